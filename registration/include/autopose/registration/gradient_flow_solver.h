#pragma once

#include <autopose/registration/extremity_roll.h>
#include <autopose/registration/invertible_fem.h>
#include <autopose/registration/limb_joints.h>
#include <autopose/registration/missing_limb.h>
#include <autopose/surface/tetrahedral_mesh.h>

#include <Eigen/Core>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace autopose {
namespace registration {

/** \brief How GradientFlowSolver minimises the posing energy (doc/posing.md "Solvers"). */
enum class PoseSolver
{
  /** Newton's method with projected per-tet Hessians, a sparse LDL^T and a line search that
    * never inverts more tets; nearest neighbours re-queried every step (pose_energy.h). */
  Newton,
  /** The paper's explicit gradient flow dx/dt = -(1/m) dE/dx (accelerated, springs implicit). */
  Explicit
};

/** \brief The similarity (or rigid) pre-alignment from the correspondences (doc/posing.md). */
struct PreAlignmentParameters
{
  /** Similarity (true: the person's size may differ from the template's) or rigid. */
  bool estimate_scale = true;
  /** With estimate_scale: > 0 = the similarity's scale (scan length per template length), rotation
    * and translation the least-squares fit for it; 0 = Umeyama's own scale, which wrong pairs bias
    * low (0.915 on the template's own body). A pose-invariant value is extremityScale
    * (extremity_scale.h: the extremity geodesics). Ignored by the rigid fit. */
  double scale = 0.0;
};

/** \brief The alignment springs (paper §3.3-3.4). Lengths are fractions of the body size L,
  * stiffnesses rates per unit of flow time. */
struct SpringParameters
{
  /** The one knob (paper Figure 5): multiplies the cloud-alignment stiffnesses K_c and K_p
    * against the elastic energy. Larger = closer fit to the scan, smaller = template shape kept. */
  double alignment_stiffness = 1.0;
  /** K_i: rate of the correspondence springs of the initial alignment (§3.3). */
  double correspondence_stiffness = 1.0;
  /** K_p relative to K_c: weight of the cloud->mesh springs. */
  double cloud_to_mesh_ratio = 1.0;
  /** Width w of the K_c falloff (fraction of L): K_c = exp (-d / (w L)^2), d squared distance
    * (paper: lambda = 1 / (w L)^2). Mesh parts farther than a few w L from any scan point are
    * not dragged (occlusion). */
  double falloff_width = 0.03;
  /** Each mesh->cloud spring pulls towards the mean of this many nearest scan points (1: the
    * nearest point, the paper). 8 averages the noise of scans with 10 mm or more but pulls clean
    * ones inside convex parts, and no noise estimate told the two apart reliably: a user's choice
    * (autopose_pose -anchor_points). */
  int cloud_neighbours = 1;
  /** Normal-line rule (degrees; >= 90: off, the paper): a mesh->cloud spring acts only when the
    * sample's nearest scan point lies within this angle of the sample's normal line (either
    * side; the template's normal carried by its control tet, setSurfaceSampleNormals). A point
    * far off to the side is a rim or another part, not the sample's own surface. 70: the best of
    * 60-90 on the benchmark subset (doc/posing.md "Normal-line rule"). */
  double cloud_normal_angle = 70.0;
  /** Scan points farther than this (fraction of L) from every sample get no cloud->mesh spring
    * (outliers, clutter). */
  double outlier_distance = 0.08;
  /** The correspondence springs' rate during the cloud stages, as a fraction of K_i (0: the
    * cloud alone decides, as in the paper). */
  double correspondence_weight_in_cloud_stage = 0.0;
};

/** \brief The elastic energy of the control volume (paper §3.2). */
struct MaterialParameters
{
  /** Young's modulus in units of K_i L^2 per unit volume (small: paper §3.2). */
  double youngs_modulus = 5e-4;
  /** Poisson ratio (large: volume kept while joints bend). */
  double poisson_ratio = 0.45;
  /** Stiff bones, soft joints (limb_joints.h; the pipeline turns it into the per-tet factor of
    * GradientFlowSolver::setTetStiffness). bone_stiffness 1: homogeneous, the paper's material. */
  LimbJointParameters limb_joints;
};

/** \brief Plastic continuation: after the cloud stage converges, the FEM rest state is set to the
  * current shape (InvertibleFEM::updateRestShape) and the cloud stage runs again. The elastic
  * energy then resists only the change of the last round, so pose and body shape follow the
  * scan (another person, clothing) while each round keeps the elements regular. */
struct PlasticParameters
{
  int rounds = 3;                 ///< plastic rounds (0: the paper's single cloud stage)
  double min_stretch = 0.6;       ///< lower bound of the accumulated stretch (singular values against the template's rest)
  double max_stretch = 1.6;       ///< its upper bound
  double stiffness_factor = 1.0;  ///< the elastic stiffness is multiplied by this each round (1: kept)
  double poisson_ratio = 0.0;     ///< Poisson ratio of the rounds, same shear modulus (< 0: MaterialParameters')
};

/** \brief When a stage ends, for both minimisers. */
struct ToleranceParameters
{
  /** Relative energy change per iteration below which a stage may end. */
  double energy = 1e-4;
  /** The tolerances are multiplied by this in the first pass of stage 1 (and its pass after a
    * re-check): it only has to bring the pose near enough to tell wrong correspondences by their
    * residual; flowing it to equilibrium pulls the body onto them. */
  double initial_alignment_factor = 20.0;
};

/** \brief The explicit gradient flow (the paper's minimiser). */
struct ExplicitFlowParameters
{
  double cfl_number = 0.9;  ///< fraction of the explicit stability bound used as the step (< 1)
  /** A stage is calm when the RMS speed of the control vertices is below this (fraction of L per
    * unit flow time) and the energy change below ToleranceParameters::energy. */
  double speed_tolerance = 1e-3;
  int max_iterations_per_stage = 3000;  ///< safety limit; reaching it is reported as not converged
  /** The nearest-neighbour pairs of both spring kinds are re-queried every this many iterations
    * and frozen in between (paper §3.4; the scan's kd-tree is built once). */
  int requery_interval = 5;
  double max_step_growth = 4.0;  ///< the step after a plastic update may grow to this multiple of the first stage's
  /** A stage that creeps (its energy fell by less than 10 x the tolerance over the last 100
    * iterations) ends from this iteration on (>= 100, the window). 200 gives a limb swinging in
    * from the extremities' start its time; a warm start begins near its answer (trackingOptions: 100). */
  int creep_from_iteration = 200;
};

/** \brief Newton's method on the same energy (PoseSolver::Newton, pose_energy.h). */
struct NewtonStageParameters
{
  /** A stage ends when the RMS step of the control vertices is below this (fraction of L; 1e-4 L
    * is 0.2 mm on a 2 m body diagonal) and the energy change below ToleranceParameters::energy. */
  double step_tolerance = 1e-4;
  /** Largest displacement of any control vertex in one step (fraction of L; <= 0: unlimited). The
    * nearest neighbours are re-queried every step and hold only near where they were found: a
    * third of falloff_width (doc/posing.md "Solvers"). */
  double max_step = 0.01;
  /** Newton minimises the stages from this one on (GradientFlowIterationInfo::stage: 1 initial
    * alignment, 2 first cloud stage and the re-check's flows, 3... the plastic rounds), the
    * explicit flow those before. 3: the stages that move the pose far pick the basin they end in
    * by their path, and from the same input Newton's first cloud stage ends in another local
    * minimum (3-4 % higher energy on a held-out scan); from a plastic round's input both reach
    * the same pose within ~1-2 mm RMS. 1: Newton everywhere except stage 1's rough passes
    * (which stop short of the pairs' equilibrium by the flow's rule); 0: those too. */
  int first_stage = 3;
  int max_iterations = 100;  ///< steps per stage; reaching it is reported as not converged
};

/** \brief The correspondences' rejection after the rough stage 1 and their re-check after the
  * first cloud stage (doc/posing.md "Re-check"). */
struct CorrespondenceRejectionParameters
{
  /** After the rough stage 1, pairs whose residual exceeds median + k * 1.4826 MAD are dropped
    * and stage 1 flows on with the rest; this is k (<= 0: no rejection). Labelled extremities are
    * kept. */
  double residual_sigmas = 3.0;
  /** After the first cloud stage (the scan alone placed the body, so a pair's residual is about
    * its own error) pairs farther than this (fraction of L) from their scan point are dropped and
    * stages 1 and 2 flow again with the rest, in place of a plastic round (<= 0: off). 0.03 =
    * falloff_width: a pair off by more pulls a part where the scan cannot pull it back. */
  double recheck_distance = 0.03;
  /** The re-check measures a pair's residual across the posed surface (along the control
    * surface's normal at its vertex) against recheck_distance, and the whole residual only
    * against springs.outlier_distance: the cloud stage cannot place a limb's surface along the
    * limb (a tube is featureless along its axis), so a residual along the surface is no evidence
    * against the pair. false: the whole residual against recheck_distance. */
  bool recheck_across_surface = false;
  /** The re-checked flow is kept only if its cloud energy is at most this fraction above the
    * first flow's (else the first is restored: the scan-placed body was wrong, e.g. crossed arms). */
  double recheck_fit_tolerance = 0.05;
};

/** \brief Roll search of the labelled extremities (doc/posing.md "Roll search"): after the first
  * cloud stage each region given by setRollRegions (a hand, a foot, the head) is turned about its
  * limb's axis and scored by its Chamfer fit to its scan points; a clear winner gets springs to its
  * turned positions during the first plastic round. Swinging an arm far by its tip leaves its roll
  * to the path, and the cloud stage alone corrects only ~40 degrees. */
struct RollSearchParameters
{
  int angles = 24;  ///< turns tried, 360 k / angles degrees (0: off)
  /** A turn is taken when its score is below (1 - margin) times the current one's. 0.18: midway
    * between a turned hand (0.77 of the current score) and the lowest minimum of every unturned
    * region on the benchmark subset (0.88). */
  double margin = 0.18;
  double stiffness = 4.0;  ///< rate of the roll springs relative to the mesh->cloud springs' K_c
  /** Geodesic radius of a region around its labelled tip, as a fraction of the template's
    * bounding-box diagonal at rest (the caller builds the regions; ~19 cm on the default template:
    * a hand up to the wrist); the region's scan points are those within this radius (fraction of
    * L) of the labelled scan point. */
  double region_radius = 0.1;
  double truncation = 0.02;  ///< truncation of the Chamfer distances of the score (fraction of L)
};

/** \brief Missing-limb search (doc/posing.md "Missing limb search"): with limb regions set
  * (setMissingLimbs: the extremities a partial labelling lacks), after the first cloud stage the
  * scan points within a limb's reach that the rest of the body does not explain are its data; the
  * limb's rest shape is swung about its root and joint onto them (articulated ICP), and a
  * placement that clearly beats the current one replaces the limb's correspondences. */
struct LimbSearchParameters
{
  int directions = 32;  ///< swing directions tried (0: off)
  int twists = 4;       ///< turns of the joint's hinge about the upper part, per direction
  /** Root radius of the limb region (built by the caller, geodesicLimbRegions): this fraction of
    * the missing tip's geodesic distance to the nearest labelled tip (a hand: up to the shoulder). */
  double root_fraction = 0.6;
  double joint_fraction = 0.75;  ///< joint (elbow) radius as a fraction of the root radius
  /** A scan point is unexplained when farther than this (fraction of L) from every posed sample
    * outside the limb: falloff_width, the cloud springs' reach (smaller takes the gaps between
    * samples and the noise for data). */
  double unexplained_distance = 0.03;
  double truncation = 0.03;  ///< truncation of the Chamfer distances of the score (fraction of L)
  /** A placement is taken when its score is below (1 - margin) times the current one's ... */
  double margin = 0.2;
  /** ... and at most this (fraction of L): a placement that fits its points more loosely is a
    * wrong one (right placements score 0.027-0.031). */
  double max_score = 0.035;
  int pairs = 12;  ///< correspondences given to a placed limb (evenly spread over its samples)
  /** Two limbs missing: > 0 takes the unexplained points and scores on a denoised copy of the scan
    * (each point the mean of its neighbours within this many times the estimated noise); 0: the
    * scan itself, since on crossed arms at sigma 15-25 mm denoising fixed as many poses as it broke. */
  double denoise_sigmas = 0.0;
  /** Two limbs missing: fill GradientFlowResult::unplaced_limbs (a limb with data that the flow
    * misplaced and no search placed). */
  bool report_unplaced = true;
};

/** \brief Parameters of the posing's deformation (paper §3.2-3.4). Every length is relative to
  * the body size L (bounding-box diagonal of the pre-aligned control volume) and every stiffness
  * is a rate (per unit of flow time), so the defaults work in any unit. Which alternative readings
  * are posed is HypothesisPolicy's (pose_hypothesis.h), not the solver's. See doc/posing.md.
  * \ingroup registration
  */
struct GradientFlowParameters
{
  /** The minimiser: Newton in the plastic rounds (newton.first_stage), the explicit flow before;
    * or the paper's explicit flow throughout (the reference). Newton: the same accuracy on every
    * case of autopose_benchmark_solver (within 0.1 mm vertex mean, 0.01 mm scan->mesh), 7 % less
    * CPU at the median (doc/benchmark_solver.md). */
  PoseSolver solver = PoseSolver::Newton;
  PreAlignmentParameters pre_alignment;
  SpringParameters springs;
  MaterialParameters material;
  PlasticParameters plastic;
  ToleranceParameters tolerances;
  ExplicitFlowParameters explicit_flow;
  NewtonStageParameters newton;
  CorrespondenceRejectionParameters rejection;
  RollSearchParameters roll;
  LimbSearchParameters limb;
};

/** \brief Per-iteration state handed to the observer (e.g. a live viewer). */
struct GradientFlowIterationInfo
{
  int stage = 0;          ///< 1 = initial alignment (correspondences), 2 = cloud alignment,
                          ///< 3... = cloud alignment after each plastic update of the rest state
  int iteration = 0;      ///< within the stage
  double energy = 0.0;    ///< total energy (elastic + springs), in the normalised frame
  double rms_speed = 0.0; ///< relative to L per unit flow time
};

/** \brief What GradientFlowSolver::solve found. */
struct GradientFlowResult
{
  Eigen::MatrixX3d positions;          ///< posed control volume vertices (input units)
  Eigen::Matrix4d pre_alignment = Eigen::Matrix4d::Identity (); ///< similarity template -> scan
  double scale = 1.0;                  ///< its scale factor
  bool converged = false;              ///< both stages met the tolerances
  int iterations[2] = {0, 0};          ///< initial alignment, cloud alignment (all rounds)
  int plastic_rounds = 0;              ///< plastic updates of the rest state done
  int rejected_correspondences = 0;    ///< dropped by the residual rejection after stage 1
  int rechecked_correspondences = 0;   ///< dropped by the re-check after the first cloud stage
  bool recheck_reverted = false;       ///< the re-checked flow fitted worse: the first one was kept
  double time_step = 0.0;              ///< flow time step used
  int inverted_tetrahedra = 0;         ///< tets with det F <= 0 at the end
  std::vector<double> energy_history;  ///< total energy at each iteration, both stages (normalised frame)
  double elastic_energy = 0.0;         ///< at the end (normalised frame)
  /** Energy of the cloud stage (PoseEnergy: elastic + springs, roll springs excluded) at the end,
    * its nearest neighbours re-queried there (normalised frame): the same function whichever
    * solver ran, so that they can be compared. */
  double final_energy = 0.0;
  double body_size = 0.0;              ///< L in input units
  std::vector<RollSearchResult> roll_searches; ///< one per roll region (empty: no search ran)
  int turned_regions = 0;              ///< regions turned by the roll search
  LimbSearchResult limb_search;        ///< the missing-limb search (starts 0: it did not run); with two
                                       ///< limbs the first one placed, else the first one searched
  std::vector<LimbSearchResult> limb_searches; ///< every limb searched, in search order (empty: none)
  double limb_noise_sigma = 0.0;       ///< two-limb search: the scan noise estimated for its denoising (scan units; 0: none)
  /** Two limbs missing (three labelled): the limbs (indices of setMissingLimbs' regions) that had
    * data (unexplained scan points, at least a quarter of the limb's share of the scan) which the
    * flow's placement did not fit (score above limb.max_score at the limb's first search), and that
    * no search placed. Such a pose is likely wrong on that limb even where it lies on the scan;
    * empty with four or five labelled, and for a limb without data (hidden in a view). */
  std::vector<int> unplaced_limbs;
  Eigen::MatrixX3d unplaced_limb_tips = Eigen::MatrixX3d (0, 3); ///< their tips on the template (rest, template units), one per row
};

/** \brief The Eigen-only core of NonRigidGradientFlowRegistration: explicit gradient flow
  * dx/dt = -(1/m) dE/dx of the control volume, E = E_elastic (InvertibleFEM) + E_align.
  * \author posing \ingroup registration
  */
class GradientFlowSolver
{
public:
  /** Called once per iteration with its figures and the current control vertex positions. */
  using Observer = std::function<void (const GradientFlowIterationInfo&, const Eigen::MatrixX3d&)>;

  GradientFlowSolver ();
  ~GradientFlowSolver ();

  /** \brief All parameters (doc/posing.md). */
  void
  setParameters (const GradientFlowParameters& parameters) { parameters_ = parameters; }
  /** \brief The parameters used by the next solve. */
  const GradientFlowParameters&
  getParameters () const { return parameters_; }

  /** \brief The control volume at rest (template pose). Its first num_surface_vertices vertices
    * are the control surface; only those are tied to the scan. */
  void
  setControlVolume (const TetrahedralMesh& volume);

  /** \brief The scan (N x 3, input units). */
  void
  setTarget (const Eigen::MatrixX3d& points);

  /** \brief Correspondences: template_points (rest pose, any points on or near the template)
    * and where they are in the scan. At least 3 non-collinear pairs.
    * \param[in] template_points one row per pair, on or near the template at rest
    * \param[in] target_points the same rows' scan points
    * \param[in] never_rejected optional, one flag per pair: true = the residual rejection after
    * the rough initial alignment never drops it (the labelled extremities: the pairs farthest
    * along the limbs, whose residual is the largest exactly when the pose change is, see
    * doc/posing.md). They still count in the median and MAD. Empty: every pair may be dropped. */
  void
  setCorrespondences (const Eigen::MatrixX3d& template_points, const Eigen::MatrixX3d& target_points,
                      const std::vector<bool>& never_rejected = std::vector<bool> ());

  /** \brief Points of the template surface where the cloud springs act, as rows of mean value
    * weights over the control surface vertices (e.g. rows of TemplateBundle::weights for a
    * subset of template vertices). Optional: without them the springs act on the control
    * vertices (the paper), which pulls a control mesh that does not lie on the template. */
  void
  setSurfaceSamples (const Eigen::MatrixXf& weights);

  /** \brief The template's surface normals at those samples, rest pose (one row per row of the
    * sample weights; any length, either sign). Optional: they enable the normal-line rule of the
    * mesh->cloud springs (SpringParameters::cloud_normal_angle); without them it is off. */
  void
  setSurfaceSampleNormals (const Eigen::MatrixX3d& normals);

  /** \brief A per-tet stiffness factor of the elastic energy (InvertibleFEM::setStiffnessScale;
    * e.g. limbStiffnessScale: stiff bones, soft joints), for both solvers. Optional: empty = a
    * homogeneous material. \throws InputError in solve when its size is not the volume's tet count. */
  void
  setTetStiffness (const Eigen::VectorXd& scale);

  /** \brief Regions of the roll search (RollSearchParameters), e.g. from
    * geodesicRollRegions around the labelled extremities; sample indices refer to
    * setSurfaceSamples' rows. Optional: none = no roll search. */
  void
  setRollRegions (const std::vector<RollRegion>& regions);

  /** \brief The limb of the extremity a partial labelling lacks (geodesicLimbRegion; its pairs
    * index setCorrespondences' rows), for the missing-limb search (LimbSearchParameters).
    * Optional: none = no search. */
  void
  setMissingLimb (const LimbRegion& region);

  /** \brief The limbs of the extremities a partial labelling lacks (geodesicLimbRegions: two when
    * three are labelled). After the first cloud stage they are searched one after the other, the
    * one with the most unexplained scan points first; a placed limb then explains its points for
    * the next one's search (doc/posing.md "Two missing limbs"). Replaces setMissingLimb's. */
  void
  setMissingLimbs (const std::vector<LimbRegion>& regions);

  /** \brief Warm start (tracking a sequence): the next solve starts from these control volume
    * positions (input units; e.g. the previous frame's GradientFlowResult::positions) with this
    * similarity as the pre-alignment (the previous GradientFlowResult::pre_alignment: the elastic
    * rest state stays the template's image under it, so frames do not drift from the template's
    * shape). It skips the pre-alignment from correspondences and the initial alignment (stage 1),
    * ignores the correspondences and the missing-limb and roll searches (there are no labelled
    * extremities), and runs the cloud stage and its plastic rounds from there. An empty matrix
    * clears it. \throws InputError in solve when the rows differ from the control volume's. */
  void
  setInitialState (const Eigen::MatrixX3d& positions, const Eigen::Matrix4d& pre_alignment);

  /** \brief Called after every iteration with the current control volume positions. */
  void
  setObserver (const Observer& observer) { observer_ = observer; }

  /** \brief Runs pre-alignment, initial alignment and cloud alignment.
    * \throws InputError for a missing or unusable input (the message says which and why)
    */
  void
  solve (GradientFlowResult& result);

  /** \brief solve up to the end of the first cloud stage (before the re-check and the plastic
    * rounds), kept paused there for resume: the race's checkpoint (doc/posing.md "Racing the
    * readings"). result is the pose there (positions, elastic_energy and inverted_tetrahedra at
    * it; final_energy is NaN: its re-query would change the state resume continues from).
    * \throws InputError as solve */
  void
  solveToFirstCloudStage (GradientFlowResult& result);

  /** \brief Continues the solve paused by solveToFirstCloudStage to the end, with the parameters,
    * inputs and observer it had: result is solve's to the bit (the solve is deterministic).
    * \throws InputError when no solve is paused, or as solve */
  void
  resume (GradientFlowResult& result);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  GradientFlowParameters parameters_;
  Observer observer_;
};

/** \brief Similarity (or rigid, estimate_scale = false) transform taking src onto dst in the
  * least-squares sense (Umeyama 1991). \throws InputError for fewer than 3 pairs. */
Eigen::Matrix4d
estimateSimilarity (const Eigen::MatrixX3d& src, const Eigen::MatrixX3d& dst, bool estimate_scale);

/** \brief Similarity transform with a given scale s taking src onto dst in the least-squares
  * sense: the rotation is Umeyama's (it does not depend on s), the translation
  * mean (dst) - s R mean (src). \throws InputError for fewer than 3 pairs or s <= 0. */
Eigen::Matrix4d
estimateSimilarityWithScale (const Eigen::MatrixX3d& src, const Eigen::MatrixX3d& dst, double scale);

} // namespace registration
} // namespace autopose

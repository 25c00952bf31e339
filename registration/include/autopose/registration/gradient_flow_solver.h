#pragma once

#include <autopose/registration/extremity_roll.h>
#include <autopose/registration/invertible_fem.h>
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

/** \brief Parameters of the gradient-flow posing (paper §3.2-3.4). Every length is relative to
  * the body size L (bounding-box diagonal of the pre-aligned control volume) and every stiffness
  * is a rate (per unit of flow time), so the defaults work in any unit. See doc/posing.md.
  * \ingroup registration
  */
struct GradientFlowParameters
{
  /** The one knob (paper Figure 5): multiplies the cloud-alignment stiffnesses K_c and K_p
    * against the elastic energy. Larger = closer fit to the scan, smaller = template shape kept. */
  double alignment_stiffness = 1.0;
  /** K_i: rate of the correspondence springs of the initial alignment (§3.3). */
  double correspondence_stiffness = 1.0;
  /** K_p relative to K_c: weight of the cloud->mesh springs. */
  double cloud_to_mesh_ratio = 1.0;
  /** Width of the K_c falloff as a fraction of L: K_c = exp (-d / (w L)^2), d squared distance
    * (paper: lambda = 1 / (w L)^2). Mesh parts farther than a few w L from any scan point are
    * not dragged (occlusion). */
  double falloff_width = 0.03;
  /** Each mesh->cloud spring pulls towards the mean of this many nearest scan points (1: the
    * nearest point, the paper). 8 averages the noise of scans with 10 mm or more but pulls clean
    * ones inside convex parts, and no noise estimate told the two apart reliably: a user's choice
    * (autopose_pose -anchor_points; doc/posing.md "Noisy scans"). */
  int cloud_neighbours = 1;
  /** Normal-line rule (degrees; >= 90: off, the paper): a mesh->cloud spring acts only when the
    * sample's nearest scan point lies within this angle of the sample's normal line (either
    * side; the template's normal carried by its control tet, setSurfaceSampleNormals). A nearest
    * point far off to the side is a rim or another part, not the sample's own surface: on single
    * views the silhouette seen from the unseen side thinned the body in every plastic round, and
    * a limb lying on another part held on to it. 70: the best of 60-90 on the benchmark subset
    * (doc/posing.md "Normal-line rule"). */
  double cloud_normal_angle = 70.0;
  /** The cloud->mesh springs are dropped for scan points farther than this (fraction of L) from
    * every control vertex (outliers, clutter). */
  double outlier_distance = 0.08;
  /** Keep the correspondence springs during cloud alignment with this fraction of K_i
    * (0: the cloud alone decides, as in the paper). */
  double correspondence_weight_in_cloud_stage = 0.0;
  /** Young's modulus of the control volume in units of K_i L^2 per unit volume (small: paper §3.2). */
  double youngs_modulus = 5e-4;
  /** Poisson ratio (large: volume kept while joints bend). */
  double poisson_ratio = 0.45;
  /** Plastic continuation: after the cloud stage converges, the FEM rest state is set to the
    * current shape (InvertibleFEM::updateRestShape) and the cloud stage runs again, this many
    * times. The elastic energy then resists only the change of the last round, so the pose and
    * body shape follow the scan (another person, clothing) while each round still keeps the
    * elements regular. 0 = the paper's single cloud stage. */
  int plastic_rounds = 3;
  /** Bounds of the accumulated plastic stretch (singular values against the template's rest). */
  double plastic_min_stretch = 0.6;
  double plastic_max_stretch = 1.6;  ///< upper bound (plastic_min_stretch: the lower)
  /** The elastic stiffness is multiplied by this at each plastic round (1 = kept). */
  double plastic_stiffness_factor = 1.0;
  /** Poisson ratio during the plastic rounds, same shear modulus (< 0: poisson_ratio). */
  double plastic_poisson_ratio = 0.0;
  /** The step after a plastic round may grow to this multiple of the first stage's step. */
  double max_step_growth = 4.0;
  /** Similarity (true: the person's size may differ from the template's) or rigid pre-alignment. */
  bool estimate_scale = true;
  /** With estimate_scale: > 0 = the similarity's scale (scan length per template length) is this,
    * rotation and translation are the least-squares fit for it; 0 = Umeyama's own scale, which
    * correspondence errors bias low (0.915 on the template's own body, doc/posing.md). A
    * pose-invariant value is extremityScale (extremity_scale.h: extremity geodesics) of an
    * ExtremaCorrespondenceEstimation; NonRigidGradientFlowRegistration takes it from its
    * correspondence estimation when it is one. Ignored by the rigid fit. */
  double pre_alignment_scale = 0.0;
  /** Fraction of the explicit stability bound used as the step (CFL number, < 1). */
  double cfl_number = 0.9;
  /** Converged when the RMS speed of the control vertices falls below this (fraction of L per
    * unit flow time) and the energy changes by less than energy_tolerance relatively. */
  double speed_tolerance = 1e-3;
  double energy_tolerance = 1e-4;  ///< relative energy change per iteration (see speed_tolerance)
  /** Both tolerances are multiplied by this for the first pass of the initial alignment (stage 1):
    * it only has to bring the pose near enough to tell wrong correspondences by their residual;
    * flowing it to equilibrium pulls the body onto them (doc/posing.md). The second
    * pass (after the rejection) and later stages use the tolerances themselves. */
  double initial_alignment_tolerance_factor = 20.0;
  /** After that rough initial alignment, correspondences whose residual exceeds
    * median + k * 1.4826 MAD are dropped and stage 1 flows on to the real tolerances with the
    * rest; this is k (<= 0: no rejection, stage 1 ends at the loose tolerances). */
  double correspondence_rejection = 3.0;
  /** Re-check of the correspondences after the first cloud stage (fraction of L; <= 0: off).
    * The scan alone has placed the body there, so a pair's residual is about its own error;
    * pairs farther than this from their scan point are dropped (labelled extremities kept) and
    * stage 1 (to the rough tolerances) and the first cloud stage flow again with the rest, in
    * place of one of the plastic_rounds. 0.03 = falloff_width, the reach
    * of the cloud springs: a pair off by more pulls a part where the scan cannot pull it back
    * (doc/posing.md "Re-check"). */
  double recheck_distance = 0.03;
  /** The re-checked flow is kept only if its cloud energy at the end of the first cloud stage is
    * at most this fraction above the first flow's (else the first is restored: the scan-placed
    * body was wrong somewhere, e.g. crossed arms). */
  double recheck_fit_tolerance = 0.05;
  /** The minimiser of the energy: Newton (tens of steps per stage) or the paper's explicit flow
    * (thousands of iterations). */
  PoseSolver solver = PoseSolver::Explicit;
  /** Newton: a stage ends when the RMS step of the control vertices is below this (fraction of
    * L; 1e-4 L is 0.2 mm on a 2 m body diagonal) and the relative energy change below
    * energy_tolerance, both times initial_alignment_tolerance_factor in the rough first pass. */
  double newton_step_tolerance = 1e-4;
  /** Newton: the largest displacement of any control vertex in one step (fraction of L; <= 0:
    * unlimited). The nearest neighbours are re-queried every step and hold only near where they
    * were found: unlimited steps jumped to a minimum of stale pairs (simulated rest pose, 20 mm
    * vertex mean against 7.9 mm with 0.01 L, a third of falloff_width; doc/posing.md "Solvers"). */
  double newton_max_step = 0.01;
  /** Newton: the initial alignment (stage 1, correspondences only) by Newton too; false: by the
    * explicit flow, whose rough first pass stops short of the pairs' equilibrium. */
  bool newton_initial_alignment = true;
  /** Newton: safety limit of steps per stage; reaching it is reported as not converged. */
  int newton_max_iterations = 100;
  /** Safety limit per stage; reaching it is reported as not converged. */
  int max_iterations_per_stage = 3000;
  /** The nearest-neighbour pairs of both spring kinds are re-queried every this many iterations
    * and frozen in between (paper §3.4; the scan's kd-tree is built once). */
  int requery_interval = 5;
  /** Roll search of the labelled extremities (doc/posing.md "Roll search"): after the first
    * cloud stage, each region given by setRollRegions (a hand, a foot, the head) is turned about
    * its limb's axis by 360 k / roll_angles degrees and scored by its Chamfer fit to its scan
    * points; a turn that beats the current placement by roll_margin gets springs from the
    * region's samples to their turned positions during the first plastic round. Swinging an arm
    * far by its tip leaves its roll to the path (arms_raised: hands turned 50-120 degrees) and the
    * cloud stage alone corrects only ~40 degrees. 0: off. */
  int roll_angles = 24;
  /** A turn is taken when its score is below (1 - roll_margin) times the current one's. 0.18:
    * midway between arms_raised's turned hand (0.77 of the current score) and the lowest
    * minimum of every unturned region on the benchmark subset (0.88: arms_crossed sigma 5 mm's
    * hand against the torso; doc/posing.md "Roll search"). */
  double roll_margin = 0.18;
  /** Rate of the roll springs relative to the mesh->cloud springs' K_c. */
  double roll_stiffness = 4.0;
  /** Geodesic radius of a region around its labelled tip, as a fraction of the template's
    * bounding-box diagonal at rest (NonRigidGradientFlowRegistration builds the regions; ~19 cm on
    * the default template: a hand up to the wrist); the ring that gives the axis reaches 30 % of
    * it further. The region's scan points are those within this radius (fraction of L) of the
    * labelled scan point. */
  double roll_region_radius = 0.1;
  /** Truncation of the Chamfer distances of the roll score (fraction of L). */
  double roll_truncation = 0.02;
  /** Missing-limb search (doc/posing.md "Missing limb search"): with a limb region set
    * (setMissingLimb: the extremity a partial labelling lacks), after the first cloud stage the
    * scan points within the limb's reach that the rest of the body does not explain are its data;
    * the template's rest shape of the limb is swung about its root and joint from
    * limb_directions x limb_twists starts (articulated ICP) onto them, and a placement that beats
    * the current one by limb_margin replaces the limb's correspondences by limb_pairs pairs to its
    * placed samples for the re-checked flow. 0: off. */
  int limb_directions = 32;
  int limb_twists = 4;  ///< turns of the joint's hinge about the upper part, per swing direction (see limb_directions)
  /** Root radius of the limb region: this fraction of the missing tip's geodesic distance to the
    * nearest labelled tip on the template (a hand: up to the shoulder). */
  double limb_root_fraction = 0.6;
  /** Joint (elbow) radius as a fraction of the root radius (geodesicLimbRegion). */
  double limb_joint_fraction = 0.75;
  /** A scan point is unexplained when farther than this (fraction of L) from every posed sample
    * outside the limb: falloff_width, the cloud springs' reach (0.01 and 0.02 L took the gaps
    * between the ~3,000 samples and the noise for data: 7,076 / 1,609 points at sigma 5 mm). */
  double limb_unexplained_distance = 0.03;
  /** Truncation of the Chamfer distances of the limb score (fraction of L). */
  double limb_truncation = 0.03;
  /** A placement is taken when its score is below (1 - limb_margin) times the current one's
    * (arms_crossed sigma 5 / 10 mm: 0.60 / 0.70). */
  double limb_margin = 0.2;
  /** ... and only when its score is at most this (fraction of L): a placement that still fits its
    * points that loosely is a wrong one (right placements score 0.027-0.031, doc/posing.md). */
  double limb_max_score = 0.035;
  /** Correspondences given to the placed limb (evenly spread over its samples). */
  int limb_pairs = 12;
  /** Two limbs missing (three labelled, setMissingLimbs with two regions): when > 0, the
    * unexplained points and the limb scores are taken on a denoised copy of the scan, each point
    * the mean of its neighbours within this many times the scan's estimated noise (estimateNoise,
    * scale-free); 0: the scan itself, the default, since on crossed-arms scans at sigma 15-25 mm
    * denoising fixed as many poses as it broke (doc/posing.md "Two missing limbs at high noise").
    * Never used with one limb missing. */
  double limb_denoise_sigmas = 0.0;
  /** Two limbs missing: fill GradientFlowResult::unplaced_limbs (a limb with data that the flow
    * misplaced and no search placed). NonRigidGradientFlowRegistration turns it off for the mirror
    * hypothesis of a four-labelled set, whose figures stay those of a four-labelled pose. */
  bool limb_report_unplaced = true;
  /** Two limbs missing (three labelled): NonRigidGradientFlowRegistration also poses the set with
    * the correspondences within either limb's region dropped before the pre-alignment (not when
    * there are none there: ExtremaMatcher puts none on the arms of a head-and-feet labelling), and keeps
    * the better fit (least elastic energy x mean scan -> mesh distance, as for left/right
    * variants). The descriptor of three distances confuses the two arms when both hands lie
    * against the body and tells them apart when the arms are free, and the fit picked the better
    * reading on every held-out scan (doc/posing.md "Two missing limbs"). The solver itself ignores it. */
  bool limb_drop_pairs_two_missing = true;
  /** Two limbs missing (three labelled), with limb_drop_pairs_two_missing: the set is also posed
    * with only its three labelled pairs (every extension pair dropped) and the better fit kept
    * (a converged pose only): at high noise the extension pairs of a head-and-feet labelling are
    * often wrong (doc/posing.md "Two missing limbs at high noise"). The solver itself ignores it. */
  bool limb_labels_only_two_missing = true;
  /** One arm missing (four labelled, the missing tip above a quarter of the template's height):
    * NonRigidGradientFlowRegistration also poses the set without the label of the missing tip's
    * mirror (mirrorTip: the other hand), as three labelled, and keeps the better fit (elastic x
    * scan -> mesh): a hand against the body often takes the other hand's label (doc/posing.md
    * "One arm missing: the mirror hypothesis"). */
  bool limb_mirror_hypothesis = true;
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
    * flow's placement did not fit (score above limb_max_score at the limb's first search), and that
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
    * mesh->cloud springs (GradientFlowParameters::cloud_normal_angle); without them it is off. */
  void
  setSurfaceSampleNormals (const Eigen::MatrixX3d& normals);

  /** \brief Regions of the roll search (GradientFlowParameters::roll_angles), e.g. from
    * geodesicRollRegions around the labelled extremities; sample indices refer to
    * setSurfaceSamples' rows. Optional: none = no roll search. */
  void
  setRollRegions (const std::vector<RollRegion>& regions);

  /** \brief The limb of the extremity a partial labelling lacks (geodesicLimbRegion; its pairs
    * index setCorrespondences' rows), for the missing-limb search (GradientFlowParameters::
    * limb_directions). Optional: none = no search. */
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

#pragma once

#include <autopose/registration/extrema_types.h>
#include <autopose/registration/hypothesis_posing.h>
#include <autopose/registration/limb_hinges.h>
#include <autopose/registration/pose_verification.h>
#include <autopose/registration/surface_detail.h>
#include <autopose/surface/mesh_sampling.h>
#include <autopose/surface/template_bundle.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace autopose {
namespace registration {

/** \brief Where the similarity pre-alignment takes its scale from. */
enum class PreAlignmentScale
{
  extremities,  ///< the extremity geodesics' ratio scan / template (pose-invariant)
  umeyama,      ///< Umeyama's least-squares fit to the correspondences (biased low by wrong pairs)
  fixed         ///< PoseOptions::fixed_scale
};

/** \brief The rules a posed template must pass to be returned as posed. */
struct AcceptanceRules
{
  /** The median scan point's distance to the posed template, as a fraction of the posed height.
    * 2 %: Gaussian noise of 25 mm RMS alone puts it at ~10 mm (0.6 % of 1.7 m); a scan of several
    * people or a diverged flow is far above. */
  double max_median_fraction = 0.02;
  /** Refuse a pose whose missing limb the scan shows but no search placed: that limb's pose is a
    * guess even where it lies on the scan. */
  bool refuse_unplaced_limbs = true;
  /** A pose whose confidence (PoseResult::pose_confidence) is below this when a competing reading
    * was posed is uncertain: that reading explains the scan almost as well (doc/verification.md).
    * It is returned posed with PoseResult::uncertain and a warning, or refused with refuse_uncertain. */
  double min_pose_confidence = kMinPoseConfidence;
  /** A pose whose kept reading leaves a larger share of the scan in unexplained regions
    * (PoseVerification::unexplained_region_fraction of its MVC image) is uncertain too: a part as
    * large as a hand is posed off its data, whatever the competitors scored (doc/verification.md). */
  double max_unexplained_region = kMaxUnexplainedRegion;
  /** A pose whose kept reading breaks the template's front/back structure (checkFrontBack: a knee or
    * an elbow bent against its joint, the head or a thigh turned against the chest beyond a person's
    * reach) is uncertain too: a body read facing backwards, wholly or in part (doc/verification.md). */
  bool check_front_back = true;
  bool refuse_uncertain = false; ///< refuse an uncertain pose instead of returning it with a warning
  /** A posed body keeps its volume (tissue is incompressible) and about its skin's area, so its
    * compactness V / A^1.5 stays near the template's (posed templates of one person: within a
    * few %). Beyond this factor either way the template was stretched over something that is no
    * one body (two people side by side, a blob) or folded into itself: refused. 1.5 leaves room
    * for the flow's own distortion and self-contact. <= 1 disables. */
  double max_compactness_change = 1.5;
};

/** \brief What seeds the posing of the next frame of a sequence (tracking; PoseResult::warmStart). */
struct WarmStart
{
  /** The posed control volume (every vertex of TemplateBundle::volume, interior ones too), scan units. */
  Eigen::MatrixX3d control_volume;
  /** The similarity template -> scan that posing started from (its scale is the person's size);
    * the elastic rest state of the next flow is the template's image under it. */
  Eigen::Matrix4d pre_alignment = Eigen::Matrix4d::Identity ();

  bool
  empty () const { return control_volume.rows () == 0; }
};

/** \brief Everything one posing needs besides the template bundle and the scan. */
struct PoseOptions
{
  int template_samples = 20000;       ///< template surface samples the correspondences live on
  std::uint64_t sample_seed = 42;     ///< their seed
  /** Scans larger than 1.5 x this are voxel-down-sampled to about this many points first: the
    * correspondence and flow stages are sized for about 20K points (the paper's scans). */
  std::size_t max_scan_points = 20000;
  ExtremaParameters extrema;          ///< the correspondence stage (paper §2.2-2.3)
  bool use_embeddings = false;        ///< also the squeezed GPS embeddings for the extremities
  bool side_hypotheses = true;        ///< pose every left/right variant the evidence cannot exclude
  double side_max_gap = 0.0;          ///< margin below which a variant is posed (<= 0: the estimator's gate)
  /** Also pose the 180-degree turned reading (hands and feet swapped) when the labelling has it and
    * the gate admitted it not: the side evidence inverts when the body is read backwards
    * (doc/verification.md "Competing readings"). */
  bool turned_reading = true;
  GradientFlowParameters flow;        ///< the deformation (paper §3.2-3.4); pre_alignment.scale is set from scale
  PreAlignmentScale scale = PreAlignmentScale::extremities; ///< the similarity's scale (flow.pre_alignment.estimate_scale false: rigid)
  double fixed_scale = 1.0;           ///< scan length per template length, for PreAlignmentScale::fixed
  HypothesisPolicy policy;            ///< alternative readings of partial labellings
  HypothesisRace race;                ///< how the primaries compete (full, or a race; doc/posing.md "Racing the readings")
  HypothesisScorer scorer = verificationScore; ///< the choice between readings (doc/verification.md)
  SurfaceDetailParameters detail;     ///< the final normal offset onto the scan
  AcceptanceRules acceptance;         ///< when a pose is refused
  PoseIterationObserver on_iteration; ///< per flow iteration (progress, pictures); may be empty
  /** Non-empty: track from it (e.g. the previous frame's PoseResult::warmStart): no samples,
    * extremities, hypotheses or pre-alignment; the cloud stage with its plastic rounds starts from
    * the given cage (GradientFlowSolver::setInitialState), then the detail step and the acceptance
    * rules. The frames of one motion must differ by a motion the cloud springs reach (a few cm per
    * frame: falloff_width of the body size); doc/sequence.md. */
  WarmStart warm_start;
  std::string template_name;          ///< named in refusals (e.g. its file); may be empty
  std::string scan_name;              ///< named in refusals; may be empty
};

/** \brief posed: the template lies on the scan; refused: see PoseResult::refusal and reason. */
enum class PoseStatus
{
  posed,
  refused
};

/** \brief Why a posing was refused. */
enum class PoseRefusal
{
  none,              ///< posed
  template_unusable, ///< the template shows no five extremities in its rest pose
  not_a_body,        ///< the scan shows no whole body (too few extremities)
  flow_failed,       ///< no hypothesis could be posed
  unplaced_limbs,    ///< a missing limb the scan shows was placed by no search
  off_the_scan,      ///< the posed template does not lie on the scan (median gate)
  not_one_body,      ///< the posed template lost its body's volume for its area (several people, a blob)
  uncertain          ///< a competing reading explains the scan almost as well (with AcceptanceRules::refuse_uncertain)
};

/** \brief One timed stage of the posing. */
struct StageTime
{
  std::string name;  ///< e.g. "correspondences"
  double ms = 0.0;   ///< wall time
};

/** \brief The outcome of poseTemplate: the posed mesh and everything a report needs. */
struct PoseResult
{
  PoseStatus status = PoseStatus::refused;
  PoseRefusal refusal = PoseRefusal::none;
  std::string reason;            ///< a sentence for a person (empty when posed without remark)
  std::vector<std::string> warnings; ///< what a posed result should be read with (e.g. kept unplaced limbs)
  double confidence = 0.0;       ///< the labelling's confidence (0..1)
  double side_confidence = 0.0;  ///< its left/right confidence (0..1)
  bool side_undecided = false;   ///< left/right variants were posed
  /** Posed from PoseOptions::warm_start: no labelling ran (confidence, side_confidence and the
    * extremities stay empty; pose_confidence is 0). */
  bool tracked = false;

  TriangleMesh posed;            ///< the posed template (template vertex order and faces), after the detail step
  TriangleMesh posed_control;    ///< the posed control surface
  GradientFlowResult flow;       ///< the kept hypothesis's flow
  bool converged = false;        ///< the kept flow met its tolerances

  HypothesisChoice choice;       ///< every hypothesis posed, the fits and the chosen one
  pcl::Correspondences correspondences; ///< the chosen primary's pairs (template sample -> scan point)
  std::shared_ptr<const MeshSamples> samples;  ///< the template samples the pairs index
  LabelledExtremities template_extremities;    ///< on the samples
  LabelledExtremities scan_extremities;        ///< on the scan, as labelled (swap_mask 0)
  double pre_alignment_scale = 0.0;            ///< the scale given to the flow (0: Umeyama's)
  std::vector<std::string> unplaced_limbs;     ///< names of the missing limbs no search placed

  Eigen::MatrixX3d scan;         ///< the scan posed against (after down-sampling)
  std::size_t scan_points_given = 0; ///< points of the scan as given
  Eigen::VectorXd scan_to_mesh;  ///< every scan point's distance to the posed template
  double median_scan_to_mesh = 0.0; ///< its median
  double posed_height = 0.0;     ///< the posed template's largest bounding-box extent
  /** The posed template's volume / area^1.5 over the template's (AcceptanceRules::max_compactness_change);
    * 0 when the posing stopped before it was computed. */
  double compactness_ratio = 0.0;
  std::vector<StageTime> stage_times; ///< correspondences, gradient flow + MVC, acceptance
  /** The pose's confidence (doc/verification.md): 1 - kept score / best competing reading's score
    * when several left/right readings were posed, else the labelling's confidence. */
  double pose_confidence = 0.0;
  int competitor_swap_mask = -1;       ///< the best competing reading (-1: none posed)
  /** pose_confidence below AcceptanceRules::min_pose_confidence, unexplained_region above
    * AcceptanceRules::max_unexplained_region, or front_back with a reversed part (a warning says which) */
  bool uncertain = false;
  double unexplained_region = 0.0;     ///< the kept reading's PoseVerification::unexplained_region_fraction (MVC image)
  FrontBackCheck front_back;           ///< checkFrontBack of the kept reading's MVC image (AcceptanceRules::check_front_back)
  /** Per posed vertex (after the detail step): distance to the nearest scan point, scan units. */
  Eigen::VectorXd vertex_scan_distance;
  std::vector<std::uint8_t> vertex_supported; ///< per posed vertex: 1 when a scan point is within support_distance
  double support_distance = 0.0;       ///< PoseVerificationParameters::support_fraction x the posed height
  double supported_fraction = 0.0;     ///< supported share of the template's vertices
  std::array<double, 5> extremity_support{}; ///< supported share near each extremity (extremitySupport; NaN: none)

  /** What seeds the next frame (PoseOptions::warm_start): the posed cage and its pre-alignment;
    * empty when no flow ran. A refused result's seed is given too: the caller decides. */
  WarmStart
  warmStart () const;
  /** The kept fit (null when none posed). */
  const CorrespondenceHypothesisFit*
  chosenFit () const;
  /** The chosen primary's left/right swap mask (0 when there was no choice). */
  int
  chosenSwapMask () const;
};

/** \brief The whole posing method (paper §2-3) on one scan: template samples, extremity
  * correspondences and their scale, hypotheses (left/right variants and the readings of partial
  * labellings), the gradient flow of each, the choice, the surface detail, the acceptance rules.
  * A scan that cannot be posed gives a refused result with a reason, never an exception; a bundle
  * without a control volume or a scan with NaN points (bad input) throws InputError. */
PoseResult
poseTemplate (const TemplateBundle& bundle, const pcl::PointCloud<pcl::PointXYZ>& scan, const PoseOptions& options = PoseOptions ());

/** \brief Stretch bounds of a tracked frame's rest against the template (PlasticParameters'
  * min_stretch, max_stretch): the template's shape within +-5 %, the proportions a person differs
  * from it by beyond the similarity; wider bounds let each frame's pose become the next one's rest
  * shape, which carries its error along (doc/sequence.md). */
constexpr std::pair<double, double> kTrackingRestStretch{0.95, 1.05};

/** \brief The most iterations a tracked frame's flow runs (ExplicitFlowParameters::
  * max_iterations_per_stage): 1.5 x the creeping test's window of 100, within which a start near
  * its answer settles; a flow still moving then (a fast limb) is continued by the next frame from
  * where it stopped, with its motion predicted, instead of holding this frame to 0.3 s of CPU. */
constexpr int kTrackingIterations = 150;

/** \brief The options that track the next frame from previous (a posed or refused result with a
  * flow): base with warm_start = previous.warmStart () and no plastic rounds besides the warm
  * start's own. That start is a plastic round from the previous pose with the rest's stretch
  * within kTrackingRestStretch of the template and the material's Poisson ratio (volume kept), so
  * further rounds only repeat it for a change of one frame, and at most kTrackingIterations
  * iterations (doc/sequence.md). The flow's stages may end by their
  * creeping test from iteration 100 (ExplicitFlowParameters::creep_from_iteration): the start is
  * near the answer, no limb has to swing in from afar. */
PoseOptions
trackingOptions (const PoseOptions& base, const PoseResult& previous);

/** rief trackingOptions from a warm start (e.g. one saved by autopose_pose_sequence). */
PoseOptions
trackingOptions (const PoseOptions& base, const WarmStart& warm);

/** \brief Writes the posed template as binary PLY, whole or not at all, with the per-vertex support
  * as vertex properties when the result has it: "supported" (uchar 0/1) and "scan_distance"
  * (float, scan units). autopose_pose and autopose_benchmark_pose write the same file with it.
  * \throws FileError naming the file */
void
savePosedTemplatePLY (const std::string& path, const PoseResult& result);

/** \brief The fit figures of a posed result as lines of text (Ceres' BriefReport in spirit): the
  * variants and their scores, iterations, rejections, searches, the kept reading.
  * \param[in] length formats a length in the scan's unit for people (e.g. "4.1 mm") */
std::string
poseReport (const PoseResult& result, const std::function<std::string (double)>& length);

} // namespace registration
} // namespace autopose

#pragma once

#include <autopose/registration/pose_hypothesis.h>
#include <autopose/registration/surface_detail.h>
#include <autopose/surface/template_bundle.h>

#include <array>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace autopose {
namespace registration {

/** \brief How one primary hypothesis posed, with the alternative reading that was kept for it
  * (NonRigidGradientFlowRegistration::getHypothesisFits). Energies are in the flow's normalised frame. */
struct CorrespondenceHypothesisFit
{
  int swap_mask = 0;              ///< left/right variant (bit 0: hands, bit 1: feet swapped), -1 = given set
  bool posed = false;             ///< the flow ran
  double energy = 0.0;            ///< total energy at the end (elastic + springs)
  double elastic_energy = 0.0;    ///< elastic part at the end
  double scan_to_mesh = 0.0;      ///< mean scan -> posed template (MVC image) distance, input units
  int inverted_tetrahedra = 0;    ///< inverted control tetrahedra at the end
  std::size_t correspondences = 0;///< used (after filtering and drops)
  std::string error;              ///< why it was not posed (empty when posed)
  bool limb_pairs_dropped = false;     ///< kept: the reading without the missing limbs' pairs (or labels only)
  bool extension_pairs_dropped = false;///< kept: the reading with the three labels alone
  bool mirror_label_dropped = false;   ///< kept: the reading without the missing hand's mirror label
  double score = 0.0;             ///< what the choice minimises (HypothesisScorer; 0 without a choice); estimated when raced_out
  /** The kept reading's score at the race's checkpoint (HypothesisRace::checkpoint); NaN when the
    * reading was not scored there (a single reading, or a flow that did not reach it). */
  double early_score = std::numeric_limits<double>::quiet_NaN ();
  /** Its scores at both checkpoints, in RaceCheckpoint order; NaN where it was not scored (the
    * second checkpoint only with HypothesisRace::measure_both). */
  std::array<double, 2> checkpoint_scores{{std::numeric_limits<double>::quiet_NaN (), std::numeric_limits<double>::quiet_NaN ()}};
  /** Posed only to the race checkpoint: its early score was beyond the race margin of the best
    * one's. Its score is then estimated from its early ratio to the kept reading
    * (HypothesisRace::final_exponent; doc/posing.md "Racing the readings"). */
  bool raced_out = false;
  double cpu_ms = 0.0;            ///< process CPU time of this primary's solves and scores (its alternatives included)
};

/** \brief How the primary hypotheses compete (PoseOptions::race; doc/posing.md "Racing the readings"). */
enum class HypothesisSchedule
{
  full,  ///< every primary posed to the end of the flow
  race   ///< the first primary posed to the end; each other one to the checkpoint first, and on only when close
};

/** \brief Where the race scores the readings on their way (GradientFlowSolver::solve's stages). */
enum class RaceCheckpoint
{
  initial_alignment,  ///< the end of stage 1, the correspondence springs alone
  first_cloud_stage   ///< the end of the first cloud stage, before the re-check and the plastic rounds
};

/** \brief The race between the primaries (doc/posing.md "Racing the readings"): the first one is
  * posed to the end and scored at the checkpoint on the way; every other one is solved to the checkpoint, scored there,
  * and posed to the end (from the start: the same result as the full schedule) only when its early
  * score is at most margin x the best early score so far. The ratios need positive scores: with a
  * scorer that gives a score <= 0 every reading is posed to the end. */
struct HypothesisRace
{
  /** race: on every case of doc/benchmark_solver.md it keeps the full schedule's reading and pose. */
  HypothesisSchedule schedule = HypothesisSchedule::race;
  RaceCheckpoint checkpoint = RaceCheckpoint::first_cloud_stage;  ///< where the readings are scored
  /** Score every fully posed reading at both checkpoints (checkpoint_scores; for the benchmarks
    * that measure the race's evidence); else only at the race's. */
  bool measure_both = false;
  /** A dropped reading's final score ratio to the kept one is estimated as its early ratio to the
    * power of this: on every development reading of doc/benchmark_solver.md and
    * doc/benchmark_race.md whose early ratio exceeded the margin, the final ratio was at least the
    * early one to the power 0.415 (early ratios of 2-256 ended at 3.3-16), so the estimate does
    * not overstate the confidence there. */
  double final_exponent = 0.4;
  /** Largest early-score ratio (reading / best) that still continues to the full solve. On the
    * development readings a ranking changed after the checkpoint only within an early ratio of 1.2
    * (the kept reading behind there); 2 leaves a factor 1.7 over it, and 2^final_exponent = 1.32
    * keeps a dropped reading's estimated confidence above kMinPoseConfidence (1 / 1.32 < 0.8). */
  double margin = 2.0;
};

/** \brief Called once per flow iteration with the control volume's vertices (input units). */
using PoseIterationObserver = std::function<void (const GradientFlowIterationInfo&, const Eigen::MatrixX3d&)>;

/** \brief What every hypothesis of one posing shares. */
struct HypothesisPosingContext
{
  const TemplateBundle* bundle = nullptr;   ///< template, control volume, mean value weights
  const Eigen::MatrixX3d* source = nullptr; ///< template points at rest that index_query indexes
  const Eigen::MatrixX3d* scan = nullptr;   ///< the scan (index_match)
  GradientFlowParameters flow;              ///< the flow's parameters
  HypothesisPolicy policy;                  ///< alternative readings of partial labellings
  HypothesisScorer scorer = elasticFitScore;///< the choice between readings (least wins)
  /** Applied to every hypothesis's pairs before posing (e.g. PCL rejectors); may be empty. */
  std::function<LabelledCorrespondences (const LabelledCorrespondences&)> filter;
  PoseIterationObserver on_iteration;       ///< progress and pictures; may be empty
  HypothesisRace race;                      ///< how the primaries compete
};

/** \brief Every hypothesis posed and the choice between them. */
struct HypothesisChoice
{
  std::vector<PoseHypothesis> hypotheses;   ///< primaries first in their order, then alternatives as posed
  std::vector<HypothesisOutcome> outcomes;  ///< one per hypothesis
  std::vector<std::array<double, 2>> checkpoint_scores; ///< one per hypothesis: its scores at the checkpoints (RaceCheckpoint order; NaN where it was not scored)
  std::vector<CorrespondenceHypothesisFit> fits; ///< one per primary, with its kept alternative's figures
  int chosen_primary = -1;                  ///< index into fits (-1: none posed)
  int chosen = -1;                          ///< index into hypotheses / outcomes (-1: none posed)
  std::string error;                        ///< why none posed (empty when one did)
};

/** \brief Poses the template with one hypothesis: filter, drops of its kind, pre-alignment,
  * gradient flow with its searches, and the MVC image. A flow that diverges ends as not posed. */
HypothesisOutcome
poseHypothesis (const HypothesisPosingContext& context, const PoseHypothesis& hypothesis);

/** \brief Poses the template from an initial cage (tracking): the cloud stage and plastic rounds
  * from positions with pre_alignment (GradientFlowSolver::setInitialState), and the MVC image; the
  * context's source is not used. A flow that diverges ends as not posed. */
HypothesisOutcome
poseFromInitialState (const HypothesisPosingContext& context, const Eigen::MatrixX3d& positions,
                      const Eigen::Matrix4d& pre_alignment);

/** \brief Poses every primary hypothesis and, for each posed one of a partial labelling, its
  * alternative readings; keeps the least score among each primary's readings, then among the
  * primaries. Scores are computed only when there is more than one reading to choose from; with
  * several primaries every reading is also scored at the race checkpoint (early_score), and under
  * HypothesisSchedule::race a primary far behind there is not posed further (raced_out). */
HypothesisChoice
poseHypotheses (const HypothesisPosingContext& context, const std::vector<PoseHypothesis>& primaries);

} // namespace registration
} // namespace autopose

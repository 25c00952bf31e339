#pragma once

#include <autopose/registration/pose_hypothesis.h>
#include <autopose/registration/surface_detail.h>
#include <autopose/surface/template_bundle.h>

#include <functional>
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
  double score = 0.0;             ///< what the choice minimises (HypothesisScorer; 0 without a choice)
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
};

/** \brief Every hypothesis posed and the choice between them. */
struct HypothesisChoice
{
  std::vector<PoseHypothesis> hypotheses;   ///< primaries first in their order, then alternatives as posed
  std::vector<HypothesisOutcome> outcomes;  ///< one per hypothesis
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
  * primaries. Scores are computed only when there is more than one reading to choose from. */
HypothesisChoice
poseHypotheses (const HypothesisPosingContext& context, const std::vector<PoseHypothesis>& primaries);

} // namespace registration
} // namespace autopose

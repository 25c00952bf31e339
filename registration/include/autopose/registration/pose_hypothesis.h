#pragma once

#include <autopose/common/triangle_mesh.h>
#include <autopose/registration/extrema_types.h>
#include <autopose/registration/gradient_flow_solver.h>
#include <autopose/surface/template_bundle.h>

#include <pcl/correspondence.h>

#include <Eigen/Core>

#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace autopose {
namespace registration {

/** \brief Label of a correspondence that is not a labelled extremity (an extended pair). */
constexpr int kExtendedPair = -1;
/** \brief Label of a correspondence that is exact but names no extremity (e.g. ground-truth pairs). */
constexpr int kExactPair = kNumExtremities;

/** \brief Correspondences template point -> scan point with explicit labels.
  *
  * A labelled pair (label >= 0) is never dropped by the flow's residual rejection. When one to
  * five pairs are labelled they are the extremity tips that the roll and missing-limb searches
  * start from; more are exact pairs with no search. */
struct LabelledCorrespondences
{
  pcl::Correspondences pairs;  ///< index_query: template point, index_match: scan point
  std::vector<int> labels;     ///< per pair: Extremity (0..4), kExactPair, or kExtendedPair

  /** The pairs labelled by PCL's in-band convention: distance 0 = labelled (kExactPair), as
    * ExtremaCorrespondenceEstimation writes its extremities and CorrespondenceRejectorExtrema keeps them. */
  static LabelledCorrespondences
  fromDistanceConvention (const pcl::Correspondences& pairs);

  /** Number of labelled pairs. */
  std::size_t
  numLabelled () const;

  /** Pair j is labelled. */
  bool
  isLabelled (std::size_t j) const { return labels[j] != kExtendedPair; }
};

/** \brief Where a hypothesis comes from; each kind is solved the way its reading needs. */
enum class HypothesisKind
{
  given,                 ///< a correspondence set given by the caller
  side_variant,          ///< a left/right variant of the labelling (swap_mask; 0 = as labelled)
  limb_pairs_dropped,    ///< three labelled: the two missing limbs' extended pairs dropped
  labels_only,           ///< three labelled: every extended pair dropped, only the labels kept
  mirror_label_dropped   ///< four labelled: the label of the missing hand's mirror dropped
};

/** \brief A short name of a hypothesis kind for reports ("side variant", ...). */
const char*
hypothesisKindName (HypothesisKind kind);

/** \brief One reading of the scan to pose: correspondences with labels and how to solve them. */
struct PoseHypothesis
{
  LabelledCorrespondences correspondences;        ///< the pairs the flow starts from
  HypothesisKind kind = HypothesisKind::given;    ///< its origin
  int swap_mask = -1;    ///< left/right variant (bit 0: hands, bit 1: feet swapped); -1: not a variant
  int parent = -1;       ///< the primary hypothesis this one reads differently (-1: it is a primary)
  bool require_converged = false;  ///< kept only when its flow converged (labels only: three springs can creep)
};

/** \brief A hypothesis after solving: the flow's result and the posed template (MVC image). */
struct HypothesisOutcome
{
  bool posed = false;                 ///< the flow ran to its end
  std::string error;                  ///< why not (empty when posed)
  GradientFlowResult flow;            ///< the flow's result
  TriangleMesh posed_template;        ///< the control volume's MVC image (before the surface detail)
  pcl::Correspondences used;          ///< the pairs the flow used (after filtering and drops)
  double scan_to_mesh = std::numeric_limits<double>::quiet_NaN (); ///< mean scan -> posed template, input units (set by the scorer)
  double score = 0.0;                 ///< what the choice minimises (0 when there was no choice)
};

/** \brief Scores a posed hypothesis against the scan; the least score is kept. It may fill the
  * outcome's figures (scan_to_mesh). Called only when there is a choice to make. */
using HypothesisScorer = std::function<double (const PoseHypothesis&, HypothesisOutcome&, const Eigen::MatrixX3d& scan)>;

/** \brief The default score: mean scan -> posed template distance x elastic energy. A wrong
  * reading (a left/right swap, a limb on the wrong data) leaves scan parts unexplained and twists
  * limbs, which raises both; the total energy is no measure, since the mesh -> cloud springs fade
  * with distance. */
double
elasticFitScore (const PoseHypothesis& hypothesis, HypothesisOutcome& outcome, const Eigen::MatrixX3d& scan);

/** \brief Which alternative readings of a partial labelling are also posed. */
struct HypothesisPolicy
{
  /** Three labelled (two limbs missing): also pose with the two limbs' extended pairs dropped. The
    * descriptor of three distances cannot tell one missing arm from the other. */
  bool limb_pairs_dropped = true;
  /** Three labelled: also pose with the three labels alone (with limb_pairs_dropped): under heavy
    * noise the few extended pairs on the lower legs are tens of mm off. */
  bool labels_only = true;
  /** Four labelled, a hand missing: also pose without the other hand's label, both arms searched.
    * A hand tucked against the body often has its partner close by, whose pairs hold it wrong. */
  bool mirror_label_dropped = true;
};

/** \brief The alternative readings of a posed primary hypothesis of a partial labelling (none for
  * five labelled), in the order they are posed.
  * \param[in] primary a hypothesis with parent -1
  * \param[in] index its index among the primaries (the alternatives' parent)
  * \param[in] source template points at rest that the pairs' index_query index
  * \param[in] template_mesh the template at rest (Y up: arms are above a quarter of its height)
  * \param[in] flow the flow's parameters (limb search fractions; no search: no alternative) */
std::vector<PoseHypothesis>
partialLabellingAlternatives (const PoseHypothesis& primary, int index, const Eigen::MatrixX3d& source,
                              const TriangleMesh& template_mesh, const GradientFlowParameters& flow,
                              const HypothesisPolicy& policy);

/** \brief The flow parameters a hypothesis is solved with: the given ones, with the drop of the
  * missing limbs' pairs only for the dropped readings, and the mirror reading's two-limb search
  * without denoising or unplaced-limb report (those belong to a three-labelling of the scan). */
GradientFlowParameters
hypothesisFlowParameters (const GradientFlowParameters& flow, const PoseHypothesis& hypothesis);

} // namespace registration
} // namespace autopose

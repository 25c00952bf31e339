// Hypotheses as values: labelled correspondences, the alternative readings of a partial labelling,
// the default score.
#include <autopose/registration/pose_hypothesis.h>
#include <autopose/registration/mesh_distance.h>
#include <autopose/registration/missing_limb.h>

#include <algorithm>

namespace autopose {
namespace registration {

LabelledCorrespondences
LabelledCorrespondences::fromDistanceConvention (const pcl::Correspondences& pairs)
{
  LabelledCorrespondences out;
  out.pairs = pairs;
  out.labels.reserve (pairs.size ());
  for (const pcl::Correspondence& c : pairs)
    out.labels.push_back (c.distance == 0.0f ? kExactPair : kExtendedPair);
  return out;
}

std::size_t
LabelledCorrespondences::numLabelled () const
{
  return static_cast<std::size_t> (std::count_if (labels.begin (), labels.end (), [] (int l) { return l != kExtendedPair; }));
}

const char*
hypothesisKindName (HypothesisKind kind)
{
  switch (kind)
  {
    case HypothesisKind::given: return "given";
    case HypothesisKind::side_variant: return "side variant";
    case HypothesisKind::limb_pairs_dropped: return "missing limbs' pairs dropped";
    case HypothesisKind::labels_only: return "labels only";
    case HypothesisKind::mirror_label_dropped: return "mirror's label dropped";
  }
  return "?";
}

double
elasticFitScore (const PoseHypothesis&, HypothesisOutcome& outcome, const Eigen::MatrixX3d& scan)
{
  outcome.scan_to_mesh = pointToMeshDistances (outcome.posed_template, scan).mean ();
  return outcome.scan_to_mesh * std::max (outcome.flow.elastic_energy, 1e-300);
}

GradientFlowParameters
hypothesisFlowParameters (const GradientFlowParameters& flow, const PoseHypothesis& hypothesis)
{
  GradientFlowParameters p = flow;
  if (hypothesis.kind == HypothesisKind::mirror_label_dropped)
  {
    // Four labelled read as three: its two-limb search as for four (no denoised data), and no
    // unplaced-limb report, which belongs to a scan labelled with three.
    p.limb.denoise_sigmas = 0.0;
    p.limb.report_unplaced = false;
  }
  return p;
}

namespace {

/** Four labelled, a hand missing: the reading without the label of the missing hand's mirror, or
  * false when the missing limb is a foot (the legs need the other foot's label) or not found. */
bool
mirrorReading (const PoseHypothesis& primary, const Eigen::MatrixX3d& source, const TriangleMesh& tm,
               const GradientFlowParameters& flow, pcl::Correspondences& three, std::vector<int>& three_labels)
{
  const LabelledCorrespondences& set = primary.correspondences;
  std::vector<std::size_t> label_rows;
  Eigen::MatrixX3d tips (4, 3);
  for (std::size_t j = 0; j < set.pairs.size () && label_rows.size () < 4; ++j)
  {
    const pcl::Correspondence& c = set.pairs[j];
    if (set.isLabelled (j) && c.index_query >= 0 && static_cast<Eigen::Index> (c.index_query) < source.rows ())
    {
      tips.row (static_cast<Eigen::Index> (label_rows.size ())) = source.row (c.index_query);
      label_rows.push_back (j);
    }
  }
  if (label_rows.size () != 4)
    return false;
  LimbRegion missing;
  geodesicLimbRegion (tm, std::vector<int> (), tips, Eigen::MatrixX3d (0, 3), flow.limb.root_fraction,
                      flow.limb.joint_fraction, missing);
  // The template stands Y up: a foot's tip lies at the bottom.
  const double floor = tm.vertices.col (1).minCoeff (), height = tm.vertices.col (1).maxCoeff () - floor;
  const bool arm = missing.tip.allFinite () && missing.tip (1) - floor > 0.25 * height;
  const int mirror = arm ? mirrorTip (tm, tips, missing.tip) : -1;
  if (mirror < 0)
    return false;
  three.clear ();
  three_labels.clear ();
  for (std::size_t j = 0; j < set.pairs.size (); ++j)
    if (j != label_rows[static_cast<std::size_t> (mirror)])
    {
      three.push_back (set.pairs[j]);
      three_labels.push_back (set.labels[j]);
    }
  return true;
}

} // namespace

std::vector<PoseHypothesis>
partialLabellingAlternatives (const PoseHypothesis& primary, int index, const Eigen::MatrixX3d& source,
                              const TriangleMesh& template_mesh, const GradientFlowParameters& flow,
                              const HypothesisPolicy& policy)
{
  std::vector<PoseHypothesis> out;
  if (flow.limb.directions <= 0)
    return out;  // no limb search: no reading differs
  const std::size_t labelled = primary.correspondences.numLabelled ();
  PoseHypothesis alt;
  alt.swap_mask = primary.swap_mask;
  alt.parent = index;
  if (labelled == 3 && policy.limb_pairs_dropped)
  {
    alt.correspondences = primary.correspondences;
    alt.kind = HypothesisKind::limb_pairs_dropped;
    out.push_back (alt);
    if (policy.labels_only)
    {
      alt.kind = HypothesisKind::labels_only;
      alt.require_converged = true;
      out.push_back (alt);
    }
  }
  if (labelled == 4 && policy.mirror_label_dropped && template_mesh.numVertices () > 0)
  {
    alt.kind = HypothesisKind::mirror_label_dropped;
    if (mirrorReading (primary, source, template_mesh, flow, alt.correspondences.pairs, alt.correspondences.labels))
      out.push_back (alt);
  }
  return out;
}

} // namespace registration
} // namespace autopose

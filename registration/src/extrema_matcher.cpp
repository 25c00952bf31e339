#include <autopose/registration/extrema_extension.h>
#include <autopose/registration/extrema_matcher.h>
#include <autopose/registration/extrema_mesh_graph.h>
#include <autopose/registration/extremity_shape.h>

#include <pcl/console/print.h>

#include <algorithm>
#include <numeric>
#include <sstream>

namespace autopose {
namespace registration {

namespace {
/** Both hands missing: extended pairs only this near a labelled foot, as a fraction of the template's
  * head-foot geodesic distance (the knee lies at about 0.28). */
constexpr double kLowerLegReach = 0.3;
} // namespace

bool
ExtremaMatcher::setTemplate (const Eigen::MatrixX3d& points, const Eigen::MatrixXd* embedding,
                             const std::array<int, kNumExtremities>* labels, const BodyGraph* graph)
{
  template_ready_ = false;
  template_result_ = LabelledExtremities ();
  message_.clear ();
  analyseTemplateBody (points, embedding, parameters_, graph, template_);
  if (template_.graph.size () < 10 || template_.eccentricity <= 0.0) {
    std::ostringstream s;
    s << "the template has " << points.rows () << " points, of which too few form a connected body";
    message_ = s.str ();
    return (false);
  }
  if (labels) {
    std::array<int, kNumExtremities> nodes;
    for (int e = 0; e < kNumExtremities; ++e) {
      const int i = (*labels)[static_cast<std::size_t> (e)];
      const int v = i >= 0 && i < points.rows () ? template_.graph.node_of_point[static_cast<std::size_t> (i)] : -1;
      if (v < 0) {
        std::ostringstream s;
        s << "template extremity " << extremityName (e) << " = point " << i
          << " is not a usable template point (valid: 0.." << points.rows () - 1 << ", on the main body)";
        message_ = s.str ();
        return (false);
      }
      nodes[static_cast<std::size_t> (e)] = v;
    }
    labelTemplateFromNodes (template_, nodes, template_body_);
    template_result_.index = *labels;
  }
  else {
    if (!labelTemplateByRestPose (template_, parameters_, template_body_, message_))
      return (false);
    for (int e = 0; e < kNumExtremities; ++e)
      template_result_.index[static_cast<std::size_t> (e)] =
          template_.graph.representative[static_cast<std::size_t> (template_body_.node[static_cast<std::size_t> (e)])];
  }
  for (int e = 0; e < kNumExtremities; ++e)
    template_result_.position[static_cast<std::size_t> (e)] =
        points.row (template_result_.index[static_cast<std::size_t> (e)]).transpose ();
  addFrontLandmark (template_.graph, template_body_);
  template_result_.complete = true;
  template_result_.accepted = true;
  template_result_.confidence = 1.0;
  template_result_.side_confidence = std::min (1.0, std::min (std::abs (template_body_.hand_side), std::abs (template_body_.foot_side)));
  std::vector<int> seeds (template_body_.node.begin (), template_body_.node.end ());
  template_nodes_ = farthestPointNodes (template_.graph, seeds, std::max (parameters_.num_correspondences, kNumExtremities));
  template_ready_ = true;
  return (true);
}

bool
ExtremaMatcher::match (const Eigen::MatrixX3d& points, const Eigen::MatrixXd* embedding, std::vector<ExtremaPair>& pairs)
{
  pairs.clear ();
  scan_result_ = LabelledExtremities ();
  matched_result_ = LabelledExtremities ();
  if (!template_ready_) {
    scan_result_.message = "no labelled template (setTemplate failed or was not called)";
    return (false);
  }
  analyseBody (points, embedding, parameters_, scan_);
  if (scan_.graph.size () < 10 || scan_.eccentricity <= 0.0) {
    for (int e = 0; e < kNumExtremities; ++e)
      scan_result_.missing.push_back (static_cast<Extremity> (e));
    std::ostringstream s;
    s << "the scan has " << points.rows () << " points, of which too few form a connected body; missing: all five";
    scan_result_.message = s.str ();
    return (false);
  }
  labelScanExtremities (template_body_, scan_, parameters_, scan_body_, scan_result_);
  // A retry's analysis replaces the scan's only when it labels all five and passes every gate.
  auto adopt_if_complete = [&] (BodyAnalysis& retry, const ExtremaParameters& retry_parameters) {
    if (retry.graph.size () < 10 || !(retry.eccentricity > 0.0) || retry.candidates.empty ())
      return;
    LabelledBody retry_body;
    LabelledExtremities retry_result;
    labelScanExtremities (template_body_, retry, retry_parameters, retry_body, retry_result);
    if (retry_result.accepted && retry_result.complete)
    {
      scan_ = std::move (retry);
      scan_body_ = retry_body;
      scan_result_ = retry_result;
    }
  };
  if (!scan_result_.complete && parameters_.contact_retry_gap > 0.0 && !parameters_.graph.cut_contacts && !scan_.refined)
  {
    // Fewer than five: a forearm or hand against the body links the two surfaces in the graph, and
    // the geodesic distances through the contact are too short for the five to fit. Cut the edges
    // that span air (on a copy of this graph) and label again; taken only when all five are
    // labelled and pass every gate. Before the finer graph (half the cost), and not on a body
    // analysed on the finer graph already.
    ExtremaParameters contact = parameters_;
    contact.graph.cut_contacts = true;
    contact.graph.contact_gap = parameters_.contact_retry_gap;
    contact.refine_factor = 1.0;
    BodyAnalysis cut;
    AnalysisStop stop;
    stop.min_strong_peaks = kNumExtremities;
    stop.strong_only = true;
    stop.graph = &scan_.graph;
    analyseBody (points, embedding, contact, stop, cut);
    adopt_if_complete (cut, contact);
  }
  if (!scan_result_.complete && parameters_.finer_retry && parameters_.refine_factor > 1.0 && !scan_.refined)
  {
    // Fewer than five labelled: a hand tucked against the body (crossed arms) may only separate
    // from it on a finer graph. The finer labelling is taken
    // only when it labels all five and passes every gate of a five-labelling. (A body analysed
    // on the finer graph already was labelled there: the same analysis would be repeated.)
    // The finer analysis is built once: analyseBody may have made it already (and not kept it);
    // otherwise it stops before the candidates' fields when fewer than five peaks are strong
    // enough, since then no five can be labelled there.
    const ExtremaParameters fine = finerGraphParameters (parameters_);
    BodyAnalysis finer;
    if (scan_.unused_finer)
      finer = std::move (*scan_.unused_finer);
    else {
      AnalysisStop stop;
      stop.min_strong_peaks = kNumExtremities;
      stop.strong_only = true;
      analyseBody (points, embedding, fine, stop, finer);
    }
    finer.refined = true;  // kept only if adopted
    adopt_if_complete (finer, fine);
  }
  scan_.unused_finer.reset ();  // not kept with the scan's analysis
  if ((scan_result_.accepted || scan_result_.side_undecided) && parameters_.check_body_shape)
    refuseIfNoBodyShape ();
  matched_body_ = scan_body_;
  matched_result_ = scan_result_;
  if (!scan_result_.accepted)
    return (false);
  extend (pairs);
  return (true);
}

void
ExtremaMatcher::refuseIfNoBodyShape ()
{
  // A blob or a ball has geodesic extremities too, and five of them can fit the template's
  // distances; but a scan samples a surface, and a body's hands and feet are the tips of limbs.
  std::string why;
  const SurfaceTestParameters surface;
  const double growth = surfaceGrowthExponent (scan_.graph, surface);
  const LimbShape limbs = measureLimbShape (scan_.graph, scan_body_.node, scan_body_.distance, headToFeetLength (scan_body_));
  PCL_DEBUG ("[autopose::ExtremaMatcher] surface growth exponent %g, limb width ratios %g %g %g %g\n", growth,
             limbs.width_ratio[1], limbs.width_ratio[2], limbs.width_ratio[3], limbs.width_ratio[4]);
  if (growth > surface.max_exponent)
  {
    std::ostringstream s;
    s.precision (2);
    s << "the points fill a volume, not a surface (around a point their number grows as the distance to the power "
      << growth << "; a scanned surface's grows as its square, a volume's as its cube; above "
      << surface.max_exponent << " is refused): a depth scan or a mesh's vertices of a body were expected";
    why = s.str ();
  }
  else
    why = limbs.message;
  if (why.empty ())
    return;
  scan_result_.accepted = false;
  scan_result_.side_undecided = false;
  scan_result_.complete = false;
  scan_result_.message = why;
  scan_result_.missing.clear ();  // none of the five is a body's
  for (int e = 0; e < kNumExtremities; ++e)
    scan_result_.missing.push_back (static_cast<Extremity> (e));
}

bool
ExtremaMatcher::matchSideVariant (int swap_mask, std::vector<ExtremaPair>& pairs)
{
  pairs.clear ();
  const auto labelled = std::count_if (matched_result_.index.begin (), matched_result_.index.end (), [] (int i) { return i >= 0; });
  // Three labelled only as the head and feet (both hands missing, ExtremaParameters::allow_two_missing).
  const bool head_and_feet = labelled == 3 && matched_result_.index[static_cast<std::size_t> (Extremity::kLeftHand)] < 0 &&
                             matched_result_.index[static_cast<std::size_t> (Extremity::kRightHand)] < 0;
  if (!template_ready_ || (labelled < kNumExtremities - 1 && !head_and_feet) ||
      !(matched_result_.accepted || matched_result_.side_undecided) || swap_mask < 0 || swap_mask > 3)
    return (false);
  scan_body_ = matched_body_;
  scan_result_ = matched_result_;
  // Swapping two labels permutes every per-extremity field of the labelled body; the side
  // evidence of a swapped pair changes sign, and up, forward and the tip areas' sum stay.
  auto swap_labels = [this] (int a, int b) {
    const auto ua = static_cast<std::size_t> (a), ub = static_cast<std::size_t> (b);
    std::swap (scan_body_.node[ua], scan_body_.node[ub]);
    std::swap (scan_body_.distance[ua], scan_body_.distance[ub]);
    std::swap (scan_body_.tip_area[ua], scan_body_.tip_area[ub]);
    scan_body_.geodesic.row (a).swap (scan_body_.geodesic.row (b));
    scan_body_.geodesic.col (a).swap (scan_body_.geodesic.col (b));
    scan_body_.embedding.row (a).swap (scan_body_.embedding.row (b));
    std::swap (scan_result_.index[ua], scan_result_.index[ub]);
    std::swap (scan_result_.position[ua], scan_result_.position[ub]);
    std::swap (scan_result_.extremity_error[ua], scan_result_.extremity_error[ub]);
    std::swap (scan_result_.extremity_coverage[ua], scan_result_.extremity_coverage[ub]);
    std::swap (scan_result_.shortfall[ua], scan_result_.shortfall[ub]);
  };
  if (swap_mask & 1) {
    swap_labels (static_cast<int> (Extremity::kLeftHand), static_cast<int> (Extremity::kRightHand));
    scan_body_.hand_side = -scan_body_.hand_side;
  }
  if (swap_mask & 2) {
    swap_labels (static_cast<int> (Extremity::kLeftFoot), static_cast<int> (Extremity::kRightFoot));
    scan_body_.foot_side = -scan_body_.foot_side;
  }
  // The variant's margins relative to itself: the gaps of the others shift by its own.
  const std::array<double, 4> gap = matched_result_.side_gap;
  for (int v = 0; v < 4; ++v)
    scan_result_.side_gap[static_cast<std::size_t> (v)] =
        gap[static_cast<std::size_t> (v ^ swap_mask)] - gap[static_cast<std::size_t> (swap_mask)];
  scan_result_.accepted = true;
  scan_result_.complete = labelled == kNumExtremities;
  // A partial labelling's missing one moves with its pair (a lone hand relabelled as the other).
  scan_result_.missing.clear ();
  for (int e = 0; e < kNumExtremities; ++e)
    if (scan_result_.index[static_cast<std::size_t> (e)] < 0)
      scan_result_.missing.push_back (static_cast<Extremity> (e));
  if (swap_mask != 0) {
    std::ostringstream s;
    s << "left/right variant " << swap_mask << " (" << ((swap_mask & 1) ? "hands" : "")
      << (swap_mask == 3 ? " and " : "") << ((swap_mask & 2) ? "feet" : "") << " swapped) of: " << matched_result_.message;
    scan_result_.message = s.str ();
  }
  extend (pairs);
  return (true);
}

void
ExtremaMatcher::extend (std::vector<ExtremaPair>& pairs)
{
  pairs.clear ();
  // The front landmark only when the template has one (the descriptors must match in length).
  if (template_body_.front >= 0)
    addFrontLandmark (scan_.graph, scan_body_);

  // The labelled extremities first, in Extremity order; a missing one (partial labelling) has no pair.
  for (int e = 0; e < kNumExtremities; ++e)
    if (scan_result_.index[static_cast<std::size_t> (e)] >= 0)
      pairs.push_back ({template_result_.index[static_cast<std::size_t> (e)], scan_result_.index[static_cast<std::size_t> (e)], 0.0, e});
  std::vector<int> extended (template_nodes_.begin () + std::min<std::size_t> (kNumExtremities, template_nodes_.size ()),
                             template_nodes_.end ());
  if (scan_result_.missing.size () >= 2) {
    // Two missing (both hands): extended pairs only on the lower legs (nearer a labelled foot than
    // kLowerLegReach x the head-foot distance), which also keeps them off the missing arms (no arm
    // node lies that near a foot), whose distances run through the shoulder on the template but
    // through the contact on the scan. With both hands against the body the torso's descriptor
    // (three distances and the chest front, which the crossed forearms cover) is ambiguous front
    // to back and the thighs' meet the contact: a few right pairs rather than many wrong ones.
    const double head_foot = 0.5 * (template_body_.geodesic (static_cast<int> (Extremity::kHead), static_cast<int> (Extremity::kLeftFoot)) +
                                    template_body_.geodesic (static_cast<int> (Extremity::kHead), static_cast<int> (Extremity::kRightFoot)));
    const auto off_lower_legs = [this, head_foot] (int v) {
      const auto u = static_cast<std::size_t> (v);
      return std::min (template_body_.distance[static_cast<std::size_t> (Extremity::kLeftFoot)][u],
                       template_body_.distance[static_cast<std::size_t> (Extremity::kRightFoot)][u]) >= kLowerLegReach * head_foot;
    };
    extended.erase (std::remove_if (extended.begin (), extended.end (), off_lower_legs), extended.end ());
  }
  std::vector<int> scan_nodes;
  std::vector<double> residual;
  matchByDescriptor (template_body_, scan_body_, scan_result_.scale, extended, scan_nodes, residual, parameters_.threads);
  for (std::size_t i = 0; i < extended.size (); ++i)
    pairs.push_back ({template_.graph.representative[static_cast<std::size_t> (extended[i])],
                      scan_.graph.representative[static_cast<std::size_t> (scan_nodes[i])], residual[i], -1});
}

std::vector<char>
ExtremaMatcher::reciprocalFlags (const std::vector<ExtremaPair>& pairs) const
{
  std::vector<char> flags (pairs.size (), 0);
  if (!scan_result_.accepted)
    return (flags);
  std::vector<int> all (static_cast<std::size_t> (template_.graph.size ()));
  std::iota (all.begin (), all.end (), 0);
  std::vector<int> scan_nodes, template_nodes;
  for (const auto& p : pairs)
    scan_nodes.push_back (scan_.graph.node_of_point[static_cast<std::size_t> (p.target)]);
  matchScanToTemplate (template_body_, scan_body_, scan_result_.scale, all, scan_nodes, template_nodes);
  // Within two voxels: the descriptor is flat across a node's immediate neighbours.
  const double tolerance = 2.0 * template_.graph.voxel_size;
  for (std::size_t i = 0; i < pairs.size (); ++i) {
    if (pairs[i].label >= 0) {
      flags[i] = 1;
      continue;
    }
    const int own = template_.graph.node_of_point[static_cast<std::size_t> (pairs[i].source)];
    flags[i] = (template_.graph.nodes.row (own) - template_.graph.nodes.row (template_nodes[i])).norm () <= tolerance;
  }
  return (flags);
}

} // namespace registration
} // namespace autopose

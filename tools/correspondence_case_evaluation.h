#pragma once
// autopose_benchmark_correspondence's measures: one case of the extremity / correspondence stage
// against its ground truth (labels, sides, extended pairs, the rejectors' pairs), and the
// development measure of a tip's hollowness (-vv).

#include <autopose/registration/correspondence_rejection_extrema.h>
#include <autopose/registration/extrema_matcher.h>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace autopose {
namespace tools {

using registration::ExtremaMatcher;
using registration::ExtremaPair;

/** Development measure (-vv): per labelled extremity, how hollow its tip's plateau is: the nodes of
  * the tip region (within 0.06 x head-foot of the tip) whose distance from the body centre lies
  * within 1.5 voxels of the tip's; the distance from their centroid to the nearest node, in voxels.
  * A closed tip's plateau is a small patch (centroid on the surface); the open rim of a cut limb is
  * a ring (centroid in the hollow). */
inline std::array<double, 5>
tipHollowness (const ExtremaMatcher& m)
{
  std::array<double, 5> out{{-1, -1, -1, -1, -1}};
  const auto& g = m.getScanAnalysis ().graph;
  const auto& b = m.getScanBody ();
  if (m.getScanAnalysis ().centre < 0 || b.node[0] < 0 || b.node[3] < 0)
    return out;
  std::vector<double> from_centre;
  registration::geodesicDistances (g, m.getScanAnalysis ().centre, from_centre);
  const double length = b.distance[0][static_cast<std::size_t> (b.node[3])];
  for (int e = 0; e < 5; ++e) {
    const int tip = b.node[static_cast<std::size_t> (e)];
    if (tip < 0)
      continue;
    const double top = from_centre[static_cast<std::size_t> (tip)];
    Eigen::Vector3d c = Eigen::Vector3d::Zero ();
    int count = 0;
    for (int v = 0; v < g.size (); ++v)
      if (b.distance[static_cast<std::size_t> (e)][static_cast<std::size_t> (v)] < 0.06 * length &&
          from_centre[static_cast<std::size_t> (v)] > top - 1.5 * g.voxel_size) {
        c += g.nodes.row (v).transpose ();
        ++count;
      }
    c /= count;
    double nearest = std::numeric_limits<double>::infinity ();
    for (int v = 0; v < g.size (); ++v)
      nearest = std::min (nearest, (g.nodes.row (v).transpose () - c).norm ());
    out[static_cast<std::size_t> (e)] = nearest / g.voxel_size;
  }
  return out;
}

struct CaseResult
{
  bool complete = false;      // accepted: five labelled, or four with one missing
  bool partial = false;       // accepted with one extremity missing
  int missing = -1;           // the missing one of a partial labelling
  std::string missing_names;  // all missing ones (two: the head and feet labelled, both hands missing)
  bool right = false;         // every labelled extremity within 5 % of height of its truth, sides right
  bool all_five = false;      // five labelled and right
  bool sides_right = false;   // labelled hands and feet each nearer their own truth than the other side's
  bool visible = true;        // all five truths have scan points nearby (partial views)
  std::vector<double> ext_error_m;  // extended pairs, metres
  std::vector<double> rejected_error_m;    // extended pairs kept by CorrespondenceRejectorExtremaResidual
  std::vector<double> reciprocal_error_m;  // extended pairs kept by the reciprocal check
  std::vector<double> neighbour_error_m;   // extended pairs kept by CorrespondenceRejectorExtremaNeighbourhood
  double height = 1.0;
  double ms = 0.0;
  double cpu = 0.0;
  double label_error[5] = {0, 0, 0, 0, 0};  // fraction of height
};

struct Condition
{
  std::string name;
  std::vector<CaseResult> cases;
};

inline double
percentile (std::vector<double> v, double q)
{
  if (v.empty ())
    return std::numeric_limits<double>::quiet_NaN ();
  std::sort (v.begin (), v.end ());
  const std::size_t i = std::min (v.size () - 1, static_cast<std::size_t> (q * (v.size () - 1) + 0.5));
  return v[i];
}

/** Evaluates pairs. truth_of_source (S x 3): where each template point truly is on the scan's
  * body (scan frame); truth_of_scan (M x 3): noise-free scan points. */
inline CaseResult
evaluate (const ExtremaMatcher& m, bool ok, const std::vector<ExtremaPair>& pairs, const Eigen::MatrixX3d& truth_of_source,
          const Eigen::MatrixX3d& truth_of_scan, double height, double ms, const Eigen::MatrixX3d& source_points,
          const Eigen::MatrixX3d& scan_points)
{
  CaseResult r;
  r.height = height;
  r.ms = ms;
  r.complete = ok;
  const auto& te = m.getTemplateExtremities ();
  // Visible: some scan point within 5 % of height of each true extremity.
  for (int e = 0; e < 5; ++e) {
    const Eigen::RowVector3d t = truth_of_source.row (te.index[static_cast<std::size_t> (e)]);
    const double d = (truth_of_scan.rowwise () - t).rowwise ().norm ().minCoeff ();
    if (d > 0.05 * height)
      r.visible = false;
  }
  if (!ok)
    return r;
  const auto& se = m.getScanExtremities ();
  r.partial = !se.complete;
  auto labelled = [&] (int label) { return se.index[static_cast<std::size_t> (label)] >= 0; };
  auto err = [&] (int label, int truth) {
    if (!labelled (label))
      return 0.0;  // a missing extremity (partial labelling) is not an error
    return (truth_of_scan.row (se.index[static_cast<std::size_t> (label)]) -
            truth_of_source.row (te.index[static_cast<std::size_t> (truth)]))
        .norm ();
  };
  r.right = true;
  for (int e = 0; e < 5; ++e) {
    if (!labelled (e))
    {
      r.missing = e;
      r.missing_names += std::string (r.missing_names.empty () ? "" : " ") + registration::extremityName (e);
    }
    r.label_error[e] = err (e, e) / height;
    r.right = r.right && err (e, e) <= 0.05 * height;
  }
  // Each labelled hand and foot nearer its own truth than the other side's (a partial labelling's
  // single hand or foot included). Joined hands share one point, which cannot be nearer both
  // truths: they are right when each lies within 5 % of its own truth (above).
  r.sides_right = true;
  for (const auto& pair : {std::make_pair (1, 2), std::make_pair (2, 1), std::make_pair (3, 4), std::make_pair (4, 3)})
    if (labelled (pair.first) && !(se.hands_joined && pair.first <= 2))
      r.sides_right = r.sides_right && err (pair.first, pair.first) < err (pair.first, pair.second);
  r.right = r.right && r.sides_right;
  r.all_five = r.right && !r.partial;
  for (const auto& p : pairs)
    if (p.label < 0)
      r.ext_error_m.push_back ((truth_of_scan.row (p.target) - truth_of_source.row (p.source)).norm ());
  // The same pairs through the rejector the posing stage may use, and through the reciprocal check.
  pcl::CorrespondencesPtr all (new pcl::Correspondences);
  for (const auto& p : pairs)
    all->emplace_back (p.source, p.target, static_cast<float> (p.residual * p.residual));
  registration::CorrespondenceRejectorExtremaResidual rejector;
  rejector.setInputCorrespondences (all);
  pcl::Correspondences kept;
  rejector.getCorrespondences (kept);
  for (const auto& c : kept)
    if (c.distance > 0.0f)
      r.rejected_error_m.push_back ((truth_of_scan.row (c.index_match) - truth_of_source.row (c.index_query)).norm ());
  {
    registration::CorrespondenceRejectorExtremaNeighbourhood nr;  // defaults: k = 4, 0.3
    nr.setSourceMatrix (source_points);
    nr.setTargetMatrix (scan_points);
    nr.setInputCorrespondences (all);
    pcl::Correspondences nk;
    nr.getCorrespondences (nk);
    for (const auto& c : nk)
      if (c.distance > 0.0f)
        r.neighbour_error_m.push_back ((truth_of_scan.row (c.index_match) - truth_of_source.row (c.index_query)).norm ());
  }
  const std::vector<char> reciprocal = m.reciprocalFlags (pairs);
  for (std::size_t i = 0; i < pairs.size (); ++i)
    if (pairs[i].label < 0 && reciprocal[i])
      r.reciprocal_error_m.push_back ((truth_of_scan.row (pairs[i].target) - truth_of_source.row (pairs[i].source)).norm ());
  return r;
}

} // namespace tools
} // namespace autopose

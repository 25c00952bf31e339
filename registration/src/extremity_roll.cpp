#include <autopose/registration/extremity_roll.h>

#include "mesh_adjacency.h"
#include "nearest_neighbour.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

namespace autopose {
namespace registration {

void
geodesicRollRegions (const TriangleMesh& mesh, const std::vector<int>& sample_vertex, const Eigen::MatrixX3d& tips,
                     double radius, double ring_width, std::vector<RollRegion>& regions)
{
  regions.assign (static_cast<std::size_t> (tips.rows ()), RollRegion ());
  const Eigen::Index nv = mesh.numVertices ();
  if (nv == 0 || mesh.numFaces () == 0 || !(radius > 0.0))
    return;
  std::vector<int> start, adj;
  detail::meshVertexAdjacency (mesh, start, adj);
  std::vector<std::vector<int>> samples_of (nv);
  for (std::size_t s = 0; s < sample_vertex.size (); ++s)
    if (sample_vertex[s] >= 0 && sample_vertex[s] < nv)
      samples_of[sample_vertex[s]].push_back (static_cast<int> (s));

  const double reach = radius + std::max (0.0, ring_width);
  std::vector<double> dist (nv);
  for (Eigen::Index t = 0; t < tips.rows (); ++t)
  {
    Eigen::Index source;
    (mesh.vertices.rowwise () - tips.row (t)).rowwise ().squaredNorm ().minCoeff (&source);
    RollRegion& region = regions[static_cast<std::size_t> (t)];
    detail::meshGeodesicFrom (mesh, start, adj, std::vector<int> (1, static_cast<int> (source)), reach, dist,
                              [&] (int v, double d) {
                                for (int s : samples_of[v])
                                  (d <= radius ? region.samples : region.ring).push_back (s);
                              });
  }
}

RollSearchResult
searchRoll (const Eigen::MatrixX3d& sample_pos, const Eigen::MatrixX3d& rest_pos, const RollRegion& region,
            const Eigen::MatrixX3d& points, int angles, double truncation, Eigen::MatrixX3d& turned)
{
  RollSearchResult result;
  turned.resize (0, 3);
  const Eigen::Index n = static_cast<Eigen::Index> (region.samples.size ());
  // Too few to tell a turn: fewer than 10 samples, ring samples or points (a region cut off by
  // the scan or a tiny template) keep the current placement.
  if (n < 10 || region.ring.size () < 3 || points.rows () < 10 || angles < 2 || rest_pos.rows () != sample_pos.rows ())
    return result;
  Eigen::Matrix3Xd current (3, n), rest (3, n);
  for (Eigen::Index i = 0; i < n; ++i)
  {
    current.col (i) = sample_pos.row (region.samples[static_cast<std::size_t> (i)]).transpose ();
    rest.col (i) = rest_pos.row (region.samples[static_cast<std::size_t> (i)]).transpose ();
  }
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero ();
  for (int s : region.ring)
    pivot += sample_pos.row (s).transpose ();
  pivot /= static_cast<double> (region.ring.size ());
  const Eigen::Vector3d axis_vector = current.rowwise ().mean () - pivot;
  if (!(axis_vector.norm () > 0.0))
    return result;
  const Eigen::Vector3d axis = axis_vector.normalized ();
  // The template's own (rest) shape of the region, placed rigidly on the posed one: the posed
  // region has already been pulled onto the scan by the cloud springs (a wrongly turned hand's
  // fingers squeezed into the scan's), so turning the posed samples always scores best at 0; the
  // rest shape keeps the thumb where the template has it, which is what tells the turn.
  const Eigen::Matrix4d fit = Eigen::umeyama (rest, current, false);
  const Eigen::Matrix3Xd base = (fit.block<3, 3> (0, 0) * rest).colwise () + fit.block<3, 1> (0, 3);

  // The score is a mean: every s-th sample and point (at most ~200 and ~400, a hand of the default
  // template has ~400 samples and ~500-1,500 points) gives the same curve at a fraction of the cost
  // (the search runs for every labelled extremity of every pose).
  const Eigen::Index sample_step = (n + 499) / 500, point_step = (points.rows () + 799) / 800;
  const Eigen::Index m = (n + sample_step - 1) / sample_step, mp = (points.rows () + point_step - 1) / point_step;
  Eigen::Matrix3Xd base_few (3, m);
  for (Eigen::Index i = 0; i < m; ++i)
    base_few.col (i) = base.col (i * sample_step);
  Eigen::MatrixX3d few_points (mp, 3);
  for (Eigen::Index i = 0; i < mp; ++i)
    few_points.row (i) = points.row (i * point_step);

  detail::NearestNeighbour scan_tree, turned_tree;
  scan_tree.build (few_points, mp);
  std::vector<int> index, used;
  std::vector<float> d2;
  Eigen::MatrixX3d q (m, 3);
  Eigen::Matrix3Xd from (3, m), to (3, m);
  result.scores.resize (static_cast<std::size_t> (angles));
  int best = 0;
  Eigen::Matrix4d best_transform = Eigen::Matrix4d::Identity ();
  for (int k = 0; k < angles; ++k)
  {
    const double angle = 2.0 * M_PI * k / angles;
    // The candidate as one rigid map of the placed rest shape: the turn about the pivot, then the
    // ICP steps.
    Eigen::Matrix4d M = Eigen::Matrix4d::Identity ();
    M.block<3, 3> (0, 0) = Eigen::AngleAxisd (angle, axis).toRotationMatrix ();
    M.block<3, 1> (0, 3) = pivot - M.block<3, 3> (0, 0) * pivot;
    q = ((M.block<3, 3> (0, 0) * base_few).colwise () + M.block<3, 1> (0, 3)).transpose ();
    // A few rigid ICP steps (pairs within the truncation) settle each start on the scan, so that
    // a small offset of the rigid placement does not decide between the turns.
    for (int step = 0; step < 3; ++step)
    {
      scan_tree.query (q, m, index, d2);
      used.clear ();
      for (Eigen::Index i = 0; i < m; ++i)
        if (std::sqrt (static_cast<double> (d2[i])) < truncation)
          used.push_back (static_cast<int> (i));
      if (used.size () < 10)
        break;
      const Eigen::Index nu = static_cast<Eigen::Index> (used.size ());
      for (Eigen::Index u = 0; u < nu; ++u)
      {
        from.col (u) = q.row (used[u]).transpose ();
        to.col (u) = few_points.row (index[used[u]]).transpose ();
      }
      const Eigen::Matrix4d T = Eigen::umeyama (from.leftCols (nu), to.leftCols (nu), false);
      q = ((q * T.block<3, 3> (0, 0).transpose ()).rowwise () + T.block<3, 1> (0, 3).transpose ()).eval ();
      M = T * M;
    }
    // Truncated: samples the scan did not see (occlusion) and scan points of a neighbouring part
    // cost at most the truncation, so they cannot decide the turn.
    const double to_scan = detail::truncatedMeanDistance (scan_tree, q, m, truncation, index, d2);
    turned_tree.build (q, m);
    result.scores[static_cast<std::size_t> (k)] =
        to_scan + detail::truncatedMeanDistance (turned_tree, few_points, mp, truncation, index, d2);
    if (k == 0 || result.scores[static_cast<std::size_t> (k)] < result.scores[static_cast<std::size_t> (best)])
    {
      best = k;
      best_transform = M;
    }
  }
  result.samples = static_cast<int> (n);
  result.points = static_cast<int> (points.rows ());
  result.score_current = result.scores[0];
  result.score_best = result.scores[static_cast<std::size_t> (best)];
  const double degrees = 360.0 * best / angles;
  result.angle = degrees > 180.0 ? degrees - 360.0 : degrees;
  turned = ((best_transform.block<3, 3> (0, 0) * base).colwise () + best_transform.block<3, 1> (0, 3)).transpose ();
  return result;
}

} // namespace registration
} // namespace autopose

#include <autopose/registration/extremity_roll.h>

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
  // Vertex adjacency (CSR) from the faces' edges; duplicates are harmless for Dijkstra.
  std::vector<int> start (nv + 1, 0), adj;
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f)
    for (int k = 0; k < 3; ++k)
    {
      ++start[mesh.faces (f, k) + 1];
      ++start[mesh.faces (f, k) + 1];
    }
  for (Eigen::Index v = 0; v < nv; ++v)
    start[v + 1] += start[v];
  adj.resize (start[nv]);
  std::vector<int> fill (start.begin (), start.end () - 1);
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f)
    for (int k = 0; k < 3; ++k)
    {
      const int a = mesh.faces (f, k), b = mesh.faces (f, (k + 1) % 3);
      adj[fill[a]++] = b;
      adj[fill[b]++] = a;
    }
  std::vector<std::vector<int>> samples_of (nv);
  for (std::size_t s = 0; s < sample_vertex.size (); ++s)
    if (sample_vertex[s] >= 0 && sample_vertex[s] < nv)
      samples_of[sample_vertex[s]].push_back (static_cast<int> (s));

  const double reach = radius + std::max (0.0, ring_width);
  std::vector<double> dist (nv);
  using Item = std::pair<double, int>;
  for (Eigen::Index t = 0; t < tips.rows (); ++t)
  {
    Eigen::Index source;
    (mesh.vertices.rowwise () - tips.row (t)).rowwise ().squaredNorm ().minCoeff (&source);
    std::fill (dist.begin (), dist.end (), std::numeric_limits<double>::infinity ());
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
    dist[source] = 0.0;
    queue.emplace (0.0, static_cast<int> (source));
    RollRegion& region = regions[static_cast<std::size_t> (t)];
    while (!queue.empty ())
    {
      const Item top = queue.top ();
      queue.pop ();
      const int v = top.second;
      if (top.first > dist[v])
        continue;
      for (int s : samples_of[v])
        (top.first <= radius ? region.samples : region.ring).push_back (s);
      for (int k = start[v]; k < start[v + 1]; ++k)
      {
        const int w = adj[k];
        const double nd = top.first + (mesh.vertices.row (v) - mesh.vertices.row (w)).norm ();
        if (nd < dist[w] && nd <= reach)
        {
          dist[w] = nd;
          queue.emplace (nd, w);
        }
      }
    }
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

  detail::NearestNeighbour scan_tree, turned_tree;
  scan_tree.build (points, points.rows ());
  std::vector<int> index;
  std::vector<float> d2;
  Eigen::MatrixX3d q (n, 3), best_q;
  result.scores.resize (static_cast<std::size_t> (angles));
  int best = 0;
  for (int k = 0; k < angles; ++k)
  {
    const double angle = 2.0 * M_PI * k / angles;
    const Eigen::Matrix3d R = Eigen::AngleAxisd (angle, axis).toRotationMatrix ();
    q = ((R * (base.colwise () - pivot)).colwise () + pivot).transpose ();
    // A few rigid ICP steps (pairs within the truncation) settle each start on the scan, so that
    // a small offset of the rigid placement does not decide between the turns.
    for (int step = 0; step < 3; ++step)
    {
      scan_tree.query (q, n, index, d2);
      std::vector<int> used;
      for (Eigen::Index i = 0; i < n; ++i)
        if (std::sqrt (static_cast<double> (d2[i])) < truncation)
          used.push_back (static_cast<int> (i));
      if (used.size () < 10)
        break;
      Eigen::Matrix3Xd from (3, used.size ()), to (3, used.size ());
      for (std::size_t u = 0; u < used.size (); ++u)
      {
        from.col (u) = q.row (used[u]).transpose ();
        to.col (u) = points.row (index[used[u]]).transpose ();
      }
      const Eigen::Matrix4d T = Eigen::umeyama (from, to, false);
      q = ((q * T.block<3, 3> (0, 0).transpose ()).rowwise () + T.block<3, 1> (0, 3).transpose ()).eval ();
    }
    // Truncated: samples the scan did not see (occlusion) and scan points of a neighbouring part
    // cost at most the truncation, so they cannot decide the turn.
    scan_tree.query (q, n, index, d2);
    double to_scan = 0.0;
    for (Eigen::Index i = 0; i < n; ++i)
      to_scan += std::min (std::sqrt (static_cast<double> (d2[i])), truncation);
    turned_tree.build (q, n);
    turned_tree.query (points, points.rows (), index, d2);
    double to_mesh = 0.0;
    for (Eigen::Index i = 0; i < points.rows (); ++i)
      to_mesh += std::min (std::sqrt (static_cast<double> (d2[i])), truncation);
    result.scores[static_cast<std::size_t> (k)] = to_scan / n + to_mesh / points.rows ();
    if (k == 0 || result.scores[static_cast<std::size_t> (k)] < result.scores[static_cast<std::size_t> (best)])
    {
      best = k;
      best_q = q;
    }
  }
  result.samples = static_cast<int> (n);
  result.points = static_cast<int> (points.rows ());
  result.score_current = result.scores[0];
  result.score_best = result.scores[static_cast<std::size_t> (best)];
  const double degrees = 360.0 * best / angles;
  result.angle = degrees > 180.0 ? degrees - 360.0 : degrees;
  turned = best_q;
  return result;
}

} // namespace registration
} // namespace autopose

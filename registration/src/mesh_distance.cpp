#include <autopose/registration/mesh_distance.h>

#include "nearest_neighbour.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace autopose {
namespace registration {

namespace {

/** Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5). */
Eigen::Vector3d
closestOnTriangle (const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                   const Eigen::Vector3d& c)
{
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot (ap), d2 = ac.dot (ap);
  if (d1 <= 0.0 && d2 <= 0.0)
    return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot (bp), d4 = ac.dot (bp);
  if (d3 >= 0.0 && d4 <= d3)
    return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0)
    return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot (cp), d6 = ac.dot (cp);
  if (d6 >= 0.0 && d5 <= d6)
    return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0)
    return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

} // namespace

Eigen::VectorXd
pointToMeshDistances (const TriangleMesh& mesh, const Eigen::MatrixX3d& points, int k)
{
  const Eigen::Index nv = mesh.numVertices (), np = points.rows ();
  Eigen::VectorXd out (np);
  if (np == 0 || nv == 0)
    return out.setConstant (std::numeric_limits<double>::quiet_NaN ());
  k = static_cast<int> (std::min<Eigen::Index> (k, nv));
  // vertex -> incident faces (CSR)
  std::vector<int> start (nv + 1, 0), faces (3 * mesh.numFaces ());
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f)
    for (int j = 0; j < 3; ++j)
      ++start[mesh.faces (f, j) + 1];
  for (Eigen::Index v = 0; v < nv; ++v)
    start[v + 1] += start[v];
  std::vector<int> fill (start.begin (), start.end () - 1);
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f)
    for (int j = 0; j < 3; ++j)
      faces[fill[mesh.faces (f, j)]++] = static_cast<int> (f);

  detail::NearestNeighbour tree;
  tree.build (mesh.vertices, nv);
  std::vector<int> index;
  std::vector<float> d2;
  tree.queryK (points, np, k, index, d2);
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < np; ++i)
  {
    const Eigen::Vector3d p = points.row (i).transpose ();
    double best = std::sqrt (static_cast<double> (d2[i * k]));  // nearest vertex: an upper bound
    for (int j = 0; j < k; ++j)
    {
      const int v = index[i * k + j];
      for (int s = start[v]; s < start[v + 1]; ++s)
      {
        const int f = faces[s];
        const Eigen::Vector3d q = closestOnTriangle (p, mesh.vertices.row (mesh.faces (f, 0)).transpose (),
                                                     mesh.vertices.row (mesh.faces (f, 1)).transpose (),
                                                     mesh.vertices.row (mesh.faces (f, 2)).transpose ());
        best = std::min (best, (p - q).norm ());
      }
    }
    out[i] = best;
  }
  return out;
}

DistanceSummary
summarizeDistances (const Eigen::VectorXd& distances, double threshold)
{
  DistanceSummary s;
  s.count = distances.size ();
  if (s.count == 0)
    return s;
  std::vector<double> sorted (distances.data (), distances.data () + s.count);
  std::sort (sorted.begin (), sorted.end ());
  s.mean = distances.mean ();
  s.rms = std::sqrt (distances.squaredNorm () / s.count);
  s.p95 = sorted[std::min<std::size_t> (sorted.size () - 1, static_cast<std::size_t> (0.95 * sorted.size ()))];
  s.max = sorted.back ();
  s.fraction_within =
      static_cast<double> (std::upper_bound (sorted.begin (), sorted.end (), threshold) - sorted.begin ()) / s.count;
  return s;
}

} // namespace registration
} // namespace autopose

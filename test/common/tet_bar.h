#pragma once
// A hand-made tetrahedral bar for the elastic energy's and the solvers' tests: unit cubes in a row,
// six tetrahedra each, every vertex on the surface; and the central-difference check of a gradient.

#include <autopose/surface/tetrahedral_mesh.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <vector>

namespace autopose {
namespace test {

/** A 1 x 1 x n bar of unit cubes, each split into 6 tets around its main diagonal (Kuhn): cube
  * corner b has bit 0 = x, bit 1 = y, bit 2 = z; every vertex is on the bar's surface. */
inline void
makeTetBar (int n, Eigen::MatrixX3d& vertices, Eigen::MatrixX4i& tets)
{
  vertices.resize (4 * (n + 1), 3);
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j < 4; ++j)
      vertices.row (4 * k + j) << (j & 1), (j >> 1), k;
  const int paths[6][2] = {{1, 3}, {1, 5}, {2, 3}, {2, 6}, {4, 5}, {4, 6}};
  tets.resize (6 * n, 4);
  for (int k = 0; k < n; ++k)
  {
    auto c = [k] (int b) { return 4 * (k + (b >> 2)) + (b & 3); };
    for (int p = 0; p < 6; ++p)
      tets.row (6 * k + p) << c (0), c (paths[p][0]), c (paths[p][1]), c (7);
  }
}

/** makeTetBar as a control volume whose vertices are all surface vertices. */
inline TetrahedralMesh
makeTetBarMesh (int n)
{
  TetrahedralMesh m;
  makeTetBar (n, m.vertices, m.tetrahedra);
  m.num_surface_vertices = m.vertices.rows ();
  return m;
}

/** A point of the bar bent by a quarter turn about an axis parallel to y at x = R (arc length kept). */
inline Eigen::RowVector3d
bendBar (const Eigen::RowVector3d& p, double R)
{
  const double a = p.z () / R;
  return Eigen::RowVector3d (R - (R - p.x ()) * std::cos (a), p.y (), (R - p.x ()) * std::sin (a));
}

/** The surface of the n-unit bar bent by bendBar (radius R), sampled every 0.25 along and across
  * each of its four long faces: the scan a bending test fits. */
inline Eigen::MatrixX3d
bentBarScan (int n, double R)
{
  std::vector<Eigen::RowVector3d> pts;
  for (double z = 0.0; z <= n + 1e-9; z += 0.25)
    for (double u = 0.0; u <= 1.0 + 1e-9; u += 0.25)
    {
      pts.push_back (bendBar (Eigen::RowVector3d (u, 0.0, z), R));
      pts.push_back (bendBar (Eigen::RowVector3d (u, 1.0, z), R));
      pts.push_back (bendBar (Eigen::RowVector3d (0.0, u, z), R));
      pts.push_back (bendBar (Eigen::RowVector3d (1.0, u, z), R));
    }
  Eigen::MatrixX3d scan (pts.size (), 3);
  for (std::size_t i = 0; i < pts.size (); ++i)
    scan.row (static_cast<Eigen::Index> (i)) = pts[i];
  return scan;
}

/** Every vertex of a bar bent by bendBar (radius R). */
inline Eigen::MatrixX3d
bentBarVertices (const Eigen::MatrixX3d& vertices, double R)
{
  Eigen::MatrixX3d bent (vertices.rows (), 3);
  for (Eigen::Index v = 0; v < vertices.rows (); ++v)
    bent.row (v) = bendBar (vertices.row (v), R);
  return bent;
}

/** The largest difference between the central difference of energy (step h) at x and gradient
  * (dE/dx, same shape as x): O(h^2 * third derivative) for a right gradient. */
template <typename Energy>
double
worstCentralDifference (const Energy& energy, const Eigen::MatrixX3d& x, const Eigen::MatrixX3d& gradient, double h = 1e-6)
{
  double worst = 0.0;
  for (Eigen::Index i = 0; i < x.rows (); ++i)
    for (int k = 0; k < 3; ++k)
    {
      Eigen::MatrixX3d xp = x, xm = x;
      xp (i, k) += h;
      xm (i, k) -= h;
      const double fd = (energy (xp) - energy (xm)) / (2.0 * h);
      worst = std::max (worst, std::abs (fd - gradient (i, k)));
    }
  return worst;
}

} // namespace test
} // namespace autopose

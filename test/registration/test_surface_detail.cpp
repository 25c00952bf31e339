// Tests of fitSurfaceDetail (doc/posing.md "Surface detail"): the final normal offset of the
// posed template onto the scan, on a sphere whose scan is a larger sphere.
#include <autopose/registration/surface_detail.h>

#include "../common/synthetic_meshes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace autopose;

namespace {

/** n points uniformly on the sphere of radius r (seeded), only those with y >= y_min. */
Eigen::MatrixX3d
spherePoints (int n, double r, double y_min, unsigned seed)
{
  std::mt19937 rng (seed);
  std::normal_distribution<double> g;
  std::vector<Eigen::RowVector3d> p;
  while (static_cast<int> (p.size ()) < n)
  {
    Eigen::RowVector3d q (g (rng), g (rng), g (rng));
    q *= r / q.norm ();
    if (q.y () >= y_min)
      p.push_back (q);
  }
  Eigen::MatrixX3d out (n, 3);
  for (int i = 0; i < n; ++i)
    out.row (i) = p[i];
  return out;
}

} // namespace

TEST (SurfaceDetail, GrowsASphereOntoALargerScan)
{
  // Template: unit icosphere (2562 vertices, edges ~0.04); scan: 20,000 points on radius 1.03
  // (a 3 % "clothing" layer: 0.03 < max_offset 0.01 L = 0.035, within radius 0.02 L = 0.069).
  TriangleMesh mesh = test::icosphere (4);
  const Eigen::MatrixX3d scan = spherePoints (20000, 1.03, -2.0, 5);
  registration::SurfaceDetailParameters p;
  const double moved = registration::fitSurfaceDetail (mesh, scan, p);
  const Eigen::VectorXd r = mesh.vertices.rowwise ().norm ();
  // The nearest scan point of a vertex lies on the outer sphere within the scan's spacing
  // (~0.025 for 20,000 points): its normal component is 0.03 minus the sag of that offset,
  // 0.025^2 / 2 = 3e-4, so after the rounds every vertex is within 0.003 (10 % of the gap).
  EXPECT_NEAR (r.mean (), 1.03, 0.003);
  EXPECT_LT ((r.array () - 1.03).abs ().maxCoeff (), 0.006);  // no vertex left behind or overshot
  EXPECT_GT (moved, 0.025);
}

TEST (SurfaceDetail, LeavesPartsWithoutDataAlone)
{
  // Scan of the top half only (y >= 0.2): the bottom has no data (occlusion) and must not move,
  // apart from the smoothing's reach (10 sweeps of 1-ring averages: ~10 edges = 0.4 from the
  // data's edge at y ~ 0.2 - radius), so vertices below y = -0.6 keep their radius 1 exactly.
  TriangleMesh mesh = test::icosphere (4);
  const TriangleMesh rest = mesh;
  const Eigen::MatrixX3d scan = spherePoints (10000, 1.03, 0.2, 6);
  registration::fitSurfaceDetail (mesh, scan, registration::SurfaceDetailParameters ());
  int top = 0;
  double top_r = 0.0;
  for (Eigen::Index i = 0; i < mesh.numVertices (); ++i)
  {
    if (rest.vertices (i, 1) < -0.6) {
      EXPECT_NEAR (mesh.vertices.row (i).norm (), 1.0, 1e-3) << "vertex " << i;
    }
    if (rest.vertices (i, 1) > 0.5)
    {
      top_r += mesh.vertices.row (i).norm ();
      ++top;
    }
  }
  EXPECT_NEAR (top_r / top, 1.03, 0.003);  // where there is data it fits (previous test)
}

TEST (SurfaceDetail, OffRoundsAndTooFewPointsChangeNothing)
{
  TriangleMesh mesh = test::icosphere (2);
  const Eigen::MatrixX3d before = mesh.vertices;
  registration::SurfaceDetailParameters p;
  p.rounds = 0;
  EXPECT_EQ (registration::fitSurfaceDetail (mesh, spherePoints (1000, 1.1, -2.0, 7), p), 0.0);
  EXPECT_EQ (registration::fitSurfaceDetail (mesh, Eigen::MatrixX3d (0, 3), registration::SurfaceDetailParameters ()), 0.0);
  EXPECT_EQ ((mesh.vertices - before).norm (), 0.0);
}

TEST (SurfaceDetail, IgnoresScanPointsOffToTheSide)
{
  // A unit square in the xy plane (normal +z), no smoothing: vertex 0 has a scan point straight
  // above it (0.1 along its normal), vertex 2's nearest scan point is 0.3 to the side and 0.1
  // up: 72 degrees off the normal (cosine 0.32 < 0.5), as the silhouette rim is for a vertex no
  // camera saw. Vertex 0 moves up by 0.1, vertex 2 must not move.
  TriangleMesh mesh;
  mesh.vertices.resize (4, 3);
  mesh.vertices << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  mesh.faces.resize (2, 3);
  mesh.faces << 0, 1, 2, 0, 2, 3;
  Eigen::MatrixX3d scan (2, 3);
  scan << 0, 0, 0.1, 1.3, 1, 0.1;
  registration::SurfaceDetailParameters p;
  p.rounds = 1;
  p.radius = 1.0;  // x L = 1.41: both points are candidates for every vertex
  p.max_offset = 0.2;
  p.smoothing_iterations = 0;
  registration::fitSurfaceDetail (mesh, scan, p);
  EXPECT_NEAR (mesh.vertices (0, 2), 0.1, 1e-12);
  EXPECT_EQ (mesh.vertices (2, 2), 0.0);
  // Without the rule the sideways point's normal component (0.1) moves vertex 2 as well.
  mesh.vertices.col (2).setZero ();
  p.min_normal_cosine = 0.0;
  registration::fitSurfaceDetail (mesh, scan, p);
  EXPECT_NEAR (mesh.vertices (2, 2), 0.1, 1e-12);
}

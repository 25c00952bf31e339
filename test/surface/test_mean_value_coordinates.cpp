#include <gtest/gtest.h>

#include <autopose/common/exceptions.h>
#include <autopose/surface/mean_value_coordinates.h>

#include "../common/synthetic_meshes.h"

#include <Eigen/Geometry>

#include <random>

using autopose::MeanValueWeights;
using autopose::TriangleMesh;

namespace {

// Points of every kind the template can have relative to its control mesh: deep inside, near
// and on faces, on edges, on vertices, and slightly outside (seeded).
Eigen::MatrixX3d
probePoints (const TriangleMesh& m, std::uint64_t seed)
{
  std::mt19937_64 rng (seed);
  std::uniform_real_distribution<double> uni (0.0, 1.0);
  std::vector<Eigen::Vector3d> pts;
  const Eigen::Vector3d lo = m.vertices.colwise ().minCoeff ().transpose ();
  const Eigen::Vector3d hi = m.vertices.colwise ().maxCoeff ().transpose ();
  // Random points of the bounding box: inside and outside (MVC are defined everywhere).
  for (int i = 0; i < 200; ++i)
    pts.push_back (lo + (hi - lo).cwiseProduct (Eigen::Vector3d (uni (rng), uni (rng), uni (rng))));
  const double offsets[] = {0.0, 1e-14, 1e-12, 1e-10, 1e-8, 1e-6, 1e-4, 1e-2, -1e-12, -1e-8, -1e-4, -1e-2};
  for (int i = 0; i < 60; ++i) {
    const int f = static_cast<int> (uni (rng) * m.numFaces ()) % static_cast<int> (m.numFaces ());
    const Eigen::Vector3d a = m.vertices.row (m.faces (f, 0)), b = m.vertices.row (m.faces (f, 1)),
                          c = m.vertices.row (m.faces (f, 2));
    const Eigen::Vector3d n = (b - a).cross (c - a).normalized ();
    double r1 = uni (rng), r2 = uni (rng);
    if (r1 + r2 > 1.0) {
      r1 = 1.0 - r1;
      r2 = 1.0 - r2;
    }
    const Eigen::Vector3d on_face = a + r1 * (b - a) + r2 * (c - a);
    const Eigen::Vector3d on_edge = a + r1 * (b - a);
    for (double o : offsets) {
      pts.push_back (on_face + o * n);  // o > 0: outside (faces are outward)
      pts.push_back (on_edge + o * n);
    }
    pts.push_back (a);
    pts.push_back (a + 1e-13 * n);
  }
  Eigen::MatrixX3d out (static_cast<Eigen::Index> (pts.size ()), 3);
  for (std::size_t i = 0; i < pts.size (); ++i)
    out.row (static_cast<Eigen::Index> (i)) = pts[i].transpose ();
  return out;
}

double
height (const TriangleMesh& m)
{
  return autopose::boundingBoxExtent (m.vertices).maxCoeff ();
}

void
expectLinearPrecision (const TriangleMesh& control, std::uint64_t seed)
{
  const Eigen::MatrixX3d points = probePoints (control, seed);
  MeanValueWeights w;
  autopose::computeMeanValueWeights (control, points, w);
  ASSERT_EQ (w.weights.rows (), points.rows ());
  ASSERT_EQ (w.weights.cols (), control.numVertices ());
  ASSERT_TRUE (w.weights.allFinite ());
  // Rows sum to 1: each is normalized in double then stored as float (relative error 6e-8 per
  // entry; entries of near-surface points are O(1)), so 1e-5 leaves room for outside points'
  // negative weights.
  const Eigen::VectorXf sums = w.weights.rowwise ().sum ();
  EXPECT_LT ((sums.array () - 1.0f).abs ().maxCoeff (), 1e-5f);
  // Linear precision (Ju et al. 2005): x = sum w_i p_i exactly, up to float storage of the
  // weights: the bound of 1e-5 of the body height.
  Eigen::MatrixX3d rebuilt;
  w.apply (control.vertices, rebuilt);
  const double tol = 1e-5 * height (control);
  for (Eigen::Index i = 0; i < points.rows (); ++i)
    ASSERT_LT ((rebuilt.row (i) - points.row (i)).norm (), tol) << "point " << i << " " << points.row (i);
  // The same in double, straight from the formula: limited only by round-off.
  Eigen::VectorXd wd;
  autopose::MeanValueScratch scratch;
  const autopose::MeanValueControl precomputed (control);
  const double diag = precomputed.diagonal;
  double worst = 0.0;
  for (Eigen::Index i = 0; i < points.rows (); ++i) {
    autopose::meanValueCoordinates (precomputed, points.row (i).transpose (), autopose::MeanValueOptions (),
                                    wd, scratch);
    worst = std::max (worst, (control.vertices.transpose () * wd - points.row (i).transpose ()).norm ());
    EXPECT_NEAR (wd.sum (), 1.0, 1e-9);
  }
  // Exact up to round-off, except that points within surface_tolerance (1e-6 of the diagonal)
  // of the surface are snapped onto it (MeanValueOptions): that is the bound, plus round-off.
  EXPECT_LT (worst, autopose::MeanValueOptions ().surface_tolerance * diag + 1e-12 * height (control));
}

} // namespace

TEST (MeanValueCoordinates, LinearPrecisionConvex)
{
  expectLinearPrecision (autopose::test::icosphere (2), 1);
}

TEST (MeanValueCoordinates, LinearPrecisionNonConvexGenusOne)
{
  expectLinearPrecision (autopose::test::torus (24, 10), 2);
}

TEST (MeanValueCoordinates, VertexAndEdgeSpecialCases)
{
  const TriangleMesh m = autopose::test::icosphere (1);
  Eigen::VectorXd w;
  autopose::MeanValueScratch scratch;
  const autopose::MeanValueControl control (m);
  // On a vertex: that vertex's weight is 1.
  autopose::meanValueCoordinates (control, m.vertices.row (5).transpose (), autopose::MeanValueOptions (), w,
                                  scratch);
  EXPECT_DOUBLE_EQ (w[5], 1.0);
  EXPECT_DOUBLE_EQ (w.sum (), 1.0);
  // On an edge at a third: weights 2/3 and 1/3 of its ends, zero elsewhere (linear along edges).
  const int a = m.faces (3, 0), b = m.faces (3, 1);
  const Eigen::Vector3d p = (2.0 * m.vertices.row (a) + m.vertices.row (b)).transpose () / 3.0;
  autopose::meanValueCoordinates (control, p, autopose::MeanValueOptions (), w, scratch);
  EXPECT_NEAR (w[a], 2.0 / 3.0, 1e-12);
  EXPECT_NEAR (w[b], 1.0 / 3.0, 1e-12);
  EXPECT_NEAR (w.cwiseAbs ().sum (), 1.0, 1e-12);
}

TEST (MeanValueCoordinates, InsideWeightsArePositiveForConvexControl)
{
  // MVC are positive inside a convex polyhedron (Ju et al. 2005, Sec. 3).
  const TriangleMesh m = autopose::test::icosphere (2);
  Eigen::MatrixX3d pts (3, 3);
  pts << 0, 0, 0, 0.3, -0.2, 0.5, -0.6, 0.1, 0.2;
  MeanValueWeights w;
  autopose::computeMeanValueWeights (m, pts, w);
  EXPECT_GT (w.weights.minCoeff (), 0.0f);
}

TEST (MeanValueCoordinates, AffineMapsAreReproduced)
{
  // Linear precision implies affine invariance: posing the control mesh by any affine map A x + t
  // moves every point by the same map. Seeded random maps, including shears and a far
  // translation (the apply centres on the control mean to keep float accuracy).
  const TriangleMesh m = autopose::test::torus (24, 10);
  const Eigen::MatrixX3d points = probePoints (m, 7);
  MeanValueWeights w;
  autopose::computeMeanValueWeights (m, points, w);
  std::mt19937_64 rng (1234);
  std::normal_distribution<double> g (0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::Matrix3d A;
    for (int i = 0; i < 9; ++i)
      A (i / 3, i % 3) = (i % 4 == 0 ? 1.0 : 0.0) + 0.5 * g (rng);
    const Eigen::RowVector3d t (100.0 * g (rng), 100.0 * g (rng), 100.0 * g (rng));
    const Eigen::MatrixX3d posed_control = (m.vertices * A.transpose ()).rowwise () + t;
    const Eigen::MatrixX3d expected = (points * A.transpose ()).rowwise () + t;
    Eigen::MatrixX3d posed;
    w.apply (posed_control, posed);
    // Same float-storage bound as for linear precision, scaled by the map's stretch.
    const double tol = 1e-5 * height (m) * A.norm ();
    EXPECT_LT ((posed - expected).rowwise ().norm ().maxCoeff (), tol) << "trial " << trial;
  }
}

TEST (MeanValueCoordinates, ApplyIgnoresInteriorRowsAndChecksSize)
{
  const TriangleMesh m = autopose::test::icosphere (1);
  Eigen::MatrixX3d pts (1, 3);
  pts << 0.1, 0.2, 0.3;
  MeanValueWeights w;
  autopose::computeMeanValueWeights (m, pts, w);
  Eigen::MatrixX3d control (m.numVertices () + 5, 3);
  control << m.vertices, Eigen::MatrixX3d::Constant (5, 3, 1e6);
  Eigen::MatrixX3d out;
  w.apply (control, out);
  EXPECT_LT ((out.row (0) - pts.row (0)).norm (), 1e-5);
  EXPECT_THROW (w.apply (m.vertices.topRows (3), out), autopose::InputError);
}

TEST (MeanValueCoordinates, BadControlIsRefused)
{
  MeanValueWeights w;
  Eigen::MatrixX3d pts = Eigen::MatrixX3d::Zero (1, 3);
  EXPECT_THROW (autopose::computeMeanValueWeights (TriangleMesh (), pts, w), autopose::InputError);
  TriangleMesh m = autopose::test::icosphere (1);
  m.faces (0, 0) = -1;
  EXPECT_THROW (autopose::computeMeanValueWeights (m, pts, w), autopose::InputError);
}

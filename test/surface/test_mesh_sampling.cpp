#include <gtest/gtest.h>

#include <autopose/common/exceptions.h>
#include <autopose/surface/mesh_sampling.h>

#include <Eigen/Geometry>

namespace {

autopose::TriangleMesh
unitTetrahedronSurface ()
{
  autopose::TriangleMesh m;
  m.vertices.resize (4, 3);
  m.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  m.faces.resize (4, 3);
  m.faces << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  return m;
}

// Distance from p to the plane of triangle f (samples must lie in their own triangle).
double
planeDistance (const autopose::TriangleMesh& m, int f, const Eigen::Vector3d& p)
{
  const Eigen::Vector3d a = m.vertices.row (m.faces (f, 0));
  const Eigen::Vector3d b = m.vertices.row (m.faces (f, 1));
  const Eigen::Vector3d c = m.vertices.row (m.faces (f, 2));
  const Eigen::Vector3d n = (b - a).cross (c - a).normalized ();
  return std::abs (n.dot (p - a));
}

TEST (MeshSampling, SamplesLieInTheirTriangle)
{
  const auto mesh = unitTetrahedronSurface ();
  const auto s = autopose::sampleMeshUniform (mesh, 2000, 7);
  ASSERT_EQ (s.points.rows (), 2000);
  for (std::size_t i = 0; i < s.locations.size (); ++i) {
    const auto& loc = s.locations[i];
    EXPECT_GE (loc.barycentric.minCoeff (), 0.0);
    EXPECT_NEAR (loc.barycentric.sum (), 1.0, 1e-12);
    EXPECT_LT (planeDistance (mesh, loc.face, s.points.row (static_cast<Eigen::Index> (i)).transpose ()), 1e-12);
  }
}

TEST (MeshSampling, AreaUniform)
{
  // The slanted face has area sqrt(3)/2, the three others 1/2: expected share 0.366 vs 0.211.
  const auto mesh = unitTetrahedronSurface ();
  const std::size_t n = 40000;
  const auto s = autopose::sampleMeshUniform (mesh, n, 1);
  std::vector<double> count (4, 0.0);
  for (const auto& loc : s.locations)
    count[static_cast<std::size_t> (loc.face)] += 1.0;
  const double total = 1.5 + std::sqrt (3.0) / 2.0;
  for (int f = 0; f < 4; ++f) {
    const double expected = (f == 3 ? std::sqrt (3.0) / 2.0 : 0.5) / total;
    const double sigma = std::sqrt (expected * (1 - expected) / n);
    EXPECT_NEAR (count[static_cast<std::size_t> (f)] / n, expected, 5 * sigma) << "face " << f;
  }
}

TEST (MeshSampling, SameSeedSameSamples)
{
  const auto mesh = unitTetrahedronSurface ();
  const auto a = autopose::sampleMeshUniform (mesh, 500, 3);
  const auto b = autopose::sampleMeshUniform (mesh, 500, 3);
  const auto c = autopose::sampleMeshUniform (mesh, 500, 4);
  EXPECT_TRUE (a.points == b.points);
  EXPECT_FALSE (a.points == c.points);
}

TEST (MeshSampling, LocationsFollowDeformation)
{
  auto mesh = unitTetrahedronSurface ();
  const auto s = autopose::sampleMeshUniform (mesh, 100, 5);
  mesh.vertices = (mesh.vertices * 2.0).rowwise () + Eigen::RowVector3d (1, 2, 3);
  const Eigen::MatrixX3d moved = autopose::locationsToPoints (mesh, s.locations);
  const Eigen::MatrixX3d expected = (s.points * 2.0).rowwise () + Eigen::RowVector3d (1, 2, 3);
  EXPECT_LT ((moved - expected).cwiseAbs ().maxCoeff (), 1e-12);
}

TEST (MeshSampling, RejectsZeroCountAndZeroArea)
{
  auto mesh = unitTetrahedronSurface ();
  EXPECT_THROW (autopose::sampleMeshUniform (mesh, 0), autopose::InputError);
  mesh.vertices.setZero ();
  EXPECT_THROW (autopose::sampleMeshUniform (mesh, 10), autopose::InputError);
}

} // namespace

#include <gtest/gtest.h>

#include <autopose/surface/tetgen/tetrahedralize.h>
#include <autopose/surface/tetrahedral_mesh.h>

#include "../common/synthetic_meshes.h"

#include <algorithm>
#include <array>
#include <map>
#include <set>
#include <vector>

using autopose::TetrahedralMesh;
using autopose::TriangleMesh;
namespace tg = autopose::tetgen;

namespace {

// Boundary triangles of a tet mesh (faces used by exactly one tet), as sorted triples.
std::set<std::array<int, 3>>
boundaryTriangles (const TetrahedralMesh& tets)
{
  std::map<std::array<int, 3>, int> count;
  for (Eigen::Index t = 0; t < tets.numTetrahedra (); ++t)
    for (int skip = 0; skip < 4; ++skip) {
      std::array<int, 3> f;
      int k = 0;
      for (int c = 0; c < 4; ++c)
        if (c != skip)
          f[k++] = tets.tetrahedra (t, c);
      std::sort (f.begin (), f.end ());
      ++count[f];
    }
  std::set<std::array<int, 3>> out;
  for (const auto& kv : count)
    if (kv.second == 1)
      out.insert (kv.first);
  return out;
}

void
expectValidVolume (const TriangleMesh& surface, const TetrahedralMesh& tets)
{
  ASSERT_GT (tets.numTetrahedra (), 0);
  ASSERT_EQ (tets.num_surface_vertices, surface.numVertices ());
  // -Y: the surface vertices come first, unchanged and in order.
  EXPECT_TRUE (tets.vertices.topRows (surface.numVertices ()) == surface.vertices);
  const autopose::TetrahedralQuality q = autopose::computeTetrahedralQuality (tets);
  EXPECT_EQ (q.non_positive, 0);
  EXPECT_GT (q.min_volume, 0.0);
  EXPECT_GT (q.min_dihedral_angle, 0.0);
  // Divergence theorem: the tets fill exactly the enclosed volume; both sums are exact up to
  // round-off (~1e-15 per term), so 1e-6 relative (the bound) has a wide margin.
  const double enclosed = autopose::signedVolume (surface);
  EXPECT_NEAR (autopose::totalVolume (tets), enclosed, 1e-6 * enclosed);
  // The boundary of the volume is the input surface, triangle for triangle, and its vertex set
  // is exactly the control vertices [0, n).
  std::set<std::array<int, 3>> input;
  for (Eigen::Index f = 0; f < surface.numFaces (); ++f) {
    std::array<int, 3> t{surface.faces (f, 0), surface.faces (f, 1), surface.faces (f, 2)};
    std::sort (t.begin (), t.end ());
    input.insert (t);
  }
  const auto boundary = boundaryTriangles (tets);
  EXPECT_TRUE (boundary == input);
  std::set<int> boundary_vertices;
  for (const auto& t : boundary)
    boundary_vertices.insert (t.begin (), t.end ());
  EXPECT_EQ (static_cast<Eigen::Index> (boundary_vertices.size ()), surface.numVertices ());
  if (!boundary_vertices.empty ()) {
    EXPECT_EQ (*boundary_vertices.begin (), 0);
    EXPECT_EQ (*boundary_vertices.rbegin (), surface.numVertices () - 1);
  }
  EXPECT_TRUE (tets.surface_faces == surface.faces);
}

} // namespace

TEST (Tetrahedralize, IcosphereFillsItsVolume)
{
  const TriangleMesh s = autopose::test::icosphere (3);
  TetrahedralMesh tets;
  tg::tetrahedralize (s, tg::TetrahedralizeOptions (), tets);
  expectValidVolume (s, tets);
}

TEST (Tetrahedralize, TorusGenusOne)
{
  const TriangleMesh s = autopose::test::torus (32, 12);
  TetrahedralMesh tets;
  tg::tetrahedralize (s, tg::TetrahedralizeOptions (), tets);
  expectValidVolume (s, tets);
}

TEST (Tetrahedralize, QualityBoundIsHonouredInside)
{
  // Interior tets are refined until radius-edge <= the bound; with -Y tets on the fixed surface
  // may exceed it, so only check that a tighter bound adds Steiner points.
  const TriangleMesh s = autopose::test::icosphere (3);
  TetrahedralMesh loose, tight;
  tg::TetrahedralizeOptions options;
  options.max_radius_edge_ratio = 3.0;
  options.min_dihedral_angle = 0.0;
  tg::tetrahedralize (s, options, loose);
  options.max_radius_edge_ratio = 1.2;
  tg::tetrahedralize (s, options, tight);
  EXPECT_GE (tight.numVertices (), loose.numVertices ());
  expectValidVolume (s, tight);
}

TEST (Tetrahedralize, InwardOrientationStillGivesPositiveTets)
{
  TriangleMesh s = autopose::test::icosphere (2);
  s.faces.col (1).swap (s.faces.col (2));
  TetrahedralMesh tets;
  tg::tetrahedralize (s, tg::TetrahedralizeOptions (), tets);
  EXPECT_EQ (autopose::computeTetrahedralQuality (tets).non_positive, 0);
  EXPECT_NEAR (autopose::totalVolume (tets), -autopose::signedVolume (s), 1e-9);
}

TEST (Tetrahedralize, SelfIntersectionIsAClearError)
{
  // Two interpenetrating spheres in one surface.
  const TriangleMesh a = autopose::test::icosphere (2);
  TriangleMesh shifted = a;
  shifted.vertices.rowwise () += Eigen::RowVector3d (0.5, 0.1, 0.05);
  const TriangleMesh s = autopose::test::merge (a, shifted);
  TetrahedralMesh tets;
  try {
    tg::tetrahedralize (s, tg::TetrahedralizeOptions (), tets);
    FAIL () << "a self-intersecting surface must be refused";
  }
  catch (const tg::TetGenError& e) {
    EXPECT_NE (std::string (e.what ()).find ("intersect"), std::string::npos) << e.what ();
  }
}

TEST (Tetrahedralize, OpenSurfaceIsRefused)
{
  TriangleMesh s = autopose::test::icosphere (2);
  TriangleMesh open = s;
  open.faces = s.faces.topRows (s.numFaces () - 1);
  TetrahedralMesh tets;
  EXPECT_THROW (tg::tetrahedralize (open, tg::TetrahedralizeOptions (), tets), pcl::PCLException);
}

TEST (Tetrahedralize, BadInputIsRefused)
{
  TriangleMesh s = autopose::test::icosphere (1);
  TetrahedralMesh tets;
  TriangleMesh bad = s;
  bad.faces (0, 0) = 10000;
  EXPECT_THROW (tg::tetrahedralize (bad, tg::TetrahedralizeOptions (), tets), autopose::InputError);
  EXPECT_THROW (tg::tetrahedralize (TriangleMesh (), tg::TetrahedralizeOptions (), tets),
                autopose::InputError);
  tg::TetrahedralizeOptions options;
  options.max_radius_edge_ratio = 0.5;
  EXPECT_THROW (tg::tetrahedralize (s, options, tets), autopose::InputError);
}

// Each validation check triggered by a small crafted mesh; counts are known by construction.

#include "test_helpers.h"

#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_validation.h>

using autopose::MeshValidationReport;
using autopose::TriangleMesh;
using autopose::validateMesh;
namespace at = autopose::test;

namespace {

bool
mentions (const MeshValidationReport& r, const std::string& word)
{
  for (const auto& p : r.problems)
    if (p.find (word) != std::string::npos)
      return true;
  return false;
}

} // namespace

TEST (MeshValidation, ClosedMeshesAreValidWithTheirGenus)
{
  const MeshValidationReport tet = validateMesh (at::tetrahedron ());
  EXPECT_TRUE (tet.isValidTemplate ());
  EXPECT_EQ (tet.genus, 0);  // V - E + F = 4 - 6 + 4 = 2
  EXPECT_EQ (tet.components, 1);
  const MeshValidationReport cube = validateMesh (at::cube ());
  EXPECT_TRUE (cube.isValidTemplate ());
  EXPECT_EQ (cube.genus, 0);
  const MeshValidationReport torus = validateMesh (at::torus (12, 8));
  EXPECT_TRUE (torus.isValidTemplate ()) << (torus.problems.empty () ? "" : torus.problems[0]);
  EXPECT_EQ (torus.genus, 1);  // V - E + F = nm - 3nm + 2nm = 0
}

TEST (MeshValidation, HoleIsFound)
{
  TriangleMesh m = at::cube ();
  m.faces.conservativeResize (11, 3);  // drop one triangle: its three edges become boundary
  const MeshValidationReport r = validateMesh (m);
  EXPECT_FALSE (r.isValidTemplate ());
  EXPECT_EQ (r.boundary_edges, 3);
  EXPECT_EQ (r.genus, -1);
  EXPECT_TRUE (mentions (r, "watertight"));
  EXPECT_TRUE (mentions (r, "3 boundary edges"));
  EXPECT_TRUE (mentions (r, "e.g. edge ("));
}

TEST (MeshValidation, TwoComponentsAreFound)
{
  const TriangleMesh m = at::merge (at::tetrahedron (), at::tetrahedron (Eigen::Vector3d (5, 0, 0)));
  const MeshValidationReport r = validateMesh (m);
  EXPECT_FALSE (r.isValidTemplate ());
  EXPECT_EQ (r.components, 2);
  EXPECT_EQ (r.vertex_components, 2);
  EXPECT_EQ (r.boundary_edges, 0);
  EXPECT_TRUE (mentions (r, "2 connected components"));
}

TEST (MeshValidation, NonManifoldEdgeIsFound)
{
  // A closed tetrahedron plus a fin (one more triangle on edge (0, 1)): edge (0, 1) is in 3 triangles.
  TriangleMesh m = at::tetrahedron ();
  m.vertices.conservativeResize (5, 3);
  m.vertices.row (4) << 0.5, -1.0, 0.0;
  m.faces.conservativeResize (5, 3);
  m.faces.row (4) << 0, 4, 1;
  const MeshValidationReport r = validateMesh (m);
  EXPECT_FALSE (r.isValidTemplate ());
  EXPECT_EQ (r.non_manifold_edges, 1);
  EXPECT_TRUE (mentions (r, "e.g. edge (0, 1)"));
}

TEST (MeshValidation, NonManifoldVertexIsFound)
{
  // Two closed tetrahedra glued at a single vertex (the origin, vertex 0): every edge is in two
  // triangles, but vertex 0 has two separate fans. The second is the first mirrored through the
  // origin (faces reversed to stay outward).
  TriangleMesh clean;
  clean.vertices.resize (7, 3);
  clean.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, -1, 0, 0, 0, -1, 0, 0, 0, -1;
  clean.faces.resize (8, 3);
  clean.faces << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3,  // first
      0, 4, 5, 0, 6, 4, 0, 5, 6, 4, 6, 5;              // mirrored
  const MeshValidationReport r = validateMesh (clean);
  EXPECT_FALSE (r.isValidTemplate ());
  EXPECT_EQ (r.non_manifold_vertices, 1);
  EXPECT_EQ (r.non_manifold_edges, 0);
  EXPECT_EQ (r.boundary_edges, 0);
  EXPECT_EQ (r.components, 2);         // by edges: two pieces
  EXPECT_EQ (r.vertex_components, 1);  // by vertices: one
  EXPECT_TRUE (mentions (r, "e.g. vertex 0"));
}

TEST (MeshValidation, FlippedFaceIsFound)
{
  TriangleMesh m = at::cube ();
  std::swap (m.faces (5, 1), m.faces (5, 2));  // one triangle flipped: its 3 edges now run twice one way
  const MeshValidationReport r = validateMesh (m);
  EXPECT_FALSE (r.isValidTemplate ());
  EXPECT_EQ (r.inconsistent_edges, 3);
  EXPECT_TRUE (mentions (r, "orientation"));
}

TEST (MeshValidation, DegenerateTrianglesAreFound)
{
  // Repeated index.
  TriangleMesh m = at::cube ();
  m.faces.conservativeResize (13, 3);
  m.faces.row (12) << 0, 1, 1;
  MeshValidationReport r = validateMesh (m);
  EXPECT_EQ (r.degenerate_faces, 1);
  EXPECT_TRUE (mentions (r, "degenerate"));
  EXPECT_TRUE (mentions (r, "e.g. triangle 12"));

  // Zero area: a vertex placed on the midpoint of an edge, the triangle (0, 1, mid) is a needle.
  TriangleMesh z = at::tetrahedron ();
  z.vertices.row (3) << 0.5, 0.0, 0.0;  // collinear with vertices 0 and 1: face (0, 1, 3) has zero area
  r = validateMesh (z);
  EXPECT_GE (r.degenerate_faces, 1);
  EXPECT_FALSE (r.isValidTemplate ());
}

TEST (MeshValidation, RequireTemplateNamesTheSourceAndEveryCheck)
{
  TriangleMesh m = at::merge (at::tetrahedron (), at::tetrahedron (Eigen::Vector3d (5, 0, 0)));
  m.faces.conservativeResize (7, 3);  // second tetrahedron open too
  try {
    autopose::requireTemplateMesh (m, "crafted.ply");
    FAIL () << "an open, two-piece mesh was accepted as a template";
  }
  catch (const autopose::InputError& e) {
    const std::string what = e.what ();
    EXPECT_NE (what.find ("'crafted.ply'"), std::string::npos) << what;
    EXPECT_NE (what.find ("watertight"), std::string::npos) << what;
    EXPECT_NE (what.find ("2 connected components"), std::string::npos) << what;
  }
}

TEST (MeshValidation, RequireTemplateFlipsAnInwardMesh)
{
  TriangleMesh m = at::cube ();
  m.faces.col (1).swap (m.faces.col (2));
  ASSERT_LT (autopose::signedVolume (m), 0.0);
  autopose::requireTemplateMesh (m, "inward cube");
  EXPECT_NEAR (autopose::signedVolume (m), 1.0, 1e-12);  // unit cube, now outward
}

TEST (MeshValidation, EmptyMeshIsInvalid)
{
  EXPECT_FALSE (validateMesh (TriangleMesh ()).isValidTemplate ());
}

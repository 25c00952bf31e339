// Tests of the conforming edge refinement that makes the dense and uneven test templates.
#include <gtest/gtest.h>

#include <autopose/common/mesh_validation.h>
#include <autopose/surface/mesh_refinement.h>

#include "../common/synthetic_meshes.h"

using autopose::TriangleMesh;

namespace {

// Splitting any set of edges keeps a closed manifold closed, manifold, of the same genus and
// orientation; each split adds one vertex and two triangles.
void
expectConforming (const TriangleMesh& mesh, int every)
{
  int count = 0;
  const autopose::RefinedMesh r = autopose::splitEdges (mesh, [&] (int, int) { return (count++ % every) == 0; });
  const Eigen::Index splits = static_cast<Eigen::Index> (r.parents.size ());
  EXPECT_GT (splits, 0);
  EXPECT_EQ (r.mesh.numVertices (), mesh.numVertices () + splits);
  EXPECT_EQ (r.mesh.numFaces (), mesh.numFaces () + 2 * splits);
  const autopose::MeshValidationReport before = autopose::validateMesh (mesh), after = autopose::validateMesh (r.mesh);
  EXPECT_TRUE (after.isValidTemplate ()) << (after.problems.empty () ? "" : after.problems[0]);
  EXPECT_EQ (after.genus, before.genus);
  EXPECT_NEAR (autopose::signedVolume (r.mesh), autopose::signedVolume (mesh), 1e-9);  // midpoints stay on the faces
  // The input's vertices come first, unchanged; replaying gives the same positions.
  EXPECT_TRUE (r.mesh.vertices.topRows (mesh.numVertices ()) == mesh.vertices);
  EXPECT_TRUE (autopose::replayRefinement (r, mesh.vertices) == r.mesh.vertices);
}

TEST (MeshRefinement, AnyEdgeSetIsConforming)
{
  for (int every : {1, 2, 3, 7}) {
    expectConforming (autopose::test::icosphere (2), every);
    expectConforming (autopose::test::torus (24, 12), every);
  }
}

TEST (MeshRefinement, RegionIsFourTimesDenser)
{
  const TriangleMesh sphere = autopose::test::icosphere (3);
  const autopose::RefinedMesh r = autopose::refineRegion (sphere, [] (const Eigen::Vector3d& c) { return c.z () > 0.5; });
  Eigen::Index inside_before = 0, inside_after = 0;
  for (Eigen::Index f = 0; f < sphere.numFaces (); ++f)
    inside_before += (sphere.vertices.row (sphere.faces (f, 0)) + sphere.vertices.row (sphere.faces (f, 1)) +
                      sphere.vertices.row (sphere.faces (f, 2))).z () / 3.0 > 0.5;
  for (Eigen::Index f = 0; f < r.mesh.numFaces (); ++f)
    inside_after += (r.mesh.vertices.row (r.mesh.faces (f, 0)) + r.mesh.vertices.row (r.mesh.faces (f, 1)) +
                     r.mesh.vertices.row (r.mesh.faces (f, 2))).z () / 3.0 > 0.5;
  EXPECT_GE (inside_after, 4 * inside_before - 20);  // 1-to-4 inside; the border ring may differ a little
  EXPECT_TRUE (autopose::validateMesh (r.mesh).isValidTemplate ());
}

TEST (MeshRefinement, LongestEdgesToATarget)
{
  const TriangleMesh sphere = autopose::test::icosphere (2);  // 320 triangles
  EXPECT_EQ (autopose::splitLongestEdges (sphere, 400).mesh.numFaces (), 400);
  EXPECT_EQ (autopose::splitLongestEdges (sphere, 4 * 320).mesh.numFaces (), 4 * 320);
  EXPECT_EQ (autopose::splitLongestEdges (sphere, 100).mesh.numFaces (), 320);  // nothing to add
}

} // namespace

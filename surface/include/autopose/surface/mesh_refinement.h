#pragma once

#include <autopose/common/triangle_mesh.h>

#include <Eigen/Core>

#include <functional>
#include <utility>
#include <vector>

namespace autopose {

/** \brief A refined mesh and where its new vertices came from. \ingroup surface */
struct RefinedMesh
{
  TriangleMesh mesh;  ///< the input's vertices first (same order), then one midpoint per split edge
  /** For vertex mesh.numVertices () - parents.size () + i: the two input vertices it is the
    * midpoint of (replayRefinement moves any posed copy of the input the same way). */
  std::vector<std::pair<int, int>> parents;
};

/** \brief Splits the chosen edges at their midpoints, conformingly: a triangle with k split edges
  * becomes k + 1 triangles (with two, the quad is cut along its shorter diagonal); orientation is
  * kept, so a closed manifold stays one of the same genus. Used to make dense and uneven test
  * templates from a coarse one.
  * \param[in] mesh the mesh to refine
  * \param[in] split_edge called once per edge (a < b, vertex indices): true to split it */
RefinedMesh
splitEdges (const TriangleMesh& mesh, const std::function<bool (int a, int b)>& split_edge);

/** \brief splitEdges of every edge of the triangles for which in_region is true (1-to-4 inside,
  * 1-to-2 or 1-to-3 on the region's border): 4x the vertex density in the region. */
RefinedMesh
refineRegion (const TriangleMesh& mesh, const std::function<bool (const Eigen::Vector3d& centroid)>& in_region);

/** \brief splitEdges of the longest edges until the mesh has about target_faces triangles (each
  * split adds two); every edge when target_faces >= 4 x the input's (one uniform 1-to-4 step). */
RefinedMesh
splitLongestEdges (const TriangleMesh& mesh, Eigen::Index target_faces);

/** \brief The refined vertex positions of another copy of the input (e.g. the input posed): the
  * first rows are vertices, the rest the midpoints listed in parents. */
Eigen::MatrixX3d
replayRefinement (const RefinedMesh& refinement, const Eigen::MatrixX3d& vertices);

} // namespace autopose

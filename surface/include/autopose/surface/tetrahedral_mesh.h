#pragma once

#include <Eigen/Core>

#include <vector>

namespace autopose {

/** \brief @b TetrahedralMesh: the control volume (PCL has no tetrahedral type).
  *
  * Vertices [0, num_surface_vertices) are exactly the control surface's vertices in the same
  * order (TetGen -Y adds no surface vertex), so the control surface indexes into it directly;
  * any further vertices are interior Steiner points. Tets are positively oriented:
  * (v1 - v0) . ((v2 - v0) x (v3 - v0)) > 0.
  * \ingroup surface
  */
struct TetrahedralMesh
{
  Eigen::MatrixX3d vertices;          ///< V x 3
  Eigen::MatrixX4i tetrahedra;        ///< T x 4 vertex indices
  Eigen::MatrixX3i surface_faces;     ///< boundary triangles (outward), indices into vertices
  Eigen::Index num_surface_vertices = 0;

  Eigen::Index numVertices () const { return vertices.rows (); }
  Eigen::Index numTetrahedra () const { return tetrahedra.rows (); }
};

} // namespace autopose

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
  Eigen::Index num_surface_vertices = 0; ///< leading vertices that are the control surface's, in its order

  /** Number of vertices V, surface and interior (Steiner) ones. */
  Eigen::Index numVertices () const { return vertices.rows (); }
  /** Number of tetrahedra T. */
  Eigen::Index numTetrahedra () const { return tetrahedra.rows (); }
};

/** \brief Quality figures of a tetrahedral mesh (angles in degrees). \ingroup surface */
struct TetrahedralQuality
{
  double min_dihedral_angle = 0.0;    ///< smallest dihedral angle of any tet
  double max_dihedral_angle = 0.0;    ///< largest dihedral angle of any tet
  double max_radius_edge_ratio = 0.0; ///< worst circumradius / shortest edge (TetGen's -q measure)
  double min_volume = 0.0;            ///< smallest signed volume (> 0 when none is inverted)
  double total_volume = 0.0;          ///< sum of signed volumes
  Eigen::Index non_positive = 0;      ///< tets with signed volume <= 0 (inverted or flat)
};

/** \brief Signed volume of tet t: (v1 - v0) . ((v2 - v0) x (v3 - v0)) / 6. */
double
tetrahedronVolume (const TetrahedralMesh& mesh, Eigen::Index t);

/** \brief Sum of the tets' signed volumes. */
double
totalVolume (const TetrahedralMesh& mesh);

/** \brief Dihedral angles, radius-edge ratios and volumes of every tet. */
TetrahedralQuality
computeTetrahedralQuality (const TetrahedralMesh& mesh);

} // namespace autopose

#pragma once

#include <Eigen/Core>

#include <pcl/PolygonMesh.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace autopose {

/** \brief @b TriangleMesh is the plain indexed triangle mesh every autopose stage exchanges.
  *
  * Vertices in the input's own units (double precision, so that validation and mean value
  * coordinates are not limited by float round-off); faces are vertex index triples, counter-
  * clockwise when seen from outside for a consistently oriented closed mesh.
  * \ingroup common
  */
struct TriangleMesh
{
  Eigen::MatrixX3d vertices;  ///< V x 3 positions
  Eigen::MatrixX3i faces;     ///< F x 3 vertex indices

  /** Number of vertices V. */
  Eigen::Index numVertices () const { return vertices.rows (); }
  /** Number of triangles F. */
  Eigen::Index numFaces () const { return faces.rows (); }
  /** True when the mesh has no vertex or no triangle. */
  bool empty () const { return vertices.rows () == 0 || faces.rows () == 0; }
};

/** \brief Converts to a pcl::PolygonMesh (PointXYZ cloud, one pcl::Vertices per triangle).
  * \param[in] mesh the mesh
  * \param[out] out the PCL mesh; previous content replaced
  */
void
toPolygonMesh (const TriangleMesh& mesh, pcl::PolygonMesh& out);

/** \brief Converts from a pcl::PolygonMesh; polygons with more than 3 vertices are fan-triangulated.
  * \param[in] in a PCL mesh whose cloud has x, y, z fields
  * \param[out] mesh the mesh; previous content replaced
  */
void
fromPolygonMesh (const pcl::PolygonMesh& in, TriangleMesh& mesh);

/** \brief The vertices as a PCL cloud (float). */
pcl::PointCloud<pcl::PointXYZ>::Ptr
verticesToCloud (const TriangleMesh& mesh);

/** \brief N x 3 positions as a PCL cloud (float), in row order. */
pcl::PointCloud<pcl::PointXYZ>::Ptr
pointsToCloud (const Eigen::MatrixX3d& points);

/** \brief A PCL cloud's positions as an N x 3 matrix (double), in point order. */
Eigen::MatrixX3d
cloudToPoints (const pcl::PointCloud<pcl::PointXYZ>& cloud);

/** \brief Axis-aligned bounding box extent (max - min per axis); zero for an empty mesh. */
Eigen::Vector3d
boundingBoxExtent (const Eigen::MatrixX3d& points);

/** \brief Total surface area. */
double
surfaceArea (const TriangleMesh& mesh);

/** \brief Signed enclosed volume (divergence theorem); positive for an outward-oriented closed mesh. */
double
signedVolume (const TriangleMesh& mesh);

/** \brief Area-weighted vertex normals, not normalised: each vertex sums the cross products
  * (b - a) x (c - a) of its triangles (twice their area along their normal). normals is resized to
  * the vertex count only when it differs (no allocation when reused); a vertex of no triangle gets 0.
  */
void
areaWeightedVertexNormals (const TriangleMesh& mesh, Eigen::MatrixX3d& normals);

} // namespace autopose

#pragma once

#include <autopose/common/triangle_mesh.h>

namespace autopose {

/** \brief Quadric edge-collapse simplification by VTK (vtkQuadricDecimation, Garland and
  * Heckbert 1997, with volume preservation) to about target_faces triangles. VTK checks only
  * that no triangle flips: the result may be non-manifold or intersect itself, so callers check
  * it (buildControlMesh does). A mesh already at or below the target is returned as is.
  * \throws InputError for an empty mesh or a target below 8 \ingroup surface */
TriangleMesh
decimateWithVtk (const TriangleMesh& mesh, int target_faces);

/** \brief Quadric voxel clustering by VTK (vtkQuadricClustering, Lindstrom 2000): one vertex
  * per occupied cube of cell_size (mesh units), at the cube's quadric optimum. Linear time, so it
  * is the first pass for huge meshes; parts closer than a cell can fuse, so cell_size must stay
  * below the smallest gap to keep (buildControlMesh uses a fraction of the mean edge length).
  * \throws InputError for an empty mesh or cell_size <= 0 \ingroup surface */
TriangleMesh
clusterWithVtk (const TriangleMesh& mesh, double cell_size);

} // namespace autopose

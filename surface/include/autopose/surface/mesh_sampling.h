#pragma once

#include <autopose/common/triangle_mesh.h>

#include <cstdint>
#include <vector>

namespace autopose {

/** \brief Where a sample lies on its mesh: a triangle and barycentric coordinates, so that its
  * position follows the mesh through any deformation that keeps connectivity.
  * \ingroup surface
  */
struct SurfaceLocation
{
  int face = -1;                              ///< triangle index
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero (); ///< weights of the face's 3 vertices, sum 1
};

/** \brief Samples spread uniformly by area over a mesh. */
struct MeshSamples
{
  Eigen::MatrixX3d points;               ///< N x 3 positions
  std::vector<SurfaceLocation> locations; ///< N locations on the mesh

  /** The position of sample i on a mesh of the same connectivity (e.g. a posed copy). */
  Eigen::Vector3d
  positionOn (const TriangleMesh& mesh, std::size_t i) const;
  /** The vertex of the sample's triangle with the largest barycentric weight. */
  int
  nearestVertex (const TriangleMesh& mesh, std::size_t i) const;
};

/** \brief Draws count points uniformly by area over the mesh (seeded; the same seed and mesh
  * give the same samples on every machine: std::mt19937_64 with explicit inverse-CDF draws).
  * \param[in] mesh a triangle mesh with non-zero area
  * \param[in] count number of samples (> 0)
  * \param[in] seed random seed
  * \return the samples
  * \throws InputError when the mesh has no area or count is not positive
  */
MeshSamples
sampleMeshUniform (const TriangleMesh& mesh, std::size_t count, std::uint64_t seed = 42);

/** \brief Positions of barycentric locations on a mesh (e.g. a posed copy of the sampled one). */
Eigen::MatrixX3d
locationsToPoints (const TriangleMesh& mesh, const std::vector<SurfaceLocation>& locations);

} // namespace autopose

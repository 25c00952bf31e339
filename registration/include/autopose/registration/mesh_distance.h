#pragma once

#include <autopose/common/triangle_mesh.h>

#include <Eigen/Core>

namespace autopose {
namespace registration {

/** \brief Distance of every point to a triangle mesh's surface: the exact point-triangle distance
  * to the triangles around the point's k nearest mesh vertices (FLANN kd-tree). For meshes whose
  * triangles are not much larger than their neighbours' spacing (any template) this is the true
  * surface distance; it is never smaller than it.
  * \param[in] mesh the surface
  * \param[in] points N x 3
  * \param[in] k nearest vertices whose triangles are tested
  * \return N distances (input units)
  * \ingroup registration
  */
Eigen::VectorXd
pointToMeshDistances (const TriangleMesh& mesh, const Eigen::MatrixX3d& points, int k = 8);

/** \brief Summary of distances in one unit: mean, RMS, 95th percentile, maximum, and the fraction
  * within a threshold. */
struct DistanceSummary
{
  double mean = 0.0;             ///< mean distance
  double rms = 0.0;              ///< root mean square distance
  double p95 = 0.0;              ///< 95th percentile
  double max = 0.0;              ///< largest distance
  double fraction_within = 0.0;  ///< of values <= threshold
  Eigen::Index count = 0;        ///< number of values summarised
};

/** \brief Summarises distances (threshold for fraction_within, same unit). */
DistanceSummary
summarizeDistances (const Eigen::VectorXd& distances, double threshold);

} // namespace registration
} // namespace autopose

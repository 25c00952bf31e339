#pragma once

#include <Eigen/Core>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <string>

namespace autopose {

/** \brief The range of body sizes and coordinates autopose accepts (doc/input.md). A person is
  * 1-2.5 m, 100-250 cm or 1000-2500 mm tall; a doll or a unit-normalised body can be smaller
  * (bodies_apose/13.obj is 0.17 units). Outside these bounds float coordinates, kd-trees (FLANN)
  * and the solvers' tolerances break down (1e-40 is subnormal; 3.4e38 is the float maximum).
  * \ingroup common */
struct PlausibleCoordinates
{
  static constexpr double min_extent = 1e-3;       ///< least largest bounding-box side (units)
  static constexpr double max_extent = 1e5;        ///< greatest largest bounding-box side (units)
  static constexpr double max_abs_coordinate = 1e6;///< greatest |x|, |y|, |z| (float keeps ~7 digits)
  /** A point farther from the median point than this many times the median distance to it is a
    * far outlier (a body's farthest point is 2-4 times the median distance; a room 10-20). */
  static constexpr double outlier_factor = 100.0;
};

/** \brief Refuses coordinates no stage can work with, before any kd-tree sees them: a NaN or
  * infinite coordinate (named by point index), a far outlier (the farthest named with its
  * position and distance, e.g. "point 1234 at (1e+30, 0, 0) is 1e+30 units from the median
  * point"), a coordinate beyond max_abs_coordinate, or a body whose largest bounding-box side is
  * outside [min_extent, max_extent]. Used by loadCloud and loadMesh, so every tool gets it.
  * \param[in] points N x 3 positions
  * \param[in] source what to call them in the message (a file name)
  * \throws InputError naming source, the problem and the accepted range */
void
requirePlausibleCoordinates (const Eigen::MatrixX3d& points, const std::string& source);

/** \brief As above, for a cloud. */
void
requirePlausibleCoordinates (const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::string& source);

} // namespace autopose

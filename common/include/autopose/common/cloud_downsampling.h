#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>

namespace autopose {

/** \brief Voxel-grid down-sampling (pcl::VoxelGrid) to about target points: the leaf size is
  * bisected on a log scale between 1e-4 and 0.2 of the bounding-box diagonal (12 steps, so within
  * ~1 % of the leaf that gives target points), and the result is the finest tried leaf that gives
  * at most target points. Used by autopose_pose and its benchmark for scans much larger than the
  * method needs (a 240K-point Kinect frame), so both see the same cloud. Deterministic.
  * \param[in] cloud the scan (not modified)
  * \param[in] target wanted number of points (> 0)
  * \return the down-sampled cloud (voxel centroids) */
pcl::PointCloud<pcl::PointXYZ>::Ptr
voxelDownSample (const pcl::PointCloud<pcl::PointXYZ>& cloud, std::size_t target);

} // namespace autopose

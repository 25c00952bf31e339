#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <string>

namespace autopose {

/** \brief Loads a point cloud from PCD (organized or not), PLY, OBJ (vertices only) or XYZ text
  * (x y z per line, extra columns ignored, '#' comments). Points with a NaN or infinite
  * coordinate are dropped; the result is unorganized and dense (is_dense = true).
  * A mesh file gives its vertices.
  * \param[in] path the file
  * \return the cloud, never empty
  * \throws FileError naming the file when it is missing, unreadable, of an unknown extension,
  *         truncated, empty, or has no finite point
  */
pcl::PointCloud<pcl::PointXYZ>::Ptr
loadCloud (const std::string& path);

/** \brief Writes a cloud as binary PCD, whole or not at all (temporary file + rename).
  * \throws FileError naming the file on failure
  */
void
saveCloudPCD (const std::string& path, const pcl::PointCloud<pcl::PointXYZ>& cloud);

} // namespace autopose

#include <autopose/common/cloud_downsampling.h>

#include <pcl/common/common.h>
#include <pcl/filters/voxel_grid.h>

#include <cmath>

namespace autopose {

pcl::PointCloud<pcl::PointXYZ>::Ptr
voxelDownSample (const pcl::PointCloud<pcl::PointXYZ>& cloud, std::size_t target)
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr out (new pcl::PointCloud<pcl::PointXYZ>);
  if (cloud.empty () || target == 0)
    return out;
  Eigen::Vector4f lo, hi;
  pcl::getMinMax3D (cloud, lo, hi);
  const double diagonal = (hi - lo).head<3> ().norm ();
  // a gives more than target points, b at most target: bisect between them (log scale).
  double a = 1e-4 * diagonal, b = 0.2 * diagonal;
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud (cloud.makeShared ());
  for (int it = 0; it < 12; ++it)
  {
    const double leaf = std::sqrt (a * b);
    grid.setLeafSize (leaf, leaf, leaf);
    grid.filter (*out);
    if (out->size () > target)
      a = leaf;
    else
      b = leaf;
  }
  grid.setLeafSize (b, b, b);
  grid.filter (*out);
  return out;
}

} // namespace autopose

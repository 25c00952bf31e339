#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <string>
#include <vector>

namespace autopose {

/** \brief What findSeparateBodies found. \ingroup common */
struct SeparateBodies
{
  /** Connected pieces of at least similar_fraction x the largest piece's points: 1 for one
    * person, 2 for two people standing apart. */
  int num_bodies = 0;
  std::vector<std::size_t> piece_points; ///< points of every piece (of the down-sampled cloud), largest first
  std::vector<double> piece_extents;     ///< largest bounding-box side of each piece (input units), same order
  double link_distance = 0.0;            ///< points closer than this are connected (input units)
  /** "the scan holds 2 separate bodies of similar size (...)" when num_bodies > 1, else empty. */
  std::string message;
};

/** \brief Connected components of a scan, to refuse a scan of several people (or a person and a
  * similar object) before posing one template to all of them. The cloud is voxel-down-sampled to
  * at most 20,000 points; two points are connected when closer than link_distance =
  * max (4 x the median nearest-neighbour spacing, 0.02 x the largest bounding-box side): a
  * person's self-occlusion shadows are narrower, and two people half a metre apart are 10 times
  * farther apart. Pieces smaller than similar_fraction of the largest (a hand cut off by a shadow,
  * stray points) do not count as bodies. Deterministic. For the pipeline's acceptance rule.
  * \param[in] cloud the scan (finite points)
  * \param[in] similar_fraction least share of the largest piece's points for another body (0..1]
  */
SeparateBodies
findSeparateBodies (const pcl::PointCloud<pcl::PointXYZ>& cloud, double similar_fraction = 0.3);

} // namespace autopose

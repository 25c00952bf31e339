#include <autopose/common/body_components.h>
#include <autopose/common/cloud_downsampling.h>

#include <pcl/common/common.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <numeric>
#include <sstream>

namespace autopose {
namespace {

/** Union-find root with path halving. */
int
root (std::vector<int>& parent, int i)
{
  while (parent[static_cast<std::size_t> (i)] != i) {
    parent[static_cast<std::size_t> (i)] = parent[static_cast<std::size_t> (parent[static_cast<std::size_t> (i)])];
    i = parent[static_cast<std::size_t> (i)];
  }
  return i;
}

double
largestSide (const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  Eigen::Vector4f lo, hi;
  pcl::getMinMax3D (cloud, lo, hi);
  return static_cast<double> ((hi - lo).head<3> ().maxCoeff ());
}

} // namespace

SeparateBodies
findSeparateBodies (const pcl::PointCloud<pcl::PointXYZ>& cloud, double similar_fraction)
{
  SeparateBodies result;
  if (cloud.size () < 2)
    return result;
  constexpr std::size_t max_points = 20000;
  const pcl::PointCloud<pcl::PointXYZ>::Ptr points =
      cloud.size () > max_points ? voxelDownSample (cloud, max_points) : cloud.makeShared ();
  const int n = static_cast<int> (points->size ());
  pcl::search::KdTree<pcl::PointXYZ> tree;
  tree.setInputCloud (points);

  std::vector<int> index (2);
  std::vector<float> sq (2);
  std::vector<double> spacing;
  spacing.reserve (static_cast<std::size_t> (n));
  for (int i = 0; i < n; ++i)
    if (tree.nearestKSearch ((*points)[static_cast<std::size_t> (i)], 2, index, sq) == 2)
      spacing.push_back (std::sqrt (static_cast<double> (sq[1])));
  std::nth_element (spacing.begin (), spacing.begin () + static_cast<long> (spacing.size () / 2), spacing.end ());
  const double median_spacing = spacing.empty () ? 0.0 : spacing[spacing.size () / 2];
  result.link_distance = std::max (4.0 * median_spacing, 0.02 * largestSide (*points));

  std::vector<int> parent (static_cast<std::size_t> (n));
  std::iota (parent.begin (), parent.end (), 0);
  for (int i = 0; i < n; ++i) {
    tree.radiusSearch ((*points)[static_cast<std::size_t> (i)], result.link_distance, index, sq);
    for (const int j : index) {
      const int a = root (parent, i), b = root (parent, j);
      if (a != b)
        parent[static_cast<std::size_t> (std::max (a, b))] = std::min (a, b);
    }
  }
  std::vector<std::vector<int>> pieces (static_cast<std::size_t> (n));
  for (int i = 0; i < n; ++i)
    pieces[static_cast<std::size_t> (root (parent, i))].push_back (i);
  pieces.erase (std::remove_if (pieces.begin (), pieces.end (), [] (const std::vector<int>& p) { return p.empty (); }),
                pieces.end ());
  std::stable_sort (pieces.begin (), pieces.end (),
                    [] (const std::vector<int>& a, const std::vector<int>& b) { return a.size () > b.size (); });
  for (const std::vector<int>& piece : pieces) {
    result.piece_points.push_back (piece.size ());
    pcl::PointCloud<pcl::PointXYZ> part (*points, piece);
    result.piece_extents.push_back (largestSide (part));
    if (static_cast<double> (piece.size ()) >= similar_fraction * static_cast<double> (pieces.front ().size ()))
      ++result.num_bodies;
  }
  if (result.num_bodies > 1) {
    std::ostringstream s;
    s.precision (3);
    s << "the scan holds " << result.num_bodies << " separate bodies of similar size (";
    for (int b = 0; b < result.num_bodies; ++b)
      s << (b ? ", " : "") << result.piece_points[static_cast<std::size_t> (b)] << " points "
        << result.piece_extents[static_cast<std::size_t> (b)] << " units across";
    s << "; no point of one is within " << result.link_distance
      << " units of another): autopose poses one person; crop the scan to one body";
    result.message = s.str ();
  }
  return result;
}

} // namespace autopose

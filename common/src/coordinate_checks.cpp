#include <autopose/common/coordinate_checks.h>
#include <autopose/common/exceptions.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

namespace autopose {
namespace {

std::string
number (double v)
{
  std::ostringstream s;
  s.precision (4);
  s << v;
  return s.str ();
}

std::string
position (const Eigen::Vector3d& p)
{
  return "(" + number (p.x ()) + ", " + number (p.y ()) + ", " + number (p.z ()) + ")";
}

/** Median of each coordinate (a robust centre: an outlier does not move it). */
Eigen::Vector3d
medianPoint (const Eigen::MatrixX3d& points)
{
  Eigen::Vector3d median;
  std::vector<double> values (static_cast<std::size_t> (points.rows ()));
  for (int k = 0; k < 3; ++k) {
    for (Eigen::Index i = 0; i < points.rows (); ++i)
      values[static_cast<std::size_t> (i)] = points (i, k);
    std::nth_element (values.begin (), values.begin () + static_cast<long> (values.size () / 2), values.end ());
    median[k] = values[values.size () / 2];
  }
  return median;
}

void
requireNoFarOutlier (const Eigen::MatrixX3d& points, const std::string& source)
{
  const Eigen::Vector3d centre = medianPoint (points);
  std::vector<double> distance (static_cast<std::size_t> (points.rows ()));
  for (Eigen::Index i = 0; i < points.rows (); ++i)
    distance[static_cast<std::size_t> (i)] = (points.row (i).transpose () - centre).norm ();
  std::vector<double> sorted = distance;
  std::nth_element (sorted.begin (), sorted.begin () + static_cast<long> (sorted.size () / 2), sorted.end ());
  const double median_distance = sorted[sorted.size () / 2];
  // A limit floored at the least extent, so that a few points around one spot are no outliers.
  const double limit = PlausibleCoordinates::outlier_factor * std::max (median_distance, PlausibleCoordinates::min_extent);
  std::size_t far = 0, farthest = 0;
  for (std::size_t i = 0; i < distance.size (); ++i) {
    if (distance[i] > limit)
      ++far;
    if (distance[i] > distance[farthest])
      farthest = i;
  }
  if (far == 0 || far * 10 > distance.size ())  // a tenth or more is a second cluster, not an outlier
    return;
  throw InputError ("'" + source + "': point " + std::to_string (farthest) + " at " +
                    position (points.row (static_cast<Eigen::Index> (farthest)).transpose ()) + " is " +
                    number (distance[farthest]) + " units from the median point, far from the rest (half the points are within " +
                    number (median_distance) + ")" + (far > 1 ? "; " + std::to_string (far) + " points are that far" : "") +
                    ": remove such outliers (e.g. crop the scan) and try again.");
}

} // namespace

void
requirePlausibleCoordinates (const Eigen::MatrixX3d& points, const std::string& source)
{
  if (points.rows () == 0)
    throw InputError ("'" + source + "': holds no points.");
  for (Eigen::Index i = 0; i < points.rows (); ++i)
    if (!points.row (i).allFinite ())
      throw InputError ("'" + source + "': point " + std::to_string (i) + " has a NaN or infinite coordinate " +
                        position (points.row (i).transpose ()) + ".");
  requireNoFarOutlier (points, source);
  const double largest = points.cwiseAbs ().maxCoeff ();
  if (largest > PlausibleCoordinates::max_abs_coordinate)
    throw InputError ("'" + source + "': a coordinate reaches " + number (largest) + "; autopose accepts |x|, |y|, |z| up to " +
                      number (PlausibleCoordinates::max_abs_coordinate) +
                      " (float keeps about 7 digits): move the body near the origin or change its unit.");
  const double extent = (points.colwise ().maxCoeff () - points.colwise ().minCoeff ()).maxCoeff ();
  if (extent < PlausibleCoordinates::min_extent || extent > PlausibleCoordinates::max_extent)
    throw InputError ("'" + source + "': the body is " + number (extent) + " units across (largest bounding-box side); "
                      "autopose accepts " + number (PlausibleCoordinates::min_extent) + " to " +
                      number (PlausibleCoordinates::max_extent) +
                      " (a person in m, cm or mm; see doc/input.md)" + (extent == 0.0 ? ": all its points are one point." : "."));
}

void
requirePlausibleCoordinates (const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::string& source)
{
  Eigen::MatrixX3d points (static_cast<Eigen::Index> (cloud.size ()), 3);
  for (std::size_t i = 0; i < cloud.size (); ++i)
    points.row (static_cast<Eigen::Index> (i)) = cloud[i].getVector3fMap ().cast<double> ().transpose ();
  requirePlausibleCoordinates (points, source);
}

} // namespace autopose

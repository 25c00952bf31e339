#include <autopose/registration/extremity_shape.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace autopose {
namespace registration {
namespace {

/** Twice the RMS distance of the nodes with distance in [r - band, r + band] from their
  * centroid, divided by r; infinite with fewer than 3 such nodes (no surface there: the tip is
  * a piece linked to the rest by a long bridge, no limb). */
double
levelSetWidthRatio (const BodyGraph& graph, const std::vector<double>& distance, double r, double band)
{
  Eigen::Vector3d sum = Eigen::Vector3d::Zero ();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero ();
  int count = 0;
  for (int i = 0; i < graph.size () && i < static_cast<int> (distance.size ()); ++i)
  {
    const double d = distance[static_cast<std::size_t> (i)];
    if (!(std::abs (d - r) <= band))
      continue;
    const Eigen::Vector3d p = graph.nodes.row (i).transpose ();
    sum += p;
    outer += p * p.transpose ();
    ++count;
  }
  if (count < 3)
    return std::numeric_limits<double>::infinity ();
  const Eigen::Vector3d mean = sum / count;
  const double variance = std::max (0.0, (outer / count - mean * mean.transpose ()).trace ());
  return 2.0 * std::sqrt (variance) / r;
}

} // namespace

LimbShape
measureLimbShape (const BodyGraph& graph, const std::array<int, kNumExtremities>& node,
                  const std::array<std::vector<double>, kNumExtremities>& distance, double head_foot_length,
                  const LimbShapeParameters& parameters)
{
  LimbShape shape;
  shape.width_ratio.fill (std::numeric_limits<double>::quiet_NaN ());
  if (!(head_foot_length > 0.0))
    return shape;
  const double r = parameters.radius_fraction * head_foot_length;
  for (int e = static_cast<int> (Extremity::kLeftHand); e < kNumExtremities; ++e)
  {
    const auto u = static_cast<std::size_t> (e);
    if (node[u] < 0 || distance[u].empty ())
      continue;
    shape.width_ratio[u] = levelSetWidthRatio (graph, distance[u], r, parameters.band_fraction * r);
    ++shape.measured;
    if (shape.width_ratio[u] < parameters.max_width_ratio)
      ++shape.limbs;
  }
  const int needed = std::min (parameters.min_limbs, shape.measured);
  if (shape.measured > 0 && shape.limbs < needed)
  {
    std::ostringstream s;
    s.precision (2);
    s << "the labelled extremities are no limbs' tips: " << shape.limbs << " of the " << shape.measured
      << " hands and feet is longer than wide (at " << parameters.radius_fraction
      << " x the head-foot length from the tip the part is";
    bool first = true;
    for (int e = static_cast<int> (Extremity::kLeftHand); e < kNumExtremities; ++e)
      if (!std::isnan (shape.width_ratio[static_cast<std::size_t> (e)]))
      {
        const double ratio = shape.width_ratio[static_cast<std::size_t> (e)];
        s << (first ? " " : ", ") << extremityName (e) << " ";
        if (std::isinf (ratio))
          s << "(no surface that far)";
        else
          s << ratio;
        first = false;
      }
    s << " x that distance wide; a limb is below " << parameters.max_width_ratio << ", at least " << needed
      << " needed): the scan shows no body with limbs (a blob, a ball, a piece of furniture?)";
    shape.message = s.str ();
  }
  return shape;
}

double
surfaceGrowthExponent (const BodyGraph& graph, const SurfaceTestParameters& parameters)
{
  const double inner = parameters.inner_voxels * graph.voxel_size, outer = parameters.outer_voxels * graph.voxel_size;
  if (graph.size () == 0 || !(inner > 0.0) || !(outer > inner))
    return std::numeric_limits<double>::quiet_NaN ();
  std::vector<double> exponent;
  for (int i = 0; i < graph.size (); i += std::max (1, parameters.sample_stride))
  {
    int n_inner = 0, n_outer = 0;
    for (int j = 0; j < graph.size (); ++j)
    {
      const double d = (graph.nodes.row (i) - graph.nodes.row (j)).norm ();
      n_inner += d <= inner;
      n_outer += d <= outer;
    }
    exponent.push_back (std::log (static_cast<double> (n_outer) / n_inner) / std::log (outer / inner));
  }
  std::nth_element (exponent.begin (), exponent.begin () + static_cast<long> (exponent.size () / 2), exponent.end ());
  return exponent[exponent.size () / 2];
}

} // namespace registration
} // namespace autopose

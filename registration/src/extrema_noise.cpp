#include <autopose/registration/extrema_noise.h>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <random>

namespace autopose {
namespace registration {

NoiseEstimate
estimateNoise (const Eigen::MatrixX3d& points, int neighbour_rank, int probes, std::uint64_t seed)
{
  NoiseEstimate out;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud (new pcl::PointCloud<pcl::PointXYZ>);
  for (Eigen::Index i = 0; i < points.rows (); ++i)
    if (points.row (i).allFinite ())
      cloud->push_back (pcl::PointXYZ (static_cast<float> (points (i, 0)), static_cast<float> (points (i, 1)),
                                       static_cast<float> (points (i, 2))));
  const int k = std::max (4, neighbour_rank);
  if (static_cast<int> (cloud->size ()) <= k)
    return out;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (cloud);
  std::mt19937_64 rng (seed);
  std::vector<double> sigmas, spacings;
  pcl::Indices nn;
  std::vector<float> d2;
  for (int p = 0; p < probes; ++p) {
    const std::size_t i = static_cast<std::size_t> (rng () % cloud->size ());
    // The plane fit needs a neighbourhood much wider than the noise: with only the 20 nearest,
    // 8 mm noise on a 5 mm grid read as 5 mm (neighbours come from the query's own layer).
    const int fit = std::max (k + 1, 3 * k + 1);
    if (static_cast<int> (cloud->size ()) <= fit || tree.nearestKSearch ((*cloud)[i], fit, nn, d2) < fit)
      continue;
    spacings.push_back (std::sqrt (d2[static_cast<std::size_t> (k)]));
    Eigen::Vector3d mean = Eigen::Vector3d::Zero ();
    for (auto j : nn)
      mean += (*cloud)[static_cast<std::size_t> (j)].getVector3fMap ().cast<double> ();
    mean /= static_cast<double> (nn.size ());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero ();
    for (auto j : nn) {
      const Eigen::Vector3d d = (*cloud)[static_cast<std::size_t> (j)].getVector3fMap ().cast<double> () - mean;
      cov += d * d.transpose ();
    }
    cov /= static_cast<double> (nn.size ());
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es (cov, Eigen::EigenvaluesOnly);
    sigmas.push_back (std::sqrt (std::max (0.0, es.eigenvalues ()[0])));
  }
  if (sigmas.empty ())
    return out;
  std::nth_element (sigmas.begin (), sigmas.begin () + static_cast<long> (sigmas.size () / 2), sigmas.end ());
  out.sigma = sigmas[sigmas.size () / 2];
  double sum = 0.0;
  for (double s : spacings)
    sum += s;
  out.spacing = sum / static_cast<double> (spacings.size ());
  return out;
}

SpectralEmbeddingParameters
noiseAdaptedEmbeddingParameters (const Eigen::MatrixX3d& points, const SpectralEmbeddingParameters& base)
{
  SpectralEmbeddingParameters p = base;
  const NoiseEstimate n = estimateNoise (points, base.neighbour_rank, 200, base.seed);
  if (n.spacing > 0.0)
    p.radius_scale = std::min (6.0, std::max (1.0, 3.0 * n.sigma / n.spacing)) * base.radius_scale;
  return p;
}

} // namespace registration
} // namespace autopose

#pragma once
// Private header of autopose_registration (posing): batched FLANN nearest neighbours.

#include <flann/flann.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

namespace autopose {
namespace registration {
namespace detail {

/** Nearest neighbour (k = 1) of many points at once, with FLANN's kd-tree (the one
  * pcl::KdTreeFLANN wraps). Batched on purpose: FLANN opens an OpenMP region per knnSearch call,
  * which for one point at a time costs more than the search itself (doc/posing.md, "Solvers").
  * Buffers are reused between calls. */
class NearestNeighbour
{
public:
  void
  build (const Eigen::MatrixX3d& points, Eigen::Index rows)
  {
    data_.resize (3 * rows);
    for (Eigen::Index i = 0; i < rows; ++i)
      for (int k = 0; k < 3; ++k)
        data_[3 * i + k] = static_cast<float> (points (i, k));
    index_.reset (new flann::Index<flann::L2_Simple<float>> (
        flann::Matrix<float> (data_.data (), rows, 3), flann::KDTreeSingleIndexParams (15)));
    index_->buildIndex ();
  }

  /** Nearest point index and squared distance for the first rows of queries. */
  void
  query (const Eigen::MatrixX3d& queries, Eigen::Index rows, std::vector<int>& index, std::vector<float>& d2)
  {
    queryK (queries, rows, 1, index, d2);
  }

  /** k nearest (row-major rows x k) for the first rows of queries. */
  void
  queryK (const Eigen::MatrixX3d& queries, Eigen::Index rows, int k, std::vector<int>& index, std::vector<float>& d2)
  {
    query_.resize (3 * rows);
    for (Eigen::Index i = 0; i < rows; ++i)
      for (int c = 0; c < 3; ++c)
        query_[3 * i + c] = static_cast<float> (queries (i, c));
    index.resize (rows * k);
    d2.resize (rows * k);
    flann::Matrix<int> idx (index.data (), rows, k);
    flann::Matrix<float> dist (d2.data (), rows, k);
    flann::SearchParams params (-1, 0.0f);  // exact (unlimited checks)
    params.cores = 1;  // serial: a few thousand queries; threads only add barrier waits on a busy machine
    index_->knnSearch (flann::Matrix<float> (query_.data (), rows, 3), idx, dist, k, params);
  }

private:
  std::vector<float> data_;
  std::vector<float> query_;
  std::unique_ptr<flann::Index<flann::L2_Simple<float>>> index_;
};

/** Mean distance of the first rows of queries to their nearest tree point, each distance capped at
  * truncation. A symmetric truncated Chamfer score is two of these (the roll and missing-limb
  * searches): a cap, so that what one side did not see (occlusion, a neighbouring part) costs at
  * most the truncation and cannot decide the fit. index and d2 are the query's reused buffers. */
inline double
truncatedMeanDistance (NearestNeighbour& tree, const Eigen::MatrixX3d& queries, Eigen::Index rows, double truncation,
                       std::vector<int>& index, std::vector<float>& d2)
{
  tree.query (queries, rows, index, d2);
  double sum = 0.0;
  for (Eigen::Index i = 0; i < rows; ++i)
    sum += std::min (std::sqrt (static_cast<double> (d2[i])), truncation);
  return (sum / rows);
}

} // namespace detail
} // namespace registration
} // namespace autopose

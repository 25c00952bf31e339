#include <autopose/registration/scan_denoise.h>

#include "nearest_neighbour.h"

#include <algorithm>
#include <vector>

namespace autopose {
namespace registration {

void
denoiseByNeighbourMean (const Eigen::MatrixX3d& points, double radius, int max_neighbours, Eigen::MatrixX3d& denoised)
{
  denoised = points;
  const Eigen::Index n = points.rows ();
  if (!(radius > 0.0) || max_neighbours < 2 || n < 2)
    return;
  const int k = static_cast<int> (std::min<Eigen::Index> (max_neighbours, n));
  detail::NearestNeighbour tree;
  tree.build (points, n);
  std::vector<int> index;
  std::vector<float> d2;
  tree.queryK (points, n, k, index, d2);  // one batched query (FLANN's cost is per call)
  const double r2 = radius * radius;
  for (Eigen::Index i = 0; i < n; ++i)
  {
    Eigen::RowVector3d sum = Eigen::RowVector3d::Zero ();
    int count = 0;
    for (int j = 0; j < k; ++j)
    {
      const std::size_t c = static_cast<std::size_t> (i * k + j);
      if (index[c] < 0 || static_cast<double> (d2[c]) > r2)
        break;  // sorted by distance
      sum += points.row (index[c]);
      ++count;
    }
    if (count > 0)
      denoised.row (i) = sum / static_cast<double> (count);
  }
}

} // namespace registration
} // namespace autopose

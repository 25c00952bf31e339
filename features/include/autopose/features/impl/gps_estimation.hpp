#pragma once

#include <autopose/features/gps_estimation.h>

#include <pcl/common/point_tests.h>

#include <exception>
#include <limits>
#include <string>
#include <vector>

namespace autopose {

template <typename PointInT, typename PointOutT>
void
GPSEstimation<PointInT, PointOutT>::computeFeature (PointCloudOut& output)
{
  embedding_ = SpectralEmbedding ();
  const auto fail = [&] (const std::string& why) {
    PCL_ERROR ("[autopose::%s::compute] %s\n", getClassName ().c_str (), why.c_str ());
    output.width = output.height = 0;
    output.clear ();
  };
  const int size = PointOutT::descriptorSize ();
  if (parameters_.num_eigenpairs > size) {
    fail ("setNumberOfEigenpairs (" + std::to_string (parameters_.num_eigenpairs) +
          ") exceeds the output point type's " + std::to_string (size) +
          " entries; use GPSSignature16 or fewer eigenpairs");
    return;
  }

  // The Laplacian uses every finite point of the search surface.
  const auto& surface = *surface_;
  std::vector<int> finite_rows;
  finite_rows.reserve (surface.size ());
  for (std::size_t i = 0; i < surface.size (); ++i)
    if (pcl::isXYZFinite (surface[i]))
      finite_rows.push_back (static_cast<int> (i));
  Eigen::MatrixX3d points (finite_rows.size (), 3);
  for (std::size_t j = 0; j < finite_rows.size (); ++j)
    points.row (j) = surface[finite_rows[j]].getVector3fMap ().template cast<double> ().transpose ();

  SpectralEmbeddingParameters p = parameters_;
  if (search_radius_ > 0.0)
    p.fixed_radius = search_radius_;
  else
    p.neighbour_rank = k_;
  SpectralEmbedding e;
  try {
    e = computeSpectralEmbedding (points, p);
  }
  catch (const std::exception& ex) {
    fail (ex.what ());
    return;
  }

  // Rows back in surface order (NaN for the non-finite points).
  const int k = p.num_eigenpairs;
  const double nan = std::numeric_limits<double>::quiet_NaN ();
  embedding_ = e;
  embedding_.gps.setConstant (surface.size (), k, nan);
  embedding_.eigenvectors.setConstant (surface.size (), k, nan);
  embedding_.used_indices.clear ();
  for (std::size_t j = 0; j < finite_rows.size (); ++j) {
    embedding_.gps.row (finite_rows[j]) = e.gps.row (j);
    embedding_.eigenvectors.row (finite_rows[j]) = e.eigenvectors.row (j);
  }
  for (const int j : e.used_indices)
    embedding_.used_indices.push_back (finite_rows[j]);

  // Output rows for indices_; an input that is not the surface takes its nearest surface point.
  const bool input_is_surface = (surface_ == input_);
  pcl::Indices nn (1);
  std::vector<float> nn_d2 (1);
  output.is_dense = true;
  for (std::size_t i = 0; i < indices_->size (); ++i) {
    const auto index = (*indices_)[i];
    int row = -1;
    if (input_is_surface)
      row = static_cast<int> (index);
    else if (pcl::isXYZFinite ((*input_)[index]) && this->tree_->nearestKSearch ((*input_)[index], 1, nn, nn_d2) > 0)
      row = static_cast<int> (nn[0]);
    bool finite = row >= 0;
    for (int c = 0; c < size; ++c) {
      const double v = (row >= 0 && c < k) ? embedding_.gps (row, c) : nan;
      output[i].gps[c] = static_cast<float> (v);
      if (c < k && !std::isfinite (v))
        finite = false;
    }
    if (!finite)
      output.is_dense = false;
  }
}

} // namespace autopose

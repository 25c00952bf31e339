#pragma once

#include <autopose/features/spectral_embedding.h>

#include <Eigen/Core>

#include <cstdint>

namespace autopose {
namespace registration {

/** \brief Noise and spacing of a cloud: at seeded probe points, the RMS distance of the 3k
  * nearest neighbours to their best-fit plane (median over probes) and the mean distance to the
  * k-th neighbour. \ingroup registration */
struct NoiseEstimate
{
  double sigma = 0.0;    ///< estimated noise standard deviation (input units)
  double spacing = 0.0;  ///< mean distance to the neighbour_rank-th neighbour
};

/** \brief Estimates noise and spacing (see NoiseEstimate).
  * \param[in] points N x 3 (NaN rows ignored)
  * \param[in] neighbour_rank k (the GPS radius uses the 20th neighbour)
  * \param[in] probes number of seeded probe points
  * \param[in] seed random seed */
NoiseEstimate
estimateNoise (const Eigen::MatrixX3d& points, int neighbour_rank = 20, int probes = 200, std::uint64_t seed = 42);

/** \brief Spectral embedding parameters whose neighbourhood is widened for the estimated noise:
  * radius_scale = clamp (3 sigma / r, 1, 6), so the kernel spans the noise layer instead of
  * splitting it into pieces (paper r from the 20th neighbour is ~5 mm; 8 mm noise broke it). */
SpectralEmbeddingParameters
noiseAdaptedEmbeddingParameters (const Eigen::MatrixX3d& points,
                                 const SpectralEmbeddingParameters& base = SpectralEmbeddingParameters ());

} // namespace registration
} // namespace autopose

#pragma once

#include <Eigen/Core>

namespace autopose {
namespace registration {

/** \brief A denoised copy of a scan for the missing-limb search: every point replaced by the mean
  * of its neighbours within radius (itself included; at most max_neighbours nearest). Averaging
  * n points of a noise layer divides its normal spread by about sqrt (n) and moves a point of a
  * curved part (an arm of radius R) inward by about radius^2 / (6 R); the search needs the former
  * (doc/posing.md "Two missing limbs at high noise"). \ingroup registration
  * \param[in] points N x 3 \param[in] radius neighbourhood radius (same units; <= 0: a plain copy)
  * \param[in] max_neighbours cap on the neighbours averaged (>= 1)
  * \param[out] denoised N x 3, row i from the neighbourhood of row i */
void
denoiseByNeighbourMean (const Eigen::MatrixX3d& points, double radius, int max_neighbours, Eigen::MatrixX3d& denoised);

} // namespace registration
} // namespace autopose

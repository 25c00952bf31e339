// denoiseByNeighbourMean (the optional denoised data of the two-limb search, doc/posing.md "Two
// missing limbs at high noise"): on a noisy plane the mean of n neighbours divides the normal
// spread by about sqrt (n); radius 0 is a plain copy.
#include <autopose/registration/scan_denoise.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace autopose::registration;

namespace {

/** A 100 x 100 grid of spacing 1 on z = 0 with seeded Gaussian noise sigma in z. */
Eigen::MatrixX3d
noisyPlane (double sigma)
{
  std::mt19937 rng (7);
  std::normal_distribution<double> noise (0.0, sigma);
  Eigen::MatrixX3d p (10000, 3);
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j)
      p.row (100 * i + j) << i, j, noise (rng);
  return p;
}

double
rmsZ (const Eigen::MatrixX3d& p)
{
  return std::sqrt (p.col (2).squaredNorm () / static_cast<double> (p.rows ()));
}

} // namespace

TEST (ScanDenoise, NeighbourMeanShrinksTheNoiseLayer)
{
  const double sigma = 0.5;  // half the spacing
  const Eigen::MatrixX3d p = noisyPlane (sigma);
  Eigen::MatrixX3d d;
  denoiseByNeighbourMean (p, 2.0, 64, d);
  ASSERT_EQ (d.rows (), p.rows ());
  std::printf ("RMS z %.3f -> %.3f\n", rmsZ (p), rmsZ (d));
  // Within radius 2 (in 3-D, with the noise) lie about 12 grid points: the spread of their mean
  // is sigma / sqrt (12) ~ 0.29 sigma; neighbours share points, so allow up to half of sigma.
  EXPECT_NEAR (rmsZ (p), sigma, 0.05 * sigma);
  EXPECT_LT (rmsZ (d), 0.5 * sigma);
  // The mean of a point's neighbours on a plane stays near the point in the plane (interior:
  // a symmetric neighbourhood; at most the radius anywhere).
  EXPECT_LT ((d.leftCols (2) - p.leftCols (2)).rowwise ().norm ().maxCoeff (), 2.0);
}

TEST (ScanDenoise, ZeroRadiusIsACopy)
{
  const Eigen::MatrixX3d p = noisyPlane (0.5);
  Eigen::MatrixX3d d;
  denoiseByNeighbourMean (p, 0.0, 64, d);
  EXPECT_EQ ((d - p).cwiseAbs ().maxCoeff (), 0.0);
  denoiseByNeighbourMean (p, 2.0, 1, d);  // one neighbour: itself
  EXPECT_EQ ((d - p).cwiseAbs ().maxCoeff (), 0.0);
}

#pragma once
// Shapes with known spectra and the alignment used to compare two embeddings.
#include <autopose/features/spectral_embedding.h>

#include <Eigen/Dense>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace autopose {
namespace test {

inline double
uniform01 (std::mt19937_64& rng)
{
  return static_cast<double> (rng () >> 11) * (1.0 / 9007199254740992.0);
}

/** n points uniform by area on a sphere (Archimedes: z uniform, azimuth uniform). */
inline Eigen::MatrixX3d
sampleSphere (int n, double radius = 1.0, std::uint64_t seed = 1)
{
  std::mt19937_64 rng (seed);
  Eigen::MatrixX3d p (n, 3);
  for (int i = 0; i < n; ++i) {
    const double z = 2.0 * uniform01 (rng) - 1.0;
    const double a = 2.0 * M_PI * uniform01 (rng);
    const double s = std::sqrt (std::max (0.0, 1.0 - z * z));
    p.row (i) << radius * s * std::cos (a), radius * s * std::sin (a), radius * z;
  }
  return p;
}

/** n points uniform by area on the side of a cylinder (axis x, no caps). */
inline Eigen::MatrixX3d
sampleCylinder (int n, double length, double radius, std::uint64_t seed = 2)
{
  std::mt19937_64 rng (seed);
  Eigen::MatrixX3d p (n, 3);
  for (int i = 0; i < n; ++i) {
    const double x = length * (uniform01 (rng) - 0.5);
    const double a = 2.0 * M_PI * uniform01 (rng);
    p.row (i) << x, radius * std::cos (a), radius * std::sin (a);
  }
  return p;
}

/** Groups of consecutive eigenvector indices that may mix: a pair flagged near-degenerate in
  * either embedding joins the same group. */
inline std::vector<std::vector<int>>
degenerateBlocks (int k, const std::vector<int>& flags_a, const std::vector<int>& flags_b)
{
  std::vector<bool> joined (k, false);  // joined[i]: i and i+1 in one block
  for (int i : flags_a)
    joined[i] = true;
  for (int i : flags_b)
    joined[i] = true;
  std::vector<std::vector<int>> blocks (1, std::vector<int> (1, 0));
  for (int i = 1; i < k; ++i) {
    if (joined[i - 1])
      blocks.back ().push_back (i);
    else
      blocks.push_back (std::vector<int> (1, i));
  }
  return blocks;
}

/** Best orthogonal Q (reflections allowed), block-diagonal over blocks, minimising ||a Q - b||. */
inline Eigen::MatrixXd
blockProcrustes (const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                 const std::vector<std::vector<int>>& blocks)
{
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero (a.cols (), a.cols ());
  for (const auto& blk : blocks) {
    const int s = static_cast<int> (blk.size ());
    Eigen::MatrixXd as (a.rows (), s), bs (b.rows (), s);
    for (int j = 0; j < s; ++j) {
      as.col (j) = a.col (blk[j]);
      bs.col (j) = b.col (blk[j]);
    }
    Eigen::JacobiSVD<Eigen::MatrixXd> svd (as.transpose () * bs, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::MatrixXd r = svd.matrixU () * svd.matrixV ().transpose ();
    for (int i = 0; i < s; ++i)
      for (int j = 0; j < s; ++j)
        q (blk[i], blk[j]) = r (i, j);
  }
  return q;
}

/** Diameter of a point set (max pairwise distance), exact for small sets, else over a stride. */
inline double
diameter (const Eigen::MatrixXd& x)
{
  const Eigen::Index n = x.rows ();
  const Eigen::Index stride = std::max<Eigen::Index> (1, n / 2000);
  double d2 = 0.0;
  for (Eigen::Index i = 0; i < n; i += stride)
    for (Eigen::Index j = 0; j < n; ++j)
      d2 = std::max (d2, (x.row (i) - x.row (j)).squaredNorm ());
  return std::sqrt (d2);
}

/** RMS of the row differences of two matched embeddings after block Procrustes, relative to the
  * diameter of b. */
inline double
alignedRelativeRms (const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                    const std::vector<std::vector<int>>& blocks)
{
  const Eigen::MatrixXd q = blockProcrustes (a, b, blocks);
  const double rms = std::sqrt ((a * q - b).rowwise ().squaredNorm ().mean ());
  return rms / diameter (b);
}

} // namespace test
} // namespace autopose

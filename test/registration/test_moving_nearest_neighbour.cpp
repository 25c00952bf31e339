// Tests of the posing springs' nearest neighbours between a fixed and a moving point set
// (registration/src/moving_nearest_neighbour.h): after every move, the answers must be those of a
// brute-force search, whether the move was small (answers kept) or large (searched again).
// Random points only (no data folder).
#include "moving_nearest_neighbour.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <utility>
#include <vector>

using autopose::registration::detail::floatDistance2;
using autopose::registration::detail::MovingQueriesNearest;
using autopose::registration::detail::MovingSitesNearest;

namespace {

Eigen::MatrixX3d
randomPoints (Eigen::Index n, std::mt19937& rng)
{
  std::uniform_real_distribution<double> u (-0.5, 0.5);
  Eigen::MatrixX3d p (n, 3);
  for (Eigen::Index i = 0; i < n; ++i)
    p.row (i) << u (rng), u (rng), 0.3 * u (rng);
  return p;
}

/** Moves every row by up to `all` and a few rows (a swinging limb) by up to `few`. */
void
move (Eigen::MatrixX3d& p, double all, double few, std::mt19937& rng)
{
  std::uniform_real_distribution<double> u (-1.0, 1.0);
  for (Eigen::Index i = 0; i < p.rows (); ++i)
  {
    const double r = i % 37 == 0 ? few : all;
    p.row (i) += r * Eigen::RowVector3d (u (rng), u (rng), u (rng));
  }
}

/** Indices of the k nearest rows of `of` to row q of `from`, nearest first (float distances). */
std::vector<int>
bruteForce (const Eigen::MatrixX3d& from, Eigen::Index q, const Eigen::MatrixX3d& of, int k)
{
  std::vector<std::pair<float, int>> d;
  for (Eigen::Index j = 0; j < of.rows (); ++j)
    d.emplace_back (floatDistance2 (from, q, of, j), static_cast<int> (j));
  std::partial_sort (d.begin (), d.begin () + k, d.end ());
  std::vector<int> out;
  for (int j = 0; j < k; ++j)
    out.push_back (d[static_cast<std::size_t> (j)].second);
  return out;
}

/** Move sizes of the sequence (body size 1): converged steps, typical steps, a jump. */
const double kMoves[][2] = {{0.0, 0.0},   {1e-5, 1e-4}, {1e-4, 0.01}, {1e-3, 0.02}, {1e-5, 0.1},
                            {0.005, 0.005}, {1e-6, 1e-6}, {0.05, 0.2},  {1e-4, 1e-3}, {1e-5, 1e-5}};

} // namespace

TEST (MovingNearestNeighbour, SitesNearestEqualsBruteForceAfterEveryMove)
{
  std::mt19937 rng (7);
  const Eigen::MatrixX3d points = randomPoints (3000, rng);
  Eigen::MatrixX3d sites = randomPoints (400, rng);
  MovingSitesNearest search;
  std::vector<int> index;
  std::vector<float> d2;
  for (int round = 0; round < 3; ++round)
    for (const auto& m : kMoves)
    {
      move (sites, m[0], m[1], rng);
      search.query (points, points.rows (), sites, sites.rows (), index, d2);
      ASSERT_EQ (index.size (), static_cast<std::size_t> (points.rows ()));
      for (Eigen::Index p = 0; p < points.rows (); ++p)
      {
        const int expected = bruteForce (points, p, sites, 1)[0];
        ASSERT_EQ (index[static_cast<std::size_t> (p)], expected) << "point " << p << ", move " << m[0] << " / " << m[1];
        EXPECT_FLOAT_EQ (d2[static_cast<std::size_t> (p)], floatDistance2 (points, p, sites, expected));
      }
    }
}

TEST (MovingNearestNeighbour, QueriesNearestEqualBruteForceAfterEveryMove)
{
  std::mt19937 rng (11);
  const Eigen::MatrixX3d points = randomPoints (3000, rng);
  for (int k : {1, 3})
  {
    Eigen::MatrixX3d queries = randomPoints (400, rng);
    MovingQueriesNearest search;
    search.build (points, points.rows ());
    std::vector<int> index;
    for (int round = 0; round < 3; ++round)
      for (const auto& m : kMoves)
      {
        move (queries, m[0], m[1], rng);
        search.queryK (points, queries, queries.rows (), k, index);
        ASSERT_EQ (index.size (), static_cast<std::size_t> (k * queries.rows ()));
        for (Eigen::Index q = 0; q < queries.rows (); ++q)
        {
          const std::vector<int> expected = bruteForce (queries, q, points, k);
          for (int j = 0; j < k; ++j)
            ASSERT_EQ (index[static_cast<std::size_t> (k * q + j)], expected[static_cast<std::size_t> (j)])
                << "query " << q << ", neighbour " << j << ", k " << k << ", move " << m[0] << " / " << m[1];
        }
      }
  }
}

#pragma once
// Private header of autopose_registration (posing): exact nearest neighbours between a fixed point
// set and one that moves a little between queries, re-searching only where the answer may change.

#include "nearest_neighbour.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace autopose {
namespace registration {
namespace detail {

/** Squared distance in float, as FLANN's L2_Simple computes it, so that a kept answer carries the
  * distance a search would have returned. */
inline float
floatDistance2 (const Eigen::MatrixX3d& a, Eigen::Index i, const Eigen::MatrixX3d& b, Eigen::Index j)
{
  float s = 0.0f;
  for (int c = 0; c < 3; ++c)
  {
    const float d = static_cast<float> (a (i, c)) - static_cast<float> (b (j, c));
    s += d * d;
  }
  return s;
}

/** Length added to every displacement in the keep tests, so that the float rounding of the stored
  * distances cannot keep a wrong answer (caller's unit; the posing's normalised frame: 1 = body size). */
constexpr double kKeepSlack = 1e-6;

/** Candidates kept per answer for the keep tests: with the 8 nearest sites, an answer stays valid
  * until something moves by about the sites' spacing, not by the gap to the second nearest. */
constexpr int kKeptCandidates = 8;

/** Nearest moving site (e.g. a posed template sample) of every fixed point (e.g. a scan point).
  * A full search keeps each point's kKeptCandidates nearest sites and the distance D of the next
  * one. While no site has moved by more than delta since, every other site is at least D - delta
  * from the point; so when the nearest of the kept candidates, at the sites' current positions,
  * lies within D - delta it is the nearest of all, and only the other points are searched again.
  * The answers are those of a full search. */
class MovingSitesNearest
{
public:
  /** \brief Nearest site index and squared distance (float, as FLANN's) for each of the first
    * n_points rows of points (fixed between calls) among the first n_sites rows of sites. */
  void
  query (const Eigen::MatrixX3d& points, Eigen::Index n_points, const Eigen::MatrixX3d& sites, Eigen::Index n_sites,
         std::vector<int>& index, std::vector<float>& d2)
  {
    index.resize (static_cast<std::size_t> (n_points));
    d2.resize (static_cast<std::size_t> (n_points));
    if (ref_sites_.rows () != n_sites || static_cast<Eigen::Index> (bound_d2_.size ()) != n_points || n_sites <= kKeptCandidates)
    {
      fullSearch (points, n_points, sites, n_sites, index, d2);
      return;
    }
    double delta2 = 0.0;
    for (Eigen::Index r = 0; r < n_sites; ++r)
      delta2 = std::max (delta2, (sites.row (r) - ref_sites_.row (r)).squaredNorm ());
    const double delta = std::sqrt (delta2) + kKeepSlack;
    redo_.clear ();
    for (Eigen::Index p = 0; p < n_points; ++p)
    {
      const int* cand = &candidates_[static_cast<std::size_t> (kKeptCandidates * p)];
      int best = cand[0];
      float best_d2 = floatDistance2 (points, p, sites, cand[0]);
      for (int j = 1; j < kKeptCandidates; ++j)
      {
        const float e = floatDistance2 (points, p, sites, cand[j]);
        if (e < best_d2)
        {
          best_d2 = e;
          best = cand[j];
        }
      }
      const double bound = std::sqrt (static_cast<double> (bound_d2_[static_cast<std::size_t> (p)])) - delta;
      if (bound > 0.0 && std::sqrt (static_cast<double> (best_d2)) <= bound)
      {
        index[static_cast<std::size_t> (p)] = best;
        d2[static_cast<std::size_t> (p)] = best_d2;
      }
      else
        redo_.push_back (static_cast<int> (p));
    }
    // Past a quarter of the points a full search (which also renews the candidates) costs no more.
    if (4 * static_cast<Eigen::Index> (redo_.size ()) > n_points)
    {
      fullSearch (points, n_points, sites, n_sites, index, d2);
      return;
    }
    if (redo_.empty ())
      return;
    redo_points_.resize (static_cast<Eigen::Index> (redo_.size ()), 3);
    for (std::size_t i = 0; i < redo_.size (); ++i)
      redo_points_.row (static_cast<Eigen::Index> (i)) = points.row (redo_[i]);
    tree_.build (sites, n_sites);
    tree_.query (redo_points_, redo_points_.rows (), redo_index_, redo_d2_);
    for (std::size_t i = 0; i < redo_.size (); ++i)
    {
      index[static_cast<std::size_t> (redo_[i])] = redo_index_[i];
      d2[static_cast<std::size_t> (redo_[i])] = redo_d2_[i];
    }
  }

private:
  void
  fullSearch (const Eigen::MatrixX3d& points, Eigen::Index n_points, const Eigen::MatrixX3d& sites, Eigen::Index n_sites,
              std::vector<int>& index, std::vector<float>& d2)
  {
    tree_.build (sites, n_sites);
    const int K = kKeptCandidates;
    if (n_sites <= K)
    {
      tree_.query (points, n_points, index, d2);
      ref_sites_.resize (0, 3);
      return;
    }
    tree_.queryK (points, n_points, K + 1, all_index_, all_d2_);
    candidates_.resize (static_cast<std::size_t> (K * n_points));
    bound_d2_.resize (static_cast<std::size_t> (n_points));
    for (Eigen::Index p = 0; p < n_points; ++p)
    {
      const std::size_t i = static_cast<std::size_t> (p);
      for (int j = 0; j < K; ++j)
        candidates_[K * i + j] = all_index_[(K + 1) * i + j];
      bound_d2_[i] = all_d2_[(K + 1) * i + K];
      index[i] = all_index_[(K + 1) * i];
      d2[i] = all_d2_[(K + 1) * i];
    }
    ref_sites_ = sites.topRows (n_sites);
  }

  NearestNeighbour tree_;
  Eigen::MatrixX3d ref_sites_ = Eigen::MatrixX3d (0, 3);
  std::vector<int> candidates_, all_index_, redo_, redo_index_;
  std::vector<float> bound_d2_, all_d2_, redo_d2_;
  Eigen::MatrixX3d redo_points_;
};

/** The k nearest fixed points (a kd-tree built once, e.g. over the scan) of every query point that
  * moves a little between calls (e.g. the posed samples). A full search keeps each query's
  * k + kKeptCandidates nearest points and the distance D of the next one, at the query's position
  * then. A query that has moved by delta since has every other point at least D - delta away; so
  * when the k nearest of its kept candidates lie within D - delta they are its k nearest of all,
  * and only the other queries are searched again. The answers (nearest first) are those of a full
  * search. */
class MovingQueriesNearest
{
public:
  /** \brief The fixed points' tree (built once, over n rows of points). */
  void
  build (const Eigen::MatrixX3d& points, Eigen::Index n)
  {
    tree_.build (points, n);
    n_points_ = n;
    ref_queries_.resize (0, 3);
  }

  /** \brief k nearest of points (row-major rows x k, nearest first) for the first rows of queries;
    * points must be the matrix given to build. */
  void
  queryK (const Eigen::MatrixX3d& points, const Eigen::MatrixX3d& queries, Eigen::Index rows, int k, std::vector<int>& index)
  {
    const int K = static_cast<int> (std::min<Eigen::Index> (k + kKeptCandidates, n_points_ - 1));
    if (ref_queries_.rows () != rows || k_ != k || K < k)
    {
      fullSearch (queries, rows, k, index);
      return;
    }
    index.resize (static_cast<std::size_t> (rows * k));
    redo_.clear ();
    order_.resize (static_cast<std::size_t> (K_));
    for (Eigen::Index q = 0; q < rows; ++q)
    {
      const int* cand = &candidates_[static_cast<std::size_t> (K_ * q)];
      for (int j = 0; j < K_; ++j)
        order_[static_cast<std::size_t> (j)] = {floatDistance2 (queries, q, points, cand[j]), cand[j]};
      std::partial_sort (order_.begin (), order_.begin () + k, order_.end ());
      const double delta = (queries.row (q) - ref_queries_.row (q)).norm () + kKeepSlack;
      const double bound = std::sqrt (static_cast<double> (bound_d2_[static_cast<std::size_t> (q)])) - delta;
      if (bound > 0.0 && std::sqrt (static_cast<double> (order_[static_cast<std::size_t> (k - 1)].first)) <= bound)
        for (int j = 0; j < k; ++j)
          index[static_cast<std::size_t> (k * q + j)] = order_[static_cast<std::size_t> (j)].second;
      else
        redo_.push_back (static_cast<int> (q));
    }
    if (4 * static_cast<Eigen::Index> (redo_.size ()) > rows)
    {
      fullSearch (queries, rows, k, index);
      return;
    }
    if (redo_.empty ())
      return;
    redo_queries_.resize (static_cast<Eigen::Index> (redo_.size ()), 3);
    for (std::size_t i = 0; i < redo_.size (); ++i)
      redo_queries_.row (static_cast<Eigen::Index> (i)) = queries.row (redo_[i]);
    tree_.queryK (redo_queries_, redo_queries_.rows (), k, redo_index_, redo_d2_);
    for (std::size_t i = 0; i < redo_.size (); ++i)
      for (int j = 0; j < k; ++j)
        index[k * static_cast<std::size_t> (redo_[i]) + j] = redo_index_[k * i + j];
  }

private:
  void
  fullSearch (const Eigen::MatrixX3d& queries, Eigen::Index rows, int k, std::vector<int>& index)
  {
    const int K = static_cast<int> (std::min<Eigen::Index> (k + kKeptCandidates, n_points_ - 1));
    if (K < k)
    {
      tree_.queryK (queries, rows, k, index, all_d2_);
      ref_queries_.resize (0, 3);
      return;
    }
    tree_.queryK (queries, rows, K + 1, all_index_, all_d2_);
    index.resize (static_cast<std::size_t> (rows * k));
    candidates_.resize (static_cast<std::size_t> (rows * K));
    bound_d2_.resize (static_cast<std::size_t> (rows));
    for (Eigen::Index q = 0; q < rows; ++q)
    {
      const std::size_t i = static_cast<std::size_t> (q);
      for (int j = 0; j < K; ++j)
        candidates_[K * i + j] = all_index_[(K + 1) * i + j];
      for (int j = 0; j < k; ++j)
        index[k * i + j] = all_index_[(K + 1) * i + j];
      bound_d2_[i] = all_d2_[(K + 1) * i + K];
    }
    ref_queries_ = queries.topRows (rows);
    k_ = k;
    K_ = K;
  }

  NearestNeighbour tree_;
  Eigen::Index n_points_ = 0;
  int k_ = 0, K_ = 0;
  Eigen::MatrixX3d ref_queries_ = Eigen::MatrixX3d (0, 3);
  std::vector<int> candidates_, all_index_, redo_, redo_index_;
  std::vector<float> bound_d2_, all_d2_, redo_d2_;
  std::vector<std::pair<float, int>> order_;
  Eigen::MatrixX3d redo_queries_;
};

} // namespace detail
} // namespace registration
} // namespace autopose

#pragma once
// Private header of autopose_registration (posing): exact nearest neighbours between a fixed point
// set and one that moves a little between queries, re-searching only where the answer may change.

#include "nearest_neighbour.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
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

/** Nearest moving site (e.g. a posed template sample) of every fixed point (e.g. a scan point).
  * A full search stores each point's nearest site r and its second-nearest distance d2; while no
  * site has moved by more than delta since, a point whose distance to r is at most d2 - delta still
  * has r as its nearest (every other site is at least d2 - delta away), so only the other points
  * are searched again. The answers are those of a full search. */
class MovingSitesNearest
{
public:
  /** \brief Nearest site index and squared distance (float) for each of the first n_points rows of
    * points (fixed between calls) among the first n_sites rows of sites. */
  void
  query (const Eigen::MatrixX3d& points, Eigen::Index n_points, const Eigen::MatrixX3d& sites, Eigen::Index n_sites,
         std::vector<int>& index, std::vector<float>& d2)
  {
    index.resize (static_cast<std::size_t> (n_points));
    d2.resize (static_cast<std::size_t> (n_points));
    const bool fresh = ref_sites_.rows () != n_sites || static_cast<Eigen::Index> (ref_index_.size ()) != n_points;
    if (fresh || n_sites < 2)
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
      const int r = ref_index_[static_cast<std::size_t> (p)];
      const float dn2 = floatDistance2 (points, p, sites, r);
      const double bound = std::sqrt (static_cast<double> (ref_second_d2_[static_cast<std::size_t> (p)])) - delta;
      if (bound > 0.0 && std::sqrt (static_cast<double> (dn2)) <= bound)
      {
        index[static_cast<std::size_t> (p)] = r;
        d2[static_cast<std::size_t> (p)] = dn2;
      }
      else
        redo_.push_back (static_cast<int> (p));
    }
    // Past a quarter of the points a full search (which also renews the reference) costs no more.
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

  /** \brief Forget the reference: the next query searches in full. */
  void
  reset () { ref_sites_.resize (0, 3); ref_index_.clear (); }

private:
  void
  fullSearch (const Eigen::MatrixX3d& points, Eigen::Index n_points, const Eigen::MatrixX3d& sites, Eigen::Index n_sites,
              std::vector<int>& index, std::vector<float>& d2)
  {
    tree_.build (sites, n_sites);
    const int k = n_sites >= 2 ? 2 : 1;
    tree_.queryK (points, n_points, k, two_index_, two_d2_);
    ref_index_.resize (static_cast<std::size_t> (n_points));
    ref_second_d2_.resize (static_cast<std::size_t> (n_points));
    for (Eigen::Index p = 0; p < n_points; ++p)
    {
      const std::size_t i = static_cast<std::size_t> (p);
      index[i] = ref_index_[i] = two_index_[k * i];
      d2[i] = two_d2_[k * i];
      ref_second_d2_[i] = k == 2 ? two_d2_[k * i + 1] : 0.0f;  // 0: never kept
    }
    ref_sites_ = sites.topRows (n_sites);
  }

  NearestNeighbour tree_;
  Eigen::MatrixX3d ref_sites_ = Eigen::MatrixX3d (0, 3);
  std::vector<int> ref_index_, two_index_, redo_, redo_index_;
  std::vector<float> ref_second_d2_, two_d2_, redo_d2_;
  Eigen::MatrixX3d redo_points_;
};

/** The k nearest fixed points (a kd-tree built once, e.g. over the scan) of every query point that
  * moves a little between calls (e.g. the posed samples). A full search stores each query's k
  * nearest and its (k+1)-th distance D at its reference position; a query that has moved by delta
  * since, whose k stored points all lie within D - delta, has the same k nearest (every other point
  * is at least D - delta away), so only the other queries are searched again. The sets are those of
  * a full search; within a kept set the order is the reference's. */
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

  /** \brief k nearest of points (row-major rows x k) for the first rows of queries; points must be
    * the matrix given to build. */
  void
  queryK (const Eigen::MatrixX3d& points, const Eigen::MatrixX3d& queries, Eigen::Index rows, int k, std::vector<int>& index)
  {
    const int kk = static_cast<int> (std::min<Eigen::Index> (k + 1, n_points_));
    if (ref_queries_.rows () != rows || k_ != k || kk <= k)
    {
      fullSearch (queries, rows, k, kk, index);
      return;
    }
    redo_.clear ();
    for (Eigen::Index q = 0; q < rows; ++q)
    {
      const double delta = (queries.row (q) - ref_queries_.row (q)).norm () + kKeepSlack;
      const double bound = std::sqrt (static_cast<double> (ref_next_d2_[static_cast<std::size_t> (q)])) - delta;
      bool keep = bound > 0.0;
      for (int j = 0; j < k && keep; ++j)
        keep = std::sqrt (static_cast<double> (floatDistance2 (queries, q, points, ref_index_[k * q + j]))) <= bound;
      if (!keep)
        redo_.push_back (static_cast<int> (q));
    }
    if (4 * static_cast<Eigen::Index> (redo_.size ()) > rows)
    {
      fullSearch (queries, rows, k, kk, index);
      return;
    }
    index = ref_index_;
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
  fullSearch (const Eigen::MatrixX3d& queries, Eigen::Index rows, int k, int kk, std::vector<int>& index)
  {
    tree_.queryK (queries, rows, kk, all_index_, all_d2_);
    index.resize (static_cast<std::size_t> (rows * k));
    ref_index_.resize (static_cast<std::size_t> (rows * k));
    ref_next_d2_.resize (static_cast<std::size_t> (rows));
    for (Eigen::Index q = 0; q < rows; ++q)
    {
      for (int j = 0; j < k; ++j)
        index[k * q + j] = ref_index_[k * q + j] = all_index_[kk * q + j];
      ref_next_d2_[static_cast<std::size_t> (q)] = kk > k ? all_d2_[kk * q + k] : 0.0f;  // 0: never kept
    }
    ref_queries_ = queries.topRows (rows);
    k_ = k;
  }

  NearestNeighbour tree_;
  Eigen::Index n_points_ = 0;
  int k_ = 0;
  Eigen::MatrixX3d ref_queries_ = Eigen::MatrixX3d (0, 3);
  std::vector<int> ref_index_, all_index_, redo_, redo_index_;
  std::vector<float> ref_next_d2_, all_d2_, redo_d2_;
  Eigen::MatrixX3d redo_queries_;
};

} // namespace detail
} // namespace registration
} // namespace autopose

#pragma once

#include <pcl/registration/correspondence_rejection.h>
#include <pcl/point_cloud.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <vector>

namespace autopose {
namespace registration {

/** \brief @b CorrespondenceRejectorExtremaResidual rejects the inconsistent pairs of
  * ExtremaCorrespondenceEstimation: those whose relative descriptor mismatch (square root of
  * Correspondence::distance) exceeds max(maximum residual, factor x median), and, optionally,
  * all but the best of several template samples matched to the same scan point (a descriptor
  * that is flat there says the match is arbitrary). Pairs with distance 0 (the five labelled
  * extremities) are never rejected.
  * \author autopose correspondence
  * \ingroup registration
  */
class CorrespondenceRejectorExtremaResidual : public pcl::registration::CorrespondenceRejector
{
public:
  /** Shared pointer to this class (PCL convention). */
  using Ptr = pcl::shared_ptr<CorrespondenceRejectorExtremaResidual>;
  /** Shared pointer to a const instance of this class (PCL convention). */
  using ConstPtr = pcl::shared_ptr<const CorrespondenceRejectorExtremaResidual>;

  CorrespondenceRejectorExtremaResidual () { rejection_name_ = "CorrespondenceRejectorExtremaResidual"; }

  /** \brief Residual (relative descriptor mismatch) up to which a pair always passes the residual
    * test, whatever the median (default 0.05); the duplicate test still applies. */
  void
  setMaximumResidual (double r)
  {
    max_residual_ = r;
  }
  /** \brief Residual up to which a pair always passes the residual test (default 0.05). */
  double
  getMaximumResidual () const
  {
    return (max_residual_);
  }
  /** \brief Residuals above factor x median are rejected unless below the maximum (default 3). */
  void
  setMedianFactor (double f)
  {
    median_factor_ = f;
  }
  /** \brief Multiple of the median residual above which pairs are rejected (default 3). */
  double
  getMedianFactor () const
  {
    return (median_factor_);
  }
  /** \brief Keep only the best pair per scan point (default true). */
  void
  setRejectDuplicates (bool b)
  {
    reject_duplicates_ = b;
  }
  /** \brief Whether only the best pair per scan point is kept (default true). */
  bool
  getRejectDuplicates () const
  {
    return (reject_duplicates_);
  }

  /** \brief Keeps, in their order, the pairs of distance 0 (the labelled extremities) and the pairs
    * whose residual sqrt(distance) is at most max(maximum residual, median factor x the median
    * residual of the non-zero pairs) and, with reject duplicates, that have the smallest distance of
    * all pairs to their scan point.
    * \param[in] original the correspondences to filter
    * \param[out] remaining the correspondences kept */
  void
  getRemainingCorrespondences (const pcl::Correspondences& original, pcl::Correspondences& remaining) override
  {
    remaining.clear ();
    std::vector<float> residuals;
    for (const auto& c : original)
      if (c.distance > 0.0f)
        residuals.push_back (std::sqrt (c.distance));
    double threshold = max_residual_;
    if (!residuals.empty ()) {
      std::nth_element (residuals.begin (), residuals.begin () + static_cast<long> (residuals.size () / 2), residuals.end ());
      threshold = std::max (threshold, median_factor_ * residuals[residuals.size () / 2]);
    }
    // Best pair per scan point.
    std::unordered_map<pcl::index_t, std::size_t> best;
    if (reject_duplicates_)
      for (std::size_t i = 0; i < original.size (); ++i) {
        auto it = best.find (original[i].index_match);
        if (it == best.end () || original[i].distance < original[it->second].distance)
          best[original[i].index_match] = i;
      }
    for (std::size_t i = 0; i < original.size (); ++i) {
      const auto& c = original[i];
      if (c.distance == 0.0f) {
        remaining.push_back (c);
        continue;
      }
      if (std::sqrt (c.distance) > threshold)
        continue;
      if (reject_duplicates_ && best[c.index_match] != i)
        continue;
      remaining.push_back (c);
    }
  }

protected:
  /** \brief PCL's rejection step (behind getCorrespondences): getRemainingCorrespondences applied
    * to the input correspondences. */
  void
  applyRejection (pcl::Correspondences& correspondences) override
  {
    getRemainingCorrespondences (*input_correspondences_, correspondences);
  }

  double max_residual_ = 0.05;    ///< residual that always passes the residual test (setMaximumResidual)
  double median_factor_ = 3.0;    ///< rejection above this multiple of the median residual (setMedianFactor)
  bool reject_duplicates_ = true; ///< keep only the best pair per scan point (setRejectDuplicates)
};

/** \brief @b CorrespondenceRejectorExtremaNeighbourhood rejects pairs of
  * ExtremaCorrespondenceEstimation that disagree with their neighbours: for each pair, the
  * distances to the k pairs nearest to it on the template (rest pose) are compared with the same
  * distances on the scan, times the scan/template scale (the median ratio over all neighbour
  * pairs). A pair whose median relative disagreement exceeds the maximum is rejected. Nearby
  * distances survive articulation (the k nearest of ~60 samples lie on the same or the adjacent
  * body part), while a pair matched to the wrong side of the torso or a limb, the ambiguity of the
  * distance descriptor, is off by the body's depth from all of its neighbours. Pairs with distance
  * 0 (the five labelled extremities) are never rejected.
  * \author autopose correspondence
  * \ingroup registration
  */
class CorrespondenceRejectorExtremaNeighbourhood : public pcl::registration::CorrespondenceRejector
{
public:
  /** Shared pointer to this class (PCL convention). */
  using Ptr = pcl::shared_ptr<CorrespondenceRejectorExtremaNeighbourhood>;
  /** Shared pointer to a const instance of this class (PCL convention). */
  using ConstPtr = pcl::shared_ptr<const CorrespondenceRejectorExtremaNeighbourhood>;

  CorrespondenceRejectorExtremaNeighbourhood () { rejection_name_ = "CorrespondenceRejectorExtremaNeighbourhood"; }

  /** \brief The template samples (the estimation's source, rest pose). */
  template <typename PointT>
  void
  setInputSource (const typename pcl::PointCloud<PointT>::ConstPtr& cloud)
  {
    source_ = toMatrix<PointT> (*cloud);
  }
  /** \brief The scan (the estimation's target). */
  template <typename PointT>
  void
  setInputTarget (const typename pcl::PointCloud<PointT>::ConstPtr& cloud)
  {
    target_ = toMatrix<PointT> (*cloud);
  }
  /** \brief The template samples as an N x 3 matrix (instead of setInputSource). */
  void
  setSourceMatrix (const Eigen::MatrixX3d& points)
  {
    source_ = points;
  }
  /** \brief The scan as an M x 3 matrix (instead of setInputTarget). */
  void
  setTargetMatrix (const Eigen::MatrixX3d& points)
  {
    target_ = points;
  }
  /** \brief Neighbours compared per pair (default 4). */
  void
  setNumberOfNeighbours (int k)
  {
    k_ = k;
  }
  /** \brief Neighbouring pairs compared per pair (default 4; at most the number of pairs - 1 are used). */
  int
  getNumberOfNeighbours () const
  {
    return (k_);
  }
  /** \brief Largest median relative disagreement |d_scan - s d_template| / (s d_template) kept
    * (default 0.3). */
  void
  setMaximumDisagreement (double d)
  {
    max_disagreement_ = d;
  }
  /** \brief Largest median relative disagreement kept (default 0.3). */
  double
  getMaximumDisagreement () const
  {
    return (max_disagreement_);
  }

  /** \brief Keeps, in their order, the pairs of distance 0 (the labelled extremities) and the pairs
    * whose median relative disagreement with their k template-nearest pairs is at most the maximum.
    * Rejects nothing when fewer than two pairs are given, when the source or target is missing
    * (PCL_WARN) or when a pair's index is outside them (PCL_ERROR).
    * \param[in] original the correspondences to filter
    * \param[out] remaining the correspondences kept */
  void
  getRemainingCorrespondences (const pcl::Correspondences& original, pcl::Correspondences& remaining) override
  {
    remaining.clear ();
    const std::size_t n = original.size ();
    const int k = std::min<int> (k_, static_cast<int> (n) - 1);
    if (k < 1 || source_.rows () == 0 || target_.rows () == 0) {
      if (source_.rows () == 0 || target_.rows () == 0)
        PCL_WARN ("[autopose::%s::getRemainingCorrespondences] No source or target cloud given; nothing rejected.\n",
                  getClassName ().c_str ());
      remaining = original;
      return;
    }
    for (const auto& c : original)
      if (c.index_query < 0 || c.index_query >= source_.rows () || c.index_match < 0 || c.index_match >= target_.rows ()) {
        PCL_ERROR ("[autopose::%s::getRemainingCorrespondences] Correspondence %d -> %d is outside the source (%ld) or "
                   "target (%ld) cloud; nothing rejected.\n",
                   getClassName ().c_str (), c.index_query, c.index_match, static_cast<long> (source_.rows ()),
                   static_cast<long> (target_.rows ()));
        remaining = original;
        return;
      }
    // k nearest pairs on the template (brute force: about 60 pairs).
    std::vector<std::vector<std::pair<double, std::size_t>>> near (n);
    std::vector<double> ratios;
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<std::pair<double, std::size_t>> d;
      d.reserve (n);
      for (std::size_t j = 0; j < n; ++j)
        if (j != i)
          d.emplace_back ((source_.row (original[i].index_query) - source_.row (original[j].index_query)).norm (), j);
      std::partial_sort (d.begin (), d.begin () + k, d.end ());
      d.resize (static_cast<std::size_t> (k));
      for (const auto& e : d)
        if (e.first > 0.0)
          ratios.push_back ((target_.row (original[i].index_match) - target_.row (original[e.second].index_match)).norm () /
                            e.first);
      near[i] = d;
    }
    if (ratios.empty ()) {
      remaining = original;
      return;
    }
    std::nth_element (ratios.begin (), ratios.begin () + static_cast<long> (ratios.size () / 2), ratios.end ());
    const double scale = ratios[ratios.size () / 2];
    for (std::size_t i = 0; i < n; ++i) {
      if (original[i].distance == 0.0f) {
        remaining.push_back (original[i]);
        continue;
      }
      std::vector<double> disagreement;
      for (const auto& e : near[i]) {
        if (!(e.first > 0.0))
          continue;
        const double d = (target_.row (original[i].index_match) - target_.row (original[e.second].index_match)).norm ();
        disagreement.push_back (std::abs (d - scale * e.first) / (scale * e.first));
      }
      if (disagreement.empty ()) {
        remaining.push_back (original[i]);
        continue;
      }
      std::nth_element (disagreement.begin (), disagreement.begin () + static_cast<long> (disagreement.size () / 2),
                        disagreement.end ());
      if (disagreement[disagreement.size () / 2] <= max_disagreement_)
        remaining.push_back (original[i]);
    }
  }

protected:
  /** \brief PCL's rejection step (behind getCorrespondences): getRemainingCorrespondences applied
    * to the input correspondences. */
  void
  applyRejection (pcl::Correspondences& correspondences) override
  {
    getRemainingCorrespondences (*input_correspondences_, correspondences);
  }

  /** \brief The x, y, z of a cloud as an N x 3 matrix (double), in point order. */
  template <typename PointT>
  static Eigen::MatrixX3d
  toMatrix (const pcl::PointCloud<PointT>& cloud)
  {
    Eigen::MatrixX3d m (static_cast<Eigen::Index> (cloud.size ()), 3);
    for (std::size_t i = 0; i < cloud.size (); ++i)
      m.row (static_cast<Eigen::Index> (i)) << cloud[i].x, cloud[i].y, cloud[i].z;
    return m;
  }

  Eigen::MatrixX3d source_;       ///< template samples (rest pose), rows indexed by Correspondence::index_query
  Eigen::MatrixX3d target_;       ///< scan points, rows indexed by Correspondence::index_match
  int k_ = 4;                     ///< neighbouring pairs compared per pair (setNumberOfNeighbours)
  double max_disagreement_ = 0.3; ///< largest median relative disagreement kept (setMaximumDisagreement)
};

} // namespace registration
} // namespace autopose

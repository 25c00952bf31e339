#pragma once

#include <pcl/registration/correspondence_rejection.h>

#include <algorithm>
#include <cmath>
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
  using Ptr = pcl::shared_ptr<CorrespondenceRejectorExtremaResidual>;
  using ConstPtr = pcl::shared_ptr<const CorrespondenceRejectorExtremaResidual>;

  CorrespondenceRejectorExtremaResidual () { rejection_name_ = "CorrespondenceRejectorExtremaResidual"; }

  /** \brief Residual (relative descriptor mismatch) always accepted below this (default 0.05). */
  void
  setMaximumResidual (double r)
  {
    max_residual_ = r;
  }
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
  bool
  getRejectDuplicates () const
  {
    return (reject_duplicates_);
  }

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
  void
  applyRejection (pcl::Correspondences& correspondences) override
  {
    getRemainingCorrespondences (*input_correspondences_, correspondences);
  }

  double max_residual_ = 0.05;
  double median_factor_ = 3.0;
  bool reject_duplicates_ = true;
};

} // namespace registration
} // namespace autopose

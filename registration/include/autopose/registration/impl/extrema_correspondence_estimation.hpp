#pragma once

#include <autopose/registration/extrema_correspondence_estimation.h>

#include <cmath>

namespace autopose {
namespace registration {

namespace detail {
template <typename PointT>
Eigen::MatrixX3d
cloudToMatrix (const pcl::PointCloud<PointT>& cloud)
{
  Eigen::MatrixX3d m (static_cast<Eigen::Index> (cloud.size ()), 3);
  for (std::size_t i = 0; i < cloud.size (); ++i)
    m.row (static_cast<Eigen::Index> (i)) << cloud[i].x, cloud[i].y, cloud[i].z;
  return m;
}
} // namespace detail

template <typename PointSource, typename PointTarget, typename Scalar>
int
ExtremaCorrespondenceEstimation<PointSource, PointTarget, Scalar>::getSourceVertex (const TriangleMesh& mesh,
                                                                                   int source_index) const
{
  if (source_index < 0 || static_cast<std::size_t> (source_index) >= source_locations_.size ())
    return (-1);
  const SurfaceLocation& loc = source_locations_[static_cast<std::size_t> (source_index)];
  if (loc.face < 0 || loc.face >= mesh.numFaces ())
    return (-1);
  int k;
  loc.barycentric.maxCoeff (&k);
  return (mesh.faces (loc.face, k));
}

template <typename PointSource, typename PointTarget, typename Scalar>
bool
ExtremaCorrespondenceEstimation<PointSource, PointTarget, Scalar>::compute (std::vector<ExtremaPair>& pairs)
{
  pairs.clear ();
  labels_.clear ();
  message_.clear ();
  // The base initCompute would build a kd-tree on the target, which this estimator never uses.
  if (!target_ || target_->empty ()) {
    PCL_ERROR ("[autopose::%s::compute] No input target dataset was given!\n", getClassName ().c_str ());
    message_ = "no target cloud";
    return (false);
  }
  if (!input_ || input_->empty ()) {
    PCL_ERROR ("[autopose::%s::compute] No input source dataset was given!\n", getClassName ().c_str ());
    message_ = "no source cloud";
    return (false);
  }
  if (source_embedding_.size () > 0 &&
      (source_embedding_.rows () != static_cast<Eigen::Index> (input_->size ()) || source_embedding_.cols () < 3)) {
    PCL_ERROR ("[autopose::%s::compute] The source embedding is %ld x %ld; it needs one row per source point (%zu) "
               "and at least 3 columns.\n",
               getClassName ().c_str (), static_cast<long> (source_embedding_.rows ()),
               static_cast<long> (source_embedding_.cols ()), input_->size ());
    message_ = "source embedding of the wrong size";
    return (false);
  }
  if (target_embedding_.size () > 0 &&
      (target_embedding_.rows () != static_cast<Eigen::Index> (target_->size ()) || target_embedding_.cols () < 3)) {
    PCL_ERROR ("[autopose::%s::compute] The target embedding is %ld x %ld; it needs one row per target point (%zu) "
               "and at least 3 columns.\n",
               getClassName ().c_str (), static_cast<long> (target_embedding_.rows ()),
               static_cast<long> (target_embedding_.cols ()), target_->size ());
    message_ = "target embedding of the wrong size";
    return (false);
  }
  if (source_dirty_ || !matcher_.hasTemplate () || analysed_source_ != input_.get () ||
      analysed_source_size_ != input_->size ()) {
    const Eigen::MatrixX3d points = detail::cloudToMatrix (*input_);
    const bool ok = matcher_.setTemplate (points, source_embedding_.size () > 0 ? &source_embedding_ : nullptr,
                                          has_user_labels_ ? &user_labels_ : nullptr,
                                          has_source_graph_ && source_graph_.node_of_point.size () == input_->size ()
                                              ? &source_graph_
                                              : nullptr);
    analysed_source_ = input_.get ();
    analysed_source_size_ = input_->size ();
    source_dirty_ = false;
    if (!ok) {
      PCL_ERROR ("[autopose::%s::compute] Template: %s\n", getClassName ().c_str (), matcher_.getMessage ().c_str ());
      message_ = "template: " + matcher_.getMessage ();
      return (false);
    }
  }
  const Eigen::MatrixX3d points = detail::cloudToMatrix (*target_);
  if (!matcher_.match (points, target_embedding_.size () > 0 ? &target_embedding_ : nullptr, pairs)) {
    PCL_WARN ("[autopose::%s::compute] No correspondences: %s\n", getClassName ().c_str (),
              matcher_.getScanExtremities ().message.c_str ());
    return (false);
  }
  return (true);
}

template <typename PointSource, typename PointTarget, typename Scalar>
void
ExtremaCorrespondenceEstimation<PointSource, PointTarget, Scalar>::determineCorrespondences (
    pcl::Correspondences& correspondences, double max_distance)
{
  correspondences.clear ();
  std::vector<ExtremaPair> pairs;
  if (!compute (pairs))
    return;
  toCorrespondences (pairs, max_distance, correspondences);
}

template <typename PointSource, typename PointTarget, typename Scalar>
void
ExtremaCorrespondenceEstimation<PointSource, PointTarget, Scalar>::toCorrespondences (
    const std::vector<ExtremaPair>& pairs, double max_distance, pcl::Correspondences& correspondences)
{
  correspondences.clear ();
  labels_.clear ();
  for (const ExtremaPair& p : pairs) {
    if (p.label < 0 && p.residual > max_distance)
      continue;
    correspondences.emplace_back (p.source, p.target, static_cast<float> (p.residual * p.residual));
    labels_.push_back (p.label);
  }
}

template <typename PointSource, typename PointTarget, typename Scalar>
void
ExtremaCorrespondenceEstimation<PointSource, PointTarget, Scalar>::determineSideVariantCorrespondences (
    int swap_mask, pcl::Correspondences& correspondences, double max_distance)
{
  correspondences.clear ();
  labels_.clear ();
  std::vector<ExtremaPair> pairs;
  if (matcher_.matchSideVariant (swap_mask, pairs))
    toCorrespondences (pairs, max_distance, correspondences);
}

template <typename PointSource, typename PointTarget, typename Scalar>
void
ExtremaCorrespondenceEstimation<PointSource, PointTarget, Scalar>::determineSideHypotheses (
    std::vector<pcl::CorrespondencesConstPtr>& sets, std::vector<int>& masks, double max_gap)
{
  sets.clear ();
  masks = getSideHypotheses (max_gap);
  if (masks.size () < 2) {
    masks.clear ();
    return;
  }
  for (int m : masks) {
    pcl::CorrespondencesPtr c (new pcl::Correspondences);
    determineSideVariantCorrespondences (m, *c);
    sets.push_back (c);
  }
}

template <typename PointSource, typename PointTarget, typename Scalar>
void
ExtremaCorrespondenceEstimation<PointSource, PointTarget, Scalar>::determineReciprocalCorrespondences (
    pcl::Correspondences& correspondences, double max_distance)
{
  correspondences.clear ();
  std::vector<ExtremaPair> pairs;
  if (!compute (pairs))
    return;
  const std::vector<char> reciprocal = matcher_.reciprocalFlags (pairs);
  for (std::size_t i = 0; i < pairs.size (); ++i) {
    const ExtremaPair& p = pairs[i];
    if (p.label < 0 && (p.residual > max_distance || !reciprocal[i]))
      continue;
    correspondences.emplace_back (p.source, p.target, static_cast<float> (p.residual * p.residual));
    labels_.push_back (p.label);
  }
}

} // namespace registration
} // namespace autopose

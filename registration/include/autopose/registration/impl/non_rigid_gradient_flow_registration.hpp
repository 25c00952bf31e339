#pragma once

#include <autopose/registration/non_rigid_gradient_flow_registration.h>
#include <autopose/registration/extrema_correspondence_estimation.h>
#include <autopose/registration/extremity_scale.h>
#include <autopose/registration/mesh_distance.h>
#include <autopose/common/exceptions.h>

#include <pcl/console/print.h>

#include <algorithm>
#include <cmath>

namespace autopose {
namespace registration {

template <typename PointSource, typename PointTarget, typename Scalar> bool
NonRigidGradientFlowRegistration<PointSource, PointTarget, Scalar>::primaryHypotheses (
    const PointCloudSourceConstPtr& source, GradientFlowParameters& parameters, std::vector<PoseHypothesis>& primaries)
{
  const auto given = [&primaries] (const pcl::Correspondences& pairs, int swap_mask) {
    PoseHypothesis h;
    h.correspondences = LabelledCorrespondences::fromDistanceConvention (pairs);
    h.kind = swap_mask >= 0 ? HypothesisKind::side_variant : HypothesisKind::given;
    h.swap_mask = swap_mask;
    primaries.push_back (h);
  };
  if (!hypotheses_.empty ())
  {
    for (std::size_t h = 0; h < hypotheses_.size (); ++h)
      given (hypotheses_[h] ? *hypotheses_[h] : pcl::Correspondences (), h < hypothesis_masks_.size () ? hypothesis_masks_[h] : -1);
    return (true);
  }
  if (correspondences_)
  {
    given (*correspondences_, -1);
    return (true);
  }
  if (!estimation_)
  {
    error_ = "no correspondences (setCorrespondences or setCorrespondenceEstimation)";
    return (false);
  }
  estimation_->setInputSource (source);
  estimation_->setInputTarget (target_);
  pcl::Correspondences corrs;
  estimation_->determineCorrespondences (corrs);
  const auto& extrema = extrema_;
  // The similarity's scale from the extremity geodesics when the estimation measured it: it does
  // not change with the pose, unlike Umeyama's, which wrong pairs bias low.
  if (extrema && parameters.pre_alignment.estimate_scale && !(parameters.pre_alignment.scale > 0.0))
    parameters.pre_alignment.scale = extremityScale (extrema->getMatcher ());  // 0 = Umeyama's
  std::vector<pcl::CorrespondencesConstPtr> variant_sets;
  std::vector<int> masks;
  if (extrema && test_side_hypotheses_)
    extrema->determineSideHypotheses (variant_sets, masks, side_max_gap_);
  for (std::size_t h = 0; h < variant_sets.size (); ++h)
    given (*variant_sets[h], masks[h]);
  if (!variant_sets.empty ())
    return (true);
  if (corrs.empty ())
  {
    error_ = "the correspondence estimation found no correspondences" + (extrema ? ": " + extrema->getMessage () : std::string ());
    return (false);
  }
  // 0: the labelling as chosen by an extrema estimator; -1: a set of unknown origin.
  given (corrs, extrema && test_side_hypotheses_ && !extrema->getSideHypotheses (side_max_gap_).empty () ? 0 : -1);
  return (true);
}

template <typename PointSource, typename PointTarget, typename Scalar> LabelledCorrespondences
NonRigidGradientFlowRegistration<PointSource, PointTarget, Scalar>::rejected (const LabelledCorrespondences& input) const
{
  pcl::Correspondences corrs = input.pairs;
  for (const auto& rejector : rejectors_)
  {
    pcl::CorrespondencesPtr in (new pcl::Correspondences (corrs));
    rejector->setInputCorrespondences (in);
    rejector->getCorrespondences (corrs);
  }
  return (LabelledCorrespondences::fromDistanceConvention (corrs));
}

template <typename PointSource, typename PointTarget, typename Scalar> bool
NonRigidGradientFlowRegistration<PointSource, PointTarget, Scalar>::computePose ()
{
  error_.clear ();
  converged_ = false;
  fitness_ = std::numeric_limits<double>::quiet_NaN ();
  used_correspondences_.clear ();
  hypothesis_fits_.clear ();
  chosen_hypothesis_ = -1;
  if (!bundle_ || bundle_->volume.numTetrahedra () == 0 || bundle_->template_mesh.empty ())
  {
    error_ = "no template bundle (setTemplateBundle with a built control volume)";
    return (false);
  }
  const TemplateBundle& bundle = *bundle_;
  if (!target_ || target_->empty ())
  {
    error_ = "the target (scan) is empty or not set (setInputTarget)";
    return (false);
  }
  // Source: template points the correspondences index; the template vertices by default.
  PointCloudSourceConstPtr source = source_;
  if (!source)
  {
    PointCloudSourcePtr vertices (new PointCloudSource);
    vertices->resize (bundle.template_mesh.numVertices ());
    for (Eigen::Index i = 0; i < bundle.template_mesh.numVertices (); ++i)
      (*vertices)[i].getVector3fMap () = bundle.template_mesh.vertices.row (i).transpose ().template cast<float> ();
    source = vertices;
  }
  const auto toPoints = [] (const auto& cloud) {
    Eigen::MatrixX3d m (cloud.size (), 3);
    for (std::size_t i = 0; i < cloud.size (); ++i)
      m.row (i) << cloud[i].x, cloud[i].y, cloud[i].z;
    return m;
  };
  const Eigen::MatrixX3d scan = toPoints (*target_), source_points = toPoints (*source);
  if (!scan.allFinite ())
  {
    error_ = "the target has NaN or infinite points (remove them first, e.g. pcl::removeNaNFromPointCloud)";
    return (false);
  }
  HypothesisPosingContext context;
  context.flow = parameters_;
  std::vector<PoseHypothesis> primaries;
  if (!primaryHypotheses (source, context.flow, primaries))
    return (false);
  context.bundle = &bundle;
  context.source = &source_points;
  context.scan = &scan;
  context.policy = policy_;
  if (!rejectors_.empty ())
    context.filter = [this] (const LabelledCorrespondences& input) { return rejected (input); };
  if (update_visualizer_)
  {
    const Eigen::Index ns = bundle.volume.num_surface_vertices;
    auto control_cloud = std::make_shared<PointCloudSource> ();
    context.on_iteration = [this, ns, control_cloud] (const GradientFlowIterationInfo&, const Eigen::MatrixX3d& x) {
      control_cloud->resize (ns);
      for (Eigen::Index i = 0; i < ns; ++i)
        (*control_cloud)[i].getVector3fMap () = x.row (i).transpose ().template cast<float> ();
      update_visualizer_ (*control_cloud, pcl::Indices (), *target_, pcl::Indices ());
    };
  }
  HypothesisChoice choice = poseHypotheses (context, primaries);
  hypothesis_fits_ = choice.fits;
  chosen_hypothesis_ = choice.chosen_primary;
  if (choice.chosen < 0)
  {
    error_ = choice.error;
    return (false);
  }
  HypothesisOutcome& kept = choice.outcomes[static_cast<std::size_t> (choice.chosen)];
  result_ = std::move (kept.flow);
  posed_template_ = std::move (kept.posed_template);
  used_correspondences_ = std::move (kept.used);
  if (detail_.rounds > 0)
    fitSurfaceDetail (posed_template_, scan, detail_);
  displacements_ = (result_.positions - bundle.volume.vertices).template cast<float> ();
  // Fitness as pcl::Registration: mean squared distance target -> posed template (surface).
  const Eigen::VectorXd d = pointToMeshDistances (posed_template_, scan);
  fitness_ = d.squaredNorm () / static_cast<double> (d.size ());
  converged_ = result_.converged;
  if (result_.inverted_tetrahedra > 0)
    PCL_WARN ("[autopose::%s::align] %d inverted control tetrahedra at the end (of %ld)\n", getClassName ().c_str (),
              result_.inverted_tetrahedra, static_cast<long> (bundle.volume.numTetrahedra ()));
  if (!converged_)
    PCL_WARN ("[autopose::%s::align] not converged within %d iterations per stage\n", getClassName ().c_str (),
              parameters_.explicit_flow.max_iterations_per_stage);
  if (!result_.unplaced_limbs.empty ())
    PCL_WARN ("[autopose::%s::align] %zu missing limb(s) with data on the scan that no search could place: the pose "
              "is likely wrong there (getResult ().unplaced_limbs)\n", getClassName ().c_str (), result_.unplaced_limbs.size ());
  return (true);
}

template <typename PointSource, typename PointTarget, typename Scalar> void
NonRigidGradientFlowRegistration<PointSource, PointTarget, Scalar>::align (PointCloudSource& output)
{
  output.clear ();
  if (!computePose ())
  {
    PCL_ERROR ("[autopose::%s::align] %s\n", getClassName ().c_str (), error_.c_str ());
    converged_ = false;
    return;
  }
  output.resize (posed_template_.numVertices ());
  for (Eigen::Index i = 0; i < posed_template_.numVertices (); ++i)
  {
    output[i].x = static_cast<float> (posed_template_.vertices (i, 0));
    output[i].y = static_cast<float> (posed_template_.vertices (i, 1));
    output[i].z = static_cast<float> (posed_template_.vertices (i, 2));
  }
  output.width = static_cast<std::uint32_t> (output.size ());
  output.height = 1;
  output.is_dense = true;
}

template <typename PointSource, typename PointTarget, typename Scalar> void
NonRigidGradientFlowRegistration<PointSource, PointTarget, Scalar>::align (pcl::PolygonMesh& output)
{
  output = pcl::PolygonMesh ();
  if (!computePose ())
  {
    PCL_ERROR ("[autopose::%s::align] %s\n", getClassName ().c_str (), error_.c_str ());
    converged_ = false;
    return;
  }
  toPolygonMesh (posed_template_, output);
}

template <typename PointSource, typename PointTarget, typename Scalar> TriangleMesh
NonRigidGradientFlowRegistration<PointSource, PointTarget, Scalar>::getPosedControlMesh () const
{
  TriangleMesh m;
  if (!bundle_ || result_.positions.rows () == 0)
    return m;
  m.faces = bundle_->control_mesh.faces;
  m.vertices = result_.positions.topRows (bundle_->volume.num_surface_vertices);
  return m;
}

} // namespace registration
} // namespace autopose

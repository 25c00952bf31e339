#pragma once

#include <autopose/registration/extrema_correspondence_estimation.h>
#include <autopose/registration/gradient_flow_solver.h>
#include <autopose/registration/hypothesis_posing.h>
#include <autopose/registration/surface_detail.h>
#include <autopose/surface/template_bundle.h>

#include <pcl/PolygonMesh.h>
#include <pcl/correspondence.h>
#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>
#include <pcl/registration/correspondence_estimation.h>
#include <pcl/registration/correspondence_rejection.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace autopose {
namespace registration {

/** \brief @b NonRigidGradientFlowRegistration poses a template mesh to a scan (paper §3.2-3.4), in
  * PCL's registration vocabulary, over the library's hypothesis posing (poseHypotheses; the whole
  * method with acceptance rules is poseTemplate, posing_pipeline.h):
  * the template's tetrahedral control volume evolves by explicit gradient flow of
  * E_elastic (invertible FEM) + E_align, and the template follows through mean value coordinates.
  *
  * E_align is first the correspondence springs K_i (after a similarity pre-alignment from the
  * same correspondences), then nearest-neighbour springs both ways, mesh->cloud with the Gaussian
  * falloff K_c (parts with no data nearby are not dragged) and cloud->mesh K_p.
  * It is a pcl::PCLBase, not a pcl::Registration (whose users assume output = T * input); names
  * follow pcl::Registration. The source is any cloud of template points in the rest pose that the
  * correspondences index (e.g. the bundle's GPS samples, or the template vertices, the default).
  * Correspondences are labelled by PCL's in-band convention: distance 0 = a labelled pair, never
  * rejected (one to five of them are the extremity tips the roll and missing-limb searches start
  * from). The alternative readings of a partial labelling follow setHypothesisPolicy. No
  * acceptance rule is applied: poseTemplate (posing_pipeline.h) refuses what should not be written.
  * \code
  * NonRigidGradientFlowRegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
  * reg.setTemplateBundle (bundle);
  * reg.setInputSource (samples);   // optional; default: the template vertices
  * reg.setInputTarget (scan);
  * reg.setCorrespondences (correspondences);  // or setCorrespondenceEstimation (estimator)
  * pcl::PolygonMesh posed;
  * reg.align (posed);
  * \endcode
  * \author posing \ingroup registration
  */
template <typename PointSource, typename PointTarget, typename Scalar = float>
class NonRigidGradientFlowRegistration : public pcl::PCLBase<PointSource>
{
public:
  using Ptr = pcl::shared_ptr<NonRigidGradientFlowRegistration<PointSource, PointTarget, Scalar>>; ///< shared pointer
  using ConstPtr = pcl::shared_ptr<const NonRigidGradientFlowRegistration<PointSource, PointTarget, Scalar>>; ///< shared pointer to const
  using Matrix4 = Eigen::Matrix<Scalar, 4, 4>; ///< homogeneous transformation (getFinalTransformation)
  using PointCloudSource = pcl::PointCloud<PointSource>; ///< template points (rest pose)
  using PointCloudSourcePtr = typename PointCloudSource::Ptr; ///< shared pointer to template points
  using PointCloudSourceConstPtr = typename PointCloudSource::ConstPtr; ///< shared pointer to const template points
  using PointCloudTarget = pcl::PointCloud<PointTarget>; ///< the scan
  using PointCloudTargetPtr = typename PointCloudTarget::Ptr; ///< shared pointer to the scan
  using PointCloudTargetConstPtr = typename PointCloudTarget::ConstPtr; ///< shared pointer to the const scan
  /** Any PCL correspondence estimator; ExtremaCorrespondenceEstimation is the one that needs no initial alignment. */
  using CorrespondenceEstimation = pcl::registration::CorrespondenceEstimationBase<PointSource, PointTarget, Scalar>;
  using CorrespondenceEstimationPtr = typename CorrespondenceEstimation::Ptr; ///< shared pointer to the estimator
  using CorrespondenceRejectorPtr = pcl::registration::CorrespondenceRejector::Ptr; ///< shared pointer to a PCL rejector
  /** The estimator that labels the extremities (no initial alignment needed). */
  using ExtremaEstimationPtr = typename ExtremaCorrespondenceEstimation<PointSource, PointTarget, Scalar>::Ptr;
  /** As pcl::Registration: the current control surface vertices and their correspondence
    * indices, the target and its indices. Called once per iteration. */
  using UpdateVisualizerCallbackSignature = void (const pcl::PointCloud<PointSource>&, const pcl::Indices&,
                                                  const pcl::PointCloud<PointTarget>&, const pcl::Indices&);

  /** \brief Empty: set the template bundle, source, target and correspondences (or an estimator), then align. */
  NonRigidGradientFlowRegistration () = default;

  /** \brief Template points in the rest pose that correspondences index (index_query).
    * Optional: the template's vertices when not set. */
  void
  setInputSource (const PointCloudSourceConstPtr& cloud)
  {
    source_ = cloud;
    pcl::PCLBase<PointSource>::setInputCloud (cloud);
  }
  /** \brief The template points set by setInputSource (null when not set). */
  PointCloudSourceConstPtr
  getInputSource () const { return (source_); }

  /** \brief The scan. */
  void
  setInputTarget (const PointCloudTargetConstPtr& cloud) { target_ = cloud; }
  /** \brief The scan set by setInputTarget (null when not set). */
  PointCloudTargetConstPtr
  getInputTarget () const { return (target_); }

  /** \brief Template mesh, control volume and mean value weights (surface::loadOrBuildTemplateBundle). */
  void
  setTemplateBundle (const std::shared_ptr<const TemplateBundle>& bundle) { bundle_ = bundle; }
  /** \brief The template bundle set by setTemplateBundle (null when not set). */
  std::shared_ptr<const TemplateBundle>
  getTemplateBundle () const { return (bundle_); }

  /** \brief Correspondences source index -> target index (e.g. from ExtremaCorrespondenceEstimation). */
  void
  setCorrespondences (const pcl::CorrespondencesConstPtr& correspondences) { correspondences_ = correspondences; }

  /** \brief Used by align when no correspondences were set: determineCorrespondences is called
    * on it with this object's source and target, then every rejector in order. */
  void
  setCorrespondenceEstimation (const CorrespondenceEstimationPtr& estimation)
  {
    estimation_ = estimation;
    extrema_.reset ();
  }
  /** \brief The same with the extrema estimator, whose labelling gives more: with
    * PreAlignmentParameters::scale 0 the similarity pre-alignment takes its pose-invariant scale
    * (extremityScale: extremity geodesics), and its left/right variants are posed
    * (setSideHypothesisTesting). */
  void
  setCorrespondenceEstimation (const ExtremaEstimationPtr& estimation)
  {
    estimation_ = estimation;
    extrema_ = estimation;
  }
  /** \brief Several candidate correspondence sets (e.g. the left/right variants of a labelling
    * whose side is undecided, ExtremaCorrespondenceEstimation::getSideHypotheses): align poses
    * the template with each and keeps the best fit (least CorrespondenceHypothesisFit::score,
    * doc/posing.md). While set,
    * it replaces setCorrespondences. swap_masks (optional, same length) label them in
    * getHypothesisFits (). */
  void
  setCorrespondenceHypotheses (const std::vector<pcl::CorrespondencesConstPtr>& hypotheses,
                               const std::vector<int>& swap_masks = std::vector<int> ())
  {
    hypotheses_ = hypotheses;
    hypothesis_masks_ = swap_masks;
  }

  /** \brief With an ExtremaCorrespondenceEstimation: when the labelling's left/right variants
    * cannot be excluded (side margin below max_gap, <= 0: the estimator's min_side_confidence),
    * pose each and keep the best fit (CorrespondenceHypothesisFit::score) instead of refusing or trusting a weak side
    * decision. On by default. */
  void
  setSideHypothesisTesting (bool enabled, double max_gap = 0.0)
  {
    test_side_hypotheses_ = enabled;
    side_max_gap_ = max_gap;
  }

  /** \brief One entry per correspondence set posed by the last align (one when there was no
    * choice), and which of them was kept. */
  const std::vector<CorrespondenceHypothesisFit>&
  getHypothesisFits () const { return (hypothesis_fits_); }
  /** \brief Index into getHypothesisFits of the fit kept by the last align (-1 before any). */
  int
  getChosenHypothesis () const { return (chosen_hypothesis_); }

  /** \brief Appends a PCL rejector, applied in order to the correspondences before the pre-alignment. */
  void
  addCorrespondenceRejector (const CorrespondenceRejectorPtr& rejector) { rejectors_.push_back (rejector); }
  /** \brief Removes every rejector. */
  void
  clearCorrespondenceRejectors () { rejectors_.clear (); }

  /** \brief Correspondences used by the last align (after rejection). */
  const pcl::Correspondences&
  getCorrespondences () const { return (used_correspondences_); }

  /** \brief All parameters (GradientFlowParameters, doc/posing.md). */
  void
  setParameters (const GradientFlowParameters& parameters) { parameters_ = parameters; }
  /** \brief The parameters used by the next align. */
  const GradientFlowParameters&
  getParameters () const { return (parameters_); }

  /** \brief Which alternative readings of a partial labelling are also posed (all by default). */
  void
  setHypothesisPolicy (const HypothesisPolicy& policy) { policy_ = policy; }
  /** \brief The alternative readings posed by the next align. */
  const HypothesisPolicy&
  getHypothesisPolicy () const { return (policy_); }

  /** \brief The shape-versus-fit knob (paper Figure 5): multiplies K_c and K_p. */
  void
  setAlignmentStiffness (double k) { parameters_.springs.alignment_stiffness = k; }
  /** \brief The shape-versus-fit knob (1 by default). */
  double
  getAlignmentStiffness () const { return (parameters_.springs.alignment_stiffness); }

  /** \brief The final normal-offset step of the posed template onto the scan (fitSurfaceDetail;
    * rounds = 0: the posed template is the cage's MVC image alone, as in the paper). */
  void
  setSurfaceDetail (const SurfaceDetailParameters& parameters) { detail_ = parameters; }
  /** \brief The parameters of the final normal-offset step. */
  const SurfaceDetailParameters&
  getSurfaceDetail () const { return (detail_); }

  /** \brief Safety limit of iterations per stage (convergence normally stops earlier). */
  void
  setMaximumIterations (int n) { parameters_.explicit_flow.max_iterations_per_stage = n; }
  /** \brief The iteration safety limit per stage. */
  int
  getMaximumIterations () const { return (parameters_.explicit_flow.max_iterations_per_stage); }

  /** \brief Poses the template; output = posed template vertices (template vertex order).
    * On failure: PCL_ERROR, empty output, hasConverged () == false. */
  void
  align (PointCloudSource& output);

  /** \brief Same, output as a mesh with the template's faces. */
  void
  align (pcl::PolygonMesh& output);

  /** \brief Both stages met their tolerances. */
  bool
  hasConverged () const { return (converged_); }

  /** \brief Mean squared distance from the target points to the nearest posed template vertex
    * (squared input units, like pcl::Registration::getFitnessScore). */
  double
  getFitnessScore () const { return (fitness_); }

  /** \brief The similarity pre-alignment template -> scan (rigid when estimate_scale is false). */
  Matrix4
  getFinalTransformation () const { return (result_.pre_alignment.template cast<Scalar> ()); }

  /** \brief Posed minus rest position of every control volume vertex. */
  const Eigen::MatrixX3f&
  getControlPointDisplacements () const { return (displacements_); }

  /** \brief The posed template (same as align's output, with double precision). */
  const TriangleMesh&
  getPosedTemplate () const { return (posed_template_); }

  /** \brief The posed control surface (bundle's control mesh faces). */
  TriangleMesh
  getPosedControlMesh () const;

  /** \brief Iterations, step, energy history, inverted tets of the last align. */
  const GradientFlowResult&
  getResult () const { return (result_); }

  /** \brief Three labelled extremities (two limbs missing): the tips, on the template at rest,
    * of the missing limbs that had data on the scan which the flow did not fit and that no
    * missing-limb search could place (GradientFlowResult::unplaced_limbs). Non-empty: the pose is
    * likely wrong on those limbs even where it lies on the scan (e.g. one arm on the other's
    * data), and a tool should refuse it rather than write it; hasConverged () does not say this
    * (it is about the flow's tolerances). Empty with four or five labelled, and for a limb that
    * the scan does not show (hidden in a view: it follows elastically). doc/posing.md. */
  const Eigen::MatrixX3d&
  getUnplacedLimbTips () const { return (result_.unplaced_limb_tips); }

  /** \brief Tets with det F <= 0 at the end of the last align. */
  int
  getNumberOfInvertedTetrahedra () const { return (result_.inverted_tetrahedra); }

  /** \brief Per-iteration callback (e.g. pcl::registration visualiser or PCLVisualizer). */
  bool
  registerVisualizationCallback (std::function<UpdateVisualizerCallbackSignature>& visualizer_callback)
  {
    if (!visualizer_callback)
      return (false);
    update_visualizer_ = visualizer_callback;
    return (true);
  }

  /** \brief Why the last align failed (empty when it did not). */
  const std::string&
  getErrorMessage () const { return (error_); }

  /** \brief "NonRigidGradientFlowRegistration", as pcl::Registration::getClassName. */
  const std::string&
  getClassName () const { return (reg_name_); }

  PCL_MAKE_ALIGNED_OPERATOR_NEW

protected:
  /** Hidden: use setInputSource. */
  using pcl::PCLBase<PointSource>::setInputCloud;

  /** Runs everything; false (with error_) when an input is unusable. */
  bool
  computePose ();

  /** The primary hypotheses from the given sets, the given correspondences or the estimator;
    * false (with error_) when there is none. */
  bool
  primaryHypotheses (const PointCloudSourceConstPtr& source, GradientFlowParameters& parameters,
                     std::vector<PoseHypothesis>& primaries);

  /** The rejectors applied in order (PCL's distance-0 convention labels their output). */
  LabelledCorrespondences
  rejected (const LabelledCorrespondences& input) const;

  std::string reg_name_ = "NonRigidGradientFlowRegistration"; ///< getClassName
  PointCloudSourceConstPtr source_; ///< template points indexed by the correspondences (optional)
  PointCloudTargetConstPtr target_; ///< the scan
  std::shared_ptr<const TemplateBundle> bundle_; ///< template mesh, control volume, mean value weights
  pcl::CorrespondencesConstPtr correspondences_; ///< given correspondences (or null: estimation_)
  std::vector<pcl::CorrespondencesConstPtr> hypotheses_; ///< given candidate sets (replace correspondences_)
  std::vector<int> hypothesis_masks_; ///< their left/right swap masks (labels in hypothesis_fits_)
  bool test_side_hypotheses_ = true; ///< pose the side variants of an undecided labelling
  double side_max_gap_ = 0.0; ///< side margin below which the variants are posed (<= 0: the estimator's)
  std::vector<CorrespondenceHypothesisFit> hypothesis_fits_; ///< one per set posed by the last align
  int chosen_hypothesis_ = -1; ///< the kept one
  CorrespondenceEstimationPtr estimation_; ///< used when no correspondences are given
  ExtremaEstimationPtr extrema_; ///< estimation_ when it is the extrema estimator (null otherwise)
  std::vector<CorrespondenceRejectorPtr> rejectors_; ///< applied in order
  pcl::Correspondences used_correspondences_; ///< after rejection, of the kept hypothesis
  GradientFlowParameters parameters_; ///< flow parameters
  HypothesisPolicy policy_; ///< alternative readings of partial labellings
  SurfaceDetailParameters detail_; ///< final normal-offset step
  std::function<UpdateVisualizerCallbackSignature> update_visualizer_; ///< per-iteration callback (may be empty)

  GradientFlowResult result_; ///< of the kept hypothesis
  TriangleMesh posed_template_; ///< the posed template (double precision)
  Eigen::MatrixX3f displacements_; ///< posed minus rest control vertices
  bool converged_ = false; ///< both stages met their tolerances
  double fitness_ = std::numeric_limits<double>::quiet_NaN (); ///< getFitnessScore
  std::string error_; ///< why the last align failed (empty: it did not)
};

} // namespace registration
} // namespace autopose

#ifdef AUTOPOSE_NO_PRECOMPILE
#include <autopose/registration/impl/non_rigid_gradient_flow_registration.hpp>
#endif

#pragma once

#include <autopose/registration/extrema_matcher.h>
#include <autopose/registration/extrema_types.h>
#include <autopose/surface/mesh_sampling.h>

#include <pcl/registration/correspondence_estimation.h>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <limits>
#include <string>
#include <vector>

namespace autopose {
namespace registration {

/** \brief @b ExtremaCorrespondenceEstimation finds the five labelled extremities of a human body
  * (head, left/right hand, left/right foot) on the template samples (source) and on a scan
  * (target), and extends them to about 60 correspondences (paper §2.2-2.3).
  *
  * Beyond the paper (doc/correspondence.md): candidates are persistent peaks of the geodesic
  * distance from the body centre on a noise-averaged neighbour graph (persistent peaks of the
  * squeezed-embedding norm fill in when embeddings are given and fewer than five are strong);
  * the head is moved to its crown; the labelling is the choice of head, hand pair and foot pair
  * whose 5 x 5 geodesic distance matrix best fits the template's (pose-invariant, unlike the
  * embedding's sign and axis flips), checked, when both embeddings are given, by the paper's rule
  * (4! limb assignments, each with its best orthogonal map: fitExtremityEmbeddings); left and
  * right come from an extrinsic chirality test (left = up x forward, forward from the toes)
  * compared with the template's, plus the intrinsic same-side geodesic test, with a confidence;
  * extension matches the normalised distance descriptors (five extremities and a chest-front
  * landmark) by Manhattan distance against every scan node. A scan more than 5x the template's
  * size is taken to be in another unit. For fewer gross errors among the extended pairs, use
  * CorrespondenceRejectorExtremaNeighbourhood.
  * Scans without five consistent extremities give a partial labelling when exactly one is missing
  * and the other four fit under stricter gates (ExtremaParameters::allow_one_missing: e.g. a hand
  * against the chest; getTargetExtremities ().accepted true, complete false), or the head and both
  * feet with both hands missing (ExtremaParameters::allow_two_missing, on by default); otherwise (e.g.
  * head to chest only) no correspondences. getMissingExtremities () says which are missing.
  *
  * Output: correspondences (template sample index -> scan point index); the first five (four for
  * a partial labelling) are the labelled extremities in Extremity order (getCorrespondenceLabels ()). Correspondence::distance holds
  * the squared relative descriptor mismatch (0 for the extremities: PCL's in-band label, which
  * CorrespondenceRejectorExtrema and NonRigidGradientFlowRegistration read; poseTemplate reads the
  * explicit getCorrespondenceLabels () instead); max_distance in
  * determineCorrespondences applies to its square root. The source is the template's samples in
  * its rest pose; with setSourceLocations each sample keeps its triangle and barycentric
  * position, so getSourceVertex () maps a correspondence to a template vertex.
  * \author autopose correspondence
  * \ingroup registration
  */
template <typename PointSource, typename PointTarget, typename Scalar = float>
class ExtremaCorrespondenceEstimation
: public pcl::registration::CorrespondenceEstimationBase<PointSource, PointTarget, Scalar>
{
public:
  /** Shared pointer to this class (PCL convention). */
  using Ptr = pcl::shared_ptr<ExtremaCorrespondenceEstimation<PointSource, PointTarget, Scalar>>;
  /** Shared pointer to a const instance of this class (PCL convention). */
  using ConstPtr = pcl::shared_ptr<const ExtremaCorrespondenceEstimation<PointSource, PointTarget, Scalar>>;
  /** The PCL base class (source and target clouds, determineCorrespondences interface). */
  using Base = pcl::registration::CorrespondenceEstimationBase<PointSource, PointTarget, Scalar>;
  using Base::corr_name_;
  using Base::getClassName;
  using Base::input_;
  using Base::target_;

  ExtremaCorrespondenceEstimation () { corr_name_ = "ExtremaCorrespondenceEstimation"; }

  /** \brief Sets every parameter (see ExtremaParameters); the template is re-analysed. */
  void
  setParameters (const ExtremaParameters& parameters)
  {
    matcher_.setParameters (parameters);
    source_dirty_ = true;
  }
  /** \brief The current parameters (those of the underlying ExtremaMatcher). */
  const ExtremaParameters&
  getParameters () const
  {
    return (matcher_.getParameters ());
  }

  /** \brief Number of correspondences including the five extremities (paper: about 60). */
  void
  setNumberOfCorrespondences (int n)
  {
    ExtremaParameters p = matcher_.getParameters ();
    p.num_correspondences = n;
    setParameters (p);
  }
  /** \brief Number of correspondences asked for, including the five extremities (default 60). */
  int
  getNumberOfCorrespondences () const
  {
    return (matcher_.getParameters ().num_correspondences);
  }

  /** \brief Squeezed GPS embedding of the source samples (rows = source points, >= 3 columns),
    * e.g. SpectralEmbedding::gps. Optional: adds embedding-norm peaks as candidates. */
  void
  setSourceEmbedding (const Eigen::MatrixXd& embedding)
  {
    source_embedding_ = embedding;
    source_dirty_ = true;
  }
  /** \brief Same for the target (rows = target points). */
  void
  setTargetEmbedding (const Eigen::MatrixXd& embedding)
  {
    target_embedding_ = embedding;
  }

  /** \brief Where each source sample lies on the template mesh (MeshSamples::locations). */
  void
  setSourceLocations (const std::vector<SurfaceLocation>& locations)
  {
    source_locations_ = locations;
  }
  /** \brief The source samples' template-mesh locations (empty unless setSourceLocations was called). */
  const std::vector<SurfaceLocation>&
  getSourceLocations () const
  {
    return (source_locations_);
  }

  /** \brief The source samples' graph over the template mesh's own edges (buildMeshBodyGraph on the
    * same samples), analysed instead of the point graph when that shows fewer than five
    * extremities: parts of the template that nearly touch stay apart (analyseTemplateBody). */
  void
  setSourceGraph (const BodyGraph& graph)
  {
    source_graph_ = graph;
    has_source_graph_ = true;
    source_dirty_ = true;
  }

  /** \brief Gives the template's five extremities (source point index per Extremity) instead of
    * the rest-pose rule (upright along ExtremaParameters::template_up, toes forward). */
  void
  setSourceExtremities (const std::array<int, kNumExtremities>& indices)
  {
    user_labels_ = indices;
    has_user_labels_ = true;
    source_dirty_ = true;
  }

  /** The template's labelled extremities (source indices). */
  const LabelledExtremities&
  getSourceExtremities () const
  {
    return (matcher_.getTemplateExtremities ());
  }
  /** The scan's labelled extremities (target indices), confidence, missing list, message. */
  const LabelledExtremities&
  getTargetExtremities () const
  {
    return (matcher_.getScanExtremities ());
  }
  /** Confidence (0..1) of the last labelling. */
  double
  getConfidence () const
  {
    return (matcher_.getScanExtremities ().confidence);
  }
  /** Extremities that could not be found on the last target (empty when all five were). */
  const std::vector<Extremity>&
  getMissingExtremities () const
  {
    return (matcher_.getScanExtremities ().missing);
  }
  /** Why the last target was refused (empty when it was not). */
  std::string
  getMessage () const
  {
    return (message_.empty () ? matcher_.getScanExtremities ().message : message_);
  }
  /** Per correspondence of the last call: Extremity (0..4) or -1 for an extended one. */
  const std::vector<int>&
  getCorrespondenceLabels () const
  {
    return (labels_);
  }
  /** The template vertex of a source sample: the corner of its triangle with the largest barycentric
    * coordinate (needs setSourceLocations and the mesh; -1 when the index or triangle is out of range). */
  int
  getSourceVertex (const TriangleMesh& mesh, int source_index) const;
  /** The non-template core (graphs, candidates) for inspection and visualisation. */
  const ExtremaMatcher&
  getMatcher () const
  {
    return (matcher_);
  }

  /** \brief Finds the correspondences (empty when the target is refused).
    * \param[out] correspondences template sample -> scan point
    * \param[in] max_distance maximum relative descriptor mismatch (not a Euclidean distance) */
  void
  determineCorrespondences (pcl::Correspondences& correspondences,
                            double max_distance = std::numeric_limits<double>::max ()) override;

  /** \brief As determineCorrespondences, keeping only pairs whose scan point's best template
    * match is the pair's template sample (within two graph voxels); extremities are kept. */
  void
  determineReciprocalCorrespondences (pcl::Correspondences& correspondences,
                                      double max_distance = std::numeric_limits<double>::max ()) override;

  /** \brief The left/right variants of the last labelling that its evidence cannot exclude:
    * swap masks (bit 0: hands swapped, bit 1: feet swapped; 0 = as labelled, always first) whose
    * side margin (LabelledExtremities::side_gap) is below max_gap. Non-empty only when five, or
    * four with one missing, or the head and feet with both hands missing were labelled: accepted, or refused only because left and right are
    * undecidable (LabelledExtremities::side_undecided), in which case a caller that can test the
    * variants (NonRigidGradientFlowRegistration poses each and keeps the best fit) may.
    * \param[in] max_gap margin below which a variant stays; <= 0: the acceptance gate,
    *            ExtremaParameters::min_side_confidence (five) or min_partial_side_confidence (four) */
  std::vector<int>
  getSideHypotheses (double max_gap = 0.0) const
  {
    std::vector<int> masks;
    const LabelledExtremities& r = matcher_.getScanExtremities ();
    const auto labelled = std::count_if (r.index.begin (), r.index.end (), [] (int i) { return i >= 0; });
    // Or three: the head and feet with both hands missing (only the feet's variants have a finite gap).
    const bool head_and_feet = labelled == 3 && r.index[static_cast<std::size_t> (Extremity::kLeftHand)] < 0 &&
                               r.index[static_cast<std::size_t> (Extremity::kRightHand)] < 0;
    if ((labelled < kNumExtremities - 1 && !head_and_feet) || !(r.accepted || r.side_undecided))
      return (masks);
    // The head and feet as four: both feet variants only below the partial gate. Offered always, the
    // fit's margin overrules confident votes that were right (doc/left_right_hypotheses.md "Three labelled").
    const double limit = max_gap > 0.0                   ? max_gap
                         : labelled == kNumExtremities ? matcher_.getParameters ().min_side_confidence
                                                       : matcher_.getParameters ().min_partial_side_confidence;
    masks.push_back (0);
    for (int v = 1; v < 4; ++v)
      if (r.side_gap[static_cast<std::size_t> (v)] < limit)
        masks.push_back (v);
    return (masks);
  }

  /** \brief The correspondences of a left/right variant of the last labelling (see
    * getSideHypotheses), without analysing the scan again; afterwards getTargetExtremities ()
    * is that variant. Empty when the last labelling did not have five, or four with one missing
    * (accepted, or refused only for an undecidable side; as getSideHypotheses), or swap_mask is not 0..3. */
  void
  determineSideVariantCorrespondences (int swap_mask, pcl::Correspondences& correspondences,
                                       double max_distance = std::numeric_limits<double>::max ());

  /** \brief The correspondences of every variant of getSideHypotheses (max_gap), in its order
    * (swap masks in masks); both empty when there is no choice to test (fewer than two variants). */
  void
  determineSideHypotheses (std::vector<pcl::CorrespondencesConstPtr>& sets, std::vector<int>& masks,
                           double max_gap = 0.0);

  /** \brief A copy of this estimator as a base pointer (PCL's virtual copy): parameters, embeddings,
    * source locations, the analysed template and the last labelling are all copied. */
  typename Base::Ptr
  clone () const override
  {
    return (Ptr (new ExtremaCorrespondenceEstimation<PointSource, PointTarget, Scalar> (*this)));
  }

protected:
  /** Checks inputs, (re-)analyses the template when needed, matches the target. */
  bool
  compute (std::vector<ExtremaPair>& pairs);

  /** pairs -> correspondences and labels_ (extended pairs above max_distance dropped). */
  void
  toCorrespondences (const std::vector<ExtremaPair>& pairs, double max_distance, pcl::Correspondences& correspondences);

private:
  ExtremaMatcher matcher_;
  Eigen::MatrixXd source_embedding_;
  Eigen::MatrixXd target_embedding_;
  std::vector<SurfaceLocation> source_locations_;
  BodyGraph source_graph_;
  bool has_source_graph_ = false;
  std::array<int, kNumExtremities> user_labels_{{-1, -1, -1, -1, -1}};
  bool has_user_labels_ = false;
  bool source_dirty_ = true;
  const void* analysed_source_ = nullptr;
  std::size_t analysed_source_size_ = 0;
  std::vector<int> labels_;
  std::string message_;
};

} // namespace registration
} // namespace autopose

#ifdef AUTOPOSE_NO_PRECOMPILE
#include <autopose/registration/impl/extrema_correspondence_estimation.hpp>
#endif

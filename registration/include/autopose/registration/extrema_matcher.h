#pragma once

#include <autopose/registration/extrema_detection.h>
#include <autopose/registration/extrema_types.h>

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace autopose {
namespace registration {

/** \brief One template-to-scan pair found by ExtremaMatcher. */
struct ExtremaPair
{
  int source = -1;       ///< template point index
  int target = -1;       ///< scan point index
  double residual = 0.0; ///< relative descriptor mismatch (0 for the five extremities)
  int label = -1;        ///< Extremity (0..4) or -1 for an extended correspondence
};

/** \brief Non-template core of ExtremaCorrespondenceEstimation (Eigen in, Eigen out): the
  * template is analysed and labelled once, then any number of scans are matched to it.
  * \ingroup registration */
class ExtremaMatcher
{
public:
  /** \brief Sets the parameters; the template must be set again afterwards. */
  void
  setParameters (const ExtremaParameters& parameters)
  {
    parameters_ = parameters;
    template_ready_ = false;
  }
  /** The parameters in use. */
  const ExtremaParameters&
  getParameters () const
  {
    return (parameters_);
  }

  /** \brief Analyses and labels the template samples.
    * \param[in] points N x 3 template samples in the rest pose
    * \param[in] embedding N x k squeezed embedding of the samples, or nullptr
    * \param[in] labels template point index per Extremity, or nullptr for the rest-pose rule
    * \param[in] graph the samples' graph over the template mesh (buildMeshBodyGraph), or nullptr:
    *            used when the point graph shows fewer than five extremities (analyseTemplateBody)
    * \return false with getMessage () when the template cannot be labelled */
  bool
  setTemplate (const Eigen::MatrixX3d& points, const Eigen::MatrixXd* embedding,
               const std::array<int, kNumExtremities>* labels = nullptr, const BodyGraph* graph = nullptr);

  /** Whether setTemplate succeeded since the last setParameters. */
  bool
  hasTemplate () const
  {
    return (template_ready_);
  }

  /** \brief Finds and labels the scan's extremities and extends the correspondences.
    * \param[in] points M x 3 scan points (NaN rows ignored)
    * \param[in] embedding M x k squeezed embedding of the scan, or nullptr
    * \param[out] pairs the labelled extremities (Extremity order; four when one is missing)
    *             then the extended pairs; empty when the scan is refused (see
    *             getScanExtremities ().message / missing)
    * \return true when the labelling is accepted: all five, or four with exactly one missing
    *         (ExtremaParameters::allow_one_missing; getScanExtremities ().missing names it) */
  bool
  match (const Eigen::MatrixX3d& points, const Eigen::MatrixXd* embedding, std::vector<ExtremaPair>& pairs);

  /** \brief Re-extends the last match with its left/right labels swapped: bit 0 of swap_mask
    * swaps the hands, bit 1 the feet (0 = the labelling as chosen; a lone hand or foot of a
    * partial labelling moves to the other side's label). Valid after a match that labelled five,
    * or four with one missing, or the head and feet with both hands missing, accepted or refused only for an undecidable side
    * (LabelledExtremities::side_undecided); the scan is not analysed again. The variant becomes
    * the scan's labelling (getScanExtremities, getScanBody) until the next match.
    * \return false (pairs empty) when the last match did not label four or five */
  bool
  matchSideVariant (int swap_mask, std::vector<ExtremaPair>& pairs);

  /** The template's labelled extremities (template point indices). */
  const LabelledExtremities&
  getTemplateExtremities () const
  {
    return (template_result_);
  }
  /** The last scan's labelled extremities, confidence and missing list. */
  const LabelledExtremities&
  getScanExtremities () const
  {
    return (scan_result_);
  }
  /** The template's graph and candidates. */
  const BodyAnalysis&
  getTemplateAnalysis () const
  {
    return (template_);
  }
  /** The last scan's graph and candidates (of the graph it was labelled on). */
  const BodyAnalysis&
  getScanAnalysis () const
  {
    return (scan_);
  }
  /** The last scan's labelled body (extremity nodes, distance fields, up and forward). */
  const LabelledBody&
  getScanBody () const
  {
    return (scan_body_);
  }
  /** The template's labelled body. */
  const LabelledBody&
  getTemplateBody () const
  {
    return (template_body_);
  }
  /** Reciprocal check of the last match: for each pair, whether the scan point's best template
    * match (among all template nodes) is within one voxel of the pair's template point. */
  std::vector<char>
  reciprocalFlags (const std::vector<ExtremaPair>& pairs) const;
  /** Why setTemplate failed. */
  const std::string&
  getMessage () const
  {
    return (message_);
  }

private:
  /** Refuses the labelling (scan_result_) of a cloud that fills a volume or whose labelled hands
    * and feet are no limbs' tips (extremity_shape.h). */
  void
  refuseIfNoBodyShape ();

  /** The labelled extremities first (Extremity order), then the extended pairs. */
  void
  extend (std::vector<ExtremaPair>& pairs);

  ExtremaParameters parameters_;
  BodyAnalysis template_;
  LabelledBody template_body_;
  LabelledExtremities template_result_;
  std::vector<int> template_nodes_;  ///< farthest-point nodes (extremities first)
  BodyAnalysis scan_;
  LabelledBody scan_body_;
  LabelledExtremities scan_result_;
  LabelledBody matched_body_;           ///< scan_body_ as labelled by the last match
  LabelledExtremities matched_result_;  ///< scan_result_ of the last match
  bool template_ready_ = false;
  std::string message_;
};

} // namespace registration
} // namespace autopose

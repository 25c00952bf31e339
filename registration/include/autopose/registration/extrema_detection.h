#pragma once

#include <autopose/registration/extrema_body_graph.h>
#include <autopose/registration/extrema_types.h>

#include <Eigen/Core>

#include <array>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace autopose {
namespace registration {

/** \brief One body (template samples or scan) prepared for the extremity stage: its graph, its
  * centre, and the candidate extremities with their geodesic distance fields. \ingroup registration */
struct BodyAnalysis
{
  BodyGraph graph;                 ///< the neighbour graph (nodes, edges) the rest refers to
  int centre = -1;                 ///< node minimising the geodesic distance to the farthest tips
  double eccentricity = 0.0;       ///< largest geodesic distance from the centre
  std::vector<int> candidates;     ///< candidate extremity nodes, strongest first
  std::vector<double> strength;    ///< persistence / eccentricity per candidate
  std::vector<char> from_embedding;///< candidate found only as an embedding-norm peak
  std::vector<std::vector<double>> distance; ///< geodesic distance field of each candidate
  Eigen::MatrixXd node_embedding;  ///< nodes x 3 squeezed embedding (empty when not given)
  bool refined = false;            ///< analysed on the finer graph (ExtremaParameters::refine_factor)
  /** The finer-graph analysis analyseBody made and did not keep (fewer than four strong
    * candidates, and no more on the finer graph), for ExtremaMatcher's retry of an incomplete
    * labelling on the same graph: built once. Null when none was made. */
  std::shared_ptr<BodyAnalysis> unused_finer;
};

/** \brief Stop an analysis before the candidates' distance fields when fewer than this many
  * geodesic peaks reach ExtremaParameters::min_labelled_strength (no embedding given): such a body
  * cannot be labelled with all five, and a finer-graph retry is taken only when it is. */
struct AnalysisStop
{
  int min_strong_peaks = 0;  ///< 0 = never stop
  /** Only candidates of labelling strength (and their fields): the matcher's retries take a result
    * only when it labels all five, which uses no weaker candidate (saves up to 7 Dijkstra runs). */
  bool strong_only = false;
  /** When set, this graph (copied; then cut when BodyGraphParameters::cut_contacts) is analysed
    * instead of one built from the points (which must be the points it was built from). */
  const BodyGraph* graph = nullptr;
};

/** \brief The same parameters with a graph of refine_factor x the nodes, and no further
  * refinement: the finer analysis of analyseBody and of ExtremaMatcher::match. */
ExtremaParameters
finerGraphParameters (const ExtremaParameters& parameters);

/** \brief Builds the graph and finds candidate extremities: persistent peaks of the geodesic
  * distance from the body centre (robust to folded limbs and merged embedding maxima), plus
  * persistent peaks of the squeezed-embedding norm (paper §2.2) that are not already there.
  * \param[in] points N x 3 (NaN rows ignored)
  * \param[in] embedding N x k (k >= 3) embedding rows of the same points, or nullptr
  * \param[in] parameters see ExtremaParameters
  * \param[out] body the analysis */
void
analyseBody (const Eigen::MatrixX3d& points, const Eigen::MatrixXd* embedding, const ExtremaParameters& parameters,
             BodyAnalysis& body);

/** \brief As analyseBody, but the candidates (and their fields) are left empty when stop applies:
  * fewer than stop.min_strong_peaks geodesic peaks of labelling strength and no embedding. Used by
  * ExtremaMatcher's finer-graph retry, which needs five. */
void
analyseBody (const Eigen::MatrixX3d& points, const Eigen::MatrixXd* embedding, const ExtremaParameters& parameters,
             const AnalysisStop& stop, BodyAnalysis& body);

/** \brief The five extremities of a body as graph nodes, with their geodesic fields and
  * left/right evidence. \ingroup registration */
struct LabelledBody
{
  std::array<int, kNumExtremities> node{{-1, -1, -1, -1, -1}};  ///< graph node per Extremity (-1 = missing)
  std::array<std::vector<double>, kNumExtremities> distance;    ///< geodesic distance field of each extremity
  /** Geodesic distances between the five extremities (Extremity order). */
  Eigen::Matrix<double, kNumExtremities, kNumExtremities> geodesic = Eigen::Matrix<double, 5, 5>::Zero ();
  double hand_side = 0.0;   ///< chirality of the hands: > 0 when left_hand is on the left
  double foot_side = 0.0;   ///< same for the feet
  Eigen::Vector3d up = Eigen::Vector3d::Zero ();      ///< head minus hips
  Eigen::Vector3d forward = Eigen::Vector3d::Zero (); ///< from the toes
  /** Per extremity: surface area (nodes x voxel^2) within a geodesic radius of
    * kTipRadiusFraction x the head-foot distance of the tip, divided by that radius squared
    * (scale-free); a tip seen from one side only has about half the template's. */
  std::array<double, kNumExtremities> tip_area{{0.0, 0.0, 0.0, 0.0, 0.0}};
  double eccentricity = 0.0; ///< the body's largest geodesic distance from its centre
  /** Front landmark (chest front, see addFrontLandmark) and its geodesic distance field; -1 and
    * empty when not found. Breaks the front/back symmetry of the five-distance descriptor. */
  int front = -1;
  std::vector<double> front_distance;  ///< geodesic distance field of the front landmark
  /** Template only: the rotation (axis times angle, the axis in body coordinates up, forward,
    * left) from the head's own axis (neck to head centre) to the direction of its crown (the body's
    * up in the rest pose); zero when not measured. A scan seen all round finds its crown along its
    * own head axis turned by this rotation, so the crown follows a tilted head. */
  Eigen::Vector3d head_tilt = Eigen::Vector3d::Zero ();
  /** Squeezed embedding (3 columns) at the five extremity nodes; NaN when no embedding was given. */
  Eigen::Matrix<double, kNumExtremities, 3> embedding =
      Eigen::Matrix<double, kNumExtremities, 3>::Constant (std::numeric_limits<double>::quiet_NaN ());
};

/** \brief Mean geodesic distance from the labelled head to the labelled feet (one foot when the
  * other is missing); 0 without the head or without a foot. */
double
headToFeetLength (const LabelledBody& body);

/** Geodesic radius of LabelledBody::tip_area as a fraction of the head-foot distance (about a
  * head's radius: 10 cm on a 1.7 m body). */
constexpr double kTipRadiusFraction = 0.06;

/** \brief Extrinsic left/right evidence: with up = head - hips and forward = toe direction
  * (perpendicular to the shins and to up), the person's left is up x forward. Returns the
  * normalised triple products ((A - B) x up) . forward of the hand pair (upper arms) and of the
  * foot pair (upper thighs), so that > 0 means A is the left one. Lengths along the limbs are
  * fractions of the head-foot geodesic distance. node and distance are in Extremity order, with
  * A = the left_hand / left_foot slot. \ingroup registration */
void
sideEvidence (const BodyGraph& graph, const std::array<int, kNumExtremities>& node,
              const std::array<const std::vector<double>*, kNumExtremities>& distance, double& hand_side,
              double& foot_side, Eigen::Vector3d& up, Eigen::Vector3d& forward);

/** Side evidence (hand_side, foot_side) below which the template's left and right are undecided:
  * the chirality votes are scaled by the toe vector's reliability, which vanishes without feet
  * pointing forward. */
constexpr double kMinTemplateSideEvidence = 0.2;

/** \brief Labels the template's extremities by the rest-pose rule: the five strongest candidates;
  * head = highest along up, feet = the two lowest, hands = the other two; left/right from
  * sideEvidence (left = up x forward, forward from the toes), which holds for any upright rest
  * pose whatever the facing direction. Without that evidence (no toes pointing forward, side
  * evidence below kMinTemplateSideEvidence) the labelling's sides are a guess: hand_side,
  * foot_side, forward and head_tilt are then zero, and scans labelled against it are
  * side-undecided. \return false with a message when the rule fails (fewer than five, not upright). */
bool
labelTemplateByRestPose (const BodyAnalysis& body, const ExtremaParameters& parameters, LabelledBody& out,
                         std::string& message);

/** \brief Labels the template from given graph nodes (e.g. user-given vertices). */
void
labelTemplateFromNodes (const BodyAnalysis& body, const std::array<int, kNumExtremities>& nodes, LabelledBody& out);

/** \brief Labels the scan's extremities against the labelled template: every choice of head,
  * hand pair and foot pair among the candidates is scored by the relative mismatch of its 5 x 5
  * geodesic distance matrix with the template's (pose-invariant); left/right is decided by the
  * extrinsic side evidence compared with the template's, plus the intrinsic same-side
  * geodesic test. When no five fit, a labelling of four with exactly one missing is accepted under
  * stricter gates (ExtremaParameters::allow_one_missing; result.accepted, !result.complete,
  * result.missing = the fifth, its node -1). Refuses (result.accepted = false, result.missing
  * filled, result.message saying what was found) otherwise or when the side is undecidable.
  * \param[out] scan_body the chosen labelling of the scan (valid when result.accepted) */
void
labelScanExtremities (const LabelledBody& template_body, const BodyAnalysis& scan, const ExtremaParameters& parameters,
                      LabelledBody& scan_body, LabelledExtremities& result);

} // namespace registration
} // namespace autopose

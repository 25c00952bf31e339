// The scan's labelling against the labelled template (labelScanExtremities): five extremities,
// else four with one missing, else the head and feet with both hands missing, else a refusal that
// says what was found. Fits: extrema_subset_fit.cpp; messages: extrema_labelling_messages.cpp.

#include <autopose/registration/extrema_detection.h>
#include <autopose/registration/extrema_embedding_fit.h>

#include "extrema_labelling_detail.h"
#include "extrema_labelling_messages.h"
#include "extrema_subset_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace autopose {
namespace registration {

using namespace detail;

namespace {

/** The left/right decision of a labelling: its margin and the margins of the other variants. */
struct SideDecision
{
  double confidence = 0.0;  ///< 0..1: half the score lead of the winner over the runner-up, clamped
  std::array<double, 4> gap{{0.0, 0.0, 0.0, 0.0}};  ///< per swap mask relative to the winner
};

/** Scores the four left/right variants of label (swap mask bit 0: hands, bit 1: feet) with
  * score_of (variant labelling, mask), swaps label to the winner and returns its margins. */
template <typename ScoreOf>
SideDecision
decideSides (std::array<int, kNumExtremities>& label, const ScoreOf& score_of)
{
  double score[4];
  for (int variant = 0; variant < 4; ++variant) {
    std::array<int, kNumExtremities> p = label;
    if (variant & 1)
      std::swap (p[kLH], p[kRH]);
    if (variant & 2)
      std::swap (p[kLF], p[kRF]);
    score[variant] = score_of (p, variant);
  }
  const int winner = static_cast<int> (std::max_element (score, score + 4) - score);
  double runner_up = -std::numeric_limits<double>::infinity ();
  for (int v = 0; v < 4; ++v)
    if (v != winner)
      runner_up = std::max (runner_up, score[v]);
  if (winner & 1)
    std::swap (label[kLH], label[kRH]);
  if (winner & 2)
    std::swap (label[kLF], label[kRF]);
  SideDecision d;
  d.confidence = std::min (1.0, 0.5 * (score[winner] - runner_up));
  for (int v = 0; v < 4; ++v)
    d.gap[static_cast<std::size_t> (v ^ winner)] = 0.5 * (score[winner] - score[v]);
  return d;
}

/** The template's chirality as a sign, 0 when its sides are undecided (labelTemplateByRestPose
  * zeroes side evidence it cannot trust): the scan's extrinsic side votes then count for nothing. */
double
templateSideSign (double side)
{
  return side > 0.0 ? 1.0 : side < 0.0 ? -1.0 : 0.0;
}

/** A 5 % worse geodesic fit of a left/right variant costs as much as a fully reliable extrinsic
  * side vote (the same-side geodesic test, the intrinsic pairing evidence). */
constexpr double kSideGeodesicWeight = 0.05;

/** What every case of the labelling shares: the strong candidates, their geodesic distances, the
  * template's, and the scale range. */
struct LabellingProblem
{
  LabellingProblem (const LabelledBody& t, const BodyAnalysis& s, const ExtremaParameters& p)
    : template_body (t), scan (s), parameters (p)
  {}
  const LabelledBody& template_body;
  const BodyAnalysis& scan;
  const ExtremaParameters& parameters;
  std::vector<int> usable;         ///< candidates of labelling strength
  int m = 0;                       ///< usable.size ()
  Eigen::MatrixXd gs;              ///< geodesic distances between the usable candidates
  Eigen::MatrixXd gt;              ///< the template's 5 x 5
  double min_scale = 0.0, max_scale = 0.0;
  double size_ratio = 1.0;         ///< scan / template eccentricity

  /** A labelling of usable indices as candidate indices (-1 stays). */
  std::array<int, kNumExtremities>
  toCandidates (std::array<int, kNumExtremities> pick) const
  {
    for (auto& c : pick)
      if (c >= 0)
        c = usable[static_cast<std::size_t> (c)];
    return pick;
  }
};

void
setUpProblem (LabellingProblem& p)
{
  for (std::size_t c = 0; c < p.scan.candidates.size (); ++c)
    if (p.scan.strength[c] >= p.parameters.min_labelled_strength)
      p.usable.push_back (static_cast<int> (c));
  p.m = static_cast<int> (p.usable.size ());
  p.gs = Eigen::MatrixXd::Zero (p.m, p.m);
  for (int i = 0; i < p.m; ++i)
    for (int j = 0; j < p.m; ++j)
      if (i != j) {
        const std::size_t a = static_cast<std::size_t> (p.usable[static_cast<std::size_t> (i)]);
        const std::size_t b = static_cast<std::size_t> (p.usable[static_cast<std::size_t> (j)]);
        p.gs (i, j) = geodesicBetween (p.scan.distance[a], p.scan.distance[b], p.scan.candidates[a], p.scan.candidates[b]);
      }
  p.gt = p.template_body.geodesic;
  // Inputs are expected in the same length unit; a scan more than 5x larger or smaller than the
  // template (by graph eccentricity) is in another unit (mm against m), so the scale range is
  // centred on that size ratio instead of refusing every labelling. 5x: a room scene around a
  // person is up to about 4.4x and must keep the normal range.
  p.min_scale = p.parameters.min_scale;
  p.max_scale = p.parameters.max_scale;
  p.size_ratio = p.template_body.eccentricity > 0.0 ? p.scan.eccentricity / p.template_body.eccentricity : 1.0;
  if (p.size_ratio > 5.0 || p.size_ratio < 0.2) {
    p.min_scale *= p.size_ratio;
    p.max_scale *= p.size_ratio;
  }
}

/** Relative mismatch of a labelling of all five (usable indices) with the template's; sub is a
  * 5 x 5 work matrix. */
double
fiveMismatch (const LabellingProblem& p, const std::array<int, kNumExtremities>& label, Eigen::MatrixXd& sub,
              double& scale)
{
  for (int i = 0; i < kNumExtremities; ++i)
    for (int j = 0; j < kNumExtremities; ++j)
      sub (i, j) = p.gs (label[static_cast<std::size_t> (i)], label[static_cast<std::size_t> (j)]);
  return matrixMismatch (p.gt, sub, p.min_scale, p.max_scale, scale);
}

/** The best labelling of all five, the best of another structure, and its truncated limb if any. */
struct FiveFit
{
  double best = std::numeric_limits<double>::infinity ();
  double second = std::numeric_limits<double>::infinity ();  ///< best of a different structure
  std::array<int, kNumExtremities> label{{-1, -1, -1, -1, -1}}; ///< usable index per extremity
  int stump = -1;                  ///< the extremity taken for a truncated limb's stump, -1 = none
  double stump_shortfall = 0.0;    ///< its shortfall (fraction of the head-foot length)
};

/** Every choice of head, hand pair and foot pair among the usable candidates, each with its best
  * left/right variant by the geodesic fit alone. A stump labelled as an extremity fits the five too
  * well to be refused by the mismatch: it is named (FiveFit::stump) and the five are not accepted. */
FiveFit
fitFive (const LabellingProblem& p)
{
  FiveFit five;
  const int m = p.m;
  Eigen::MatrixXd sub (kNumExtremities, kNumExtremities);
  if (m >= kNumExtremities)
    for (int h = 0; h < m; ++h)
      for (int a = 0; a < m; ++a)
        for (int b = a + 1; b < m; ++b)
          for (int c = 0; c < m; ++c)
            for (int d = c + 1; d < m; ++d) {
              if (a == h || b == h || c == h || d == h || c == a || c == b || d == a || d == b)
                continue;
              double structure = std::numeric_limits<double>::infinity ();
              std::array<int, kNumExtremities> structure_label{};
              for (int variant = 0; variant < 4; ++variant) {
                const std::array<int, kNumExtremities> label{
                    {h, (variant & 1) ? b : a, (variant & 1) ? a : b, (variant & 2) ? d : c, (variant & 2) ? c : d}};
                double scale;
                const double e = fiveMismatch (p, label, sub, scale);
                if (e < structure) {
                  structure = e;
                  structure_label = label;
                }
              }
              if (structure < five.best) {
                five.second = five.best;
                five.best = structure;
                five.label = structure_label;
              }
              else if (structure < five.second)
                five.second = structure;
            }
  if (five.best <= p.parameters.max_geodesic_error)
    five.stump = truncatedExtremity (p.gt, p.gs, five.label, p.parameters.max_truncation, p.min_scale, p.max_scale,
                                     five.stump_shortfall);
  return five;
}

/** Per labelled extremity: its scan point, position, signed distance mismatch and tip coverage. */
void
fillExtremityResults (const LabellingProblem& p, const LabelledBody& scan_body, double scale, LabelledExtremities& result)
{
  for (int e = 0; e < kNumExtremities; ++e) {
    const int v = scan_body.node[static_cast<std::size_t> (e)];
    if (v < 0) {
      result.position[static_cast<std::size_t> (e)].setConstant (std::numeric_limits<double>::quiet_NaN ());
      continue;
    }
    result.index[static_cast<std::size_t> (e)] = p.scan.graph.representative[static_cast<std::size_t> (v)];
    result.position[static_cast<std::size_t> (e)] = p.scan.graph.nodes.row (v).transpose ();
    double diff = 0.0, sum = 0.0;
    for (int j = 0; j < kNumExtremities; ++j)
      if (j != e && scan_body.node[static_cast<std::size_t> (j)] >= 0) {
        diff += scan_body.geodesic (e, j) - scale * p.template_body.geodesic (e, j);
        sum += scale * p.template_body.geodesic (e, j);
      }
    result.extremity_error[static_cast<std::size_t> (e)] = sum > 0.0 ? diff / sum : 0.0;
    const double t = p.template_body.tip_area[static_cast<std::size_t> (e)];
    result.extremity_coverage[static_cast<std::size_t> (e)] =
        t > 0.0 ? scan_body.tip_area[static_cast<std::size_t> (e)] / t : 0.0;
  }
}

/** Confidence of a labelling: its fit against the gate, times the margin of the best structure
  * (best) over another one (second), times its left/right margin (geometric mean). */
double
labellingConfidence (double fit, double best, double second, double max_error, double side_confidence)
{
  const double structure_confidence =
      std::max (0.0, 1.0 - fit / max_error) *
      std::min (1.0, std::isfinite (second) ? (second - best) / std::max (best, 0.02) : 1.0);
  return std::sqrt (std::max (0.0, structure_confidence) * side_confidence);
}

/** Five labelled (the fit passed its gate): left and right from the extrinsic side evidence against
  * the template's plus the same-side geodesic test, the head moved to its crown, the paper's
  * embedding check, and the side gate. */
void
labelFive (const LabellingProblem& p, const FiveFit& five, LabelledBody& scan_body, LabelledExtremities& result)
{
  const BodyAnalysis& scan = p.scan;
  std::array<int, kNumExtremities> label = five.label;
  Eigen::MatrixXd sub (kNumExtremities, kNumExtremities);
  fillLabelled (scan, p.toCandidates (label), scan_body);
  computeSides (scan.graph, scan_body);
  const double th = templateSideSign (p.template_body.hand_side);
  const double tf = templateSideSign (p.template_body.foot_side);
  const SideDecision sides = decideSides (label, [&] (const std::array<int, kNumExtremities>& variant_label, int variant) {
    const double sh = (variant & 1) ? -1.0 : 1.0;
    const double sf = (variant & 2) ? -1.0 : 1.0;
    double scale;
    const double geo = fiveMismatch (p, variant_label, sub, scale);
    return sh * th * scan_body.hand_side + sf * tf * scan_body.foot_side - (geo - five.best) / kSideGeodesicWeight;
  });
  fillLabelled (scan, p.toCandidates (label), scan_body);
  refineHead (scan.graph, scan_body, &p.template_body);
  fillEmbedding (scan, scan_body);
  computeSides (scan.graph, scan_body);

  double scale;
  result.geodesic_error = fiveMismatch (p, label, sub, scale);
  result.scale = scale;
  result.shortfall = extremityShortfalls (p.gt, p.gs, label, p.min_scale, p.max_scale);
  result.side_confidence = sides.confidence;
  result.side_gap = sides.gap;
  result.confidence =
      labellingConfidence (result.geodesic_error, five.best, five.second, p.parameters.max_geodesic_error,
                           result.side_confidence);
  fillExtremityResults (p, scan_body, scale, result);
  // The paper's rule (4! limb assignments, each with its best orthogonal map) as a check: it cannot
  // tell left from right (reflections tie), but it can tell a hand from a foot.
  const EmbeddingFit fit = fitExtremityEmbeddings (p.template_body.embedding, scan_body.embedding);
  if (fit.valid) {
    result.embedding_error = fit.grouping_error;
    result.embedding_other_error = fit.other_error;
    if (p.parameters.embedding_check_ratio > 0.0 && fit.other_error < p.parameters.embedding_check_ratio * fit.grouping_error) {
      result.message = embeddingCheckMessage (fit.other_error, fit.grouping_error);
      return;
    }
  }
  if (result.side_confidence < p.parameters.min_side_confidence) {
    result.message = fiveSideUndecidedMessage (result.side_confidence, p.parameters.min_side_confidence,
                                               scan_body.hand_side, scan_body.foot_side);
    result.side_undecided = true;
    return;
  }
  result.complete = true;
  result.accepted = true;
}

/** A partial labelling (pick has one or two -1): left and right from the side evidence of the
  * labelled ones (the partial evidence, see computeSides) and the same-side geodesic test, as for
  * five; accepted when the head has more tip area than a labelled hand and the side confidence
  * reaches min_partial_side_confidence. max_error: the gate its fit passed (for the confidence). */
void
labelPartial (const LabellingProblem& p, const SubsetFit& fit, const std::string& five_reason, double max_error,
              LabelledBody& scan_body, LabelledExtremities& result)
{
  const BodyAnalysis& scan = p.scan;
  std::array<int, kNumExtremities> label = fit.pick;
  fillLabelled (scan, p.toCandidates (label), scan_body);
  computeSides (scan.graph, scan_body, &p.template_body, fit.scale);
  const double th = templateSideSign (p.template_body.hand_side);
  const double tf = templateSideSign (p.template_body.foot_side);
  // Both hands missing: swapping them changes nothing, so only the feet's two variants compete.
  const bool no_hands = label[kLH] < 0 && label[kRH] < 0;
  const SideDecision sides = decideSides (label, [&] (const std::array<int, kNumExtremities>& variant_label, int variant) {
    if (no_hands && (variant & 1))
      return -std::numeric_limits<double>::infinity ();
    double scale;
    const double geo = subsetMismatch (p.gt, p.gs, variant_label, p.min_scale, p.max_scale, scale);
    return ((variant & 1) ? -th : th) * scan_body.hand_side + ((variant & 2) ? -tf : tf) * scan_body.foot_side -
           (geo - fit.best) / kSideGeodesicWeight;
  });

  result = LabelledExtremities ();
  double scale;
  result.geodesic_error = subsetMismatch (p.gt, p.gs, label, p.min_scale, p.max_scale, scale);
  result.shortfall = extremityShortfalls (p.gt, p.gs, label, p.min_scale, p.max_scale);
  result.scale = scale;
  fillLabelled (scan, p.toCandidates (label), scan_body);
  refineHead (scan.graph, scan_body, &p.template_body);
  fillEmbedding (scan, scan_body);
  computeSides (scan.graph, scan_body, &p.template_body, scale);
  scan_body.eccentricity = scan.eccentricity;
  int missing = -1;
  std::string missing_names;
  for (int e = 0; e < kNumExtremities; ++e)
    if (label[static_cast<std::size_t> (e)] < 0) {
      missing = e;
      result.missing.push_back (static_cast<Extremity> (e));
      missing_names += std::string (missing_names.empty () ? "" : " ") + extremityName (e);
    }
  const bool three = result.missing.size () == 2;
  result.side_confidence = sides.confidence;
  result.side_gap = sides.gap;
  result.confidence = labellingConfidence (result.geodesic_error, fit.best, fit.second, max_error, result.side_confidence);
  fillExtremityResults (p, scan_body, scale, result);
  // A head and a hand swapped fit the distances as well when the hand touches the body; the head
  // has more surface around its tip (the search already skips most such labellings).
  if (scan_body.node[kH] >= 0)
    for (int h : {kLH, kRH})
      if (scan_body.node[static_cast<std::size_t> (h)] >= 0 &&
          scan_body.tip_area[kH] < scan_body.tip_area[static_cast<std::size_t> (h)]) {
        result.message = headHandSwapMessage (missing, h, scan_body.tip_area[kH], scan_body.tip_area[static_cast<std::size_t> (h)]);
        result.missing.clear ();
        return;
      }
  if (result.side_confidence < p.parameters.min_partial_side_confidence) {
    result.message =
        partialSideUnclearMessage (three, missing_names, result.side_confidence, p.parameters.min_partial_side_confidence);
    // The labelled ones and the missing ones stay: only the side is undecided, which a caller may
    // test by posing (ExtremaMatcher::matchSideVariant, doc/left_right_hypotheses.md).
    result.side_undecided = true;
    return;
  }
  result.message = partialAcceptedMessage (three, missing_names, five_reason, result.geodesic_error, fit.second);
  result.accepted = true;
}

/** A refused partial labelling whose side alone is undecided: returned instead of a bare refusal
  * so that a caller can pose its side variants. */
struct UndecidedPartial
{
  bool set = false;
  LabelledExtremities result;
  LabelledBody body;
};

/** Four with one missing, under the partial gates (fit, no stump, margin over another structure).
  * \return true when accepted (in scan_body and result); else reason says why. */
bool
labelFour (const LabellingProblem& p, const FiveFit& five, const SubsetFit& four, LabelledBody& scan_body,
           LabelledExtremities& result, std::string& reason, UndecidedPartial& undecided)
{
  const ExtremaParameters& parameters = p.parameters;
  double four_shortfall = 0.0;
  const int four_stump =
      truncatedExtremity (p.gt, p.gs, four.pick, parameters.max_truncation, p.min_scale, p.max_scale, four_shortfall);
  if (four.best > parameters.max_partial_geodesic_error)
    reason = looseFitReason ("the best four", four.best, parameters.max_partial_geodesic_error,
                             "max_partial_geodesic_error");
  else if (four_stump >= 0)
    reason = truncatedFourReason (four_stump, four_shortfall);
  else if (four.second - four.best < parameters.min_partial_margin)
    reason = closeRivalReason ("another choice of four", four.second, four.best);
  else {
    labelPartial (p, four, noFiveReason (five.stump, five.best, five.stump_shortfall, parameters.max_geodesic_error),
                  parameters.max_partial_geodesic_error, scan_body, result);
    if (result.accepted)
      return true;
    if (result.side_undecided)
      undecided = {true, result, scan_body};
    reason = result.message;
  }
  return false;
}

/** Geodesic distances from a hand's tip, as fractions of the head-foot length, between which the
  * forearms of joined hands are looked for (about 14 to 31 cm on a 1.7 m body: past the wrists,
  * short of the elbows), in steps of kForearmStep. */
constexpr double kForearmFrom = 0.08, kForearmTo = 0.18, kForearmStep = 0.02;

/** Two forearms, side by side, are at least this fraction of the head-foot length apart (about
  * 5 cm: a forearm's width). */
constexpr double kForearmSeparation = 0.03;

/** Whether two forearms leave the tip of `field` at the geodesic distance a: the nodes at that
  * distance form exactly two pieces that each hold at least a quarter of them (one hand has one
  * forearm there), on either side of the body (across, the lateral axis from the two hips) and at
  * least a forearm's width apart across it. separation: that distance as a fraction of length. */
bool
twoForearmsAt (const BodyGraph& graph, const std::vector<double>& field, const Eigen::Vector3d& hip_a,
               const Eigen::Vector3d& hip_b, const Eigen::Vector3d& head, double length, double a, double& separation)
{
  separation = 0.0;
  const double band = std::max (1.5 * graph.voxel_size, 0.02 * length);
  const int n = graph.size ();
  std::vector<int> piece (static_cast<std::size_t> (n), -2);  // -2: off the band, -1: not yet reached
  int in_band = 0;
  for (int v = 0; v < n; ++v)
    if (std::abs (field[static_cast<std::size_t> (v)] - a) < band) {
      piece[static_cast<std::size_t> (v)] = -1;
      ++in_band;
    }
  std::vector<Eigen::Vector3d> centroid;
  std::vector<int> size;
  std::vector<int> stack;
  for (int s = 0; s < n; ++s) {
    if (piece[static_cast<std::size_t> (s)] != -1)
      continue;
    const int id = static_cast<int> (size.size ());
    size.push_back (0);
    centroid.push_back (Eigen::Vector3d::Zero ());
    piece[static_cast<std::size_t> (s)] = id;
    stack.assign (1, s);
    while (!stack.empty ()) {
      const int v = stack.back ();
      stack.pop_back ();
      ++size.back ();
      centroid.back () += graph.nodes.row (v).transpose ();
      for (int e = graph.offsets[static_cast<std::size_t> (v)]; e < graph.offsets[static_cast<std::size_t> (v) + 1]; ++e) {
        const int u = graph.targets[static_cast<std::size_t> (e)];
        if (piece[static_cast<std::size_t> (u)] == -1) {
          piece[static_cast<std::size_t> (u)] = id;
          stack.push_back (u);
        }
      }
    }
  }
  std::vector<Eigen::Vector3d> forearm;
  for (std::size_t i = 0; i < size.size (); ++i)
    if (4 * size[i] >= in_band)
      forearm.push_back (centroid[i] / size[i]);
  if (forearm.size () != 2 || !hip_a.allFinite () || !hip_b.allFinite ())
    return false;
  const Eigen::Vector3d mid_hips = 0.5 * (hip_a + hip_b);
  const Eigen::Vector3d up = (head - mid_hips).normalized ();
  Eigen::Vector3d across = hip_a - hip_b;
  across -= across.dot (up) * up;
  if (!(across.norm () > 0.0))
    return false;
  across.normalize ();
  const double side_0 = (forearm[0] - mid_hips).dot (across), side_1 = (forearm[1] - mid_hips).dot (across);
  separation = std::abs (side_0 - side_1) / length;
  return side_0 * side_1 < 0.0 && separation >= kForearmSeparation;
}

/** Whether two forearms meet at the tip of `field` (twoForearmsAt at some distance between the
  * wrists and the elbows: clasped hands may touch along the wrists). */
bool
twoForearmsMeet (const BodyGraph& graph, const std::vector<double>& field, const Eigen::Vector3d& hip_a,
                 const Eigen::Vector3d& hip_b, const Eigen::Vector3d& head, double length, double& separation)
{
  for (double f = kForearmFrom; f <= kForearmTo + 1e-9; f += kForearmStep)
    if (twoForearmsAt (graph, field, hip_a, hip_b, head, length, f * length, separation))
      return true;
  return false;
}

/** Both hands at the lone hand of four whose side alone is undecided, when two forearms meet at it
  * (hands joined, e.g. clasped above the head: the two hand peaks are one). The hands' own distance
  * is left out of the fit (contact only shortens it); the feet's side decides left and right, the
  * hands' two variants being the same. \return true when accepted (in scan_body and result). */
bool
labelJoinedHands (const LabellingProblem& p, const SubsetFit& four, LabelledBody& scan_body, LabelledExtremities& result)
{
  const ExtremaParameters& parameters = p.parameters;
  const BodyAnalysis& scan = p.scan;
  std::array<int, kNumExtremities> label = four.pick;
  if ((label[kLH] < 0) == (label[kRH] < 0) || label[kH] < 0 || label[kLF] < 0 || label[kRF] < 0)
    return false;
  const int hand = label[kLH] >= 0 ? label[kLH] : label[kRH];
  label[kLH] = label[kRH] = hand;
  LabelledBody body;
  fillLabelled (scan, p.toCandidates (label), body);
  const double length = headToFeetLength (body);
  const double band = std::max (1.5 * scan.graph.voxel_size, 0.02 * length);
  const Eigen::Vector3d hip_a = ringCentroid (scan.graph, body.distance[kLF], 0.42 * length, band);
  const Eigen::Vector3d hip_b = ringCentroid (scan.graph, body.distance[kRF], 0.42 * length, band);
  double separation = 0.0;
  if (!(length > 0.0) || !twoForearmsMeet (scan.graph, body.distance[kLH], hip_a, hip_b,
                                           scan.graph.nodes.row (body.node[kH]).transpose (), length, separation))
    return false;
  double scale;
  const double fit = subsetMismatch (p.gt, p.gs, label, p.min_scale, p.max_scale, scale, true);
  if (!(fit <= parameters.max_partial_geodesic_error))
    return false;
  computeSides (scan.graph, body);
  const double tf = templateSideSign (p.template_body.foot_side);
  const SideDecision sides = decideSides (label, [&] (const std::array<int, kNumExtremities>& variant_label, int variant) {
    if (variant & 1)
      return -std::numeric_limits<double>::infinity ();  // the hands swapped are the same labelling
    double s;
    const double geo = subsetMismatch (p.gt, p.gs, variant_label, p.min_scale, p.max_scale, s, true);
    return ((variant & 2) ? -tf : tf) * body.foot_side - (geo - fit) / kSideGeodesicWeight;
  });
  if (sides.confidence < parameters.min_partial_side_confidence)
    return false;
  result = LabelledExtremities ();
  scan_body = LabelledBody ();
  fillLabelled (scan, p.toCandidates (label), scan_body);
  refineHead (scan.graph, scan_body, &p.template_body);
  fillEmbedding (scan, scan_body);
  computeSides (scan.graph, scan_body);
  scan_body.eccentricity = scan.eccentricity;
  result.geodesic_error = subsetMismatch (p.gt, p.gs, label, p.min_scale, p.max_scale, scale, true);
  result.scale = scale;
  result.shortfall = extremityShortfalls (p.gt, p.gs, four.pick, p.min_scale, p.max_scale);
  const double hand_shortfall = std::isnan (result.shortfall[kLH]) ? result.shortfall[kRH] : result.shortfall[kLH];
  result.shortfall[kLH] = result.shortfall[kRH] = hand_shortfall;
  result.side_confidence = sides.confidence;
  result.side_gap = sides.gap;
  result.confidence =
      labellingConfidence (result.geodesic_error, four.best, four.second, parameters.max_partial_geodesic_error, sides.confidence);
  fillExtremityResults (p, scan_body, scale, result);
  result.message = handsJoinedMessage (result.geodesic_error, separation, sides.confidence);
  result.hands_joined = true;
  result.complete = true;
  result.accepted = true;
  return true;
}

/** The head and both feet (both hands missing), under their gates (fit of the head-foot distances,
  * a head's tip area, margin over another head or pair of feet). \return true when accepted. */
bool
labelHeadAndFeet (const LabellingProblem& p, const SubsetFit& feet, const std::vector<double>& area, double head_like,
                  LabelledBody& scan_body, LabelledExtremities& result, std::string& reason, UndecidedPartial& undecided)
{
  const ExtremaParameters& parameters = p.parameters;
  if (!(feet.best <= parameters.max_two_missing_geodesic_error)) {
    reason = looseFitReason ("the head and feet", feet.best, parameters.max_two_missing_geodesic_error,
                             "max_two_missing_geodesic_error");
    return false;
  }
  // A hand or a neck stump has two near-equal distances to the feet as well.
  if (!headAreaPlausible (feet.pick, area, head_like)) {
    reason = headAreaReason (area.empty () ? 0.0 : area[static_cast<std::size_t> (feet.pick[kH])], head_like);
    return false;
  }
  if (feet.second - feet.best < parameters.min_two_missing_margin) {
    reason = closeRivalReason ("another head or pair of feet", feet.second, feet.best);
    return false;
  }
  SubsetFit as_subset = feet;
  as_subset.best = subsetMismatch (p.gt, p.gs, feet.pick, p.min_scale, p.max_scale, as_subset.scale);
  as_subset.second = as_subset.best + (feet.second - feet.best);  // the margin, on the subset measure
  LabelledExtremities three_result;
  LabelledBody three_body;
  labelPartial (p, as_subset, "only three extremities fit", parameters.max_two_missing_geodesic_error, three_body,
                three_result);
  if (three_result.accepted || three_result.side_undecided) {
    // The gate's measure and margin, not the three pairs' plain mismatch (the feet's distance is
    // contact-shortened), and the scale of the head-foot distances.
    three_result.geodesic_error = feet.best;
    three_result.scale = feet.scale;
    three_result.confidence =
        std::sqrt (std::max (0.0, 1.0 - feet.best / parameters.max_two_missing_geodesic_error) *
                   std::min (1.0, (feet.second - feet.best) / std::max (feet.best, 0.02)) * three_result.side_confidence);
    if (three_result.accepted) {
      three_result.message =
          headAndFeetAcceptedMessage (p.m, feet.best, p.gs (feet.pick[kLF], feet.pick[kRF]) / (feet.scale * p.gt (kLF, kRF)),
                                      feet.second);
      result = three_result;
      scan_body = three_body;
      return true;
    }
    // Only the feet's side is undecided (a side view): kept for a caller that poses both feet
    // variants (getSideHypotheses; doc/left_right_hypotheses.md).
    undecided = {true, three_result, three_body};
  }
  reason = three_result.message;
  return false;
}

/** No five accepted: four with one missing, else (at most four strong candidates and no four fit)
  * the head and feet, else a refusal naming what was found and why each case was not accepted. */
void
labelWithMissing (const LabellingProblem& p, const FiveFit& five, LabelledBody& scan_body, LabelledExtremities& result)
{
  const ExtremaParameters& parameters = p.parameters;
  const LabelledBody& template_body = p.template_body;
  // Tip areas at the size-ratio scale (the fit's own scale is not known before the fit).
  const double length_estimate =
      std::min (p.max_scale, std::max (p.min_scale, p.size_ratio)) * headFootLength (template_body);
  const std::vector<double> area = candidateTipAreas (p.scan, p.usable, length_estimate);
  const double head_like =
      std::sqrt (template_body.tip_area[kH] * 0.5 * (template_body.tip_area[kLH] + template_body.tip_area[kRH]));
  const int excluded = five.stump >= 0 ? five.label[static_cast<std::size_t> (five.stump)] : -1;
  const SubsetFit four = fitSubsets (p.gt, p.gs, 4, p.min_scale, p.max_scale, area, 0.0, excluded);
  const bool four_fits = four.best <= parameters.max_geodesic_error;
  RefusalReport report;
  UndecidedPartial undecided;
  if (four_fits && parameters.allow_one_missing &&
      labelFour (p, five, four, scan_body, result, report.partial_reason, undecided))
    return;
  // A lone hand whose side alone is undecided may be both hands, joined.
  if (undecided.set && undecided.result.missing.size () == 1 && parameters.allow_joined_hands &&
      labelJoinedHands (p, four, scan_body, result))
    return;
  // Three fit clutter too easily: only with three or four strong candidates and no four fitting.
  const bool few = !four_fits && (p.m == 3 || p.m == 4);
  const SubsetFit three = few ? fitSubsets (p.gt, p.gs, 3, p.min_scale, p.max_scale, area, head_like, excluded) : SubsetFit ();
  const bool three_fits = three.best <= parameters.max_geodesic_error;
  SubsetFit feet;
  bool feet_found = false;  // reported as found even when a later gate refuses it
  if (few) {
    feet = fitHeadAndFeet (p.gt, p.gs, p.min_scale, p.max_scale);
    feet_found = feet.best <= parameters.max_two_missing_geodesic_error &&
                 feet.second - feet.best >= parameters.min_two_missing_margin && headAreaPlausible (feet.pick, area, head_like);
    if (!parameters.allow_two_missing && feet_found)
      report.three_reason = "allow_two_missing is off";
    if (parameters.allow_two_missing &&
        labelHeadAndFeet (p, feet, area, head_like, scan_body, result, report.three_reason, undecided))
      return;
  }

  report.strong_candidates = p.m;
  report.five_error = five.best;
  report.max_error = parameters.max_geodesic_error;
  report.stump = five.stump;
  report.stump_shortfall = five.stump_shortfall;
  report.max_truncation = parameters.max_truncation;
  report.found = four_fits ? four.pick : feet_found ? feet.pick : three.pick;
  report.found_error = four_fits ? four.best : feet_found ? feet.best : three.best;
  for (int e = 0; e < kNumExtremities; ++e) {
    if ((four_fits || three_fits || feet_found) && report.found[static_cast<std::size_t> (e)] >= 0)
      report.present.push_back (static_cast<Extremity> (e));
    else
      report.missing.push_back (static_cast<Extremity> (e));
  }
  result = LabelledExtremities ();
  result.geodesic_error = five.best;
  result.missing = report.missing;
  if (undecided.set) {
    result = undecided.result;
    scan_body = undecided.body;
  }
  result.message = refusalMessage (report);
}

} // namespace

void
labelScanExtremities (const LabelledBody& template_body, const BodyAnalysis& scan, const ExtremaParameters& parameters,
                      LabelledBody& scan_body, LabelledExtremities& result)
{
  result = LabelledExtremities ();
  scan_body = LabelledBody ();
  LabellingProblem problem (template_body, scan, parameters);
  setUpProblem (problem);
  const FiveFit five = fitFive (problem);
  if (five.best <= parameters.max_geodesic_error && five.stump < 0)
    labelFive (problem, five, scan_body, result);
  else
    labelWithMissing (problem, five, scan_body, result);
}

} // namespace registration
} // namespace autopose

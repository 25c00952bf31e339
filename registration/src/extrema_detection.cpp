#include <autopose/registration/extrema_detection.h>
#include "extrema_labelling_detail.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <unordered_map>

namespace autopose {
namespace registration {

using namespace detail;

namespace {

int
argMax (const std::vector<double>& v)
{
  int best = -1;
  for (std::size_t i = 0; i < v.size (); ++i)
    if (std::isfinite (v[i]) && (best < 0 || v[i] > v[static_cast<std::size_t> (best)]))
      best = static_cast<int> (i);
  return best;
}


/** Toe vector of one foot: tip minus mid-foot, with its component along the shin removed (so it
  * points forward). Its direction is taken from the centroid of the toe cap (nodes within
  * kToeCapFraction x head-foot of the tip) rather than from the tip node alone, its length from the
  * tip (the reliability of the side vote scales with it): the single tip node of a noisy or
  * one-sided foot wanders sideways, the cap's centroid much less. False when a ring of the foot is
  * not found (e.g. a foot cut by the view). */
bool
toeVector (const BodyGraph& graph, const Eigen::Vector3d& tip, const std::vector<double>& distance, double length,
           double band, Eigen::Vector3d& toe)
{
  // 4 % of head-foot (7 cm on a 1.7 m body): the front third of the foot, short of the mid-foot ring.
  constexpr double kToeCapFraction = 0.04;
  const Eigen::Vector3d mid = ringCentroid (graph, distance, 0.07 * length, band);
  const Eigen::Vector3d ankle = ringCentroid (graph, distance, 0.13 * length, band);
  const Eigen::Vector3d shin = ringCentroid (graph, distance, 0.24 * length, band);
  if (!mid.allFinite () || !ankle.allFinite () || !shin.allFinite ())
    return false;
  Eigen::Vector3d axis = ankle - shin;
  toe = tip - mid;
  Eigen::Vector3d cap = Eigen::Vector3d::Zero ();
  int count = 0;
  for (int v = 0; v < graph.size (); ++v)
    if (distance[static_cast<std::size_t> (v)] < kToeCapFraction * length) {
      cap += graph.nodes.row (v).transpose ();
      ++count;
    }
  if (count > 0 && (cap / count - mid).norm () > 0.0)
    toe = (cap / count - mid).normalized () * toe.norm ();
  if (axis.norm () > 0.0) {
    axis.normalize ();
    toe -= toe.dot (axis) * axis;
  }
  return true;
}

/** As ringCentroid, over the nodes nearer this tip than the other one (other: the distance field
  * of the paired limb's tip): the cross-section of this limb alone where the pair touch. */
Eigen::Vector3d
ownRingCentroid (const BodyGraph& graph, const std::vector<double>& distance, const std::vector<double>& other,
                 double a, double band)
{
  Eigen::Vector3d sum = Eigen::Vector3d::Zero ();
  int count = 0;
  for (int v = 0; v < graph.size (); ++v) {
    const std::size_t i = static_cast<std::size_t> (v);
    if (std::abs (distance[i] - a) < band && !(other[i] < distance[i])) {
      sum += graph.nodes.row (v).transpose ();
      ++count;
    }
  }
  return count > 0 ? Eigen::Vector3d (sum / count)
                   : Eigen::Vector3d::Constant (std::numeric_limits<double>::quiet_NaN ());
}

} // namespace

namespace detail {

/** Centroid of the nodes whose distance from a tip lies within band of a: the cross-section of
  * a limb at that geodesic distance, i.e. a point on the limb's axis. */
Eigen::Vector3d
ringCentroid (const BodyGraph& graph, const std::vector<double>& distance, double a, double band)
{
  Eigen::Vector3d sum = Eigen::Vector3d::Zero ();
  int count = 0;
  for (int v = 0; v < graph.size (); ++v)
    if (std::abs (distance[static_cast<std::size_t> (v)] - a) < band) {
      sum += graph.nodes.row (v).transpose ();
      ++count;
    }
  if (count == 0)
    return Eigen::Vector3d::Constant (std::numeric_limits<double>::quiet_NaN ());
  return sum / count;
}

double
geodesicBetween (const std::vector<double>& from_a, const std::vector<double>& from_b, int a, int b)
{
  return 0.5 * (from_a[static_cast<std::size_t> (b)] + from_b[static_cast<std::size_t> (a)]);
}

/** Head-foot geodesic distance of a complete labelled body (mean of the two feet). */
double
headFootLength (const LabelledBody& body)
{
  return 0.5 * (body.geodesic (kH, kLF) + body.geodesic (kH, kRF));
}

} // namespace detail

namespace {


void
analyseBodyOnce (const Eigen::MatrixX3d& points, const Eigen::MatrixXd* embedding, const ExtremaParameters& parameters,
                 const AnalysisStop& stop, BodyAnalysis& body);

int
strongCandidates (const BodyAnalysis& body, double min_strength)
{
  int strong = 0;
  for (double st : body.strength)
    strong += st >= min_strength;
  return strong;
}

} // namespace

void
analyseBody (const Eigen::MatrixX3d& points, const Eigen::MatrixXd* embedding, const ExtremaParameters& parameters,
             BodyAnalysis& body)
{
  analyseBody (points, embedding, parameters, AnalysisStop (), body);
}

void
analyseBody (const Eigen::MatrixX3d& points, const Eigen::MatrixXd* embedding, const ExtremaParameters& parameters,
             const AnalysisStop& stop, BodyAnalysis& body)
{
  analyseBodyOnce (points, embedding, parameters, stop, body);
  if (stop.min_strong_peaks > 0 && body.candidates.empty ())
    return;  // stopped (or no body): nothing to refine
  // Fewer than four strong candidates (so not even a partial labelling is possible): an extremity
  // may touch the body closer than the voxel, so hand and body share nodes and the hand's peak
  // merges; the voxel grows with noise (the node count is fixed and a noisy shell fills more
  // voxels). One finer graph resolves such a contact; it is kept only when it has more strong
  // candidates, and the labelling's gates judge it as any other. Not with four: those can be
  // labelled partially on this graph.
  if (!(parameters.refine_factor > 1.0) || body.graph.size () < 10)
    return;
  const int strong = strongCandidates (body, parameters.min_labelled_strength);
  if (strong >= kNumExtremities - 1)
    return;
  auto finer = std::make_shared<BodyAnalysis> ();
  analyseBodyOnce (points, embedding, finerGraphParameters (parameters), AnalysisStop (), *finer);
  if (finer->graph.size () >= 10 && finer->eccentricity > 0.0 && strongCandidates (*finer, parameters.min_labelled_strength) > strong)
  {
    body = std::move (*finer);
    body.refined = true;
  }
  else
    body.unused_finer = finer;  // the matcher's retry would build the same
}

ExtremaParameters
finerGraphParameters (const ExtremaParameters& parameters)
{
  ExtremaParameters fine = parameters;
  fine.graph.target_nodes = static_cast<int> (std::lround (parameters.refine_factor * parameters.graph.target_nodes));
  fine.refine_factor = 1.0;
  return fine;
}

namespace {

void
analyseBodyOnce (const Eigen::MatrixX3d& points, const Eigen::MatrixXd* embedding, const ExtremaParameters& parameters,
                 const AnalysisStop& stop, BodyAnalysis& body)
{
  body = BodyAnalysis ();
  if (stop.graph)
    body.graph = *stop.graph;
  else
    buildBodyGraph (points, parameters.graph, body.graph);
  if (parameters.graph.cut_contacts)
    cutContactEdges (points, body.graph, parameters.graph.contact_gap);
  const BodyGraph& g = body.graph;
  const int n = g.size ();
  if (n < 10)
    return;

  // Centre: geodesic farthest-point sweeps give four tips; the centre minimises the distance to
  // the farthest of them (the graph centre of a body lies in the torso).
  std::vector<double> d;
  geodesicDistances (g, 0, d);
  int tip = argMax (d);
  std::vector<double> max_to_tips (static_cast<std::size_t> (n), 0.0);
  std::vector<double> min_to_tips (static_cast<std::size_t> (n), std::numeric_limits<double>::infinity ());
  for (int sweep = 0; sweep < 4 && tip >= 0; ++sweep) {
    geodesicDistances (g, tip, d);
    for (int v = 0; v < n; ++v) {
      max_to_tips[static_cast<std::size_t> (v)] = std::max (max_to_tips[static_cast<std::size_t> (v)], d[static_cast<std::size_t> (v)]);
      min_to_tips[static_cast<std::size_t> (v)] = std::min (min_to_tips[static_cast<std::size_t> (v)], d[static_cast<std::size_t> (v)]);
    }
    tip = argMax (min_to_tips);
  }
  body.centre = static_cast<int> (std::min_element (max_to_tips.begin (), max_to_tips.end ()) - max_to_tips.begin ());
  std::vector<double> from_centre;
  geodesicDistances (g, body.centre, from_centre);
  body.eccentricity = from_centre[static_cast<std::size_t> (argMax (from_centre))];
  if (!(body.eccentricity > 0.0))
    return;

  const double merge = parameters.merge_radius * body.eccentricity;
  auto covered = [&] (int node) {
    for (const auto& field : body.distance)
      if (field[static_cast<std::size_t> (node)] < merge)
        return true;  // a stronger candidate already covers this extremity
    return false;
  };
  // Peaks in order become candidates unless a stronger candidate covers them, up to
  // max_candidates. With ExtremaParameters::threads > 1 their distance fields are computed in
  // parallel batches of one peak per thread; which peaks are kept is decided in order afterwards,
  // exactly as one at a time (a peak covered by a batch-mate wastes its field).
  const int threads = std::max (1, parameters.threads);
  const int batch_size = threads;
  std::vector<std::vector<double>> fields;
  std::vector<std::size_t> batch;
  // strength: persistence / eccentricity, or for embedding-norm peaks 0.5 x persistence / max norm.
  double max_norm = 0.0;
  auto strength_of = [&] (double persistence, bool embedded) {
    return embedded ? 0.5 * persistence / max_norm : persistence / body.eccentricity;
  };
  auto add_peaks = [&] (const std::vector<std::pair<int, double>>& peaks, bool embedded) {
    std::size_t next = 0;
    while (next < peaks.size () && static_cast<int> (body.candidates.size ()) < parameters.max_candidates) {
      const int room = parameters.max_candidates - static_cast<int> (body.candidates.size ());
      batch.clear ();
      for (; next < peaks.size () && static_cast<int> (batch.size ()) < std::min (room, batch_size); ++next) {
        // Peaks come by decreasing persistence: past the labelling strength nothing more is needed.
        if (stop.strong_only && strength_of (peaks[next].second, embedded) < parameters.min_labelled_strength) {
          next = peaks.size ();
          break;
        }
        if (!covered (peaks[next].first))
          batch.push_back (next);
      }
      fields.resize (batch.size ());
      const int count = static_cast<int> (batch.size ());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (count > 1)
      for (int b = 0; b < count; ++b)
        geodesicDistances (g, peaks[batch[static_cast<std::size_t> (b)]].first, fields[static_cast<std::size_t> (b)]);
      for (int b = 0; b < count; ++b) {
        const auto& p = peaks[batch[static_cast<std::size_t> (b)]];
        if (static_cast<int> (body.candidates.size ()) >= parameters.max_candidates)
          break;
        if (covered (p.first))
          continue;
        body.candidates.push_back (p.first);
        body.strength.push_back (strength_of (p.second, embedded));
        body.from_embedding.push_back (embedded ? 1 : 0);
        body.distance.push_back (std::move (fields[static_cast<std::size_t> (b)]));
      }
    }
  };

  const auto peaks = persistentPeaks (g, from_centre, parameters.min_persistence * body.eccentricity);
  const bool have_embedding = embedding && embedding->cols () >= 3 && embedding->rows () == points.rows ();
  if (stop.min_strong_peaks > 0 && !have_embedding) {
    // Peaks are sorted by persistence: count those of labelling strength.
    int strong = 0;
    for (const auto& p : peaks)
      strong += p.second / body.eccentricity >= parameters.min_labelled_strength;
    if (strong < stop.min_strong_peaks)
      return;
  }
  add_peaks (peaks, false);

  if (have_embedding) {
    body.node_embedding = averageOverNodes (g, embedding->leftCols (3));
    std::vector<double> norm (static_cast<std::size_t> (n));
    for (int v = 0; v < n; ++v) {
      norm[static_cast<std::size_t> (v)] = body.node_embedding.row (v).norm ();  // NaN stays NaN
      if (std::isfinite (norm[static_cast<std::size_t> (v)]))
        max_norm = std::max (max_norm, norm[static_cast<std::size_t> (v)]);
    }
    // Embedding-norm peaks (paper §2.2) only fill in when fewer than five strong geodesic peaks
    // exist: an extra norm peak (an elbow or knee of a crouch) can be labelled as a hand.
    int strong = 0;
    for (double st : body.strength)
      strong += st >= parameters.min_labelled_strength;
    if (max_norm > 0.0 && strong < kNumExtremities) {
      const auto epeaks = persistentPeaks (g, norm, parameters.min_embedding_persistence * max_norm);
      // Embedding peaks rank after every geodesic one of the same strength.
      add_peaks (epeaks, true);
    }
  }
}

} // namespace

double
headToFeetLength (const LabelledBody& body)
{
  const std::vector<double>& head = body.distance[kH];
  if (body.node[kH] < 0 || head.empty ())
    return 0.0;
  double length = 0.0;
  int feet = 0;
  for (int f : {kLF, kRF})
    if (body.node[static_cast<std::size_t> (f)] >= 0) {
      length += head[static_cast<std::size_t> (body.node[static_cast<std::size_t> (f)])];
      ++feet;
    }
  return feet > 0 ? length / feet : 0.0;
}

void
sideEvidence (const BodyGraph& graph, const std::array<int, kNumExtremities>& node,
              const std::array<const std::vector<double>*, kNumExtremities>& distance, double& hand_side,
              double& foot_side, Eigen::Vector3d& up, Eigen::Vector3d& forward)
{
  hand_side = foot_side = 0.0;
  const std::vector<double>& head = *distance[kH];
  const double length = 0.5 * (head[static_cast<std::size_t> (node[kLF])] + head[static_cast<std::size_t> (node[kRF])]);
  const double band = std::max (1.5 * graph.voxel_size, 0.02 * length);
  auto position = [&graph] (int v) -> Eigen::Vector3d { return graph.nodes.row (v).transpose (); };

  // Upper thighs and upper arms: the limbs' axes near the trunk, each ring kept to its own limb
  // (nodes nearer its tip than the other tip's): thighs that touch join the two legs in the graph,
  // and a ring taken across both lies on the midline, its side a matter of noise.
  const Eigen::Vector3d hip_a = ownRingCentroid (graph, *distance[kLF], *distance[kRF], 0.42 * length, band);
  const Eigen::Vector3d hip_b = ownRingCentroid (graph, *distance[kRF], *distance[kLF], 0.42 * length, band);
  const double arm_a = head[static_cast<std::size_t> (node[kLH])];
  const double arm_b = head[static_cast<std::size_t> (node[kRH])];
  const Eigen::Vector3d shoulder_a = ownRingCentroid (graph, *distance[kLH], *distance[kRH], 0.5 * arm_a, band);
  const Eigen::Vector3d shoulder_b = ownRingCentroid (graph, *distance[kRH], *distance[kLH], 0.5 * arm_b, band);
  up = position (node[kH]) - 0.5 * (hip_a + hip_b);
  if (!up.allFinite () || up.norm () == 0.0) {
    up.setZero ();
    forward.setZero ();
    return;
  }
  up.normalize ();

  // Toes point forward: tip minus mid-foot, perpendicular to the shin.
  forward.setZero ();
  for (int foot : {kLF, kRF}) {
    Eigen::Vector3d toe;
    if (toeVector (graph, position (node[foot]), *distance[foot], length, band, toe))
      forward += toe;
  }
  forward -= forward.dot (up) * up;
  const double reliability = std::min (1.0, forward.norm () / (0.08 * length));
  if (forward.norm () == 0.0)
    return;
  forward.normalize ();

  auto triple = [&] (const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const Eigen::Vector3d lateral = a - b;
    if (!lateral.allFinite () || lateral.norm () == 0.0)
      return 0.0;
    return lateral.cross (up).dot (forward) / lateral.norm ();
  };
  hand_side = reliability * triple (shoulder_a, shoulder_b);
  foot_side = reliability * triple (hip_a, hip_b);
}

namespace detail {

void
fillLabelled (const BodyAnalysis& body, const std::array<int, kNumExtremities>& candidate_of_label, LabelledBody& out)
{
  for (int e = 0; e < kNumExtremities; ++e) {
    const int c = candidate_of_label[static_cast<std::size_t> (e)];
    // -1: the extremity is missing (a partial labelling); it keeps no node and no field.
    out.node[static_cast<std::size_t> (e)] = c >= 0 ? body.candidates[static_cast<std::size_t> (c)] : -1;
    if (c >= 0)
      out.distance[static_cast<std::size_t> (e)] = body.distance[static_cast<std::size_t> (c)];
    else
      out.distance[static_cast<std::size_t> (e)].clear ();
  }
  for (int i = 0; i < kNumExtremities; ++i)
    for (int j = 0; j < kNumExtremities; ++j)
      out.geodesic (i, j) = i == j || out.node[static_cast<std::size_t> (i)] < 0 || out.node[static_cast<std::size_t> (j)] < 0
                                ? 0.0
                                : geodesicBetween (out.distance[static_cast<std::size_t> (i)], out.distance[static_cast<std::size_t> (j)],
                                                   out.node[static_cast<std::size_t> (i)], out.node[static_cast<std::size_t> (j)]);
}

} // namespace detail

namespace {

/** Side evidence of a partial labelling (one extremity missing: node -1). A pair with both limbs
  * is voted as in sideEvidence; a single limb is voted against the body's midline: its upper arm
  * (thigh) minus a midline point, perpendicular to up, along left = up x forward. Midline points:
  * the mid-hips for a single hand; for a single foot the centroid of the torso (the nodes off the
  * labelled limbs; the unlabelled leg stays in it and pulls it towards the missing side, i.e. away
  * from the tested foot). Up: head - mid-hips (hand missing), head - torso (foot missing),
  * torso - mid-hips (head missing: the head cap is part of the torso set). Lengths that need the
  * missing head come from the template's geodesic matrix times the scale. */
void
partialSideEvidence (const BodyGraph& graph, const LabelledBody& b, const LabelledBody& template_body, double scale,
                     double& hand_side, double& foot_side, Eigen::Vector3d& up, Eigen::Vector3d& forward)
{
  hand_side = foot_side = 0.0;
  up.setZero ();
  forward.setZero ();
  auto present = [&b] (int e) { return b.node[static_cast<std::size_t> (e)] >= 0; };
  auto field = [&b] (int e) -> const std::vector<double>& { return b.distance[static_cast<std::size_t> (e)]; };
  auto position = [&graph] (int v) -> Eigen::Vector3d { return graph.nodes.row (v).transpose (); };
  auto head_to = [&] (int e) {
    return present (kH) ? field (kH)[static_cast<std::size_t> (b.node[static_cast<std::size_t> (e)])]
                        : scale * template_body.geodesic (kH, e);
  };
  double length = 0.0;
  int feet = 0;
  for (int f : {kLF, kRF})
    if (present (f)) {
      length += head_to (f);
      ++feet;
    }
  if (feet == 0 || !(length > 0.0))
    return;
  length /= feet;
  const double band = std::max (1.5 * graph.voxel_size, 0.02 * length);
  const Eigen::Vector3d nan = Eigen::Vector3d::Constant (std::numeric_limits<double>::quiet_NaN ());
  std::array<Eigen::Vector3d, kNumExtremities> root;  // upper arm / upper thigh per limb
  root.fill (nan);
  for (int f : {kLF, kRF})
    if (present (f))
      root[static_cast<std::size_t> (f)] = ringCentroid (graph, field (f), 0.42 * length, band);
  for (int h : {kLH, kRH})
    if (present (h))
      root[static_cast<std::size_t> (h)] = ringCentroid (graph, field (h), 0.5 * head_to (h), band);
  Eigen::Vector3d torso = Eigen::Vector3d::Zero ();
  int count = 0;
  for (int v = 0; v < graph.size (); ++v) {
    bool limb = false;
    for (int h : {kLH, kRH})
      limb = limb || (present (h) && field (h)[static_cast<std::size_t> (v)] < 0.6 * head_to (h));
    for (int f : {kLF, kRF})
      limb = limb || (present (f) && field (f)[static_cast<std::size_t> (v)] < 0.45 * length);
    if (!limb) {
      torso += position (v);
      ++count;
    }
  }
  if (count == 0)
    return;
  torso /= count;
  const Eigen::Vector3d hips = 0.5 * (root[kLF] + root[kRF]);  // NaN when a foot is missing
  if (!present (kH))
    up = torso - hips;
  else if (!present (kLF) || !present (kRF))
    up = position (b.node[kH]) - torso;
  else
    up = position (b.node[kH]) - hips;
  if (!up.allFinite () || up.norm () == 0.0) {
    up.setZero ();
    return;
  }
  up.normalize ();
  for (int f : {kLF, kRF}) {
    if (!present (f))
      continue;
    Eigen::Vector3d toe;
    if (toeVector (graph, position (b.node[static_cast<std::size_t> (f)]), field (f), length, band, toe))
      forward += toe;
  }
  forward -= forward.dot (up) * up;
  // The toe vector of one foot is half of two: the same reliability per foot.
  const double reliability = std::min (1.0, forward.norm () / (0.04 * feet * length));
  if (forward.norm () == 0.0)
    return;
  forward.normalize ();
  const Eigen::Vector3d left = up.cross (forward);
  auto pair_vote = [&] (const Eigen::Vector3d& a, const Eigen::Vector3d& c) {
    const Eigen::Vector3d lateral = a - c;
    if (!lateral.allFinite () || lateral.norm () == 0.0)
      return 0.0;
    return lateral.dot (left) / lateral.norm ();
  };
  auto midline_vote = [&] (const Eigen::Vector3d& p, const Eigen::Vector3d& origin) {
    Eigen::Vector3d v = p - origin;
    v -= v.dot (up) * up;
    if (!v.allFinite () || v.norm () == 0.0)
      return 0.0;
    return v.dot (left) / v.norm ();
  };
  if (present (kLH) && present (kRH))
    hand_side = pair_vote (root[kLH], root[kRH]);
  else if (present (kLH))
    hand_side = midline_vote (root[kLH], hips);
  else if (present (kRH))
    hand_side = -midline_vote (root[kRH], hips);
  if (present (kLF) && present (kRF))
    foot_side = pair_vote (root[kLF], root[kRF]);
  else if (present (kLF))
    foot_side = midline_vote (root[kLF], torso);
  else if (present (kRF))
    foot_side = -midline_vote (root[kRF], torso);
  hand_side *= reliability;
  foot_side *= reliability;
}

} // namespace

namespace detail {

/** Side evidence and tip areas. With an extremity missing (node -1) the partial evidence is used;
  * template_body and scale then supply the lengths the missing head would give. */
void
computeSides (const BodyGraph& graph, LabelledBody& out, const LabelledBody* template_body, double scale)
{
  const bool partial = std::find (out.node.begin (), out.node.end (), -1) != out.node.end ();
  double length = 0.0;
  if (partial) {
    if (!template_body)
      return;
    partialSideEvidence (graph, out, *template_body, scale, out.hand_side, out.foot_side, out.up, out.forward);
    length = scale * headFootLength (*template_body);
  }
  else {
    std::array<const std::vector<double>*, kNumExtremities> fields;
    for (int e = 0; e < kNumExtremities; ++e)
      fields[static_cast<std::size_t> (e)] = &out.distance[static_cast<std::size_t> (e)];
    sideEvidence (graph, out.node, fields, out.hand_side, out.foot_side, out.up, out.forward);
    const std::vector<double>& head = out.distance[kH];
    length = 0.5 * (head[static_cast<std::size_t> (out.node[kLF])] + head[static_cast<std::size_t> (out.node[kRF])]);
  }
  const double radius = kTipRadiusFraction * length;
  for (int e = 0; e < kNumExtremities; ++e) {
    if (out.node[static_cast<std::size_t> (e)] < 0) {
      out.tip_area[static_cast<std::size_t> (e)] = 0.0;
      continue;
    }
    int count = 0;
    for (double d : out.distance[static_cast<std::size_t> (e)])
      count += d < radius;
    out.tip_area[static_cast<std::size_t> (e)] =
        radius > 0.0 ? count * graph.voxel_size * graph.voxel_size / (radius * radius) : 0.0;
  }
}

void
fillEmbedding (const BodyAnalysis& body, LabelledBody& out)
{
  if (body.node_embedding.rows () != body.graph.size () || body.node_embedding.cols () < 3)
    return;
  for (int e = 0; e < kNumExtremities; ++e)
    if (out.node[static_cast<std::size_t> (e)] >= 0)
      out.embedding.row (e) = body.node_embedding.row (out.node[static_cast<std::size_t> (e)]).leftCols (3);
}

} // namespace detail

namespace {

/** Head's own up axis: from the neck (the cross-section kNeckFraction x head-foot geodesic distance
  * below the crown) to the centroid of the head cap (nodes within kHeadCentreFraction). It turns
  * with the head; mid-hips to head does not, and a neck and head tilted by up to 30 degrees each
  * (as the simulated poses do) would move the crown picked along the body axis by 2-4 % of height. */
bool
headOwnAxis (const BodyGraph& graph, const std::vector<double>& from_crown, double length, double band,
             Eigen::Vector3d& axis)
{
  constexpr double kNeckFraction = 0.13;
  constexpr double kHeadCentreFraction = 0.08;
  const Eigen::Vector3d neck = ringCentroid (graph, from_crown, kNeckFraction * length, band);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero ();
  int count = 0;
  for (int v = 0; v < graph.size (); ++v)
    if (from_crown[static_cast<std::size_t> (v)] < kHeadCentreFraction * length) {
      centre += graph.nodes.row (v).transpose ();
      ++count;
    }
  if (!neck.allFinite () || count == 0)
    return false;
  axis = centre / count - neck;
  if (!(axis.norm () > 0.0))
    return false;
  axis.normalize ();
  return true;
}

/** Crown of a head cap (nodes with from_peak below cap) along axis: the centroid of the top slab
  * (within slab of the highest node), snapped to the nearest slab node. The dome is flat on top, so
  * the single highest node wanders with noise and small tilts of the axis; the slab's centroid
  * does not. slab = 0: the highest node. */
int
crownAlong (const BodyGraph& graph, const std::vector<double>& from_peak, double cap, const Eigen::Vector3d& axis,
            double slab, int fallback)
{
  double top = -std::numeric_limits<double>::infinity ();
  int highest = fallback;
  for (int v = 0; v < graph.size (); ++v)
    if (from_peak[static_cast<std::size_t> (v)] < cap) {
      const double h = graph.nodes.row (v).dot (axis.transpose ());
      if (h > top) {
        top = h;
        highest = v;
      }
    }
  if (!(slab > 0.0) || highest < 0)
    return highest;
  Eigen::Vector3d c = Eigen::Vector3d::Zero ();
  int count = 0;
  for (int v = 0; v < graph.size (); ++v)
    if (from_peak[static_cast<std::size_t> (v)] < cap && graph.nodes.row (v).dot (axis.transpose ()) > top - slab) {
      c += graph.nodes.row (v).transpose ();
      ++count;
    }
  c /= count;
  int best = highest;
  double nearest = std::numeric_limits<double>::infinity ();
  for (int v = 0; v < graph.size (); ++v)
    if (from_peak[static_cast<std::size_t> (v)] < cap && graph.nodes.row (v).dot (axis.transpose ()) > top - slab) {
      const double d = (graph.nodes.row (v).transpose () - c).squaredNorm ();
      if (d < nearest) {
        nearest = d;
        best = v;
      }
    }
  return best;
}

} // namespace

namespace detail {

/** Moves the head from the geodesic peak, which wanders over the round dome with the pose (5-7 %
  * of height), to the crown of the head cap (within kHeadCapFraction x head-foot distance of the
  * peak): the centroid of the top slab along a direction (crownAlong).
  * - Template (template_body nullptr, rest pose): along the body's up axis (mid-hips to head), and
  *   the rotation from the head's own axis to that direction is kept in head_tilt.
  * - Scan whose head is seen all round (head tip area at least kOwnAxisCoverage of the template's)
  *   with the body frame known: along its own head axis turned by the template's head_tilt, twice
  *   (the second time from the first crown). The crown then turns with a tilted head.
  * - Otherwise (one-sided views: the head centre of a half-seen cap is biased towards the camera):
  *   the highest node along the body's up axis.
  * Recomputes the head's distance field and geodesic row. */
void
refineHead (const BodyGraph& graph, LabelledBody& out, const LabelledBody* template_body)
{
  constexpr double kHeadCapFraction = 0.05;
  // A slab of 1.2 % of the head-foot length (2 cm, under a voxel): the flat top of the dome.
  constexpr double kSlabFraction = 0.012;
  // A head seen all round has about the template's tip area, one seen from one side about half.
  constexpr double kOwnAxisCoverage = 0.85;
  // A head's own axis more than 60 degrees from the body's up is not a tilt but a failed estimate
  // (self-occlusion): neck and head together tilt at most about 55 degrees in the simulator's
  // joint limits and about 50 in people.
  const double kMaxTiltCosine = std::cos (60.0 * EIGEN_PI / 180.0);
  if (out.node[kH] < 0)
    return;
  const std::vector<double>& head = out.distance[kH];
  // With a foot missing (partial labelling) the one foot gives the length and the hip.
  const double length = headToFeetLength (out);
  if (!(length > 0.0))
    return;
  const int feet = (out.node[kLF] >= 0) + (out.node[kRF] >= 0);
  const double band = std::max (1.5 * graph.voxel_size, 0.02 * length);
  const double cap = kHeadCapFraction * length;
  Eigen::Vector3d hips = Eigen::Vector3d::Zero ();
  for (int f : {kLF, kRF})
    if (out.node[static_cast<std::size_t> (f)] >= 0)
      hips += ringCentroid (graph, out.distance[static_cast<std::size_t> (f)], 0.42 * length, band) / feet;
  if (!hips.allFinite ())
    return;
  Eigen::Vector3d body_up = graph.nodes.row (out.node[kH]).transpose () - hips;
  if (body_up.norm () == 0.0)
    return;
  body_up.normalize ();
  // The body frame (up, forward, left) of computeSides, when it is there.
  Eigen::Matrix3d frame = Eigen::Matrix3d::Zero ();
  const bool have_frame = out.up.norm () > 0.5 && out.forward.norm () > 0.5;
  if (have_frame) {
    frame.col (0) = out.up.normalized ();
    frame.col (1) = out.forward.normalized ();
    frame.col (2) = frame.col (0).cross (frame.col (1)).normalized ();
  }

  int best = out.node[kH];
  if (!template_body) {
    best = crownAlong (graph, head, cap, body_up, kSlabFraction * length, best);
    out.head_tilt.setZero ();
    std::vector<double> from;
    geodesicDistances (graph, best, from);
    Eigen::Vector3d own;
    if (have_frame && headOwnAxis (graph, from, length, band, own)) {
      const Eigen::Vector3d k = own.cross (body_up);
      const double angle = std::atan2 (k.norm (), own.dot (body_up));
      if (k.norm () > 0.0)
        out.head_tilt = frame.transpose () * (k.normalized () * angle);
    }
  }
  else {
    bool all_round = false;
    if (have_frame) {
      const double radius = kTipRadiusFraction * length;
      int count = 0;
      for (double d : head)
        count += d < radius;
      const double area = radius > 0.0 ? count * graph.voxel_size * graph.voxel_size / (radius * radius) : 0.0;
      all_round = template_body->tip_area[kH] > 0.0 && area >= kOwnAxisCoverage * template_body->tip_area[kH];
    }
    bool moved = false;
    if (all_round) {
      const Eigen::Vector3d tilt = frame * template_body->head_tilt;
      std::vector<double> from = head;
      for (int iteration = 0; iteration < 2; ++iteration) {
        if (iteration > 0)
          geodesicDistances (graph, best, from);
        Eigen::Vector3d own;
        if (!headOwnAxis (graph, from, length, band, own))
          break;
        const Eigen::Vector3d direction = tilt.norm () > 0.0 ? Eigen::AngleAxisd (tilt.norm (), tilt.normalized ()) * own : own;
        if (direction.dot (body_up) < kMaxTiltCosine) {
          moved = false;
          break;
        }
        best = crownAlong (graph, from, cap, direction, kSlabFraction * length, best);
        moved = true;
      }
    }
    if (!moved)
      best = crownAlong (graph, head, cap, body_up, 0.0, out.node[kH]);
  }
  if (best == out.node[kH])
    return;
  out.node[kH] = best;
  geodesicDistances (graph, best, out.distance[kH]);
  for (int j = 0; j < kNumExtremities; ++j)
    if (j != kH && out.node[static_cast<std::size_t> (j)] >= 0)
      out.geodesic (kH, j) = out.geodesic (j, kH) =
          geodesicBetween (out.distance[kH], out.distance[static_cast<std::size_t> (j)], out.node[kH], out.node[static_cast<std::size_t> (j)]);
}

} // namespace detail

void
labelTemplateFromNodes (const BodyAnalysis& body, const std::array<int, kNumExtremities>& nodes, LabelledBody& out)
{
  out = LabelledBody ();
  out.node = nodes;
  out.eccentricity = body.eccentricity;
  for (int e = 0; e < kNumExtremities; ++e)
    geodesicDistances (body.graph, nodes[static_cast<std::size_t> (e)], out.distance[static_cast<std::size_t> (e)]);
  for (int i = 0; i < kNumExtremities; ++i)
    for (int j = 0; j < kNumExtremities; ++j)
      out.geodesic (i, j) = i == j ? 0.0
                                   : geodesicBetween (out.distance[static_cast<std::size_t> (i)], out.distance[static_cast<std::size_t> (j)],
                                                      nodes[static_cast<std::size_t> (i)], nodes[static_cast<std::size_t> (j)]);
  computeSides (body.graph, out);
}

bool
labelTemplateByRestPose (const BodyAnalysis& body, const ExtremaParameters& parameters, LabelledBody& out,
                         std::string& message)
{
  out = LabelledBody ();
  std::vector<int> geodesic_candidates;
  for (std::size_t c = 0; c < body.candidates.size (); ++c)
    if (!body.from_embedding[c])
      geodesic_candidates.push_back (static_cast<int> (c));
  if (geodesic_candidates.size () < 5) {
    std::ostringstream s;
    s << "the template shows " << geodesic_candidates.size ()
      << " geodesic extremities instead of 5 (a watertight template in a rest pose with the limbs apart is needed, "
         "or give the five extremity vertices)";
    message = s.str ();
    return false;
  }
  geodesic_candidates.resize (5);
  const Eigen::Vector3d up_axis = parameters.template_up.normalized ();
  std::sort (geodesic_candidates.begin (), geodesic_candidates.end (), [&] (int a, int b) {
    return body.graph.nodes.row (body.candidates[static_cast<std::size_t> (a)]).dot (up_axis.transpose ()) >
           body.graph.nodes.row (body.candidates[static_cast<std::size_t> (b)]).dot (up_axis.transpose ());
  });
  // Highest = head; then the two hands; the two lowest = feet.
  std::array<int, kNumExtremities> label{{geodesic_candidates[0], geodesic_candidates[1], geodesic_candidates[2],
                                           geodesic_candidates[3], geodesic_candidates[4]}};
  fillLabelled (body, label, out);
  computeSides (body.graph, out);
  if (out.hand_side < 0.0) {
    std::swap (label[kLH], label[kRH]);
  }
  if (out.foot_side < 0.0) {
    std::swap (label[kLF], label[kRF]);
  }
  fillLabelled (body, label, out);
  out.eccentricity = body.eccentricity;
  refineHead (body.graph, out, nullptr);
  fillEmbedding (body, out);
  computeSides (body.graph, out);
  if (out.up.dot (up_axis) < 0.5) {
    std::ostringstream s;
    s << "the template's rest pose is not upright along the up axis (up . axis = " << out.up.dot (up_axis)
      << "; give the template's up axis, or the five extremity vertices)";
    message = s.str ();
    return false;
  }
  if (std::abs (out.hand_side) < kMinTemplateSideEvidence || std::abs (out.foot_side) < kMinTemplateSideEvidence) {
    // No toes pointing forward (feet cut at the ankles, a symmetric foot): the template's left and
    // right are a guess. Its side evidence and forward are dropped, so that every scan labelled
    // against it is side-undecided and its left/right variants are decided by the fit.
    out.hand_side = out.foot_side = 0.0;
    out.forward.setZero ();
    out.head_tilt.setZero ();
  }
  return true;
}

} // namespace registration
} // namespace autopose

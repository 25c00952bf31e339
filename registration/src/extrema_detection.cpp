#include <autopose/registration/extrema_detection.h>
#include <autopose/registration/extrema_embedding_fit.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <unordered_map>

namespace autopose {
namespace registration {

namespace {

constexpr int kH = static_cast<int> (Extremity::kHead);
constexpr int kLH = static_cast<int> (Extremity::kLeftHand);
constexpr int kRH = static_cast<int> (Extremity::kRightHand);
constexpr int kLF = static_cast<int> (Extremity::kLeftFoot);
constexpr int kRF = static_cast<int> (Extremity::kRightFoot);

int
argMax (const std::vector<double>& v)
{
  int best = -1;
  for (std::size_t i = 0; i < v.size (); ++i)
    if (std::isfinite (v[i]) && (best < 0 || v[i] > v[static_cast<std::size_t> (best)]))
      best = static_cast<int> (i);
  return best;
}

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

/** Toe vector of one foot: tip minus mid-foot, with its component along the shin removed (so it
  * points forward). Its direction is taken from the centroid of the toe cap (nodes within
  * kToeCapFraction x head-foot of the tip) rather than from the tip node alone, its length from the
  * tip (the reliability of the side vote scales with it): the single tip node of a noisy or
  * one-sided foot wanders sideways, the cap's centroid much less (measured, doc/correspondence.md
  * step 4). False when a ring of the foot is not found (e.g. a foot cut by the view). */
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

/** Relative mismatch of two 5 x 5 (or k x k) geodesic matrices, with the best scale in range. */
double
matrixMismatch (const Eigen::MatrixXd& templ, const Eigen::MatrixXd& scan, double min_scale, double max_scale,
                double& scale)
{
  double tt = 0.0, ts = 0.0, sum_t = 0.0;
  for (Eigen::Index i = 0; i < templ.rows (); ++i)
    for (Eigen::Index j = i + 1; j < templ.cols (); ++j) {
      tt += templ (i, j) * templ (i, j);
      ts += templ (i, j) * scan (i, j);
      sum_t += templ (i, j);
    }
  scale = tt > 0.0 ? ts / tt : 1.0;
  scale = std::min (max_scale, std::max (min_scale, scale));
  double err = 0.0;
  for (Eigen::Index i = 0; i < templ.rows (); ++i)
    for (Eigen::Index j = i + 1; j < templ.cols (); ++j)
      err += std::abs (scale * templ (i, j) - scan (i, j));
  return sum_t > 0.0 ? err / (scale * sum_t) : std::numeric_limits<double>::infinity ();
}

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
  // may touch the body (crossed arms) closer than the voxel, so hand and body share nodes and the
  // hand's peak merges. The voxel grows with noise (the node count is fixed and a noisy shell fills
  // more voxels: crossed arms at sigma 0 / 5 / 10 / 20 mm gave voxels of 2.0 / 2.4 / 2.8 / 3.3 cm),
  // which is what lost both hands at sigma 10 mm. One finer graph resolves such a contact; it is
  // kept only when it has more strong candidates, and the labelling's gates judge it as any other.
  // Not with four: those can be labelled partially on this graph, and the finer one was measured to
  // change such results (doc/correspondence.md step 13).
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
    body.unused_finer = finer;  // the matcher's retry would build the same (doc/correspondence.md step 14)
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
    // exist: with embeddings given, extra norm peaks (an elbow or knee of a crouch) were labelled
    // as a hand 7-9 % of height off in 2 of 14 preset scans, and no case needed them otherwise.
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

  // Upper thighs and upper arms: the limbs' axes near the trunk.
  const Eigen::Vector3d hip_a = ringCentroid (graph, *distance[kLF], 0.42 * length, band);
  const Eigen::Vector3d hip_b = ringCentroid (graph, *distance[kRF], 0.42 * length, band);
  const double arm_a = head[static_cast<std::size_t> (node[kLH])];
  const double arm_b = head[static_cast<std::size_t> (node[kRH])];
  const Eigen::Vector3d shoulder_a = ringCentroid (graph, *distance[kLH], 0.5 * arm_a, band);
  const Eigen::Vector3d shoulder_b = ringCentroid (graph, *distance[kRH], 0.5 * arm_b, band);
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

namespace {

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

/** Side evidence and tip areas. With an extremity missing (node -1) the partial evidence is used;
  * template_body and scale then supply the lengths the missing head would give. */
void
computeSides (const BodyGraph& graph, LabelledBody& out, const LabelledBody* template_body = nullptr, double scale = 1.0)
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

/** Head's own up axis: from the neck (the cross-section kNeckFraction x head-foot geodesic distance
  * below the crown) to the centroid of the head cap (nodes within kHeadCentreFraction). It turns
  * with the head; mid-hips to head does not (the simulated poses tilt the neck and head by up to
  * 30 degrees each, which moved the crown picked along the body axis by 2-4 % of height). */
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

/** Moves the head from the geodesic peak, which wanders over the round dome with the pose (5-7 %
  * of height), to the crown of the head cap (within kHeadCapFraction x head-foot distance of the
  * peak): the centroid of the top slab along a direction (crownAlong).
  * - Template (template_body nullptr, rest pose): along the body's up axis (mid-hips to head), and
  *   the rotation from the head's own axis to that direction is kept in head_tilt.
  * - Scan whose head is seen all round (head tip area at least kOwnAxisCoverage of the template's)
  *   with the body frame known: along its own head axis turned by the template's head_tilt, twice
  *   (the second time from the first crown). The crown then turns with a tilted head.
  * - Otherwise (one-sided views: the head centre of a half-seen cap is biased towards the camera):
  *   the highest node along the body's up axis, as before.
  * Recomputes the head's distance field and geodesic row. */
void
refineHead (const BodyGraph& graph, LabelledBody& out, const LabelledBody* template_body)
{
  constexpr double kHeadCapFraction = 0.05;
  // A slab of 1.2 % of the head-foot length (2 cm, under a voxel): the flat top of the dome.
  constexpr double kSlabFraction = 0.012;
  // Heads seen all round measure a tip area of 0.83-1.6 x the template's on the complete simulated
  // scans, one- and three-camera views 0.37-0.82 (doc/correspondence.md step 2).
  constexpr double kOwnAxisCoverage = 0.85;
  // A head's own axis more than 60 degrees from the body's up is not a tilt but a failed estimate
  // (self-occlusion): neck and head together tilt at most about 55 degrees in the simulator's
  // joint limits (neck 30 + head 20 forward, 15 + 15 sideways) and about 50 in people.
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

} // namespace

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
  if (out.up.dot (up_axis) < 0.5 || std::abs (out.hand_side) < 0.2 || std::abs (out.foot_side) < 0.2) {
    std::ostringstream s;
    s << "the template's rest pose does not fix left and right (up . axis = " << out.up.dot (up_axis)
      << ", hand side " << out.hand_side << ", foot side " << out.foot_side
      << "; an upright template with the toes pointing forward is needed, or give the five extremity vertices)";
    message = s.str ();
    return false;
  }
  return true;
}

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

/** Best labelling of k of the five extremities (the others missing) among the usable candidates. */
struct SubsetFit
{
  double best = std::numeric_limits<double>::infinity ();
  double second = std::numeric_limits<double>::infinity ();  ///< best of another structure
  std::array<int, kNumExtremities> pick{{-1, -1, -1, -1, -1}}; ///< usable index per label, -1 = missing
  double scale = 1.0;
};

/** Relative geodesic mismatch of a labelling of some extremities (usable index per label, -1 =
  * missing) over its present pairs, with the best scale in range; no allocation. */
double
subsetMismatch (const Eigen::MatrixXd& gt, const Eigen::MatrixXd& gs, const std::array<int, kNumExtremities>& pick,
                double min_scale, double max_scale, double& scale)
{
  double tt = 0.0, ts = 0.0, sum_t = 0.0;
  for (int i = 0; i < kNumExtremities; ++i)
    for (int j = i + 1; j < kNumExtremities; ++j) {
      const int a = pick[static_cast<std::size_t> (i)], b = pick[static_cast<std::size_t> (j)];
      if (a < 0 || b < 0)
        continue;
      tt += gt (i, j) * gt (i, j);
      ts += gt (i, j) * gs (a, b);
      sum_t += gt (i, j);
    }
  scale = tt > 0.0 ? ts / tt : 1.0;
  scale = std::min (max_scale, std::max (min_scale, scale));
  double err = 0.0;
  for (int i = 0; i < kNumExtremities; ++i)
    for (int j = i + 1; j < kNumExtremities; ++j) {
      const int a = pick[static_cast<std::size_t> (i)], b = pick[static_cast<std::size_t> (j)];
      if (a >= 0 && b >= 0)
        err += std::abs (scale * gt (i, j) - gs (a, b));
    }
  return sum_t > 0.0 ? err / (scale * sum_t) : std::numeric_limits<double>::infinity ();
}

/** Structure of a labelling: the head's candidate and the unordered candidates of the hands and
  * of the feet (left/right swaps, which the geodesic fit cannot tell apart, are one structure). */
long
structureKey (const std::array<int, kNumExtremities>& pick)
{
  auto code = [&pick] (int e) { return static_cast<long> (pick[static_cast<std::size_t> (e)] + 1); };
  const long h0 = std::min (code (kLH), code (kRH)), h1 = std::max (code (kLH), code (kRH));
  const long f0 = std::min (code (kLF), code (kRF)), f1 = std::max (code (kLF), code (kRF));
  return code (kH) | h0 << 8 | h1 << 16 | f0 << 24 | f1 << 32;
}

/** Surface around each candidate tip (nodes within kTipRadiusFraction x the template's head-foot
  * length times the size ratio, as LabelledBody::tip_area), per usable candidate. */
std::vector<double>
candidateTipAreas (const BodyAnalysis& scan, const std::vector<int>& usable, double length)
{
  std::vector<double> area (usable.size (), 0.0);
  const double radius = kTipRadiusFraction * length;
  if (!(radius > 0.0))
    return area;
  for (std::size_t i = 0; i < usable.size (); ++i) {
    int count = 0;
    for (double d : scan.distance[static_cast<std::size_t> (usable[i])])
      count += d < radius;
    area[i] = count * scan.graph.voxel_size * scan.graph.voxel_size / (radius * radius);
  }
  return area;
}

/** Head against hand by the surface around the tip (the geodesic fit of four or three cannot tell
  * them apart when a hand touches the body): the template's head has r = 1.7 times a hand's. With
  * both labelled, the head's area must exceed the hand's (right: ratio about r, swapped about
  * 1/r; the geometric mean is 1). A lone head or hand (three labelled, for the refusal message)
  * must be on its side of the geometric mean of the template's head and hand areas; so must a
  * foot of three labelled without the head (the head has more than twice a foot's area: 3.52 against
  * 1.51 / 1.72 on the default template; without this, the head and feet of crossed arms at sigma
  * 10 mm were reported as "two hands and a foot": a head at 3.85 labelled as a foot). */
bool
tipAreasPlausible (const std::array<int, kNumExtremities>& pick, const std::vector<double>& area, double head_like)
{
  if (area.empty ())
    return true;
  const int h = pick[kH];
  if (h < 0 && head_like > 0.0)
    for (int foot : {kLF, kRF}) {
      const int c = pick[static_cast<std::size_t> (foot)];
      if (c >= 0 && area[static_cast<std::size_t> (c)] >= head_like)
        return false;
    }
  for (int hand : {kLH, kRH}) {
    const int c = pick[static_cast<std::size_t> (hand)];
    if (c < 0)
      continue;
    if (h >= 0 && area[static_cast<std::size_t> (h)] < area[static_cast<std::size_t> (c)])
      return false;
    if (h < 0 && head_like > 0.0 && area[static_cast<std::size_t> (c)] >= head_like)
      return false;
  }
  if (h >= 0 && head_like > 0.0 && pick[kLH] < 0 && pick[kRH] < 0 && area[static_cast<std::size_t> (h)] < head_like)
    return false;
  return true;
}

/** Every labelling of k of the five extremities by distinct usable candidates (all subsets of k
  * labels, all injective maps) that tipAreasPlausible accepts (area empty: all): the best and the
  * best of another structure. head_like > 0 also checks a lone head or hand (see there). */
SubsetFit
fitSubsets (const Eigen::MatrixXd& gt, const Eigen::MatrixXd& gs, int k, double min_scale, double max_scale,
            const std::vector<double>& area = std::vector<double> (), double head_like = 0.0, int excluded = -1)
{
  SubsetFit fit;
  const int m = static_cast<int> (gs.rows ());
  if (m < k || k < 2)
    return fit;
  std::unordered_map<long, double> by_structure;
  long best_key = -1;
  std::array<int, kNumExtremities> pick;
  std::array<int, kNumExtremities> labels;
  std::function<void (int)> recurse = [&] (int depth) {
    if (depth == k) {
      if (!tipAreasPlausible (pick, area, head_like))
        return;
      double scale;
      const double e = subsetMismatch (gt, gs, pick, min_scale, max_scale, scale);
      const long key = structureKey (pick);
      auto it = by_structure.find (key);
      if (it == by_structure.end ())
        by_structure.emplace (key, e);
      else if (e < it->second)
        it->second = e;
      if (e < fit.best) {
        fit.best = e;
        fit.pick = pick;
        fit.scale = scale;
        best_key = key;
      }
      return;
    }
    const int label = labels[static_cast<std::size_t> (depth)];
    for (int c = 0; c < m; ++c) {
      if (c == excluded || std::find (pick.begin (), pick.end (), c) != pick.end ())
        continue;
      pick[static_cast<std::size_t> (label)] = c;
      recurse (depth + 1);
      pick[static_cast<std::size_t> (label)] = -1;
    }
  };
  for (int mask = 0; mask < (1 << kNumExtremities); ++mask) {
    if (__builtin_popcount (static_cast<unsigned> (mask)) != k)
      continue;
    int n = 0;
    for (int e = 0; e < kNumExtremities; ++e)
      if (mask & (1 << e))
        labels[static_cast<std::size_t> (n++)] = e;
    pick.fill (-1);
    recurse (0);
  }
  for (const auto& kv : by_structure)
    if (kv.first != best_key)
      fit.second = std::min (fit.second, kv.second);
  return fit;
}

/** The head and both feet among the usable candidates (both hands missing; doc/correspondence.md
  * step 16). The two head-foot distances are the triangle's reliable sides: the scale is fitted on
  * them, and their relative mismatch counts in full. The foot-foot distance runs through the crotch,
  * where the thighs touch and the graph joins them lower down the more noise widens the voxel
  * (measured on 20 crossed-arms scans at sigma 20 mm: 0.80-0.90 x the template's), so it counts only
  * when it is longer than the template's (contact never lengthens a geodesic) or shorter than
  * kFeetFloor x the template's. Relative to the template's three distances. best / second: the best
  * labelling and the best with another head or another pair of feet. */
constexpr double kFeetFloor = 0.75;

/** A head-and-feet labelling leaves the other strong candidates unlabelled: they must be the missing
  * hands (or their stumps), and a hand's geodesic distances to the head and feet are at most the
  * template's farthest hand's times the scale, since contact only shortens a geodesic. A candidate
  * farther than kUnlabelledReach x that from the labelled head or a labelled foot is another tip of a
  * larger body, so the labelling's scale is wrong (ama_bouncing_partial color_mesh_0040: the hand on
  * the hip as the "head" of a 0.6 x body fitted at 0.009, the true head 1.44 x the farthest hand's
  * reach from the feet; doc/correspondence.md step 17). 1.15: geodesics on a noisy graph run longer
  * than on the template by up to the fit's own tolerance (0.06) and more along zigzags. */
constexpr double kUnlabelledReach = 1.15;

/** The head of a head-and-feet labelling by its tip area: a head's (at least head_like, the geometric
  * mean of the template's head and hand areas) or, for a head seen from one side only, more than
  * either labelled foot. */
bool
headAreaPlausible (const std::array<int, kNumExtremities>& pick, const std::vector<double>& area, double head_like)
{
  if (area.empty () || pick[kH] < 0)
    return false;
  const double h = area[static_cast<std::size_t> (pick[kH])];
  return h >= head_like ||
         (h > area[static_cast<std::size_t> (pick[kLF])] && h > area[static_cast<std::size_t> (pick[kRF])]);
}

SubsetFit
fitHeadAndFeet (const Eigen::MatrixXd& gt, const Eigen::MatrixXd& gs, double min_scale, double max_scale)
{
  SubsetFit fit;
  const int m = static_cast<int> (gs.rows ());
  const double t_sum = gt (kH, kLF) + gt (kH, kRF) + gt (kLF, kRF);
  const double hand_to_head = std::max (gt (kH, kLH), gt (kH, kRH));
  const double hand_to_foot = std::max ({gt (kLH, kLF), gt (kLH, kRF), gt (kRH, kLF), gt (kRH, kRF)});
  for (int h = 0; h < m; ++h)
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b) {
        if (a == h || b == h || a == b)
          continue;
        const double scale =
            std::min (max_scale, std::max (min_scale, (gs (h, a) + gs (h, b)) / (gt (kH, kLF) + gt (kH, kRF))));
        const double ff = scale * gt (kLF, kRF);
        const double err = (std::abs (scale * gt (kH, kLF) - gs (h, a)) + std::abs (scale * gt (kH, kRF) - gs (h, b)) +
                            std::max (0.0, gs (a, b) - ff) + std::max (0.0, kFeetFloor * ff - gs (a, b))) /
                           (scale * t_sum);
        std::array<int, kNumExtremities> pick{{h, -1, -1, a, b}};
        // Every other strong candidate within a hand's reach of the head and feet at this scale.
        double reach = 0.0;
        for (int c = 0; c < m; ++c)
          if (c != h && c != a && c != b)
            reach = std::max ({reach, gs (c, h) / (scale * hand_to_head), gs (c, a) / (scale * hand_to_foot),
                               gs (c, b) / (scale * hand_to_foot)});
        if (reach > kUnlabelledReach)
          continue;
        if (err < fit.best) {
          // Another structure: a different head or pair of feet (a left/right swap is the same one).
          if (fit.pick[kH] != h || std::min (fit.pick[kLF], fit.pick[kRF]) != std::min (a, b) ||
              std::max (fit.pick[kLF], fit.pick[kRF]) != std::max (a, b))
            fit.second = fit.best;
          fit.best = err;
          fit.pick = pick;
          fit.scale = scale;
        }
        else if (err < fit.second &&
                 (fit.pick[kH] != h || std::min (fit.pick[kLF], fit.pick[kRF]) != std::min (a, b) ||
                  std::max (fit.pick[kLF], fit.pick[kRF]) != std::max (a, b)))
          fit.second = err;
      }
  return fit;
}

/** A truncated limb (a hand or foot cut off by the view, a head without its top) leaves a stump
  * that is still a geodesic peak and fits the five almost as well, so it would be labelled 7-20 %
  * of height off. Its distances to the other labelled extremities all fall short of the
  * template's by the cut length: with the scale fitted on the pairs without it, the mean shortfall
  * of its own pairs, as a fraction of the head-foot length (positive = short; NaN = not labelled). */
std::array<double, kNumExtremities>
extremityShortfalls (const Eigen::MatrixXd& gt, const Eigen::MatrixXd& gs, const std::array<int, kNumExtremities>& pick,
                     double min_scale, double max_scale)
{
  std::array<double, kNumExtremities> out;
  out.fill (std::numeric_limits<double>::quiet_NaN ());
  const double length = 0.5 * (gt (kH, kLF) + gt (kH, kRF));
  if (!(length > 0.0))
    return out;
  for (int e = 0; e < kNumExtremities; ++e) {
    if (pick[static_cast<std::size_t> (e)] < 0)
      continue;
    std::array<int, kNumExtremities> others = pick;
    others[static_cast<std::size_t> (e)] = -1;
    double scale;
    subsetMismatch (gt, gs, others, min_scale, max_scale, scale);
    double sum = 0.0;
    int count = 0;
    for (int j = 0; j < kNumExtremities; ++j)
      if (j != e && pick[static_cast<std::size_t> (j)] >= 0) {
        sum += gs (pick[static_cast<std::size_t> (e)], pick[static_cast<std::size_t> (j)]) - scale * gt (e, j);
        ++count;
      }
    out[static_cast<std::size_t> (e)] = count > 0 ? -sum / count / (scale * length) : 0.0;
  }
  return out;
}

/** The label whose extremityShortfalls value exceeds max_truncation the most, or -1. */
int
truncatedExtremity (const Eigen::MatrixXd& gt, const Eigen::MatrixXd& gs, const std::array<int, kNumExtremities>& pick,
                    double max_truncation, double min_scale, double max_scale, double& shortfall)
{
  int worst = -1;
  shortfall = 0.0;
  if (!(max_truncation > 0.0))
    return -1;
  const std::array<double, kNumExtremities> f = extremityShortfalls (gt, gs, pick, min_scale, max_scale);
  for (int e = 0; e < kNumExtremities; ++e)
    if (f[static_cast<std::size_t> (e)] > max_truncation && f[static_cast<std::size_t> (e)] > shortfall) {
      shortfall = f[static_cast<std::size_t> (e)];
      worst = e;
    }
  return worst;
}

/** A partial labelling (four.pick has one -1): left and right from the side evidence of the four
  * (partialSideEvidence) and the same-side geodesic test, as for five; accepted (result.accepted)
  * when the side confidence reaches min_partial_side_confidence, else result.message says why. */
void
labelPartial (const LabelledBody& template_body, const BodyAnalysis& scan, const std::vector<int>& usable,
              const Eigen::MatrixXd& gt, const Eigen::MatrixXd& gs, const SubsetFit& four, const std::string& five_reason,
              double min_scale, double max_scale, const ExtremaParameters& parameters, LabelledBody& scan_body,
              LabelledExtremities& result, double max_error)
{
  auto to_candidates = [&usable] (std::array<int, kNumExtremities> p) {
    for (auto& c : p)
      if (c >= 0)
        c = usable[static_cast<std::size_t> (c)];
    return p;
  };
  std::array<int, kNumExtremities> label = four.pick;
  fillLabelled (scan, to_candidates (label), scan_body);
  computeSides (scan.graph, scan_body, &template_body, four.scale);
  const double th = template_body.hand_side >= 0.0 ? 1.0 : -1.0;
  const double tf = template_body.foot_side >= 0.0 ? 1.0 : -1.0;
  // Both hands missing (three labelled): swapping them changes nothing, so those variants are no
  // competitors; only the feet's two variants are decided.
  const bool no_hands = label[kLH] < 0 && label[kRH] < 0;
  const SideDecision sides = decideSides (label, [&] (const std::array<int, kNumExtremities>& p, int variant) {
    if (no_hands && (variant & 1))
      return -std::numeric_limits<double>::infinity ();
    double scale;
    const double geo = subsetMismatch (gt, gs, p, min_scale, max_scale, scale);
    return ((variant & 1) ? -th : th) * scan_body.hand_side + ((variant & 2) ? -tf : tf) * scan_body.foot_side -
           (geo - four.best) / 0.05;
  });

  result = LabelledExtremities ();
  double scale;
  result.geodesic_error = subsetMismatch (gt, gs, label, min_scale, max_scale, scale);
  result.shortfall = extremityShortfalls (gt, gs, label, min_scale, max_scale);
  result.scale = scale;
  fillLabelled (scan, to_candidates (label), scan_body);
  refineHead (scan.graph, scan_body, &template_body);
  fillEmbedding (scan, scan_body);
  computeSides (scan.graph, scan_body, &template_body, scale);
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
  const double structure_confidence =
      std::max (0.0, 1.0 - result.geodesic_error / max_error) *
      std::min (1.0, std::isfinite (four.second) ? (four.second - four.best) / std::max (four.best, 0.02) : 1.0);
  result.confidence = std::sqrt (std::max (0.0, structure_confidence) * result.side_confidence);
  for (int e = 0; e < kNumExtremities; ++e) {
    const int v = scan_body.node[static_cast<std::size_t> (e)];
    if (v < 0) {
      result.position[static_cast<std::size_t> (e)].setConstant (std::numeric_limits<double>::quiet_NaN ());
      continue;
    }
    result.index[static_cast<std::size_t> (e)] = scan.graph.representative[static_cast<std::size_t> (v)];
    result.position[static_cast<std::size_t> (e)] = scan.graph.nodes.row (v).transpose ();
    double diff = 0.0, sum = 0.0;
    for (int j = 0; j < kNumExtremities; ++j)
      if (j != e && scan_body.node[static_cast<std::size_t> (j)] >= 0) {
        diff += scan_body.geodesic (e, j) - scale * template_body.geodesic (e, j);
        sum += scale * template_body.geodesic (e, j);
      }
    result.extremity_error[static_cast<std::size_t> (e)] = sum > 0.0 ? diff / sum : 0.0;
    const double t = template_body.tip_area[static_cast<std::size_t> (e)];
    result.extremity_coverage[static_cast<std::size_t> (e)] = t > 0.0 ? scan_body.tip_area[static_cast<std::size_t> (e)] / t : 0.0;
  }
  std::ostringstream s;
  // A head and a hand swapped fit the six geodesic distances as well when the hand touches the
  // body (the contact shortens its distances to the feet below the head's). The head has more
  // surface around its tip than a hand (ratio r = 2.97 / 1.73 = 1.7 on the default template):
  // right labellings give a scan ratio about r, swapped ones about 1/r; the geometric mean of the
  // two, 1, is the threshold. (The search already skips such labellings: tipAreasPlausible.)
  if (scan_body.node[kH] >= 0)
    for (int h : {kLH, kRH})
      if (scan_body.node[static_cast<std::size_t> (h)] >= 0 &&
          scan_body.tip_area[kH] < scan_body.tip_area[static_cast<std::size_t> (h)]) {
        s << "four extremities found (" << extremityName (missing) << " missing) but the labelled head has less surface "
          << "around its tip than the " << extremityName (h) << " (" << scan_body.tip_area[kH] << " < "
          << scan_body.tip_area[static_cast<std::size_t> (h)] << "; a head and a hand swapped?)";
        result.message = s.str ();
        result.missing.clear ();
        return;
      }
  if (result.side_confidence < parameters.min_partial_side_confidence) {
    s << (three ? "three" : "four") << " extremities found (" << missing_names << " missing) but left and right are not clear enough "
      << "(side confidence " << result.side_confidence << " < " << parameters.min_partial_side_confidence << ")";
    result.message = s.str ();
    // The four and the missing one (or the head and feet and both hands) stay: only the side is
    // undecided (side_undecided), which a caller may test by posing (ExtremaMatcher::matchSideVariant;
    // three labelled: the feet's two variants, doc/left_right_hypotheses.md).
    result.side_undecided = true;
    return;
  }
  s << "partial labelling: " << missing_names << " missing (" << five_reason << "; the " << (three ? "three" : "four")
    << " others fit at " << result.geodesic_error << ", the next choice of " << (three ? "three" : "four") << " at "
    << four.second << ")";
  result.message = s.str ();
  result.accepted = true;
}

} // namespace

void
labelScanExtremities (const LabelledBody& template_body, const BodyAnalysis& scan, const ExtremaParameters& parameters,
                      LabelledBody& scan_body, LabelledExtremities& result)
{
  result = LabelledExtremities ();
  scan_body = LabelledBody ();
  // Only candidates strong enough to be an extremity take part.
  std::vector<int> usable;
  for (std::size_t c = 0; c < scan.candidates.size (); ++c)
    if (scan.strength[c] >= parameters.min_labelled_strength)
      usable.push_back (static_cast<int> (c));
  const int m = static_cast<int> (usable.size ());
  Eigen::MatrixXd gs = Eigen::MatrixXd::Zero (m, m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      if (i != j)
        gs (i, j) = geodesicBetween (scan.distance[static_cast<std::size_t> (usable[static_cast<std::size_t> (i)])],
                                     scan.distance[static_cast<std::size_t> (usable[static_cast<std::size_t> (j)])],
                                     scan.candidates[static_cast<std::size_t> (usable[static_cast<std::size_t> (i)])],
                                     scan.candidates[static_cast<std::size_t> (usable[static_cast<std::size_t> (j)])]);
  const Eigen::MatrixXd gt = template_body.geodesic;

  // Inputs are expected in the same length unit; a scan more than 5x larger or smaller than the
  // template (by graph eccentricity) is in another unit (mm vs m, or a model 0.17 units tall), so
  // the scale range is centred on that size ratio instead of refusing every labelling (5x: a room
  // scene around a person, the Kinect frame, measured 4.4x and must keep the normal range).
  double min_scale = parameters.min_scale, max_scale = parameters.max_scale;
  const double size_ratio = template_body.eccentricity > 0.0 ? scan.eccentricity / template_body.eccentricity : 1.0;
  if (size_ratio > 5.0 || size_ratio < 0.2) {
    min_scale *= size_ratio;
    max_scale *= size_ratio;
  }

  double best = std::numeric_limits<double>::infinity ();
  double second = std::numeric_limits<double>::infinity ();  // best of a different structure
  std::array<int, kNumExtremities> best_label{{-1, -1, -1, -1, -1}};
  Eigen::MatrixXd sub (kNumExtremities, kNumExtremities);
  auto evaluate = [&] (const std::array<int, kNumExtremities>& p, double& scale) {
    for (int i = 0; i < kNumExtremities; ++i)
      for (int j = 0; j < kNumExtremities; ++j)
        sub (i, j) = gs (p[static_cast<std::size_t> (i)], p[static_cast<std::size_t> (j)]);
    return matrixMismatch (gt, sub, min_scale, max_scale, scale);
  };
  if (m >= kNumExtremities) {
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
                const std::array<int, kNumExtremities> p{
                    {h, (variant & 1) ? b : a, (variant & 1) ? a : b, (variant & 2) ? d : c, (variant & 2) ? c : d}};
                double scale;
                const double e = evaluate (p, scale);
                if (e < structure) {
                  structure = e;
                  structure_label = p;
                }
              }
              if (structure < best) {
                second = best;
                best = structure;
                best_label = structure_label;
              }
              else if (structure < second)
                second = structure;
            }
  }

  // A stump labelled as an extremity fits the five too well to be refused by the mismatch: it is
  // taken out (the partial search below may then label the other four).
  double stump_shortfall = 0.0;
  const int stump = best <= parameters.max_geodesic_error
                        ? truncatedExtremity (gt, gs, best_label, parameters.max_truncation, min_scale, max_scale, stump_shortfall)
                        : -1;
  const int excluded = stump >= 0 ? best_label[static_cast<std::size_t> (stump)] : -1;
  if (!(best <= parameters.max_geodesic_error) || stump >= 0) {
    result.geodesic_error = best;
    // What is there: the best consistent labelling of four (three fit clutter too easily: a room
    // scene gave a "head, hand and foot"; they are only reported when there are no more).
    // Tip areas at the size-ratio scale (the fit's own scale is not known before the fit).
    const double length_estimate = std::min (max_scale, std::max (min_scale, size_ratio)) * headFootLength (template_body);
    const std::vector<double> area = candidateTipAreas (scan, usable, length_estimate);
    const double head_like = std::sqrt (template_body.tip_area[kH] * 0.5 * (template_body.tip_area[kLH] + template_body.tip_area[kRH]));
    const SubsetFit four = fitSubsets (gt, gs, 4, min_scale, max_scale, area, 0.0, excluded);
    const bool four_fits = four.best <= parameters.max_geodesic_error;
    std::string partial_reason;
    LabelledExtremities undecided_partial;
    LabelledBody undecided_body;
    if (four_fits && parameters.allow_one_missing) {
      std::ostringstream r;
      double four_shortfall = 0.0;
      const int four_stump =
          truncatedExtremity (gt, gs, four.pick, parameters.max_truncation, min_scale, max_scale, four_shortfall);
      if (four.best > parameters.max_partial_geodesic_error)
        r << "the best four fit at " << four.best << " > " << parameters.max_partial_geodesic_error
          << " (max_partial_geodesic_error)";
      else if (four_stump >= 0)
        r << "its " << extremityName (four_stump) << " falls short of the template's distances by " << four_shortfall
          << " of the body length (a truncated limb?)";
      else if (four.second - four.best < parameters.min_partial_margin)
        r << "another choice of four fits almost as well (" << four.second << " against " << four.best << ")";
      else {
        std::ostringstream five_reason;
        if (stump >= 0)
          five_reason << "the five fit at " << best << " but their " << extremityName (stump) << " falls short by "
                      << stump_shortfall << " of the body length: a truncated limb";
        else
          five_reason << "no five candidates fit: best mismatch " << best << " > " << parameters.max_geodesic_error;
        labelPartial (template_body, scan, usable, gt, gs, four, five_reason.str (), min_scale, max_scale, parameters,
                      scan_body, result, parameters.max_partial_geodesic_error);
        if (result.accepted)
          return;
        if (result.side_undecided) {
          undecided_partial = result;
          undecided_body = scan_body;
        }
        r << result.message;
      }
      partial_reason = r.str ();
    }
    const SubsetFit three =
        !four_fits && (m == 3 || m == 4) ? fitSubsets (gt, gs, 3, min_scale, max_scale, area, head_like, excluded) : SubsetFit ();
    const bool three_fits = three.best <= parameters.max_geodesic_error;
    // Two missing (doc/correspondence.md step 16): the head and both feet, when no four fit and at
    // most four candidates are strong (with more, three fit clutter); the two head-foot distances
    // fit (fitHeadAndFeet), the head is clearly the apex (margin over another head or pair), and the
    // feet's sides are clear.
    std::string three_reason;
    // The head and feet, when their fit and margin pass (reported as what was found even if another
    // gate refuses them: the best three of any structure may take a foot for the head).
    bool feet_found = false;
    SubsetFit feet;
    if (!four_fits && (m == 3 || m == 4)) {
      feet = fitHeadAndFeet (gt, gs, min_scale, max_scale);
      feet_found = feet.best <= parameters.max_two_missing_geodesic_error &&
                   feet.second - feet.best >= parameters.min_two_missing_margin &&
                   headAreaPlausible (feet.pick, area, head_like);
    }
    if (!four_fits && (m == 3 || m == 4) && !parameters.allow_two_missing && feet_found)
      three_reason = "allow_two_missing is off";
    if (!four_fits && (m == 3 || m == 4) && parameters.allow_two_missing) {
      std::ostringstream r;
      if (!(feet.best <= parameters.max_two_missing_geodesic_error))
        r << "the head and feet fit at " << feet.best << " > " << parameters.max_two_missing_geodesic_error
          << " (max_two_missing_geodesic_error)";
      else if (!headAreaPlausible (feet.pick, area, head_like))
        // A hand or a neck stump has two near-equal distances to the feet as well (crossed arms with
        // the head hidden: a hand 30 % of height off was taken for the head, with less surface than
        // a head and than either foot); the head must have a head's surface (as in step 7's
        // three-candidate report) or, seen from one side only, more than either foot.
        r << "the labelled head has less surface around its tip than a head ("
          << (area.empty () ? 0.0 : area[static_cast<std::size_t> (feet.pick[kH])]) << " < " << head_like
          << ") and than a foot";
      else if (feet.second - feet.best < parameters.min_two_missing_margin)
        r << "another head or pair of feet fits almost as well (" << feet.second << " against " << feet.best << ")";
      else {
        SubsetFit as_subset = feet;
        as_subset.best = subsetMismatch (gt, gs, feet.pick, min_scale, max_scale, as_subset.scale);
        as_subset.second = as_subset.best + (feet.second - feet.best);  // the margin, on the subset measure
        LabelledExtremities three_result;
        LabelledBody three_body;
        labelPartial (template_body, scan, usable, gt, gs, as_subset, "only three extremities fit", min_scale, max_scale,
                      parameters, three_body, three_result, parameters.max_two_missing_geodesic_error);
        if (three_result.accepted || three_result.side_undecided) {
          // The gate's measure and margin, not the three pairs' plain mismatch (the feet's distance
          // is contact-shortened, see fitHeadAndFeet).
          three_result.geodesic_error = feet.best;
          three_result.scale = feet.scale;  // from the head-foot distances (the descriptors use it)
          three_result.confidence =
              std::sqrt (std::max (0.0, 1.0 - feet.best / parameters.max_two_missing_geodesic_error) *
                         std::min (1.0, (feet.second - feet.best) / std::max (feet.best, 0.02)) * three_result.side_confidence);
          std::ostringstream t;
          t << "partial labelling: left_hand right_hand missing (only " << m
            << " strong candidates and no four fit; the head and feet fit at " << feet.best << " (head-foot distances; the "
            << "feet's own distance " << gs (feet.pick[kLF], feet.pick[kRF]) / (feet.scale * gt (kLF, kRF))
            << " x the template's), another head or pair of feet at " << feet.second << ")";
          if (three_result.accepted) {
            three_result.message = t.str ();
            result = three_result;
            scan_body = three_body;
            return;
          }
          // Only the feet's side is undecided (a side view: toes across the view, thighs overlapping):
          // refused like an undecided four, the labelling kept for a caller that poses both feet
          // variants (getSideHypotheses; doc/left_right_hypotheses.md, "Three labelled").
          undecided_partial = three_result;
          undecided_body = three_body;
        }
        r << three_result.message;
      }
      three_reason = r.str ();
    }
    const std::array<int, kNumExtremities>& found = four_fits ? four.pick : feet_found ? feet.pick : three.pick;
    result = LabelledExtremities ();
    result.geodesic_error = best;
    std::vector<Extremity> present;
    for (int e = 0; e < kNumExtremities; ++e) {
      if ((four_fits || three_fits || feet_found) && found[static_cast<std::size_t> (e)] >= 0)
        present.push_back (static_cast<Extremity> (e));
      else
        result.missing.push_back (static_cast<Extremity> (e));
    }
    std::ostringstream s;
    if (stump >= 0)
      s << "five candidates fit (mismatch " << best << "), but the " << extremityName (stump)
        << " falls short of the template's distances by " << stump_shortfall
        << " of the body length (max_truncation " << parameters.max_truncation << "): a truncated limb, not an extremity";
    else if (m < kNumExtremities)
      s << "only " << m << " extremity candidate(s) strong enough on the scan (5 needed, or 4 with one missing)";
    else
      s << "no five candidates match the template's extremity distances (best relative mismatch " << best
        << " > max " << parameters.max_geodesic_error << ")";
    if (!present.empty ()) {
      s << "; found:";
      for (Extremity e : present)
        s << " " << extremityName (e);
      s << " (geodesic mismatch " << (four_fits ? four.best : feet_found ? feet.best : three.best);
      const std::array<int, kNumExtremities>& f = found;
      if ((f[kLH] >= 0) != (f[kRH] >= 0) || (f[kLF] >= 0) != (f[kRF] >= 0))
        s << "; left/right of a single hand or foot not decided, so a missing one may be its other side";
      s << ")";
    }
    else if (m > 0)
      s << "; none of them fit as four extremities";
    if (!partial_reason.empty ())
      s << "; not accepted as a partial labelling: " << partial_reason;
    if (!three_reason.empty ())
      s << "; not accepted with both hands missing: " << three_reason;
    s << "; missing:";
    for (Extremity e : result.missing)
      s << " " << extremityName (e);
    if (undecided_partial.side_undecided) {
      // Refused, but the partial labelling whose side alone is unclear is what is returned.
      result = undecided_partial;
      scan_body = undecided_body;
    }
    result.message = s.str ();
    return;
  }

  // Back from usable to candidate indices.
  for (auto& c : best_label)
    c = usable[static_cast<std::size_t> (c)];
  auto evaluate_candidates = [&] (std::array<int, kNumExtremities> p, double& scale) {
    for (auto& c : p)
      c = static_cast<int> (std::find (usable.begin (), usable.end (), c) - usable.begin ());
    return evaluate (p, scale);
  };
  // Left and right: extrinsic side evidence on the chosen structure, compared with the template's.
  fillLabelled (scan, best_label, scan_body);
  computeSides (scan.graph, scan_body);
  const double th = template_body.hand_side >= 0.0 ? 1.0 : -1.0;
  const double tf = template_body.foot_side >= 0.0 ? 1.0 : -1.0;
  const SideDecision sides = decideSides (best_label, [&] (const std::array<int, kNumExtremities>& p, int variant) {
    const double sh = (variant & 1) ? -1.0 : 1.0;
    const double sf = (variant & 2) ? -1.0 : 1.0;
    double scale;
    const double geo = evaluate_candidates (p, scale);
    // Same-side geodesic test: the intrinsic pairing evidence, weighted so that a 5 % worse
    // geodesic fit costs as much as a fully reliable extrinsic vote.
    return sh * th * scan_body.hand_side + sf * tf * scan_body.foot_side - (geo - best) / 0.05;
  });
  fillLabelled (scan, best_label, scan_body);
  refineHead (scan.graph, scan_body, &template_body);
  fillEmbedding (scan, scan_body);
  computeSides (scan.graph, scan_body);

  double scale;
  result.geodesic_error = evaluate_candidates (best_label, scale);
  result.scale = scale;
  {
    std::array<int, kNumExtremities> u = best_label;
    for (auto& c : u)
      c = static_cast<int> (std::find (usable.begin (), usable.end (), c) - usable.begin ());
    result.shortfall = extremityShortfalls (gt, gs, u, min_scale, max_scale);
  }
  result.side_confidence = sides.confidence;
  result.side_gap = sides.gap;  // margin of every other left/right variant, by swap mask relative to the chosen one
  const double structure_confidence =
      std::max (0.0, 1.0 - result.geodesic_error / parameters.max_geodesic_error) *
      std::min (1.0, std::isfinite (second) ? (second - best) / std::max (best, 0.02) : 1.0);
  result.confidence = std::sqrt (std::max (0.0, structure_confidence) * result.side_confidence);
  for (int e = 0; e < kNumExtremities; ++e) {
    double diff = 0.0, sum = 0.0;
    for (int j = 0; j < kNumExtremities; ++j)
      if (j != e) {
        diff += scan_body.geodesic (e, j) - scale * template_body.geodesic (e, j);
        sum += scale * template_body.geodesic (e, j);
      }
    result.extremity_error[static_cast<std::size_t> (e)] = sum > 0.0 ? diff / sum : 0.0;
    const double t = template_body.tip_area[static_cast<std::size_t> (e)];
    result.extremity_coverage[static_cast<std::size_t> (e)] = t > 0.0 ? scan_body.tip_area[static_cast<std::size_t> (e)] / t : 0.0;
  }

  for (int e = 0; e < kNumExtremities; ++e) {
    const int v = scan_body.node[static_cast<std::size_t> (e)];
    result.index[static_cast<std::size_t> (e)] = scan.graph.representative[static_cast<std::size_t> (v)];
    result.position[static_cast<std::size_t> (e)] = scan.graph.nodes.row (v).transpose ();
  }
  // The paper's rule (4! limb assignments, each with its best orthogonal map) as a check: it cannot
  // tell left from right (reflections tie), but it can tell a hand from a foot.
  const EmbeddingFit fit = fitExtremityEmbeddings (template_body.embedding, scan_body.embedding);
  if (fit.valid) {
    result.embedding_error = fit.grouping_error;
    result.embedding_other_error = fit.other_error;
    if (parameters.embedding_check_ratio > 0.0 && fit.other_error < parameters.embedding_check_ratio * fit.grouping_error) {
      std::ostringstream s;
      s << "the squeezed-embedding fit (paper: 4! limb assignments with the best rotation) takes a hand for a foot: "
           "residual "
        << fit.other_error << " against " << fit.grouping_error << " for the geodesic labelling";
      result.message = s.str ();
      return;
    }
  }
  if (result.side_confidence < parameters.min_side_confidence) {
    std::ostringstream s;
    // Name the weaker pair: its chirality vote (|triple product|, 1 = clear) is what is missing.
    const bool hands_weaker = std::abs (scan_body.hand_side) < std::abs (scan_body.foot_side);
    s << "five extremities found but left and right are undecidable (side confidence " << result.side_confidence
      << " < " << parameters.min_side_confidence << "); weakest: "
      << (hands_weaker ? "left_hand / right_hand" : "left_foot / right_foot") << " (chirality "
      << std::abs (hands_weaker ? scan_body.hand_side : scan_body.foot_side) << "; hands "
      << std::abs (scan_body.hand_side) << ", feet " << std::abs (scan_body.foot_side) << "; toes not visible?)";
    result.message = s.str ();
    result.side_undecided = true;
    return;
  }
  result.complete = true;
  result.accepted = true;
}

} // namespace registration
} // namespace autopose

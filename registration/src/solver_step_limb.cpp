// The missing-limb search after the first cloud stage (doc/posing.md "Missing limb search"): the
// scan points within a missing limb's reach that no posed sample outside the limb explains are
// its data (a hand tucked against the body that the labelling could not name: the wrong extension
// pairs there pull the arm onto another part of the scan, where the cloud holds it). The limb's
// rest shape is swung onto them (searchMissingLimb); a clear winner replaces the limb's
// correspondences by pairs to its placed samples, for the flow that follows. With two limbs
// missing they are searched in turn, the one with the most unexplained points first; a placed
// limb's samples move to its placement, so that the points it explains are no longer the next
// one's data.
#include "solver_stages.h"

#include <autopose/registration/extrema_noise.h>
#include <autopose/registration/scan_denoise.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace autopose {
namespace registration {
namespace detail {

namespace {

/** What the searches of one call share. */
struct LimbSearchData
{
  Eigen::MatrixX3d rest_samples;   // the samples on the pre-aligned template
  Eigen::MatrixX3d current;        // the samples, with the limbs placed so far
  const Eigen::MatrixX3d* scan = nullptr;  // the search's scan (denoised with two limbs missing)
  std::vector<char> in_limb;       // scratch: per sample, in the limb searched
};

/** The search is on and every limb's sample indices exist. */
bool
limbSearchPossible (const SolverState& s)
{
  const GradientFlowParameters& par = s.par;
  if (s.warm || par.limb.directions <= 0 || par.limb.twists <= 0 || s.in.limbs.empty () || s.in.sample_weights.rows () == 0)
    return false;
  for (const LimbRegion& limb : s.in.limbs)
  {
    if (limb.distal.empty () || limb.root.empty ())
      return false;
    for (const std::vector<int>* part : {&limb.distal, &limb.proximal, &limb.root, &limb.joint})
      for (int sidx : *part)
        if (sidx < 0 || sidx >= s.samples.count)
          return false;
  }
  return true;
}

/** The scan points within the limb's reach (from its root pivot, on the rest shape, with 10 % to
  * spare) that no current sample outside the limb explains. False when fewer than 10 samples lie
  * outside it. */
bool
unexplainedPoints (SolverState& s, LimbSearchData& data, const LimbRegion& limb, Eigen::MatrixX3d& unexplained)
{
  const Eigen::Index n = s.samples.count, np = s.num_points;
  std::vector<char>& in_limb = data.in_limb;
  std::fill (in_limb.begin (), in_limb.end (), 0);
  for (const std::vector<int>* part : {&limb.distal, &limb.proximal})
    for (int sidx : *part)
      in_limb[static_cast<std::size_t> (sidx)] = 1;
  Eigen::RowVector3d pivot = Eigen::RowVector3d::Zero (), rest_pivot = Eigen::RowVector3d::Zero ();
  for (int sidx : limb.root)
  {
    pivot += data.current.row (sidx);
    rest_pivot += data.rest_samples.row (sidx);
  }
  pivot /= static_cast<double> (limb.root.size ());
  rest_pivot /= static_cast<double> (limb.root.size ());
  double reach = 0.0;
  for (Eigen::Index r = 0; r < n; ++r)
    if (in_limb[static_cast<std::size_t> (r)])
      reach = std::max (reach, (data.rest_samples.row (r) - rest_pivot).norm ());
  reach *= 1.1;
  Eigen::MatrixX3d others (n, 3);
  Eigen::Index no = 0;
  for (Eigen::Index r = 0; r < n; ++r)
    if (!in_limb[static_cast<std::size_t> (r)])
      others.row (no++) = data.current.row (r);
  unexplained.resize (0, 3);
  if (no < 10)
    return false;
  NearestNeighbour others_tree;
  others_tree.build (others, no);
  std::vector<int>& nn_index = s.cloud.nn_index;
  std::vector<float>& nn_d2 = s.cloud.nn_d2;
  const Eigen::MatrixX3d& scan = *data.scan;
  others_tree.query (scan, np, nn_index, nn_d2);
  const double tau2 = s.par.limb.unexplained_distance * s.par.limb.unexplained_distance;
  Eigen::Index nu = 0;
  for (Eigen::Index p = 0; p < np; ++p)
    nu += nn_d2[p] > tau2 && (scan.row (p) - pivot).norm () <= reach;
  unexplained.resize (nu, 3);
  for (Eigen::Index p = 0, u = 0; p < np; ++p)
    if (nn_d2[p] > tau2 && (scan.row (p) - pivot).norm () <= reach)
      unexplained.row (u++) = scan.row (p);
  return true;
}

/** The limbs not placed yet, the most unexplained points first. */
std::vector<std::size_t>
searchOrder (SolverState& s, LimbSearchData& data)
{
  std::vector<std::size_t> order;
  for (std::size_t l = 0; l < s.in.limbs.size (); ++l)
    if (!s.limb.done[l])
      order.push_back (l);
  if (order.size () > 1)
  {
    Eigen::MatrixX3d unexplained;
    std::vector<Eigen::Index> count (s.in.limbs.size (), 0);
    for (std::size_t l : order)
      if (unexplainedPoints (s, data, s.in.limbs[l], unexplained))
        count[l] = unexplained.rows ();
    std::stable_sort (order.begin (), order.end (), [&count] (std::size_t i, std::size_t j) { return count[i] > count[j]; });
  }
  return order;
}

/** The placed limb's own correspondences (wrong: they put it where it is) give way to limb.pairs
  * pairs from evenly spread limb samples (their control vertex of largest weight) to their
  * placements; the limb's samples move there for the next limb's search. */
void
replaceLimbPairs (SolverState& s, LimbSearchData& data, const LimbRegion& limb, const Eigen::MatrixX3d& placed)
{
  CorrespondenceSprings& corr = s.corr;
  const SampleWeights& w = s.samples.rows;
  for (int j : limb.pairs)
    if (j >= 0 && j < corr.count)
      corr.active[static_cast<std::size_t> (j)] = 0;
  const Eigen::Index n_limb = placed.rows ();
  const Eigen::Index n_distal = static_cast<Eigen::Index> (limb.distal.size ());
  auto sampleOf = [&] (Eigen::Index i) {
    return i < n_distal ? limb.distal[static_cast<std::size_t> (i)] : limb.proximal[static_cast<std::size_t> (i - n_distal)];
  };
  for (Eigen::Index i = 0; i < n_limb; ++i)
    data.current.row (sampleOf (i)) = placed.row (i);
  const int pairs = std::max (1, s.par.limb.pairs);
  const Eigen::Index old = corr.count;
  corr.count += pairs;
  corr.target.conservativeResize (corr.count, 3);
  if (corr.kept.empty ())
    corr.kept.assign (static_cast<std::size_t> (old), false);
  for (int k = 0; k < pairs; ++k)
  {
    const Eigen::Index i = std::min<Eigen::Index> (n_limb - 1, (2 * k + 1) * n_limb / (2 * pairs));
    const int sidx = sampleOf (i);
    int v = w.col[w.start[sidx]];
    double wmax = -std::numeric_limits<double>::infinity ();
    for (int c = w.start[sidx]; c < w.start[sidx + 1]; ++c)
      if (w.w[c] > wmax)
      {
        wmax = w.w[c];
        v = w.col[c];
      }
    corr.vertex.push_back (v);
    corr.target.row (old + k) = placed.row (i);
    corr.active.push_back (1);
    corr.kept.push_back (true);
  }
}

/** Records the first search of limb l: 1 when it found data for the limb (unexplained points, at
  * least a quarter of the limb's share of the scan) that the flow's placement does not fit
  * (score above limb.max_score). Such a limb that no search placed is "unplaced". */
void
recordFirstSearch (SolverState& s, std::size_t l, const LimbSearchResult& ls)
{
  if (s.limb.searched[l])
    return;
  const LimbRegion& limb = s.in.limbs[l];
  s.limb.searched[l] = 1;
  const double share = static_cast<double> (limb.distal.size () + limb.proximal.size ()) / static_cast<double> (s.samples.count);
  s.limb.misfit[l] = ls.starts > 0 && ls.score_current > s.par.limb.max_score &&
                     static_cast<double> (ls.unexplained_points) >= 0.25 * share * static_cast<double> (s.num_points);
}

} // namespace

bool
searchMissingLimbs (SolverState& s)
{
  const GradientFlowParameters& par = s.par;
  GradientFlowResult& result = s.result;
  if (!limbSearchPossible (s))
    return false;
  LimbSearchData data;
  s.samples.rows.apply (s.rest, s.cloud.sample_pos);
  data.rest_samples = s.cloud.sample_pos;
  s.samples.rows.apply (s.flow.x, s.cloud.sample_pos);
  data.current = s.cloud.sample_pos;
  data.in_limb.resize (static_cast<std::size_t> (s.samples.count));
  // Two limbs missing: the search's data from a denoised copy of the scan (computed once), so that
  // heavy noise neither counts as unexplained nor lifts the right placement's score.
  if (s.in.limbs.size () >= 2 && par.limb.denoise_sigmas > 0.0 && s.limb.denoised_scan.rows () == 0)
  {
    const NoiseEstimate noise = estimateNoise (s.scan);
    denoiseByNeighbourMean (s.scan, par.limb.denoise_sigmas * noise.sigma, 64, s.limb.denoised_scan);
    result.limb_noise_sigma = noise.sigma * s.frame.body_size;
  }
  data.scan = s.limb.denoised_scan.rows () == s.num_points ? &s.limb.denoised_scan : &s.scan;
  Eigen::MatrixX3d unexplained, placed;
  bool any = false;
  for (std::size_t l : searchOrder (s, data))
  {
    const LimbRegion& limb = s.in.limbs[l];
    if (!unexplainedPoints (s, data, limb, unexplained))
      return any;
    LimbSearchResult ls = searchMissingLimb (data.current, data.rest_samples, limb, unexplained, par.limb.directions,
                                             par.limb.twists, par.limb.truncation, placed);
    ls.placed = placed.rows () > 0 && ls.score_best < (1.0 - par.limb.margin) * ls.score_current &&
                ls.score_best <= par.limb.max_score;
    result.limb_searches.push_back (ls);
    recordFirstSearch (s, l, ls);
    if (result.limb_searches.size () == 1 || (ls.placed && !result.limb_search.placed))
      result.limb_search = ls;
    if (!ls.placed)
      continue;
    any = true;
    s.limb.done[l] = 1;
    replaceLimbPairs (s, data, limb, placed);
  }
  return any;
}

void
reportUnplacedLimbs (SolverState& s)
{
  // Two limbs missing: a limb with data that the flow misplaced and no search placed is likely
  // wrong though it may lie on the scan (an arm on the other arm's data), so it is reported, not
  // hidden. A limb without data (hidden in a view) is not.
  GradientFlowResult& result = s.result;
  if (s.in.limbs.size () < 2 || !s.par.limb.report_unplaced)
    return;
  for (std::size_t l = 0; l < s.in.limbs.size (); ++l)
    if (s.limb.misfit[l] && !s.limb.done[l])
    {
      result.unplaced_limbs.push_back (static_cast<int> (l));
      result.unplaced_limb_tips.conservativeResize (result.unplaced_limb_tips.rows () + 1, 3);
      result.unplaced_limb_tips.bottomRows (1) = s.in.limbs[l].tip;
    }
}

} // namespace detail
} // namespace registration
} // namespace autopose

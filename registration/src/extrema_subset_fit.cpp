#include "extrema_subset_fit.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <unordered_map>

namespace autopose {
namespace registration {
namespace detail {

namespace {

/** Foot-foot distance of a head-and-feet labelling, as a fraction of the template's, below which it
  * counts against the fit (fitHeadAndFeet): the distance runs through the crotch, where touching
  * thighs join the graph lower down the more noise widens the voxel; contact only shortens it. */
constexpr double kFeetFloor = 0.75;

/** A head-and-feet labelling leaves the other strong candidates unlabelled: they must be the missing
  * hands (or their stumps), whose geodesic distances to the head and feet are at most the template's
  * farthest hand's times the scale, since contact only shortens a geodesic. A candidate farther than
  * kUnlabelledReach x that is another tip of a larger body, so the labelling's scale is wrong (e.g. a
  * hand on the hip taken for the head of a smaller body). 1.15: geodesics on a noisy graph run longer
  * than on the template by up to the fit's own tolerance (0.06) and more along zigzags. */
constexpr double kUnlabelledReach = 1.15;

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

/** Head against hand by the surface around the tip (the geodesic fit of four or three cannot tell
  * them apart when a hand touches the body; a human head has about 1.7 times a hand's area and more
  * than twice a foot's). With both labelled, the head's area must exceed the hand's (right: ratio
  * about 1.7, swapped about 1/1.7; their geometric mean is 1). A lone head or hand, or a foot of
  * three labelled without the head, must be on its side of head_like, the geometric mean of the
  * template's head and hand areas. */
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

} // namespace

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



/** Relative geodesic mismatch of a labelling of some extremities (usable index per label, -1 =
  * missing) over its present pairs, with the best scale in range; no allocation. */
double
subsetMismatch (const Eigen::MatrixXd& gt, const Eigen::MatrixXd& gs, const std::array<int, kNumExtremities>& pick,
                double min_scale, double max_scale, double& scale, bool hands_joined)
{
  double tt = 0.0, ts = 0.0, sum_t = 0.0;
  for (int i = 0; i < kNumExtremities; ++i)
    for (int j = i + 1; j < kNumExtremities; ++j) {
      const int a = pick[static_cast<std::size_t> (i)], b = pick[static_cast<std::size_t> (j)];
      if (a < 0 || b < 0 || (hands_joined && i == kLH && j == kRH))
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
      if (a >= 0 && b >= 0 && !(hands_joined && i == kLH && j == kRH))
        err += std::abs (scale * gt (i, j) - gs (a, b));
    }
  return sum_t > 0.0 ? err / (scale * sum_t) : std::numeric_limits<double>::infinity ();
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


/** Every labelling of k of the five extremities by distinct usable candidates (all subsets of k
  * labels, all injective maps) that tipAreasPlausible accepts (area empty: all): the best and the
  * best of another structure. head_like > 0 also checks a lone head or hand (see there). */
SubsetFit
fitSubsets (const Eigen::MatrixXd& gt, const Eigen::MatrixXd& gs, int k, double min_scale, double max_scale,
            const std::vector<double>& area, double head_like, int excluded)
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
  * that is still a geodesic peak and fits the five almost as well. Its distances to the other labelled extremities all fall short of the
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

} // namespace detail
} // namespace registration
} // namespace autopose

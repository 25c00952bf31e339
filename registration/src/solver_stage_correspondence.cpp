// The correspondence stages of one solve: stage 1 (initial alignment by the correspondences
// alone) with the residual rejection, and the re-check after the first cloud stage with the
// flows it starts again (doc/posing.md "The stages of one solve").
#include "recheck_rejection.h"
#include "solver_stages.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace autopose {
namespace registration {
namespace detail {

namespace {

/** After a rough initial alignment a wrong correspondence is the one its spring cannot bring
  * home against the elastic energy: residuals above median + k * 1.4826 MAD (robust sigma) are
  * dropped, the labelled extremities kept. */
void
rejectByResidual (SolverState& s)
{
  CorrespondenceSprings& corr = s.corr;
  const Eigen::Index nc = corr.count;
  std::vector<double> r (nc), dev (nc);
  for (Eigen::Index j = 0; j < nc; ++j)
    r[j] = (s.flow.x.row (corr.vertex[j]) - corr.target.row (j)).norm ();
  std::vector<double> sorted = r;
  std::nth_element (sorted.begin (), sorted.begin () + nc / 2, sorted.end ());
  const double median = sorted[nc / 2];
  for (Eigen::Index j = 0; j < nc; ++j)
    dev[j] = std::abs (r[j] - median);
  std::nth_element (dev.begin (), dev.begin () + nc / 2, dev.end ());
  // Floor of 0.5 % of L (~1 cm on a body): residuals that small are never a wrong pair, and a
  // near-zero MAD (exact pairs) must not turn noise into rejections.
  const double threshold = std::max (median + s.par.rejection.residual_sigmas * 1.4826 * dev[nc / 2], 0.005);
  s.rejection_threshold = threshold;
  for (Eigen::Index j = 0; j < nc; ++j)
    if (r[j] > threshold && corr.rejectable (j))
    {
      corr.active[j] = 0;
      ++s.result.rejected_correspondences;
    }
}

/** An active pair that the rejection may drop (an extension pair). */
bool
hasLoosePairs (const CorrespondenceSprings& corr)
{
  for (Eigen::Index j = 0; j < corr.count; ++j)
    if (corr.active[j] && corr.rejectable (j))
      return true;
  return false;
}

/** The re-check's test (recheckContradicts): active extension pairs the scan-placed body
  * contradicts are dropped. Returns how many. */
int
dropFarPairs (SolverState& s)
{
  CorrespondenceSprings& corr = s.corr;
  Eigen::MatrixX3d normals;  // empty: the whole residual is tested
  if (s.par.rejection.recheck_across_surface)
    controlSurfaceNormals (s.in.volume, s.flow.x, normals);
  int dropped = 0;
  for (Eigen::Index j = 0; j < corr.count; ++j)
    if (corr.active[j] && corr.rejectable (j) && recheckContradicts (s, normals, j))
    {
      corr.active[j] = 0;
      ++dropped;
    }
  return dropped;
}

/** Stages 1 (rough tolerances: it starts next to its goal and only has to shift the body off the
  * dropped pairs) and 2 again from the current pose, in the place of one plastic round (the same
  * accuracy in less time). The new flow must fit the scan about as well as the one before: if
  * its cloud energy is clearly higher, the scan-placed body the re-check trusted was wrong
  * somewhere (e.g. crossed arms, whose first cloud stage put a forearm on the other arm), and the
  * pose before is restored. */
void
flowAgain (SolverState& s, int& plastic_rounds)
{
  const Eigen::MatrixX3d x_before = s.flow.x;
  const double cloud_energy_before = s.last_cloud_energy;
  if (plastic_rounds > 0)
    --plastic_rounds;
  const bool converged = minimiseStage (s, 1, s.par.tolerances.initial_alignment_factor);
  s.result.converged = s.result.converged && converged;
  cloudStage (s);
  if (s.last_cloud_energy > (1.0 + s.par.rejection.recheck_fit_tolerance) * cloud_energy_before)
  {
    s.flow.x = x_before;
    s.result.recheck_reverted = true;
  }
}

} // namespace

void
initialAlignmentStage (SolverState& s)
{
  // The rough first pass only prepares the cloud stage: looser tolerances (see the parameter).
  const bool loose_pairs = hasLoosePairs (s.corr);
  bool converged = minimiseStage (s, 1, s.rejection_done ? 1.0 : s.par.tolerances.initial_alignment_factor);
  // Three labelled, posed with its labels only: nothing to reject, so no second pass, which
  // would only creep about the near-collinear head-feet line to the iteration limit.
  if (!s.rejection_done && !loose_pairs && s.in.limbs.size () >= 2)
    s.rejection_done = true;
  if (!s.rejection_done)
  {
    rejectByResidual (s);
    s.rejection_done = true;
    converged = minimiseStage (s, 1, 1.0);  // the inliers, to the real tolerances
  }
  s.result.converged = s.result.converged && converged;
}

void
recheckStage (SolverState& s, int& plastic_rounds)
{
  // After the first cloud stage the correspondence springs are off, so the scan alone has placed
  // the body, and the elastic energy has relaxed the local bumps that wrong pairs pulled in stage
  // 1: each pair's residual is now about its own error. A pair farther than recheck_distance
  // (the cloud springs' reach) is dropped; labelled extremities are kept.
  if (!(s.par.rejection.recheck_distance > 0.0))
    return;
  const bool limb_placed = searchMissingLimbs (s);
  const bool limb_retry = limb_placed && std::find (s.limb.done.begin (), s.limb.done.end (), 0) != s.limb.done.end ();
  const int dropped = dropFarPairs (s);
  s.result.rechecked_correspondences = dropped;
  if (dropped == 0 && !limb_placed)
    return;
  flowAgain (s, plastic_rounds);
  // Two limbs missing, one placed and one not: the re-checked flow has now fitted the placed one
  // to its points, so the other one's data is what is left unexplained; it is searched once
  // more, and a placement flows once more.
  if (limb_retry && !s.result.recheck_reverted && searchMissingLimbs (s))
    flowAgain (s, plastic_rounds);
}

} // namespace detail
} // namespace registration
} // namespace autopose

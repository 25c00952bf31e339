// The roll search between the first cloud stage and the first plastic round (doc/posing.md
// "Roll search"): each labelled extremity's region, the template's rest shape of it, turned about
// its limb's axis and scored against the scan points around its labelled scan point.
#include "solver_stages.h"

namespace autopose {
namespace registration {
namespace detail {

namespace {

/** The region's sample indices that exist. */
RollRegion
validRegion (const RollRegion& region, Eigen::Index n_samples)
{
  RollRegion valid;
  for (int sidx : region.samples)
    if (sidx >= 0 && sidx < n_samples)
      valid.samples.push_back (sidx);
  for (int sidx : region.ring)
    if (sidx >= 0 && sidx < n_samples)
      valid.ring.push_back (sidx);
  return valid;
}

/** The region's scan points: within the region radius of its labelled scan point (the tip, e.g.
  * a finger tip: the ball holds the hand and not the forearm beyond the wrist). Better than the
  * points whose nearest sample is in the region: a turned hand's samples do not lie on its own
  * scan points. */
void
regionScanPoints (const SolverState& s, const RollRegion& region, Eigen::MatrixX3d& points)
{
  points.resize (0, 3);
  if (region.correspondence < 0 || region.correspondence >= s.corr.count)
    return;
  const double radius2 = s.par.roll.region_radius * s.par.roll.region_radius;
  const Eigen::RowVector3d tip = s.corr.target.row (region.correspondence);
  Eigen::Index count = 0;
  for (Eigen::Index q = 0; q < s.num_points; ++q)
    count += (s.scan.row (q) - tip).squaredNorm () <= radius2;
  points.resize (count, 3);
  for (Eigen::Index q = 0, c = 0; q < s.num_points; ++q)
    if ((s.scan.row (q) - tip).squaredNorm () <= radius2)
      points.row (c++) = s.scan.row (q);
}

} // namespace

void
searchRolls (SolverState& s)
{
  const GradientFlowParameters& par = s.par;
  CloudSprings& c = s.cloud;
  RollSprings& roll = s.roll;
  s.samples.rows.apply (s.rest, c.sample_pos);  // the template's shape (pre-aligned, normalised frame)
  const Eigen::MatrixX3d rest_sample_pos = c.sample_pos;
  s.samples.rows.apply (s.flow.x, c.sample_pos);
  Eigen::MatrixX3d points, turned;
  for (const RollRegion& region : s.in.roll_regions)
  {
    const RollRegion valid = validRegion (region, s.samples.count);
    regionScanPoints (s, region, points);
    RollSearchResult rs = searchRoll (c.sample_pos, rest_sample_pos, valid, points, par.roll.angles, par.roll.truncation, turned);
    // A clear winner gets springs to its turned positions.
    rs.turned = !rs.scores.empty () && rs.angle != 0.0 && rs.score_best < (1.0 - par.roll.margin) * rs.score_current;
    if (rs.turned)
    {
      const Eigen::Index old = roll.anchor.rows ();
      roll.anchor.conservativeResize (old + turned.rows (), 3);
      roll.anchor.bottomRows (turned.rows ()) = turned;
      roll.sample.insert (roll.sample.end (), valid.samples.begin (), valid.samples.end ());
      ++s.result.turned_regions;
    }
    s.result.roll_searches.push_back (rs);
  }
  roll.active = !roll.sample.empty ();
}

} // namespace detail
} // namespace registration
} // namespace autopose

// Roll search of the labelled extremities (doc/posing.md "Roll search"): on the default template
// (MakeHuman base mesh), a scan whose left hand is turned about the forearm axis must be found
// turned by that angle, and the template's own hand must be found unturned.
#include <autopose/common/default_template.h>
#include <autopose/registration/extremity_roll.h>
#include <autopose/simulation/skeleton.h>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <vector>

using namespace autopose;
using namespace autopose::registration;

namespace {

/** The template, every 4th vertex as a surface sample (as the registration samples ~3,000 of
  * its 13,380 vertices) and the left hand's roll region (geodesic radius 0.1 of the bounding-box
  * diagonal, the default roll.region_radius). */
struct HandCase
{
  TriangleMesh tpl;
  std::vector<int> sample_vertex;
  Eigen::MatrixX3d samples;
  RollRegion region;
  Eigen::Vector3d pivot, axis;
};

const HandCase&
handCase ()
{
  static const HandCase c = [] {
    HandCase h;
    h.tpl = loadDefaultTemplate ();
    for (Eigen::Index i = 0; i < h.tpl.numVertices (); i += 4)
      h.sample_vertex.push_back (static_cast<int> (i));
    h.samples.resize (static_cast<Eigen::Index> (h.sample_vertex.size ()), 3);
    for (std::size_t s = 0; s < h.sample_vertex.size (); ++s)
      h.samples.row (static_cast<Eigen::Index> (s)) = h.tpl.vertices.row (h.sample_vertex[s]);
    const TemplateExtremities named = findExtremities (h.tpl, defaultTemplateSkeleton ());
    const double size = (h.tpl.vertices.colwise ().maxCoeff () - h.tpl.vertices.colwise ().minCoeff ()).norm ();
    std::vector<RollRegion> regions;
    geodesicRollRegions (h.tpl, h.sample_vertex, h.tpl.vertices.row (named.left_hand), 0.1 * size, 0.03 * size, regions);
    h.region = regions.front ();
    // The axis as searchRoll takes it: ring centroid -> region centroid.
    Eigen::RowVector3d ring = Eigen::RowVector3d::Zero (), hand = Eigen::RowVector3d::Zero ();
    for (int s : h.region.ring)
      ring += h.samples.row (s);
    for (int s : h.region.samples)
      hand += h.samples.row (s);
    ring /= static_cast<double> (h.region.ring.size ());
    hand /= static_cast<double> (h.region.samples.size ());
    h.pivot = ring.transpose ();
    h.axis = (hand - ring).transpose ().normalized ();
    return h;
  }();
  return c;
}

/** The hand's vertices (geodesically within the region) turned by degrees about the axis: the
  * "scan" of that hand. */
Eigen::MatrixX3d
turnedHandPoints (double degrees)
{
  const HandCase& h = handCase ();
  const Eigen::Matrix3d R = Eigen::AngleAxisd (degrees * M_PI / 180.0, h.axis).toRotationMatrix ();
  Eigen::MatrixX3d points (static_cast<Eigen::Index> (h.region.samples.size ()) * 4, 3);
  Eigen::Index n = 0;
  for (int s : h.region.samples)
    for (int k = 0; k < 4; ++k)  // the sample's vertex and the next three (a denser scan than the samples)
    {
      const int v = h.sample_vertex[static_cast<std::size_t> (s)] + k;
      if (v < h.tpl.numVertices ())
        points.row (n++) = (R * (h.tpl.vertices.row (v).transpose () - h.pivot) + h.pivot).transpose ();
    }
  points.conservativeResize (n, 3);
  return points;
}

} // namespace

TEST (ExtremityRoll, GeodesicRegionIsTheHandNotTheThigh)
{
  // The A-pose hand hangs a few cm beside the thigh: a geodesic region must hold no thigh
  // sample. Every region sample lies within the radius (0.1 of the diagonal, ~19 cm) of the tip
  // along the surface, hence also in space; none is below the tip's height by more than that
  // either, and the ring (the forearm's wrist end) is above the hand (the arm hangs down).
  const HandCase& h = handCase ();
  ASSERT_GE (h.region.samples.size (), 100u);  // the MakeHuman hand: ~1,500 vertices, every 4th
  ASSERT_GE (h.region.ring.size (), 10u);
  const TemplateExtremities named = findExtremities (h.tpl, defaultTemplateSkeleton ());
  const Eigen::RowVector3d tip = h.tpl.vertices.row (named.left_hand);
  const double size = (h.tpl.vertices.colwise ().maxCoeff () - h.tpl.vertices.colwise ().minCoeff ()).norm ();
  for (int s : h.region.samples)
    EXPECT_LE ((h.samples.row (s) - tip).norm (), 0.1 * size + 1e-9);
  // Thigh samples would lie on the body's side of the hand, towards the midline (x = 0): the
  // hand's samples stay on the tip's side of the midline.
  for (int s : h.region.samples)
    EXPECT_GT (h.samples (s, 0) * tip[0], 0.0) << "sample " << s;
  EXPECT_GT (h.pivot[1], tip[1]);  // the wrist is above the hanging hand's tip
}

TEST (ExtremityRoll, FindsAHandTurnedAboutTheForearm)
{
  // The scan's hand turned by +90 and -90 degrees: the search (24 angles, 15 degrees apart)
  // must find that turn within one step, and it must beat the current placement by more than
  // the default margin (roll.margin = 0.15), since the turned hand fits its scan exactly.
  const HandCase& h = handCase ();
  const double truncation = 0.02 * (h.tpl.vertices.colwise ().maxCoeff () - h.tpl.vertices.colwise ().minCoeff ()).norm ();
  for (double turn : {90.0, -90.0, 150.0})
  {
    Eigen::MatrixX3d turned;
    const RollSearchResult r = searchRoll (h.samples, h.samples, h.region, turnedHandPoints (turn), 24, truncation, turned);
    ASSERT_EQ (r.scores.size (), 24u);
    std::printf ("turn %.0f: found %.0f, score %.5f against %.5f at 0\n", turn, r.angle, r.score_best, r.score_current);
    double diff = std::fmod (std::abs (r.angle - turn), 360.0);
    diff = std::min (diff, 360.0 - diff);
    EXPECT_LE (diff, 15.0) << "turn " << turn << " found " << r.angle;
    EXPECT_LT (r.score_best, 0.85 * r.score_current) << "turn " << turn;
    EXPECT_EQ (turned.rows (), static_cast<Eigen::Index> (h.region.samples.size ()));
  }
}

TEST (ExtremityRoll, KeepsAHandThatFits)
{
  // The scan is the template's own hand: 0 degrees must score best (no turn to take).
  const HandCase& h = handCase ();
  const double truncation = 0.02 * (h.tpl.vertices.colwise ().maxCoeff () - h.tpl.vertices.colwise ().minCoeff ()).norm ();
  Eigen::MatrixX3d turned;
  const RollSearchResult r = searchRoll (h.samples, h.samples, h.region, turnedHandPoints (0.0), 24, truncation, turned);
  EXPECT_EQ (r.angle, 0.0);
  // Too few points: no search, no turn.
  const RollSearchResult none = searchRoll (h.samples, h.samples, h.region, turnedHandPoints (0.0).topRows (5), 24, truncation, turned);
  EXPECT_TRUE (none.scores.empty ());
  EXPECT_EQ (turned.rows (), 0);
}

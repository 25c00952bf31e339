// Partial labellings (ExtremaParameters::allow_one_missing): when no five extremities fit but four
// do, the four are labelled and the fifth is named missing, never invented. Simulated scans of the
// poseable default template (exact ground truth: each template sample's location on the posed
// mesh), made in memory as autopose_benchmark_correspondence makes them; the Kinect frame (head to
// chest only) must stay refused.
#include "extrema_test_template.h"

#include <gtest/gtest.h>

#include "shared_data.h"

#include <autopose/common/cloud_io.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/triangle_mesh.h>
#include <autopose/registration/extrema_matcher.h>
#include <autopose/simulation/depth_camera.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/scan_simulation.h>
#include <autopose/surface/mesh_sampling.h>

#include <algorithm>
#include <fstream>
#include <limits>
#include <queue>
#include <string>

using autopose::registration::Extremity;
using autopose::registration::ExtremaMatcher;
using autopose::registration::ExtremaPair;
using autopose::registration::extremityName;

namespace {

const std::string kData = AUTOPOSE_DATA_DIR;

using autopose::test::TemplateSetup;
using autopose::test::setup;

struct Scan
{
  Eigen::MatrixX3d points;
  Eigen::MatrixX3d clean_points;     // the points without their noise (scan frame)
  Eigen::MatrixX3d truth_of_sample;  // where each template sample lies on the scanned body (scan frame)
  double height = 0.0;
};

/** A scan of a pose of the poseable template (any preset name, including the hard ones) by the
  * camera preset: sampling_seed seeds the scan's sampling, motion_seed its rigid motion. */
Scan
scanOfPreset (const std::string& preset, bool another_person, double sigma, const std::string& cameras,
              std::uint64_t sampling_seed, std::uint64_t motion_seed)
{
  const TemplateSetup& s = setup ();
  const autopose::ShapeVariation shape =
      another_person ? autopose::ShapeVariation::anotherPerson () : autopose::ShapeVariation ();
  const autopose::TriangleMesh posed = s.pt.posed (s.pt.presetPose (preset), shape);
  autopose::ScanOptions options;
  options.point_count = 20000;
  options.noise.sigma = sigma;
  options.seed = sampling_seed;
  options.motion = autopose::randomRigidMotion (motion_seed);
  const autopose::SimulatedScan scan = autopose::simulateScan (posed, autopose::cameraPreset (cameras, posed), options);
  Scan out;
  out.points = scan.points;
  out.clean_points = scan.clean_points;
  out.truth_of_sample = autopose::locationsToPoints (posed, s.samples.locations);
  out.truth_of_sample = (out.truth_of_sample * scan.motion.linear ().transpose ()).rowwise () + scan.motion.translation ().transpose ();
  out.height = s.height * shape.height_scale;
  return out;
}

/** A complete scan of a preset (clean unless sigma > 0, metres), seeded as the correspondence
  * benchmark seeds preset k (or with scan_seed for both the sampling and the rigid motion, as the
  * pose benchmark seeds its cases). */
Scan
simulate (const std::string& preset, int k, bool another_person, double sigma = 0.0, int scan_seed = -1)
{
  return scanOfPreset (preset, another_person, sigma, "complete", static_cast<std::uint64_t> (scan_seed >= 0 ? scan_seed : 100 + k),
                       static_cast<std::uint64_t> (scan_seed >= 0 ? scan_seed : 200 + k));
}

/** Distance (fraction of height) of the scan point labelled e from the truth of the template's
  * extremity t. */
double
error (const ExtremaMatcher& m, const Scan& scan, int e, int t)
{
  const int si = m.getScanExtremities ().index[static_cast<std::size_t> (e)];
  const int ti = m.getTemplateExtremities ().index[static_cast<std::size_t> (t)];
  return (scan.points.row (si) - scan.truth_of_sample.row (ti)).norm () / scan.height;
}

/** The partial labelling must be exactly right: one extremity missing and named, each of the four
  * labelled within 5 % of height of its own truth (the criterion, ~9 cm: smaller than a
  * hand, so a wrong limb is caught) and nearer its own truth than the other side's (left/right),
  * and the pairs: the four labelled first (Extremity order), then extended ones. */
void
expectRightPartial (const ExtremaMatcher& m, const Scan& scan, bool ok, const std::vector<ExtremaPair>& pairs)
{
  const auto& r = m.getScanExtremities ();
  ASSERT_TRUE (ok) << r.message;
  EXPECT_TRUE (r.accepted);
  EXPECT_FALSE (r.complete);
  ASSERT_EQ (r.missing.size (), 1u) << r.message;
  const int missing = static_cast<int> (r.missing[0]);
  EXPECT_EQ (r.index[static_cast<std::size_t> (missing)], -1);
  EXPECT_NE (r.message.find (extremityName (missing)), std::string::npos) << r.message;
  const int other_side[5] = {0, 2, 1, 4, 3};
  int labelled = 0;
  for (int e = 0; e < 5; ++e) {
    if (e == missing)
      continue;
    ASSERT_GE (r.index[static_cast<std::size_t> (e)], 0) << extremityName (e);
    EXPECT_LT (error (m, scan, e, e), 0.05) << extremityName (e);
    if (e != 0) {
      EXPECT_LT (error (m, scan, e, e), error (m, scan, e, other_side[e])) << extremityName (e) << " on the wrong side";
    }
    EXPECT_EQ (pairs[static_cast<std::size_t> (labelled)].label, e);
    EXPECT_EQ (pairs[static_cast<std::size_t> (labelled)].residual, 0.0);
    ++labelled;
  }
  // The extension still runs: 60 template nodes, 5 of them the template's extremities, of which the
  // missing one has no pair, so 4 + 55 pairs.
  EXPECT_EQ (pairs.size (), 59u);
  for (std::size_t i = 4; i < pairs.size (); ++i)
    EXPECT_EQ (pairs[i].label, -1);
}

/** A matcher on the default graph alone (refine_factor 1: no finer graph, neither in the analysis
  * nor in the matcher's retry; no contact retry), with the template of s. */
void
setUpCoarse (ExtremaMatcher& m, const TemplateSetup& s, autopose::registration::ExtremaParameters p = {})
{
  p.refine_factor = 1.0;
  p.contact_retry_gap = 0.0;
  m.setParameters (p);
  ASSERT_TRUE (m.setTemplate (s.samples.points, nullptr)) << m.getMessage ();
}

} // namespace

// Arms crossed over the chest: a hand touches the body, the contact short-circuits the neighbour
// graph and no five-labelling fits (mismatch 0.10-0.12 > 0.09); the four others fit at 0.03.
// On the default graph alone (refine_factor 1: the finer graph's retry of the matcher off).
TEST (ExtremaPartial, ArmsCrossedIsLabelledPartiallyAndRight)
{
  const TemplateSetup& s = setup ();
  ExtremaMatcher m;
  setUpCoarse (m, s);
  if (HasFatalFailure ())
    return;
  for (bool another : {false, true}) {
    SCOPED_TRACE (another ? "another person" : "default template");
    const Scan scan = simulate ("arms_crossed", 5, another);
    std::vector<ExtremaPair> pairs;
    const bool ok = m.match (scan.points, nullptr, pairs);
    expectRightPartial (m, scan, ok, pairs);
    // A hand is the missing one (the other hand's contact is what broke the five).
    const Extremity missing = m.getScanExtremities ().missing.empty () ? Extremity::kHead : m.getScanExtremities ().missing[0];
    EXPECT_TRUE (missing == Extremity::kLeftHand || missing == Extremity::kRightHand) << extremityName (missing);
  }
}

namespace {

/** Crossed arms at sigma 5 mm, the default template's own body and another person's, matched with
  * these parameters: all five labelled, each within 5 % of height of its own truth (the issue's
  * criterion) and nearer it than the other side's. */
void
expectCrossedArmsFiveRight (const autopose::registration::ExtremaParameters& p)
{
  const TemplateSetup& s = setup ();
  ExtremaMatcher m;
  m.setParameters (p);
  ASSERT_TRUE (m.setTemplate (s.samples.points, nullptr)) << m.getMessage ();
  for (bool another : {false, true}) {
    SCOPED_TRACE (another ? "another person" : "default template");
    const Scan scan = simulate ("arms_crossed", 5, another);
    std::vector<ExtremaPair> pairs;
    ASSERT_TRUE (m.match (scan.points, nullptr, pairs)) << m.getScanExtremities ().message;
    ASSERT_TRUE (m.getScanExtremities ().complete) << m.getScanExtremities ().message;
    const int other_side[5] = {0, 2, 1, 4, 3};
    for (int e = 0; e < 5; ++e) {
      EXPECT_LT (error (m, scan, e, e), 0.05) << extremityName (e);
      if (e != 0) {
        EXPECT_LT (error (m, scan, e, e), error (m, scan, e, other_side[e])) << extremityName (e) << " on the wrong side";
      }
    }
  }
}

} // namespace

// The contact retry alone (no finer graph): the edges across the air between the crossed forearms
// and the body are cut (doc/correspondence.md step 15), and all five must be labelled right, by
// the same criterion as on the finer graph below.
TEST (ExtremaPartial, ArmsCrossedFiveWithContactEdgesCut)
{
  autopose::registration::ExtremaParameters p;
  p.refine_factor = 1.0;
  expectCrossedArmsFiveRight (p);
}

// With finer_retry the matcher retries a labelling of fewer than five on a graph of twice the
// nodes (ExtremaMatcher::match, doc/correspondence.md): there the right hand tucked under the left
// arm separates from it, and all five must be labelled right: each within 5 % of height of its own
// truth (the criterion) and nearer it than the other side's.
TEST (ExtremaPartial, ArmsCrossedFiveOnTheFinerGraph)
{
  // The finer-graph retry alone (off by default since the contact retry does this, step 15).
  autopose::registration::ExtremaParameters p;
  p.finer_retry = true;
  p.contact_retry_gap = 0.0;
  expectCrossedArmsFiveRight (p);
}

// The switch: without allow_one_missing the same scan is refused, with the hand named missing.
TEST (ExtremaPartial, SwitchedOffRefusesAndNamesTheHand)
{
  const TemplateSetup& s = setup ();
  autopose::registration::ExtremaParameters p;
  p.allow_one_missing = false;
  ExtremaMatcher m;
  setUpCoarse (m, s, p);  // the default graph alone, as above
  if (HasFatalFailure ())
    return;
  const Scan scan = simulate ("arms_crossed", 5, false);
  std::vector<ExtremaPair> pairs;
  EXPECT_FALSE (m.match (scan.points, nullptr, pairs));
  EXPECT_TRUE (pairs.empty ());
  EXPECT_FALSE (m.getScanExtremities ().accepted);
  const auto& missing = m.getScanExtremities ().missing;
  ASSERT_EQ (missing.size (), 1u) << m.getScanExtremities ().message;
  EXPECT_TRUE (missing[0] == Extremity::kLeftHand || missing[0] == Extremity::kRightHand);
}

// Crossed arms under sigma = 10 mm noise: the voxel grows with the noise (2.0 cm clean, 2.8 cm here,
// the node count being fixed), a hand touching the other arm shares nodes with it and both hands
// lose their peaks (strength < 0.08, 0.12 needed): only the head and the feet are candidates, so the
// scan was refused. With fewer than five strong candidates the body is analysed once more on a
// graph of twice the nodes (refine_factor), which separates the left hand: the same partial
// labelling as on the clean scan (the right hand, tucked under the left arm, missing) must follow,
// each labelled extremity within 5 % of height of its truth (the criterion).
TEST (ExtremaPartial, FinerGraphSeparatesAHandTouchingTheBodyUnderNoise)
{
  const TemplateSetup& s = setup ();
  const Scan scan = simulate ("arms_crossed", 5, false, 0.010);
  ExtremaMatcher coarse;
  autopose::registration::ExtremaParameters no_three;
  no_three.allow_two_missing = false;  // the head and feet alone would be accepted (step 16)
  setUpCoarse (coarse, s, no_three);
  if (HasFatalFailure ())
    return;
  std::vector<ExtremaPair> pairs;
  // Without the finer graph: refused, both hands named missing (the cause this test guards).
  EXPECT_FALSE (coarse.match (scan.points, nullptr, pairs)) << coarse.getScanExtremities ().message;
  EXPECT_EQ (coarse.getScanExtremities ().missing.size (), 2u) << coarse.getScanExtremities ().message;

  ExtremaMatcher m;
  ASSERT_TRUE (m.setTemplate (s.samples.points, nullptr)) << m.getMessage ();
  const bool ok = m.match (scan.points, nullptr, pairs);
  expectRightPartial (m, scan, ok, pairs);
  ASSERT_EQ (m.getScanExtremities ().missing.size (), 1u);
  EXPECT_EQ (m.getScanExtremities ().missing[0], Extremity::kRightHand) << m.getScanExtremities ().message;
  // The finer graph is the one labelled: more nodes than the coarse one.
  EXPECT_GT (m.getScanAnalysis ().graph.size (), coarse.getScanAnalysis ().graph.size () * 3 / 2);
}

/** A labelling of the head and both feet (ExtremaParameters::allow_two_missing): both hands named
  * missing with no pair, the three within 5 % of height of their truth (the criterion, about
  * 9 cm: less than the 0.3 m between the feet, so a foot taken for the other, or for the head, 1.7 m
  * away, fails), each foot nearer its own truth than the other's, and extended pairs only on the
  * template's lower legs (nearer a foot than 0.3 x the head-foot distance: on the arms a pair is matched
  * through the contact, on the torso and thighs front and back are confused; doc/correspondence.md
  * step 17), every one of them within 0.1 x the body's height of its truth (about 17 cm: measured at
  * most 152 mm on 26 held-out crossed-arms scans at sigma 5-20 mm, while a pair on the wrong leg or
  * the torso lies 0.3 m or more away). With strict_feet false (sigma 20 mm) a foot need only lie within half the true
  * feet's separation of its own truth (0.15 m here: the point is at that foot and at no other tip;
  * at sigma 20 mm the tips wander, measured 1-7 % of height on 17 held-out crossed-arms scans). */
void
expectRightHeadAndFeet (const ExtremaMatcher& m, const Scan& scan, bool ok, const std::vector<ExtremaPair>& pairs,
                        bool strict_feet = true)
{
  const auto& r = m.getScanExtremities ();
  ASSERT_TRUE (ok) << r.message;
  EXPECT_TRUE (r.accepted);
  EXPECT_FALSE (r.complete);
  ASSERT_EQ (r.missing.size (), 2u) << r.message;
  EXPECT_EQ (r.missing[0], Extremity::kLeftHand);
  EXPECT_EQ (r.missing[1], Extremity::kRightHand);
  EXPECT_NE (r.message.find ("left_hand right_hand missing"), std::string::npos) << r.message;
  for (int e : {1, 2})
    EXPECT_EQ (r.index[static_cast<std::size_t> (e)], -1);
  const auto truth = [&] (int t) {
    return scan.truth_of_sample.row (m.getTemplateExtremities ().index[static_cast<std::size_t> (t)]);
  };
  const double feet_apart = (truth (3) - truth (4)).norm () / scan.height;
  for (int e : {0, 3, 4}) {
    ASSERT_GE (r.index[static_cast<std::size_t> (e)], 0) << extremityName (e);
    EXPECT_LT (error (m, scan, e, e), e == 0 || strict_feet ? 0.05 : 0.5 * feet_apart) << extremityName (e);
  }
  EXPECT_LT (error (m, scan, 3, 3), error (m, scan, 3, 4)) << "left_foot on the wrong side";
  EXPECT_LT (error (m, scan, 4, 4), error (m, scan, 4, 3)) << "right_foot on the wrong side";
  // The three, and the extension on the lower legs: 8 of the template's 55 farthest-point nodes lie
  // there; at least 4 (two per leg) so that the legs are held.
  ASSERT_GE (pairs.size (), 3u + 4u);
  EXPECT_EQ (pairs[0].label, 0);
  EXPECT_EQ (pairs[1].label, 3);
  EXPECT_EQ (pairs[2].label, 4);
  const auto& tb = m.getTemplateBody ();
  const auto& graph = m.getTemplateAnalysis ().graph;
  const double head_foot = 0.5 * (tb.geodesic (0, 3) + tb.geodesic (0, 4));
  for (std::size_t i = 3; i < pairs.size (); ++i) {
    EXPECT_EQ (pairs[i].label, -1);
    const int v = graph.node_of_point[static_cast<std::size_t> (pairs[i].source)];
    EXPECT_LT (std::min (tb.distance[3][static_cast<std::size_t> (v)], tb.distance[4][static_cast<std::size_t> (v)]), 0.3 * head_foot)
        << "extended pair " << i << " off the template's lower legs";
    EXPECT_LT ((scan.clean_points.row (pairs[i].target) - scan.truth_of_sample.row (pairs[i].source)).norm (), 0.1 * scan.height)
        << "extended pair " << i;
  }
}

// The pose benchmark's crossed arms at sigma 10 mm (its seed 122) on the default graph alone has
// three strong candidates, at the true head and feet (ground truth below): with both hands against
// the body they are labelled as the head and both feet, both hands missing (step 16). With
// allow_two_missing off the refusal's report must name those as found and the two hands as missing
// (before, the head was taken for a foot: its tip area, 3.85, is more than twice a foot's).
TEST (ExtremaPartial, ThreeCandidatesAreLabelledAsHeadAndFeet)
{
  const TemplateSetup& s = setup ();
  const Scan scan = simulate ("arms_crossed", 0, false, 0.010, 122);
  ExtremaMatcher m;
  autopose::registration::ExtremaParameters three;
  three.allow_two_missing = true;
  setUpCoarse (m, s, three);
  if (HasFatalFailure ())
    return;
  std::vector<ExtremaPair> pairs;
  const bool ok = m.match (scan.points, nullptr, pairs);
  // Ground truth: the strong candidates are the head and the two feet (each within 5 % of height of
  // the truth of one of them).
  const auto& a = m.getScanAnalysis ();
  int strong = 0;
  for (std::size_t c = 0; c < a.candidates.size (); ++c) {
    if (a.strength[c] < m.getParameters ().min_labelled_strength)
      continue;
    ++strong;
    double nearest = std::numeric_limits<double>::infinity ();
    for (int e : {0, 3, 4}) {
      const int ti = m.getTemplateExtremities ().index[static_cast<std::size_t> (e)];
      nearest = std::min (nearest, (a.graph.nodes.row (a.candidates[c]) - scan.truth_of_sample.row (ti)).norm () / scan.height);
    }
    EXPECT_LT (nearest, 0.05) << "candidate " << c;
  }
  ASSERT_EQ (strong, 3);
  expectRightHeadAndFeet (m, scan, ok, pairs);

  ExtremaMatcher off;
  autopose::registration::ExtremaParameters no_three;
  no_three.allow_two_missing = false;
  setUpCoarse (off, s, no_three);
  if (HasFatalFailure ())
    return;
  ASSERT_FALSE (off.match (scan.points, nullptr, pairs));
  const auto& missing = off.getScanExtremities ().missing;
  ASSERT_EQ (missing.size (), 2u) << off.getScanExtremities ().message;
  EXPECT_EQ (missing[0], Extremity::kLeftHand) << off.getScanExtremities ().message;
  EXPECT_EQ (missing[1], Extremity::kRightHand) << off.getScanExtremities ().message;
  EXPECT_NE (off.getScanExtremities ().message.find ("found: head left_foot right_foot"), std::string::npos)
      << off.getScanExtremities ().message;
}

// The pose benchmark's refused crossed arms at sigma 20 mm (seed 123; allow_two_missing on): only the
// head and the feet are strong candidates (the hands lie against the body inside the noise layer),
// and the plain three-pair mismatch is 0.08 (the feet's distance through the crotch is 0.82 x the
// template's: the thighs join in the graph). Labelled as the head and both feet, both hands missing.
TEST (ExtremaPartial, CrossedArmsUnderHeavyNoiseAreLabelledAsHeadAndFeet)
{
  const TemplateSetup& s = setup ();
  const Scan scan = simulate ("arms_crossed", 0, false, 0.020, 123);
  ExtremaMatcher m;
  autopose::registration::ExtremaParameters three;
  three.allow_two_missing = true;
  m.setParameters (three);
  ASSERT_TRUE (m.setTemplate (s.samples.points, nullptr)) << m.getMessage ();
  std::vector<ExtremaPair> pairs;
  const bool ok = m.match (scan.points, nullptr, pairs);
  expectRightHeadAndFeet (m, scan, ok, pairs, false);
  // Off: refused, both hands named missing, the head and feet named found.
  ExtremaMatcher off;
  autopose::registration::ExtremaParameters no_three;
  no_three.allow_two_missing = false;
  off.setParameters (no_three);
  ASSERT_TRUE (off.setTemplate (s.samples.points, nullptr)) << off.getMessage ();
  EXPECT_FALSE (off.match (scan.points, nullptr, pairs));
  EXPECT_FALSE (off.getScanExtremities ().accepted);
  ASSERT_EQ (off.getScanExtremities ().missing.size (), 2u) << off.getScanExtremities ().message;
  EXPECT_EQ (off.getScanExtremities ().missing[0], Extremity::kLeftHand);
  EXPECT_EQ (off.getScanExtremities ().missing[1], Extremity::kRightHand);
}

// Left and right on a single view: the toe vector's direction comes from the toe cap's centroid
// (0.04 x head-foot), not from the tip node alone, which wanders sideways on a half-seen foot. These
// two one-camera random poses of the benchmark (random7, random11: k = 7 + s) were refused as "left
// and right undecidable" (side confidence 0.37, 0.38 < 0.4) with the tip node; they must now be
// labelled with all five within 5 % of height of their truth (the criterion) and each hand
// and foot nearer its own truth than the other side's, at a side confidence above the gate.
TEST (ExtremaPartial, OneCameraSidesFromTheToeCap)
{
  const TemplateSetup& s = setup ();
  ExtremaMatcher m;
  ASSERT_TRUE (m.setTemplate (s.samples.points, nullptr)) << m.getMessage ();
  const int other_side[5] = {0, 2, 1, 4, 3};
  for (int r : {7, 11}) {
    SCOPED_TRACE ("random" + std::to_string (r));
    const int k = 7 + r;
    const autopose::TriangleMesh posed = s.pt.posed (s.pt.randomPose (static_cast<std::uint64_t> (1000 + r)));
    autopose::ScanOptions options;
    options.point_count = 20000;
    options.seed = static_cast<std::uint64_t> (100 + k);
    options.motion = autopose::randomRigidMotion (static_cast<std::uint64_t> (200 + k));
    const autopose::SimulatedScan sim = autopose::simulateScan (posed, autopose::cameraPreset ("front", posed), options);
    Scan scan;
    scan.points = sim.points;
    scan.truth_of_sample = autopose::locationsToPoints (posed, s.samples.locations);
    scan.truth_of_sample = (scan.truth_of_sample * sim.motion.linear ().transpose ()).rowwise () + sim.motion.translation ().transpose ();
    scan.height = s.height;
    std::vector<ExtremaPair> pairs;
    ASSERT_TRUE (m.match (scan.points, nullptr, pairs)) << m.getScanExtremities ().message;
    const auto& res = m.getScanExtremities ();
    EXPECT_TRUE (res.complete) << res.message;
    EXPECT_GE (res.side_confidence, m.getParameters ().min_side_confidence);
    for (int e = 0; e < 5; ++e) {
      EXPECT_LT (error (m, scan, e, e), 0.05) << extremityName (e);
      if (e != 0) {
        EXPECT_LT (error (m, scan, e, e), error (m, scan, e, other_side[e])) << extremityName (e) << " on the wrong side";
      }
    }
  }
}

/** The scan with the points within radius (fraction of height) of the true tip of e removed. */
Scan
hide (Scan scan, const ExtremaMatcher& m, Extremity e, double radius)
{
  const int ti = m.getTemplateExtremities ().index[static_cast<std::size_t> (e)];
  const Eigen::RowVector3d tip = scan.truth_of_sample.row (ti);
  Eigen::MatrixX3d kept (scan.points.rows (), 3), kept_clean (scan.points.rows (), 3);
  Eigen::Index n = 0;
  for (Eigen::Index i = 0; i < scan.points.rows (); ++i)
    if ((scan.points.row (i) - tip).norm () > radius * scan.height) {
      kept_clean.row (n) = scan.clean_points.row (i);
      kept.row (n++) = scan.points.row (i);
    }
  scan.points = kept.topRows (n);
  scan.clean_points = kept_clean.topRows (n);
  return scan;
}

// An extremity hidden: the points within 18-25 % of height of its true tip removed (a hand and
// forearm, a foot and shin, the head and neck out of the view). What is left of the limb is a
// stump that may still be a candidate and fit the five (mismatch 0.02-0.09): the truncation test
// (max_truncation, its distances fall short by 0.10-0.16 of the body length) takes it out, and the
// extremity must be named missing with the other four right, never the stump labelled in its
// place (it would sit 18-25 % of height from the truth). This covers the three partial branches
// (a single hand, a single foot against the midline, a missing head: up from the torso).
TEST (ExtremaPartial, HiddenExtremityIsNamedMissing)
{
  const TemplateSetup& s = setup ();
  ExtremaMatcher m;
  ASSERT_TRUE (m.setTemplate (s.samples.points, nullptr)) << m.getMessage ();
  struct Hidden
  {
    const char* preset;
    int k;
    Extremity e;
    double radius;
  };
  for (const Hidden& h : {Hidden{"t_pose", 1, Extremity::kRightHand, 0.25}, Hidden{"walking", 3, Extremity::kRightHand, 0.18},
                          Hidden{"walking", 3, Extremity::kRightFoot, 0.18}, Hidden{"walking", 3, Extremity::kHead, 0.18}}) {
    SCOPED_TRACE (std::string (h.preset) + " without " + extremityName (h.e));
    const Scan scan = hide (simulate (h.preset, h.k, false), m, h.e, h.radius);
    std::vector<ExtremaPair> pairs;
    const bool ok = m.match (scan.points, nullptr, pairs);
    expectRightPartial (m, scan, ok, pairs);
    const auto& r = m.getScanExtremities ();
    ASSERT_EQ (r.missing.size (), 1u);
    EXPECT_EQ (r.missing[0], h.e) << r.message;
  }
}

TEST (ExtremaPartial, KinectHeadToChestStaysRefused)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("kinect_person/person.pcd");
  const std::string path = kData + "/kinect_person/person.pcd";
  const TemplateSetup& s = setup ();
  ExtremaMatcher m;
  ASSERT_TRUE (m.setTemplate (s.samples.points, nullptr)) << m.getMessage ();
  const Eigen::MatrixX3d points = autopose::cloudToPoints (*autopose::loadCloud (path));
  std::vector<ExtremaPair> pairs;
  EXPECT_FALSE (m.match (points, nullptr, pairs));
  EXPECT_TRUE (pairs.empty ());
  EXPECT_FALSE (m.getScanExtremities ().accepted);
  // Head to chest: no legs, so at least both feet are missing (two: never a partial labelling).
  const auto& missing = m.getScanExtremities ().missing;
  EXPECT_NE (std::find (missing.begin (), missing.end (), Extremity::kLeftFoot), missing.end ());
  EXPECT_NE (std::find (missing.begin (), missing.end (), Extremity::kRightFoot), missing.end ());
  // With the head-and-feet labelling on (allow_two_missing): still refused, and nothing offered for
  // posing by side variants (no feet, so no head and feet).
  ExtremaMatcher three;
  autopose::registration::ExtremaParameters p;
  p.allow_two_missing = true;
  three.setParameters (p);
  ASSERT_TRUE (three.setTemplate (s.samples.points, nullptr)) << three.getMessage ();
  EXPECT_FALSE (three.match (points, nullptr, pairs));
  EXPECT_TRUE (pairs.empty ());
  EXPECT_FALSE (three.getScanExtremities ().accepted);
  EXPECT_FALSE (three.getScanExtremities ().side_undecided);
  EXPECT_FALSE (three.matchSideVariant (0, pairs));
}

// Too few candidates: the AMA jumping source as a scan of the default template has its forearms
// against the torso (3-5 cm: the graph's voxel adjacency links them), so only the head and the feet
// are strong candidates on the graph as built. Without the contact retry (doc/correspondence.md step
// 15) the refusal must name what was found and exactly the two hands as missing (not all five).
TEST (ExtremaPartial, TooFewCandidatesNamesWhatWasFound)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_jumping_noise/mesh_0000_source.obj");
  const std::string path = kData + "/ama_jumping_noise/mesh_0000_source.obj";
  const TemplateSetup& s = setup ();
  ExtremaMatcher m;
  autopose::registration::ExtremaParameters parameters;
  parameters.contact_retry_gap = 0.0;
  parameters.allow_two_missing = false;  // the refusal's report (on, the head and feet would be labelled)
  m.setParameters (parameters);
  ASSERT_TRUE (m.setTemplate (s.samples.points, nullptr)) << m.getMessage ();
  const Eigen::MatrixX3d points = autopose::cloudToPoints (*autopose::loadCloud (path));
  std::vector<ExtremaPair> pairs;
  EXPECT_FALSE (m.match (points, nullptr, pairs));
  const auto& r = m.getScanExtremities ();
  EXPECT_FALSE (r.accepted);
  ASSERT_EQ (r.missing.size (), 2u) << r.message;
  EXPECT_EQ (r.missing[0], Extremity::kLeftHand) << r.message;
  EXPECT_EQ (r.missing[1], Extremity::kRightHand) << r.message;
  EXPECT_NE (r.message.find ("found: head left_foot right_foot"), std::string::npos) << r.message;
}

// The same scan with the contact retry (the default): the edges across the air between forearm and
// torso are cut and all five are labelled. Ground truth is the source mesh's own surface, which has
// no contact (no two vertices within 2 cm are more than 0.3 m apart along it): the five labelled
// points' geodesic distances along the mesh edges must fit the template's matrix as a real body does
// (the stage's five-labelling limit 0.09; real and simulated bodies fit at 0.01-0.06, a hand taken
// at the elbow or the hip falls short by 0.3 m or more), and the head must be the top of the body.
TEST (ExtremaPartial, ContactRetryLabelsTheForearmsAgainstTheTorso)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_jumping_noise/mesh_0000_source.obj");
  const std::string path = kData + "/ama_jumping_noise/mesh_0000_source.obj";
  const TemplateSetup& s = setup ();
  ExtremaMatcher m;
  ASSERT_TRUE (m.setTemplate (s.samples.points, nullptr)) << m.getMessage ();
  const autopose::TriangleMesh mesh = autopose::loadMesh (path);
  const Eigen::MatrixX3d points = autopose::cloudToPoints (*autopose::loadCloud (path));
  std::vector<ExtremaPair> pairs;
  ASSERT_TRUE (m.match (points, nullptr, pairs)) << m.getScanExtremities ().message;
  const auto& r = m.getScanExtremities ();
  ASSERT_TRUE (r.complete) << r.message;
  // Mesh-edge Dijkstra from the mesh vertex at each labelled point (the mesh loader may order the
  // vertices differently from the cloud loader).
  std::array<int, 5> vertex;
  for (int e = 0; e < 5; ++e) {
    Eigen::Index v;
    (mesh.vertices.rowwise () - points.row (r.index[static_cast<std::size_t> (e)])).rowwise ().squaredNorm ().minCoeff (&v);
    vertex[static_cast<std::size_t> (e)] = static_cast<int> (v);
  }
  std::vector<std::vector<std::pair<int, double>>> adjacency (static_cast<std::size_t> (mesh.numVertices ()));
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.faces (f, k), b = mesh.faces (f, (k + 1) % 3);
      const double l = (mesh.vertices.row (a) - mesh.vertices.row (b)).norm ();
      adjacency[static_cast<std::size_t> (a)].emplace_back (b, l);
      adjacency[static_cast<std::size_t> (b)].emplace_back (a, l);
    }
  Eigen::Matrix<double, 5, 5> geodesic;
  for (int e = 0; e < 5; ++e) {
    std::vector<double> d (adjacency.size (), std::numeric_limits<double>::infinity ());
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
    d[static_cast<std::size_t> (vertex[static_cast<std::size_t> (e)])] = 0.0;
    queue.emplace (0.0, vertex[static_cast<std::size_t> (e)]);
    while (!queue.empty ()) {
      const Item top = queue.top ();
      queue.pop ();
      if (top.first > d[static_cast<std::size_t> (top.second)])
        continue;
      for (const auto& edge : adjacency[static_cast<std::size_t> (top.second)])
        if (top.first + edge.second < d[static_cast<std::size_t> (edge.first)]) {
          d[static_cast<std::size_t> (edge.first)] = top.first + edge.second;
          queue.emplace (d[static_cast<std::size_t> (edge.first)], edge.first);
        }
    }
    for (int j = 0; j < 5; ++j)
      geodesic (e, j) = d[static_cast<std::size_t> (vertex[static_cast<std::size_t> (j)])];
  }
  const Eigen::Matrix<double, 5, 5>& t = m.getTemplateBody ().geodesic;
  double tt = 0.0, ts = 0.0;
  for (int i = 0; i < 5; ++i)
    for (int j = i + 1; j < 5; ++j) {
      tt += t (i, j) * t (i, j);
      ts += t (i, j) * geodesic (i, j);
    }
  const double scale = ts / tt;
  double err = 0.0, sum = 0.0;
  for (int i = 0; i < 5; ++i)
    for (int j = i + 1; j < 5; ++j) {
      err += std::abs (scale * t (i, j) - geodesic (i, j));
      sum += scale * t (i, j);
    }
  EXPECT_LT (err / sum, 0.09) << "the five labelled points do not fit the template along the mesh surface:\n" << geodesic << "\ntemplate x " << scale << ":\n" << scale * t;
  // Left and right: along the mesh, as on the template, each hand is nearer its own side's foot (by
  // about the hip width: the template's 1.957 / 2.030 and 1.946 / 2.037).
  EXPECT_LT (geodesic (1, 3), geodesic (1, 4)) << geodesic;
  EXPECT_LT (geodesic (2, 4), geodesic (2, 3)) << geodesic;
  Eigen::Index top;
  points.col (1).maxCoeff (&top);
  EXPECT_LT ((points.row (top) - points.row (r.index[0])).norm (), 0.1) << "the head is not at the top";
}

// The neighbour graph is voxelised in the points' principal frame (extrema_body_graph.cpp), so a
// rigid motion of the scan changes nothing but rounding: the same labelling and the same pairs.
// With the former axis-aligned grid a random motion gave other nodes and other extended pairs (on
// this scan only 2 of 60 pairs stayed, and the extremities moved to other points). Rounding can
// move a point across a voxel boundary, so 95 % identical
// pairs is asked of the extension; the labelled extremities must be identical.
TEST (ExtremaPartial, RigidMotionOfTheScanGivesTheSamePairs)
{
  const TemplateSetup& s = setup ();
  ExtremaMatcher m;
  ASSERT_TRUE (m.setTemplate (s.samples.points, nullptr)) << m.getMessage ();
  const Scan scan = simulate ("walking", 1, false);
  std::vector<ExtremaPair> before, after;
  ASSERT_TRUE (m.match (scan.points, nullptr, before)) << m.getScanExtremities ().message;
  const auto labelled = m.getScanExtremities ().index;
  const Eigen::Isometry3d motion = autopose::randomRigidMotion (77);
  const Eigen::MatrixX3d moved = (scan.points * motion.linear ().transpose ()).rowwise () + motion.translation ().transpose ();
  ASSERT_TRUE (m.match (moved, nullptr, after)) << m.getScanExtremities ().message;
  EXPECT_EQ (m.getScanExtremities ().index, labelled);
  ASSERT_EQ (after.size (), before.size ());
  std::size_t same = 0;
  for (std::size_t i = 0; i < before.size (); ++i)
    same += (before[i].source == after[i].source && before[i].target == after[i].target) ? 1 : 0;
  EXPECT_GE (static_cast<double> (same), 0.95 * static_cast<double> (before.size ())) << same << " of " << before.size ();
}

// Must stay refused: crossed arms with the head hidden (points within 18 or 25 % of height of its tip
// removed). Four candidates (the free hand, the neck stump, the feet) and no four fit; the free hand
// has two near-equal distances to the feet, like a head, and was labelled as the head 30 % of height
// off until the head-area gate (step 16): a hand's tip has less surface than a head's.
TEST (ExtremaPartial, HandIsNotTakenForAHiddenHead)
{
  const TemplateSetup& s = setup ();
  ExtremaMatcher m;
  autopose::registration::ExtremaParameters three;
  three.allow_two_missing = true;
  m.setParameters (three);
  ASSERT_TRUE (m.setTemplate (s.samples.points, nullptr)) << m.getMessage ();
  for (double radius : {0.18, 0.25}) {
    SCOPED_TRACE ("arms_crossed without the head, radius " + std::to_string (radius));
    const Scan scan = hide (simulate ("arms_crossed", 5, false), m, Extremity::kHead, radius);
    std::vector<ExtremaPair> pairs;
    const bool ok = m.match (scan.points, nullptr, pairs);
    const auto& r = m.getScanExtremities ();
    if (ok) {
      // Accepted only without a head label (the head is not in view).
      EXPECT_EQ (r.index[0], -1) << r.message;
    }
    EXPECT_NE (std::find (r.missing.begin (), r.missing.end (), Extremity::kHead), r.missing.end ()) << r.message;
  }
}

namespace {

/** A scan of a pose of the poseable template (any preset name, including the hard ones). */
Scan
simulatePose (const std::string& preset, bool another_person, double sigma, const std::string& cameras, int seed)
{
  return scanOfPreset (preset, another_person, sigma, cameras, static_cast<std::uint64_t> (seed), static_cast<std::uint64_t> (seed + 100));
}

} // namespace

// Hands joined above the head: the two hand peaks are one candidate between the shoulders, so four
// are strong and the four with one hand "missing" cannot decide that hand's side. Two forearms meet
// at that candidate: both hands are labelled there (hands_joined), each within 5 % of height of its
// own truth, and the feet on their own sides.
TEST (ExtremaPartial, JoinedHandsAreBothLabelledAtOnePoint)
{
  const TemplateSetup& s = setup ();
  ExtremaMatcher m;
  m.setParameters ({});
  ASSERT_TRUE (m.setTemplate (s.samples.points, nullptr)) << m.getMessage ();
  for (bool another : {false, true}) {
    SCOPED_TRACE (another ? "another person" : "default template");
    const Scan scan = simulatePose ("hands_joined_overhead", another, 0.0, "complete", 3);
    std::vector<ExtremaPair> pairs;
    const bool ok = m.match (scan.points, nullptr, pairs);
    const auto& r = m.getScanExtremities ();
    ASSERT_TRUE (ok) << r.message;
    EXPECT_TRUE (r.hands_joined) << r.message;
    EXPECT_TRUE (r.missing.empty ()) << r.message;
    EXPECT_EQ (r.index[1], r.index[2]);
    for (int e = 0; e < 5; ++e)
      EXPECT_LT (error (m, scan, e, e), 0.05) << extremityName (e);
    EXPECT_LT (error (m, scan, 3, 3), error (m, scan, 3, 4)) << "left_foot on the wrong side";
    EXPECT_LT (error (m, scan, 4, 4), error (m, scan, 4, 3)) << "right_foot on the wrong side";
  }
}

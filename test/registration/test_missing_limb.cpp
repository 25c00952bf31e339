// Missing-limb search (doc/posing.md "Missing limb search"): the limb of the extremity a partial
// labelling lacks is found on the template from the four labelled tips, and its rest shape swung
// about the shoulder and bent at the elbow is found again from the points of such a pose.
#include <autopose/common/default_template.h>
#include <autopose/registration/missing_limb.h>
#include <autopose/simulation/skeleton.h>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

using namespace autopose;
using namespace autopose::registration;

namespace {

/** The template, every 4th vertex a surface sample (as the registration samples ~3,000 of its
  * 13,380 vertices), and the right hand's limb found from the other four named tips. */
struct LimbCase
{
  TriangleMesh tpl;
  TemplateExtremities named;
  std::vector<int> sample_vertex;
  Eigen::MatrixX3d samples;
  LimbRegion limb;
  double height = 0.0;
};

const LimbCase&
limbCase ()
{
  static const LimbCase c = [] {
    LimbCase l;
    l.tpl = loadDefaultTemplate ();
    l.named = findExtremities (l.tpl, defaultTemplateSkeleton ());
    l.height = l.tpl.vertices.col (1).maxCoeff () - l.tpl.vertices.col (1).minCoeff ();
    for (Eigen::Index i = 0; i < l.tpl.numVertices (); i += 4)
      l.sample_vertex.push_back (static_cast<int> (i));
    l.samples.resize (static_cast<Eigen::Index> (l.sample_vertex.size ()), 3);
    for (std::size_t s = 0; s < l.sample_vertex.size (); ++s)
      l.samples.row (static_cast<Eigen::Index> (s)) = l.tpl.vertices.row (l.sample_vertex[s]);
    Eigen::MatrixX3d tips (4, 3);
    tips << l.tpl.vertices.row (l.named.head_top), l.tpl.vertices.row (l.named.left_hand), l.tpl.vertices.row (l.named.left_foot),
        l.tpl.vertices.row (l.named.right_foot);
    // Two pair points: one on the right hand (in the limb), one on the left foot (not).
    Eigen::MatrixX3d pairs (2, 3);
    pairs.row (0) = l.tpl.vertices.row (l.named.right_hand);
    pairs.row (1) = l.tpl.vertices.row (l.named.left_foot);
    geodesicLimbRegion (l.tpl, l.sample_vertex, tips, pairs, 0.6, 0.75, l.limb);  // the registration's defaults
    return l;
  }();
  return c;
}

/** Centroid of some samples. */
Eigen::Vector3d
centroid (const Eigen::MatrixX3d& samples, const std::vector<int>& which)
{
  Eigen::Vector3d c = Eigen::Vector3d::Zero ();
  for (int s : which)
    c += samples.row (s).transpose ();
  return c / static_cast<double> (which.size ());
}

} // namespace

TEST (MissingLimb, RegionOfTheMissingHandIsTheArm)
{
  const LimbCase& l = limbCase ();
  // The tip: the peak of geodesic distance from the four, i.e. the right hand's finger tip; the
  // named vertex is the hand's lowest point, both on the fingers: within 5 % of the height.
  const double tip_error = (l.limb.tip - l.tpl.vertices.row (l.named.right_hand)).norm ();
  std::printf ("missing tip %.1f mm from the named right hand; %zu distal, %zu proximal, %zu root, %zu joint samples\n",
               1000.0 * tip_error, l.limb.distal.size (), l.limb.proximal.size (), l.limb.root.size (), l.limb.joint.size ());
  EXPECT_LT (tip_error, 0.05 * l.height);
  ASSERT_GE (l.limb.distal.size (), 10u);
  ASSERT_GE (l.limb.proximal.size (), 10u);
  ASSERT_GE (l.limb.root.size (), 3u);
  ASSERT_GE (l.limb.joint.size (), 3u);
  // Geodesic, not Euclidean: the A-pose hand hangs beside the thigh, yet no limb sample may lie
  // on the legs (below the crotch: lower than 45 % of the height above the feet).
  const double floor = l.tpl.vertices.col (1).minCoeff ();
  for (const std::vector<int>* part : {&l.limb.distal, &l.limb.proximal})
    for (int s : *part)
      ASSERT_GT (l.samples (s, 1) - floor, 0.45 * l.height) << "sample " << s << " of the arm lies on a leg";
  // The root ring is the shoulder: above the hand, on the hand's side (the template faces +Z, the
  // right hand on -X), and not past the body's midline.
  const Eigen::Vector3d root = centroid (l.samples, l.limb.root);
  const double mid_x = 0.5 * (l.tpl.vertices (l.named.left_hand, 0) + l.tpl.vertices (l.named.right_hand, 0));
  EXPECT_GT (root.y (), l.tpl.vertices (l.named.right_hand, 1) + 0.2 * l.height);
  EXPECT_EQ (root.x () < mid_x, l.tpl.vertices (l.named.right_hand, 0) < mid_x);
  // Only the hand's pair belongs to the limb.
  ASSERT_EQ (l.limb.pairs.size (), 1u);
  EXPECT_EQ (l.limb.pairs.front (), 0);
}

TEST (MissingLimb, FindsTheArmSwungAndBentFromItsPoints)
{
  const LimbCase& l = limbCase ();
  // The "scan" of the missing arm: its rest shape swung 70 degrees forward about the shoulder
  // (the root ring's centroid) and its forearm bent 80 degrees at the elbow: the crossed arms'
  // kind of placement. The current placement is the rest one (the arm left hanging).
  const Eigen::Vector3d pivot = centroid (l.samples, l.limb.root), joint = centroid (l.samples, l.limb.joint);
  const Eigen::Matrix3d Rs = Eigen::AngleAxisd (70.0 * M_PI / 180.0, Eigen::Vector3d::UnitX ()).toRotationMatrix ();
  const Eigen::Vector3d bent_joint = Rs * (joint - pivot) + pivot;
  const Eigen::Matrix3d Re = Eigen::AngleAxisd (80.0 * M_PI / 180.0, Eigen::Vector3d::UnitX ()).toRotationMatrix ();
  Eigen::MatrixX3d truth (static_cast<Eigen::Index> (l.limb.distal.size () + l.limb.proximal.size ()), 3);
  Eigen::Index n = 0;
  for (int s : l.limb.distal)
    truth.row (n++) = (Re * (Rs * (l.samples.row (s).transpose () - pivot) + pivot - bent_joint) + bent_joint).transpose ();
  for (int s : l.limb.proximal)
    truth.row (n++) = (Rs * (l.samples.row (s).transpose () - pivot) + pivot).transpose ();
  const double size = (l.tpl.vertices.colwise ().maxCoeff () - l.tpl.vertices.colwise ().minCoeff ()).norm ();
  Eigen::MatrixX3d placed;
  const LimbSearchResult r = searchMissingLimb (l.samples, l.samples, l.limb, truth, 32, 4, 0.03 * size, placed);
  ASSERT_EQ (placed.rows (), truth.rows ());
  const double mean_error = (placed - truth).rowwise ().norm ().mean ();
  std::printf ("%d starts, score current %.4f best %.4f, placed samples %.1f mm from the truth on average\n", r.starts,
               r.score_current, r.score_best, 1000.0 * mean_error);
  // The rest placement is far from the bent arm's points, the found one on them: its score must
  // be well below the margin of the registration (0.7 of the current).
  EXPECT_LT (r.score_best, 0.5 * r.score_current);
  // Exact points of the same rigid parts: the placement must come back to within 2 % of the
  // height (~3 cm, a quarter of a forearm's length; the elbow's pivot is a ring centroid, not the
  // joint, so the two parts do not fit perfectly at once).
  EXPECT_LT (mean_error, 0.02 * l.height);
}

TEST (MissingLimb, TooFewPointsSearchNothing)
{
  const LimbCase& l = limbCase ();
  Eigen::MatrixX3d placed, points = l.samples.topRows (20);
  const LimbSearchResult r = searchMissingLimb (l.samples, l.samples, l.limb, points, 32, 4, 0.05, placed);
  EXPECT_EQ (r.starts, 0);
  EXPECT_EQ (placed.rows (), 0);
  EXPECT_FALSE (r.placed);
}

TEST (MissingLimb, TwoMissingHandsGiveBothArms)
{
  // Three labelled (head and both feet: both hands tucked against the body, doc/posing.md "Two
  // missing limbs"): the two regions are the two arms, one per hand, disjoint, and the first one's
  // region is the one geodesicLimbRegion finds for that hand from the other four tips.
  const LimbCase& l = limbCase ();
  Eigen::MatrixX3d tips (3, 3);
  tips << l.tpl.vertices.row (l.named.head_top), l.tpl.vertices.row (l.named.left_foot), l.tpl.vertices.row (l.named.right_foot);
  Eigen::MatrixX3d pairs (3, 3);
  pairs.row (0) = l.tpl.vertices.row (l.named.right_hand);
  pairs.row (1) = l.tpl.vertices.row (l.named.left_hand);
  pairs.row (2) = l.tpl.vertices.row (l.named.left_foot);
  std::vector<LimbRegion> limbs;
  geodesicLimbRegions (l.tpl, l.sample_vertex, tips, pairs, 2, 0.6, 0.75, limbs);
  ASSERT_EQ (limbs.size (), 2u);
  // Each tip on one of the named hands (the peak of geodesic distance lies on the fingers, the
  // named vertex is the hand's lowest point: within 5 % of the height, as above), one each.
  int on_left = 0, on_right = 0;
  for (const LimbRegion& limb : limbs)
  {
    const double to_left = (limb.tip - l.tpl.vertices.row (l.named.left_hand)).norm ();
    const double to_right = (limb.tip - l.tpl.vertices.row (l.named.right_hand)).norm ();
    on_left += to_left < 0.05 * l.height;
    on_right += to_right < 0.05 * l.height;
    ASSERT_GE (limb.distal.size (), 10u);
    ASSERT_GE (limb.proximal.size (), 10u);
    ASSERT_GE (limb.root.size (), 3u);
    ASSERT_GE (limb.joint.size (), 3u);
    // An arm, not a leg (as above), and only its own hand's pair.
    const double floor = l.tpl.vertices.col (1).minCoeff ();
    for (const std::vector<int>* part : {&limb.distal, &limb.proximal})
      for (int s : *part)
        ASSERT_GT (l.samples (s, 1) - floor, 0.45 * l.height) << "sample " << s << " of an arm lies on a leg";
    ASSERT_EQ (limb.pairs.size (), 1u);
    EXPECT_EQ (limb.pairs.front (), to_left < to_right ? 1 : 0);
  }
  EXPECT_EQ (on_left, 1);
  EXPECT_EQ (on_right, 1);
  // Disjoint: no sample in both arms.
  std::vector<int> count (l.sample_vertex.size (), 0);
  for (const LimbRegion& limb : limbs)
    for (const std::vector<int>* part : {&limb.distal, &limb.proximal})
      for (int s : *part)
        ++count[static_cast<std::size_t> (s)];
  EXPECT_EQ (*std::max_element (count.begin (), count.end ()), 1);
  // One missing: the same region as geodesicLimbRegion's (the right hand from the other four).
  Eigen::MatrixX3d four (4, 3);
  four << l.tpl.vertices.row (l.named.head_top), l.tpl.vertices.row (l.named.left_hand), l.tpl.vertices.row (l.named.left_foot),
      l.tpl.vertices.row (l.named.right_foot);
  std::vector<LimbRegion> one;
  geodesicLimbRegions (l.tpl, l.sample_vertex, four, pairs.topRows (2), 1, 0.6, 0.75, one);
  ASSERT_EQ (one.size (), 1u);
  EXPECT_EQ (one.front ().distal, l.limb.distal);
  EXPECT_EQ (one.front ().proximal, l.limb.proximal);
  EXPECT_EQ (one.front ().root, l.limb.root);
  EXPECT_EQ (one.front ().pairs, l.limb.pairs);
}

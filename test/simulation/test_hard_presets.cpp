// Tests of the presets of issue 19's failure classes: valid posed meshes, what each pose is meant
// to show, and skin that does not pass through other body parts beyond a bound.
#include <gtest/gtest.h>

#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_validation.h>
#include <autopose/simulation/poseable_template.h>

#include <algorithm>
#include <cstdio>
#include <memory>

namespace {

using namespace autopose;

const PoseableTemplate&
poseable ()
{
  static const std::unique_ptr<PoseableTemplate> t (new PoseableTemplate (PoseableTemplate::fromDefaultTemplate ()));
  return *t;
}

// Body groups for the penetration test: forearm + hand and lower leg + foot of each side, and
// the trunk with the head. Upper arms and thighs are left out: they join the trunk, and their
// skin meets it at every pose.
const std::vector<std::vector<int>>&
bodyGroups ()
{
  static const std::vector<std::vector<int>> groups = {
      {left_elbow, left_wrist}, {right_elbow, right_wrist}, {left_knee, left_ankle}, {right_knee, right_ankle},
      {pelvis, spine, chest, neck, head}};
  return groups;
}

const char* const kGroupNames[] = {"left forearm", "right forearm", "left lower leg", "right lower leg", "trunk"};

// Deepest point of group a's vertices inside group b's skin: for each vertex of a, the nearest
// triangle of b (by its centroid among the 8 nearest, then exact), and the depth below that
// triangle's plane when the vertex lies behind it and within 3 cm of it.
double
penetrationDepth (const TriangleMesh& m, const std::vector<int>& dom, const std::vector<int>& a, const std::vector<int>& b)
{
  auto in = [&] (Eigen::Index v, const std::vector<int>& set) {
    return std::find (set.begin (), set.end (), dom[static_cast<std::size_t> (v)]) != set.end ();
  };
  // Only b's triangles near a's bounding box and a's vertices near b's can meet: 6 cm margin = the 3 cm
  // centroid distance plus a triangle's size.
  Eigen::Vector3d lo_a = Eigen::Vector3d::Constant (1e9), hi_a = -lo_a, lo_b = lo_a, hi_b = -lo_a;
  for (Eigen::Index v = 0; v < m.numVertices (); ++v) {
    const Eigen::Vector3d p = m.vertices.row (v);
    if (in (v, a)) {
      lo_a = lo_a.cwiseMin (p);
      hi_a = hi_a.cwiseMax (p);
    }
    if (in (v, b)) {
      lo_b = lo_b.cwiseMin (p);
      hi_b = hi_b.cwiseMax (p);
    }
  }
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant (0.06);
  auto inside = [] (const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    return (p.array () >= lo.array ()).all () && (p.array () <= hi.array ()).all ();
  };
  std::vector<Eigen::Index> faces;
  for (Eigen::Index f = 0; f < m.numFaces (); ++f)
    if (in (m.faces (f, 0), b) && in (m.faces (f, 1), b) && in (m.faces (f, 2), b) &&
        inside (m.vertices.row (m.faces (f, 0)).transpose (), lo_a - margin, hi_a + margin))
      faces.push_back (f);
  double deepest = 0.0;
  for (Eigen::Index v = 0; v < m.numVertices () && !faces.empty (); ++v) {
    if (!in (v, a))
      continue;
    const Eigen::Vector3d p = m.vertices.row (v);
    if (!inside (p, lo_b - margin, hi_b + margin))
      continue;
    double best = 1e9;
    Eigen::Index nearest = -1;
    for (Eigen::Index f : faces) {
      const Eigen::Vector3d c = (m.vertices.row (m.faces (f, 0)) + m.vertices.row (m.faces (f, 1)) + m.vertices.row (m.faces (f, 2))) / 3.0;
      const double d = (c - p).squaredNorm ();
      if (d < best) {
        best = d;
        nearest = f;
      }
    }
    if (nearest < 0 || best > 0.03 * 0.03)
      continue;
    const Eigen::Vector3d x0 = m.vertices.row (m.faces (nearest, 0)), x1 = m.vertices.row (m.faces (nearest, 1)),
                          x2 = m.vertices.row (m.faces (nearest, 2));
    const Eigen::Vector3d n = (x1 - x0).cross (x2 - x0).normalized ();
    const double signed_distance = (p - x0).dot (n);
    if (signed_distance < 0.0)
      deepest = std::max (deepest, -signed_distance);
  }
  return deepest;
}

TEST (HardPresets, EveryPresetIsAValidPosedMeshOnTheFloor)
{
  const auto& t = poseable ();
  const double floor = t.restMesh ().vertices.col (1).minCoeff ();
  ASSERT_EQ (PoseableTemplate::hardPresetNames ().size (), 9u);
  for (const auto& name : PoseableTemplate::hardPresetNames ()) {
    for (const ShapeVariation& shape : {ShapeVariation (), ShapeVariation::anotherPerson ()}) {
      const TriangleMesh m = t.posed (t.presetPose (name), shape);
      ASSERT_TRUE (m.faces == t.restMesh ().faces) << name;
      EXPECT_TRUE (validateMesh (m).isValidTemplate ()) << name;
    }
    EXPECT_NEAR (t.posed (t.presetPose (name)).vertices.col (1).minCoeff (), floor, 1e-9) << name;
  }
  EXPECT_EQ (PoseableTemplate::allPresetNames ().size (), PoseableTemplate::presetNames ().size () + 9u);
}

TEST (HardPresets, EachPoseShowsItsClass)
{
  const auto& t = poseable ();
  const auto s = [&] (const char* name) { return t.posedSkeleton (t.presetPose (name)); };
  const Skeleton up = s ("arms_up");
  for (int tip : {left_hand_tip, right_hand_tip})
    EXPECT_GT (up[tip].y (), up[head_top].y () + 0.35);  // straight arms: the tips far above the head
  const Skeleton joined = s ("hands_joined_overhead");
  EXPECT_LT ((joined[left_hand_tip] - joined[right_hand_tip]).norm (), 0.06);
  EXPECT_GT (joined[left_hand_tip].y (), joined[head_top].y () + 0.1);
  const Skeleton tree = s ("tree_pose");
  EXPECT_LT ((tree[left_ankle] - tree[right_knee]).norm (), 0.2);      // the foot at the other knee
  EXPECT_LT ((tree[left_hand_tip] - tree[right_hand_tip]).norm (), 0.06);
  const Skeleton heel = s ("heel_to_buttock");
  EXPECT_GT (heel[left_ankle].y (), heel[left_knee].y () + 0.25);       // the lower leg folded up
  EXPECT_LT (heel[left_ankle].z (), heel[pelvis].z () - 0.1);           // behind the body
  const Skeleton kneel = s ("kneeling_arms_raised");
  EXPECT_LT (kneel[left_knee].y (), 0.1);
  EXPECT_LT (kneel[right_knee].y (), 0.1);
  EXPECT_GT (kneel[left_hand_tip].y (), kneel[head_top].y ());
  const Skeleton squat = s ("deep_squat");
  EXPECT_LT (squat[pelvis].y (), squat[left_knee].y () + 0.15);
  const Skeleton lunge = s ("lunge_arm_overhead");
  EXPECT_GT (lunge[left_ankle].z () - lunge[right_ankle].z (), 0.8);   // a wide stride
  EXPECT_GT (lunge[right_hand_tip].y (), lunge[head_top].y ());
  const Skeleton hips = s ("hands_on_hips");
  for (int w : {left_wrist, right_wrist})
    EXPECT_LT (std::abs (hips[w].y () - hips[pelvis].y ()), 0.15);
  const Skeleton fight = s ("fighting_stance");
  for (int w : {left_wrist, right_wrist})
    EXPECT_GT (fight[w].z (), fight[chest].z () + 0.15);                // forearms in front of the chest
}

TEST (HardPresets, SkinPassesThroughOtherPartsByLessThanOneCentimetre)
{
  // Bound: 10 mm. It is the compression of soft tissue where a hand presses on a hip or a heel
  // on a buttock, and it is below the benchmark's sigma 8 mm noise plus its point spacing, so a
  // scan cannot tell it from contact; the failure limit is 30 mm of vertex error.
  const auto& t = poseable ();
  const std::vector<int> dom = t.dominantJoint ();
  const auto& groups = bodyGroups ();
  for (const auto& name : PoseableTemplate::hardPresetNames ()) {
    const TriangleMesh m = t.posed (t.presetPose (name));
    double worst = 0.0;
    std::string where = "none";
    for (std::size_t a = 0; a < groups.size (); ++a)
      for (std::size_t b = 0; b < groups.size (); ++b) {
        if (a == b)
          continue;
        const double d = penetrationDepth (m, dom, groups[a], groups[b]);
        if (d > worst) {
          worst = d;
          where = std::string (kGroupNames[a]) + " into " + kGroupNames[b];
        }
      }
    std::printf ("preset %-22s deepest penetration %5.1f mm (%s)\n", name.c_str (), worst * 1e3, where.c_str ());
    EXPECT_LT (worst, 0.010) << name << ": " << where;
  }
}

} // namespace

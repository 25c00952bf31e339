// Tests of motion-capture clips (BVH through Assimp) and their retargeting onto the template's rig.
#include <gtest/gtest.h>

#include <autopose/common/exceptions.h>
#include <autopose/simulation/motion_retargeting.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

namespace {

using namespace autopose;

const std::string kBvhFolder = "/usr/share/assimp/models/BVH/";

const PoseableTemplate&
poseable ()
{
  static const std::unique_ptr<PoseableTemplate> t (new PoseableTemplate (PoseableTemplate::fromDefaultTemplate ()));
  return *t;
}

const MotionClip&
clip (const std::string& name)
{
  static std::map<std::string, std::unique_ptr<MotionClip>> clips;
  auto& c = clips[name];
  if (!c)
    c.reset (new MotionClip (loadMotionClip (kBvhFolder + name)));
  return *c;
}

std::string
readText (const std::string& path)
{
  std::ifstream in (path);
  std::stringstream s;
  s << in.rdbuf ();
  return s.str ();
}

// Counts of the file's own declarations, independent of Assimp.
struct BvhCounts
{
  int joints = 0;  // ROOT, JOINT and End Site entries
  int frames = 0;  // the "Frames:" line
};

BvhCounts
countBvh (const std::string& text)
{
  BvhCounts c;
  std::istringstream in (text);
  std::string word;
  while (in >> word) {
    if (word == "ROOT" || word == "JOINT" || word == "End")
      ++c.joints;
    if (word == "Frames:") {
      in >> c.frames;
      break;
    }
  }
  return c;
}

// The numbers of one frame line of the MOTION section.
std::vector<double>
frameValues (const std::string& text, int frame)
{
  std::istringstream in (text.substr (text.find ("Frame Time:")));
  std::string line;
  std::getline (in, line);
  for (int f = 0; f <= frame; ++f)
    std::getline (in, line);
  std::istringstream values (line);
  std::vector<double> v;
  double x;
  while (values >> x)
    v.push_back (x);
  return v;
}

Eigen::Quaterniond
axisAngle (const Eigen::Vector3d& axis, double degrees)
{
  return Eigen::Quaterniond (Eigen::AngleAxisd (degrees * M_PI / 180.0, axis));
}

TEST (MotionClip, LoadsTheCmuAndBoxingClipsWithEveryJointAndFrame)
{
  for (const std::string name : {"01_01.bvh", "01_03.bvh", "Boxing_Toes.bvh"}) {
    const BvhCounts expected = countBvh (readText (kBvhFolder + name));
    const MotionClip& c = clip (name);
    EXPECT_EQ (c.numJoints (), expected.joints) << name;
    EXPECT_EQ (c.numFrames (), expected.frames) << name;
    EXPECT_EQ (c.parents[0], -1) << name;
    for (int j = 1; j < c.numJoints (); ++j)
      EXPECT_LT (c.parents[static_cast<std::size_t> (j)], j) << name;  // parent before child
  }
  EXPECT_EQ (clip ("01_01.bvh").numFrames (), 2752);  // the figures
  EXPECT_EQ (clip ("01_03.bvh").numFrames (), 4511);
  EXPECT_EQ (clip ("Boxing_Toes.bvh").numFrames (), 3069);
}

TEST (MotionClip, RotationsFollowTheFilesChannelOrder)
{
  // Boxing_Toes.bvh: the root's channels are X Y Z position, then Z X Y rotation (intrinsic, in
  // that order); frame 1, read from the text here.
  const std::string text = readText (kBvhFolder + "Boxing_Toes.bvh");
  const std::vector<double> v = frameValues (text, 1);
  ASSERT_GE (v.size (), 6u);
  const Eigen::Quaterniond expected = axisAngle (Eigen::Vector3d::UnitZ (), v[3]) * axisAngle (Eigen::Vector3d::UnitX (), v[4]) *
                                      axisAngle (Eigen::Vector3d::UnitY (), v[5]);
  const MotionClip& c = clip ("Boxing_Toes.bvh");
  EXPECT_LT (c.rotations[1][0].angularDistance (expected), 1e-5);
  EXPECT_NEAR ((c.root_positions[1] - Eigen::Vector3d (v[0], v[1], v[2])).norm (), 0.0, 1e-4);
  // Forward kinematics keeps the bone lengths of the rest offsets.
  const std::vector<Eigen::Vector3d> x = c.jointPositions (1500);
  for (int j = 1; j < c.numJoints (); ++j)
    EXPECT_NEAR ((x[static_cast<std::size_t> (j)] - x[static_cast<std::size_t> (c.parents[static_cast<std::size_t> (j)])]).norm (),
                 c.offsets[static_cast<std::size_t> (j)].norm (), 1e-9);
}

TEST (MotionClip, BadFilesAreRefusedWithTheirName)
{
  EXPECT_THROW (loadMotionClip ("/nonexistent/clip.bvh"), FileError);
  // A mesh without animation.
  const std::string mesh = ::testing::TempDir () + "no_motion.obj";
  std::ofstream (mesh) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  try {
    loadMotionClip (mesh);
    ADD_FAILURE () << "a mesh without animation was accepted";
  }
  catch (const FileError& e) {
    EXPECT_NE (std::string (e.what ()).find ("no_motion.obj"), std::string::npos) << e.what ();
  }
  // A clip cut in the middle of its hierarchy.
  const std::string text = readText (kBvhFolder + "01_01.bvh");
  const std::string cut = ::testing::TempDir () + "cut.bvh";
  std::ofstream (cut) << text.substr (0, 1500);
  EXPECT_THROW (loadMotionClip (cut), FileError);
}

// Direction of template bone j in a posed skeleton.
Eigen::Vector3d
templateBone (const Skeleton& s, int j)
{
  return (s[jointBoneChild (j)] - s[j]).normalized ();
}

TEST (MotionRetargeter, EveryTemplateBonePointsWhereItsClipBonePoints)
{
  for (const std::string name : {"01_01.bvh", "Boxing_Toes.bvh"}) {
    const MotionClip& c = clip (name);
    const MotionRetargeter r (poseable (), c);
    RetargetOptions unturned;
    unturned.face_front_at_start = false;
    const MotionRetargeter raw (poseable (), c, unturned);
    for (int frame : {0, 700, 1400, 2100}) {
      const Skeleton s = poseable ().posedSkeleton (raw.pose (frame));
      const std::vector<Eigen::Vector3d> x = c.jointPositions (frame), rest_x = c.restPositions ();
      const std::vector<Eigen::Quaterniond> clip_rotation = c.globalRotations (frame);
      double worst = 0.0;
      for (int j = 0; j < kNumSkinnedJoints; ++j) {
        const RetargetJoint& m = r.mapping ().joints[static_cast<std::size_t> (j)];
        // The clip bone as posed, through the driver's rotation (exact for a bone_end that is
        // not moved by joints between it and the driver).
        const Eigen::Vector3d rest = rest_x[static_cast<std::size_t> (c.find (m.bone_end))] - rest_x[static_cast<std::size_t> (c.find (m.driver))];
        const Eigen::Vector3d clip_bone = (clip_rotation[static_cast<std::size_t> (c.find (m.driver))] * rest).normalized ();
        worst = std::max (worst, std::acos (std::min (1.0, templateBone (s, j).dot (clip_bone))));
      }
      EXPECT_LT (worst, 1e-6) << name << " frame " << frame;
      // And the limbs' bones, measured on the clip's joint positions (the drivers' ends).
      for (int j : {left_shoulder, left_elbow, right_shoulder, right_elbow, left_hip, left_knee, right_hip, right_knee}) {
        const RetargetJoint& m = r.mapping ().joints[static_cast<std::size_t> (j)];
        const Eigen::Vector3d clip_bone = (x[static_cast<std::size_t> (c.find (m.bone_end))] - x[static_cast<std::size_t> (c.find (m.driver))]).normalized ();
        EXPECT_GT (templateBone (s, j).dot (clip_bone), std::cos (1e-6)) << name << " " << jointName (j);
      }
    }
  }
}

TEST (MotionRetargeter, BonesKeepTheirLengthsAndTheHipsFollowTheClip)
{
  const auto& t = poseable ();
  const MotionClip& c = clip ("01_03.bvh");
  const MotionRetargeter r (t, c);
  EXPECT_EQ (r.mapping ().convention, knownRetargetMappings ()[0].convention);
  const Skeleton rest = t.skeleton ();
  const Skeleton a = t.posedSkeleton (r.pose (1000)), b = t.posedSkeleton (r.pose (3000));
  for (int j = 1; j < kNumJoints; ++j) {
    const int p = jointParent (j);
    EXPECT_NEAR ((a[j] - a[p]).norm (), (rest[j] - rest[p]).norm (), 1e-9) << jointName (j);
  }
  // Rigid parts of the skin (every weight on one joint) keep their shape exactly: the part of
  // the joint with most such vertices.
  const TriangleMesh m = t.posed (r.pose (3000));
  std::vector<std::vector<Eigen::Index>> rigid (kNumSkinnedJoints);
  for (Eigen::Index v = 0; v < t.weights ().rows (); ++v)
    for (int j = 0; j < kNumSkinnedJoints; ++j)
      if (t.weights () (v, j) == 1.0)
        rigid[static_cast<std::size_t> (j)].push_back (v);
  const auto& part = *std::max_element (rigid.begin (), rigid.end (), [] (const auto& x, const auto& y) { return x.size () < y.size (); });
  ASSERT_GE (part.size (), 10u);
  for (std::size_t k = 1; k < part.size (); k += std::max<std::size_t> (1, part.size () / 50))
    EXPECT_NEAR ((m.vertices.row (part[k]) - m.vertices.row (part[0])).norm (),
                 (t.restMesh ().vertices.row (part[k]) - t.restMesh ().vertices.row (part[0])).norm (), 1e-9);
  // The hip midpoint travels the clip's distance times the legs' scale.
  const std::vector<Eigen::Vector3d> xa = c.jointPositions (1000), xb = c.jointPositions (3000);
  const int lh = c.find ("LeftUpLeg"), rh = c.find ("RightUpLeg");
  const double clip_travel = (0.5 * (xb[static_cast<std::size_t> (lh)] + xb[static_cast<std::size_t> (rh)]) -
                              0.5 * (xa[static_cast<std::size_t> (lh)] + xa[static_cast<std::size_t> (rh)])).norm ();
  const double travel = (0.5 * (b[left_hip] + b[right_hip]) - 0.5 * (a[left_hip] + a[right_hip])).norm ();
  EXPECT_NEAR (travel, r.scale () * clip_travel, 1e-9);
  // The scale matches the legs: CMU's unit is a few centimetres.
  EXPECT_GT (r.scale (), 0.03);
  EXPECT_LT (r.scale (), 0.08);
}

TEST (MotionRetargeter, AStandingFrameHasBothFeetOnTheFloorFacingFront)
{
  const auto& t = poseable ();
  const double floor = t.restMesh ().vertices.col (1).minCoeff ();
  const MotionClip& c = clip ("Boxing_Toes.bvh");
  const MotionRetargeter r (t, c);
  EXPECT_EQ (r.mapping ().convention, knownRetargetMappings ()[1].convention);
  // Frame 0: the boxer stands in guard; both feet's soles (lowest vertices near each toe)
  // within 2 cm of the floor (the frame where the clip's feet come lowest defines the floor;
  // 2 cm is a sole's give between a standing frame and that one).
  const Skeleton s = t.posedSkeleton (r.pose (0));
  const TriangleMesh m = t.posed (r.pose (0));
  for (int toe : {left_toe, right_toe}) {
    double lowest = 1e9;
    for (Eigen::Index v = 0; v < m.numVertices (); ++v)
      if ((m.vertices.row (v).transpose () - s[toe]).norm () < 0.2)
        lowest = std::min (lowest, m.vertices (v, 1));
    EXPECT_NEAR (lowest, floor, 0.02) << jointName (toe);
  }
  // Upright and facing +Z (face_front_at_start): head above the pelvis, the toes in front.
  EXPECT_GT (s[head_top].y () - s[pelvis].y (), 0.5);
  EXPECT_GT ((s[left_toe] - s[left_ankle]).z () + (s[right_toe] - s[right_ankle]).z (), 0.1);
  EXPECT_GT (s[left_hip].x (), s[right_hip].x ());
  EXPECT_THROW (r.pose (c.numFrames ()), InputError);
}

TEST (MotionRetargeter, AnUnknownSkeletonIsRefusedNamingTheMissingJoints)
{
  MotionClip c = clip ("Boxing_Toes.bvh");
  for (auto& n : c.names)
    if (n == "LeftKnee")
      n = "LeftShin";
  try {
    const MotionRetargeter r (poseable (), c);
    ADD_FAILURE () << "an unknown skeleton was accepted";
  }
  catch (const InputError& e) {
    EXPECT_NE (std::string (e.what ()).find ("LeftKnee"), std::string::npos) << e.what ();
  }
}

} // namespace

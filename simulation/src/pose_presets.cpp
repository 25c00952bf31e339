// Pose presets, random poses within joint limits, and body-shape variations.
#include <autopose/common/exceptions.h>
#include <autopose/simulation/poseable_template.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace autopose {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

double
uniform01 (std::mt19937_64& rng)
{
  return static_cast<double> (rng () >> 11) * (1.0 / 9007199254740992.0);
}

Eigen::Quaterniond
rot (const Eigen::Vector3d& axis, double deg)
{
  return Eigen::Quaterniond (Eigen::AngleAxisd (deg * kDeg, axis.normalized ()));
}
Eigen::Quaterniond
rotX (double deg) { return rot (Eigen::Vector3d::UnitX (), deg); }
Eigen::Quaterniond
rotZ (double deg) { return rot (Eigen::Vector3d::UnitZ (), deg); }


// The right-side twin of a left joint (and back); the torso maps to itself.
int
mirrorJoint (int j)
{
  const int left[] = {left_clavicle, left_shoulder, left_elbow, left_wrist, left_hip, left_knee, left_ankle,
                      left_hand_tip, left_toe};
  const int right[] = {right_clavicle, right_shoulder, right_elbow, right_wrist, right_hip, right_knee,
                       right_ankle, right_hand_tip, right_toe};
  for (int k = 0; k < 9; ++k) {
    if (left[k] == j)
      return right[k];
    if (right[k] == j)
      return left[k];
  }
  return j;
}

// Mirror of a rotation in the plane x = 0 (axis (x, y, z) -> (x, -y, -z) for a proper rotation).
Eigen::Quaterniond
mirrorRotation (const Eigen::Quaterniond& q)
{
  return Eigen::Quaterniond (q.w (), q.x (), -q.y (), -q.z ());
}

// Builds a pose joint by joint, in parent-before-child order, from local rotations or from world
// directions that a bone should point at.
class PoseBuilder
{
public:
  explicit PoseBuilder (const Skeleton& s) : s_ (s), global_ (kNumJoints, Eigen::Quaterniond::Identity ()) {}

  // Local rotation of joint j (relative to its parent, in rest axes).
  void
  local (int j, const Eigen::Quaterniond& q)
  {
    pose_.rotations[static_cast<std::size_t> (j)] = q;
    update ();
  }
  // Local rotation of a left joint, and the mirrored one on its right twin.
  void
  localBoth (int left, const Eigen::Quaterniond& q)
  {
    pose_.rotations[static_cast<std::size_t> (left)] = q;
    pose_.rotations[static_cast<std::size_t> (mirrorJoint (left))] = mirrorRotation (q);
    update ();
  }
  // Rotates joint j so that its bone points at the world direction dir (minimal rotation).
  void
  aim (int j, const Eigen::Vector3d& dir)
  {
    update ();
    const Eigen::Vector3d rest = s_[jointBoneChild (j)] - s_[j];
    const Eigen::Quaterniond g = Eigen::Quaterniond::FromTwoVectors (rest, dir.normalized ());
    const int p = jointParent (j);
    pose_.rotations[static_cast<std::size_t> (j)] = (p < 0 ? g : global_[static_cast<std::size_t> (p)].conjugate () * g);
    update ();
  }
  void
  aimBoth (int left, const Eigen::Vector3d& dir)
  {
    aim (left, dir);
    aim (mirrorJoint (left), Eigen::Vector3d (-dir.x (), dir.y (), dir.z ()));
  }
  // Keeps joint j's global orientation at the rest orientation (e.g. a foot flat on the floor).
  void
  keepGlobal (int j, const Eigen::Quaterniond& g = Eigen::Quaterniond::Identity ())
  {
    update ();
    pose_.rotations[static_cast<std::size_t> (j)] = global_[static_cast<std::size_t> (jointParent (j))].conjugate () * g;
    update ();
  }
  const Pose&
  pose () const { return pose_; }

private:
  void
  update ()
  {
    for (int j = 0; j < kNumJoints; ++j) {
      const int p = jointParent (j);
      global_[static_cast<std::size_t> (j)] =
          p < 0 ? pose_.rotations[0] : global_[static_cast<std::size_t> (p)] * pose_.rotations[static_cast<std::size_t> (j)];
    }
  }
  const Skeleton& s_;
  Pose pose_;
  std::vector<Eigen::Quaterniond> global_;
};

// Distance between segments [p0, p1] and [q0, q1] (sampled finely enough for the capsule test).
double
segmentSegmentDistance (const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                        const Eigen::Vector3d& q1)
{
  double best = std::numeric_limits<double>::infinity ();
  for (int a = 0; a <= 10; ++a) {
    const Eigen::Vector3d p = p0 + (p1 - p0) * (a / 10.0);
    const Eigen::Vector3d ab = q1 - q0;
    const double t = std::min (1.0, std::max (0.0, (p - q0).dot (ab) / std::max (1e-30, ab.squaredNorm ())));
    best = std::min (best, (q0 + t * ab - p).norm ());
  }
  return best;
}

struct Capsule
{
  int a, b;      // joints
  double radius; // metres on the default template
  int group;     // capsules of one group are not tested against each other
};

// Body capsules for the self-collision test of random poses; radii measured on the default
// template (half the thickness of each part).
const Capsule kCapsules[] = {
    {pelvis, chest, 0.13, 0}, {chest, neck, 0.12, 0}, {neck, head_top, 0.09, 0}, {pelvis, left_hip, 0.09, 0},
    {pelvis, right_hip, 0.09, 0},
    {left_elbow, left_wrist, 0.04, 1}, {left_wrist, left_hand_tip, 0.04, 1},
    {right_elbow, right_wrist, 0.04, 2}, {right_wrist, right_hand_tip, 0.04, 2},
    {left_hip, left_knee, 0.07, 3}, {left_knee, left_ankle, 0.05, 3}, {left_ankle, left_toe, 0.04, 3},
    {right_hip, right_knee, 0.07, 4}, {right_knee, right_ankle, 0.05, 4}, {right_ankle, right_toe, 0.04, 4},
    {left_shoulder, left_elbow, 0.045, 5}, {right_shoulder, right_elbow, 0.045, 6}};

// True when two body parts that are not neighbours come closer than their radii (scaled by the
// skeleton's size relative to the default template).
bool
collides (const Skeleton& s, double size_scale)
{
  const int n = static_cast<int> (sizeof (kCapsules) / sizeof (kCapsules[0]));
  for (int i = 0; i < n; ++i)
    for (int k = i + 1; k < n; ++k) {
      const Capsule& a = kCapsules[i];
      const Capsule& b = kCapsules[k];
      if (a.group == b.group)
        continue;
      // Upper arms touch the torso at the shoulder, thighs the hips: those pairs are neighbours.
      if ((a.group == 0 && (b.group == 3 || b.group == 4) ) || (a.group == 0 && (b.group == 5 || b.group == 6)))
        continue;
      if ((a.group == 1 && b.group == 5) || (a.group == 2 && b.group == 6))
        continue;
      if (segmentSegmentDistance (s[a.a], s[a.b], s[b.a], s[b.b]) < (a.radius + b.radius) * size_scale)
        return true;
    }
  return false;
}

// Joint limits of the random poses, in degrees, as rotations about the rest axes X (flexion:
// negative swings a hanging limb forward), Y (twist about the vertical), Z (abduction: positive
// moves a left limb outward), for the left side; the right side is mirrored.
struct Limit
{
  int joint;
  double x_lo, x_hi, y_lo, y_hi, z_lo, z_hi;
};
const Limit kLimits[] = {
    {spine, -10, 30, -20, 20, -15, 15},      {chest, -10, 20, -20, 20, -10, 10},
    {neck, -20, 30, -30, 30, -15, 15},       {head, -20, 20, -30, 30, -15, 15},
    {left_clavicle, -10, 10, -10, 10, -5, 25},
    {left_shoulder, -90, 40, -30, 30, -15, 90},
    {left_elbow, -10, 10, -20, 20, 0, 0},    // plus flexion about the elbow hinge (below)
    {left_wrist, -30, 30, -20, 20, -30, 30},
    {left_hip, -70, 20, -20, 20, -5, 35},
    {left_knee, 0, 90, -5, 5, 0, 0},
    {left_ankle, -20, 30, -5, 5, -10, 10}};

Eigen::Quaterniond
eulerXYZ (double x, double y, double z)
{
  return rotZ (z) * rot (Eigen::Vector3d::UnitY (), y) * rotX (x);
}

// Both arms straight up beside the head (issue 19 class 2).
void
armsUp (PoseBuilder& b)
{
  b.localBoth (left_clavicle, rotZ (25));
  b.aimBoth (left_shoulder, Eigen::Vector3d (0.12, 1, 0.02));
  b.aimBoth (left_elbow, Eigen::Vector3d (0.08, 1, 0.04));
  b.aimBoth (left_wrist, Eigen::Vector3d (0.05, 1, 0.06));
}

// Upper arms almost vertical, forearms and hands inward: the finger tips meet above the head.
void
handsJoinedOverhead (PoseBuilder& b)
{
  b.localBoth (left_clavicle, rotZ (20));
  b.aimBoth (left_shoulder, Eigen::Vector3d (0.1, 1, 0.05));
  b.aimBoth (left_elbow, Eigen::Vector3d (-0.6, 0.8, 0.05));
  b.aimBoth (left_wrist, Eigen::Vector3d (-0.45, 1, 0.05));
}

// The nine presets of the failure classes of issue 19 (contact, raised limbs, kneeling, one-camera
// occlusion); false when name is none of them.
bool
hardPreset (PoseBuilder& b, const std::string& name)
{
  const Eigen::Vector3d up = Eigen::Vector3d::UnitY ();
  if (name == "arms_up")
    armsUp (b);
  else if (name == "hands_joined_overhead")
    handsJoinedOverhead (b);
  else if (name == "tree_pose") {
    // Standing on the right leg, the left thigh out to the side, the left sole against the
    // inside of the right knee (toes down); hands joined overhead (class 3).
    handsJoinedOverhead (b);
    b.aim (left_hip, Eigen::Vector3d (0.75, -0.6, 0.25));
    b.aim (left_knee, Eigen::Vector3d (-0.95, -0.29, -0.13));
    Eigen::Matrix3d sole_inward;  // rest X -> -Z, rest Y (the sole's normal is -Y) -> +X, rest Z (toes) -> -Y
    sole_inward << 0, 1, 0, 0, 0, -1, -1, 0, 0;
    b.keepGlobal (left_ankle, Eigen::Quaterniond (sole_inward));
  }
  else if (name == "heel_to_buttock") {
    // The left lower leg folded back, the heel near the buttock (class 4).
    b.local (left_hip, rotX (5));
    b.local (left_knee, rotX (140));
    b.local (left_ankle, rotX (30));
  }
  else if (name == "kneeling_arms_raised") {
    // Both knees and shins on the floor, upright torso, both arms raised (class 5).
    b.localBoth (left_knee, rotX (90));
    b.localBoth (left_ankle, rotX (70));
    b.localBoth (left_clavicle, rotZ (20));
    b.aimBoth (left_shoulder, Eigen::Vector3d (0.5, 1, 0.05));
    b.aimBoth (left_elbow, Eigen::Vector3d (0.3, 1, 0.1));
    b.aimBoth (left_wrist, Eigen::Vector3d (0.25, 1, 0.1));
  }
  else if (name == "deep_squat") {
    // Hips far below the knees' height is not reached by skinning: thighs just below horizontal,
    // knees folded, heels down, torso leaning forward, arms forward for balance.
    b.local (spine, rotX (25));
    b.local (chest, rotX (10));
    b.local (neck, rotX (-25));
    b.localBoth (left_hip, rotX (-100) * rotZ (15));
    b.localBoth (left_knee, rotX (125));
    b.keepGlobal (left_ankle);
    b.keepGlobal (right_ankle);
    b.aimBoth (left_shoulder, Eigen::Vector3d (0.15, -0.1, 1));
    b.aimBoth (left_elbow, Eigen::Vector3d (0.05, 0, 1));
    b.aimBoth (left_wrist, Eigen::Vector3d (0.0, -0.1, 1));
  }
  else if (name == "lunge_arm_overhead") {
    // Wide lunge, left leg forward (shin vertical), right leg far back on its toes; the right arm
    // over the head, the left one forward (class 7).
    b.local (left_hip, rotX (-80));
    b.local (left_knee, rotX (80));
    b.keepGlobal (left_ankle);
    b.local (right_hip, rotX (50));
    b.local (right_knee, rotX (15));
    b.keepGlobal (right_ankle, rotX (40));
    b.aim (right_shoulder, Eigen::Vector3d (-0.15, 1, 0));
    b.aim (right_elbow, Eigen::Vector3d (0.25, 1, 0));
    b.aim (right_wrist, Eigen::Vector3d (0.45, 1, 0));
    b.aim (left_shoulder, Eigen::Vector3d (0.2, -0.3, 1));
    b.aim (left_elbow, Eigen::Vector3d (0.1, -0.1, 1));
  }
  else if (name == "hands_on_hips") {
    // Elbows out to the sides and slightly back, hands on the waist, fingers forward (class 6).
    b.aimBoth (left_shoulder, Eigen::Vector3d (0.155, -0.215, -0.06));
    b.aimBoth (left_elbow, Eigen::Vector3d (-0.1, -0.12, 0.05));
    b.aimBoth (left_wrist, Eigen::Vector3d (-0.15, -0.35, 1));
  }
  else if (name == "fighting_stance") {
    // Boxing guard: left foot forward, knees slightly bent, the fists at the chin, both forearms
    // in front of the chest (class 6).
    b.local (spine, rot (up, -10));
    b.local (left_hip, rotX (-20));
    b.local (left_knee, rotX (20));
    b.keepGlobal (left_ankle);
    b.local (right_hip, rotX (15) * rotZ (-5));
    b.local (right_knee, rotX (15));
    b.keepGlobal (right_ankle);
    b.aim (left_shoulder, Eigen::Vector3d (0.05, -0.45, 0.9));
    b.aim (left_elbow, Eigen::Vector3d (-0.3, 0.95, 0.1));
    b.aim (left_wrist, Eigen::Vector3d (-0.3, 0.6, 0.5));
    b.aim (right_shoulder, Eigen::Vector3d (-0.12, -0.6, 0.75));
    b.aim (right_elbow, Eigen::Vector3d (0.35, 0.9, 0.2));
    b.aim (right_wrist, Eigen::Vector3d (0.3, 0.7, 0.4));
  }
  else
    return false;
  return true;
}

} // namespace

std::vector<std::string>
PoseableTemplate::presetNames ()
{
  return {"rest", "t_pose", "arms_raised", "walking", "knee_raised", "arms_crossed", "crouch"};
}

std::vector<std::string>
PoseableTemplate::hardPresetNames ()
{
  return {"arms_up", "hands_joined_overhead", "tree_pose", "heel_to_buttock", "kneeling_arms_raised",
          "deep_squat", "lunge_arm_overhead", "hands_on_hips", "fighting_stance"};
}

std::vector<std::string>
PoseableTemplate::allPresetNames ()
{
  std::vector<std::string> names = presetNames ();
  for (const auto& n : hardPresetNames ())
    names.push_back (n);
  return names;
}

Pose
PoseableTemplate::presetPose (const std::string& name) const
{
  PoseBuilder b (skeleton_);
  const Eigen::Vector3d up = Eigen::Vector3d::UnitY ();
  if (name == "rest")
    return Pose ();
  if (name == "t_pose") {
    b.aimBoth (left_shoulder, Eigen::Vector3d (1, 0, 0));
    b.aimBoth (left_elbow, Eigen::Vector3d (1, 0, 0));
    b.aimBoth (left_wrist, Eigen::Vector3d (1, -0.05, 0));
  }
  else if (name == "arms_raised") {
    b.localBoth (left_clavicle, rotZ (20));
    b.aimBoth (left_shoulder, Eigen::Vector3d (0.5, 1, 0.05));
    b.aimBoth (left_elbow, Eigen::Vector3d (0.2, 1, 0.1));
    b.aimBoth (left_wrist, Eigen::Vector3d (0.15, 1, 0.1));
  }
  else if (name == "walking") {
    b.local (left_hip, rotX (-25));
    b.local (left_knee, rotX (10));
    b.keepGlobal (left_ankle);
    b.local (right_hip, rotX (20));
    b.local (right_knee, rotX (30));
    b.local (right_ankle, rotX (-15));
    b.local (left_shoulder, rotX (20));
    b.local (right_shoulder, rotX (-20));
    b.local (spine, rot (up, 5));
  }
  else if (name == "knee_raised") {
    b.local (left_hip, rotX (-80));
    b.local (left_knee, rotX (85));
    b.keepGlobal (left_ankle);
  }
  else if (name == "arms_crossed") {
    // Forearms across the body in front of the chest, the left one above the right, both clear
    // of the torso and of each other (checked in test_poseable_template).
    b.aim (left_shoulder, Eigen::Vector3d (0.2, -0.45, 0.85));
    b.aim (left_elbow, Eigen::Vector3d (-1, 0.1, 0.15));
    b.aim (left_wrist, Eigen::Vector3d (-1, 0.05, 0.1));
    b.aim (right_shoulder, Eigen::Vector3d (-0.2, -0.9, 0.4));
    b.aim (right_elbow, Eigen::Vector3d (1, 0.05, 0.5));
    b.aim (right_wrist, Eigen::Vector3d (1, 0.05, 0.2));
  }
  else if (name == "crouch") {
    b.local (spine, rotX (20));
    b.local (chest, rotX (10));
    b.local (neck, rotX (-15));
    b.localBoth (left_hip, rotX (-65) * rotZ (8));
    b.localBoth (left_knee, rotX (90));
    b.keepGlobal (left_ankle);
    b.keepGlobal (right_ankle);
    b.localBoth (left_shoulder, rotX (-50));
  }
  else if (!hardPreset (b, name)) {
    std::string names;
    for (const auto& n : allPresetNames ())
      names += (names.empty () ? "" : ", ") + n;
    throw InputError ("unknown pose preset '" + name + "'; use one of: " + names);
  }
  Pose pose = b.pose ();
  // Keep the lowest point on the rest floor (the standing foot, or both in a crouch).
  const TriangleMesh m = posed (pose);
  pose.root_translation.y () = rest_.vertices.col (1).minCoeff () - m.vertices.col (1).minCoeff ();
  return pose;
}

Pose
PoseableTemplate::randomPose (std::uint64_t seed, double amount) const
{
  if (!(amount >= 0.0 && amount <= 1.0))
    throw InputError ("randomPose: amount must be in [0, 1] (got " + std::to_string (amount) + ")");
  std::mt19937_64 rng (seed);
  const double size_scale = (skeleton_[head_top] - skeleton_[left_ankle]).norm () / 1.585;
  Pose pose;
  for (int attempt = 0; attempt < 200; ++attempt) {
    pose = Pose ();
    auto draw = [&] (double lo, double hi) { return amount * (lo + (hi - lo) * uniform01 (rng)); };
    for (const Limit& l : kLimits) {
      const double x = draw (l.x_lo, l.x_hi), y = draw (l.y_lo, l.y_hi), z = draw (l.z_lo, l.z_hi);
      Eigen::Quaterniond q = eulerXYZ (x, y, z);
      const int twin = mirrorJoint (l.joint);
      pose.rotations[static_cast<std::size_t> (l.joint)] = q;
      if (twin != l.joint) {
        // The right side draws its own angles, mirrored into its own axes.
        const double x2 = draw (l.x_lo, l.x_hi), y2 = draw (l.y_lo, l.y_hi), z2 = draw (l.z_lo, l.z_hi);
        pose.rotations[static_cast<std::size_t> (twin)] = mirrorRotation (eulerXYZ (x2, y2, z2));
      }
    }
    // Elbow flexion about the hinge axis (perpendicular to upper arm and forearm at rest):
    // rest is ~40 deg flexed; the range goes from almost straight to 120 deg.
    for (int e : {left_elbow, right_elbow}) {
      const int sh = e == left_elbow ? left_shoulder : right_shoulder;
      const int wr = e == left_elbow ? left_wrist : right_wrist;
      const Eigen::Vector3d axis = (skeleton_[e] - skeleton_[sh]).cross (skeleton_[wr] - skeleton_[e]);
      pose.rotations[static_cast<std::size_t> (e)] =
          rot (axis, amount * (-35.0 + 115.0 * uniform01 (rng))) * pose.rotations[static_cast<std::size_t> (e)];
    }
    if (!collides (posedSkeleton (pose), size_scale))
      break;
  }
  const TriangleMesh m = posed (pose);
  pose.root_translation.y () = rest_.vertices.col (1).minCoeff () - m.vertices.col (1).minCoeff ();
  return pose;
}

bool
ShapeVariation::isIdentity () const
{
  if (height_scale != 1.0)
    return false;
  for (double s : length_scale)
    if (s != 1.0)
      return false;
  for (double s : girth_scale)
    if (s != 1.0)
      return false;
  return true;
}

ShapeVariation
ShapeVariation::random (std::uint64_t seed, double amount)
{
  std::mt19937_64 rng (seed);
  auto draw = [&] (double range) { return 1.0 + amount * range * (2.0 * uniform01 (rng) - 1.0); };
  ShapeVariation s;
  for (int j = 0; j < kNumSkinnedJoints; ++j) {
    if (mirrorJoint (j) < j)
      continue;  // the right side copies the left (people are nearly symmetric)
    const double l = draw (0.08), g = draw (0.15);
    s.length_scale[static_cast<std::size_t> (j)] = s.length_scale[static_cast<std::size_t> (mirrorJoint (j))] = l;
    s.girth_scale[static_cast<std::size_t> (j)] = s.girth_scale[static_cast<std::size_t> (mirrorJoint (j))] = g;
  }
  s.height_scale = draw (0.08);
  return s;
}

ShapeVariation
ShapeVariation::anotherPerson ()
{
  ShapeVariation s;
  auto both = [&] (int left, double length, double girth) {
    for (int j : {left, mirrorJoint (left)}) {
      s.length_scale[static_cast<std::size_t> (j)] = length;
      s.girth_scale[static_cast<std::size_t> (j)] = girth;
    }
  };
  both (left_hip, 1.08, 0.9);
  both (left_knee, 1.06, 0.9);
  both (left_shoulder, 1.04, 0.88);
  both (left_elbow, 1.04, 0.88);
  s.girth_scale[spine] = 1.12;
  s.girth_scale[chest] = 1.1;
  s.girth_scale[pelvis] = 1.05;
  s.height_scale = 1.06;
  return s;
}

} // namespace autopose

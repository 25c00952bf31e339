// Retargeting of motion-capture clips onto the poseable template's rig (doc/simulation.md).
#include <autopose/common/exceptions.h>
#include <autopose/simulation/motion_retargeting.h>

#include <algorithm>
#include <limits>

namespace autopose {

namespace {

RetargetMapping
cmuMapping ()
{
  RetargetMapping m;
  m.convention = "CMU (cgspeed BVH)";
  m.joints[pelvis] = {"Hips", "Spine"};
  m.joints[spine] = {"Spine", "Spine1"};
  m.joints[chest] = {"Spine1", "Neck1"};
  m.joints[neck] = {"Neck1", "Head"};
  m.joints[head] = {"Head", "EndSite_Head"};
  m.joints[left_clavicle] = {"LeftShoulder", "LeftArm"};
  m.joints[left_shoulder] = {"LeftArm", "LeftForeArm"};
  m.joints[left_elbow] = {"LeftForeArm", "LeftHand"};
  m.joints[left_wrist] = {"LeftHand", "EndSite_LFingers"};
  m.joints[right_clavicle] = {"RightShoulder", "RightArm"};
  m.joints[right_shoulder] = {"RightArm", "RightForeArm"};
  m.joints[right_elbow] = {"RightForeArm", "RightHand"};
  m.joints[right_wrist] = {"RightHand", "EndSite_RFingers"};
  m.joints[left_hip] = {"LeftUpLeg", "LeftLeg"};
  m.joints[left_knee] = {"LeftLeg", "LeftFoot"};
  m.joints[left_ankle] = {"LeftFoot", "LeftToeBase"};
  m.joints[right_hip] = {"RightUpLeg", "RightLeg"};
  m.joints[right_knee] = {"RightLeg", "RightFoot"};
  m.joints[right_ankle] = {"RightFoot", "RightToeBase"};
  return m;
}

RetargetMapping
motionBuilderMapping ()
{
  RetargetMapping m;
  m.convention = "MotionBuilder-style BVH (Ab, Chest, Collar)";
  m.joints[pelvis] = {"Hips", "Ab"};
  m.joints[spine] = {"Ab", "Chest"};
  m.joints[chest] = {"Chest", "Neck"};
  m.joints[neck] = {"Neck", "Head"};
  m.joints[head] = {"Head", "EndSite_Head"};
  m.joints[left_clavicle] = {"LeftCollar", "LeftShoulder"};
  m.joints[left_shoulder] = {"LeftShoulder", "LeftElbow"};
  m.joints[left_elbow] = {"LeftElbow", "LeftWrist"};
  m.joints[left_wrist] = {"LeftWrist", "EndSite_LeftWrist"};
  m.joints[right_clavicle] = {"RightCollar", "RightShoulder"};
  m.joints[right_shoulder] = {"RightShoulder", "RightElbow"};
  m.joints[right_elbow] = {"RightElbow", "RightWrist"};
  m.joints[right_wrist] = {"RightWrist", "EndSite_RightWrist"};
  m.joints[left_hip] = {"LeftHip", "LeftKnee"};
  m.joints[left_knee] = {"LeftKnee", "LeftAnkle"};
  m.joints[left_ankle] = {"LeftAnkle", "LeftToes"};
  m.joints[right_hip] = {"RightHip", "RightKnee"};
  m.joints[right_knee] = {"RightKnee", "RightAnkle"};
  m.joints[right_ankle] = {"RightAnkle", "RightToes"};
  return m;
}

std::vector<std::string>
missingNames (const RetargetMapping& m, const MotionClip& clip)
{
  std::vector<std::string> missing;
  for (const RetargetJoint& j : m.joints)
    for (const std::string& name : {j.driver, j.bone_end})
      if (clip.find (name) < 0 && std::find (missing.begin (), missing.end (), name) == missing.end ())
        missing.push_back (name);
  return missing;
}

RetargetMapping
chooseMapping (const MotionClip& clip)
{
  const RetargetMapping* best = nullptr;
  std::vector<std::string> best_missing;
  for (const RetargetMapping& m : knownRetargetMappings ()) {
    const std::vector<std::string> missing = missingNames (m, clip);
    if (missing.empty ())
      return m;
    if (!best || missing.size () < best_missing.size ()) {
      best = &m;
      best_missing = missing;
    }
  }
  std::string list;
  for (const auto& n : best_missing)
    list += (list.empty () ? "" : ", ") + n;
  throw InputError ("motion clip '" + clip.source + "': its skeleton matches no known joint mapping; the closest (" +
                    best->convention + ") lacks the joints " + list + " (doc/simulation.md lists the mappings)");
}

// Length hip-knee-ankle of one leg.
double
legLength (const Eigen::Vector3d& hip, const Eigen::Vector3d& knee, const Eigen::Vector3d& ankle)
{
  return (knee - hip).norm () + (ankle - knee).norm ();
}

} // namespace

const std::vector<RetargetMapping>&
knownRetargetMappings ()
{
  static const std::vector<RetargetMapping> mappings = {cmuMapping (), motionBuilderMapping ()};
  return mappings;
}

MotionRetargeter::MotionRetargeter (const PoseableTemplate& poseable, const MotionClip& clip,
                                    const RetargetOptions& options)
  : poseable_ (poseable), clip_ (clip), mapping_ (chooseMapping (clip))
{
  if (clip.numFrames () == 0)
    throw InputError ("motion clip '" + clip.source + "': has no frame");
  const Skeleton& s = poseable.skeleton ();
  const std::vector<Eigen::Vector3d> rest = clip.restPositions ();
  for (int j = 0; j < kNumSkinnedJoints; ++j)
    driver_[static_cast<std::size_t> (j)] = clip.find (mapping_.joints[static_cast<std::size_t> (j)].driver);
  auto clipJoint = [&] (int template_joint) { return driver_[static_cast<std::size_t> (template_joint)]; };
  left_hip_ = clipJoint (left_hip);
  right_hip_ = clipJoint (right_hip);

  // The clip must share the template's axes (Y up, facing +Z, the person's left at +X).
  const Eigen::Vector3d foot = rest[static_cast<std::size_t> (clip.find (mapping_.joints[left_ankle].bone_end))] -
                               rest[static_cast<std::size_t> (clipJoint (left_ankle))];
  const Eigen::Vector3d up = rest[static_cast<std::size_t> (clipJoint (head))] - rest[static_cast<std::size_t> (clipJoint (left_ankle))];
  if (!(rest[static_cast<std::size_t> (left_hip_)].x () > rest[static_cast<std::size_t> (right_hip_)].x ()) ||
      !(foot.z () > 0.0) || !(up.y () > 0.0))
    throw InputError ("motion clip '" + clip.source + "': its rest pose is not Y up, facing +Z with the left hip at +X "
                      "(the axes retargeting assumes)");

  // Rest alignment: aim the template's bones at the clip's rest bone directions, parent first.
  for (int j = 0; j < kNumSkinnedJoints; ++j) {
    const int p = jointParent (j);
    const Eigen::Quaterniond parent_alignment = p < 0 ? Eigen::Quaterniond::Identity () : alignment_[static_cast<std::size_t> (p)];
    const Eigen::Vector3d template_bone = parent_alignment * (s[jointBoneChild (j)] - s[j]);
    const Eigen::Vector3d clip_bone = rest[static_cast<std::size_t> (clip.find (mapping_.joints[static_cast<std::size_t> (j)].bone_end))] -
                                      rest[static_cast<std::size_t> (clipJoint (j))];
    alignment_[static_cast<std::size_t> (j)] = Eigen::Quaterniond::FromTwoVectors (template_bone, clip_bone) * parent_alignment;
  }

  const auto at = [&] (int template_joint) { return rest[static_cast<std::size_t> (clipJoint (template_joint))]; };
  const double clip_legs = legLength (at (left_hip), at (left_knee), at (left_ankle)) +
                           legLength (at (right_hip), at (right_knee), at (right_ankle));
  const double template_legs = legLength (s[left_hip], s[left_knee], s[left_ankle]) +
                               legLength (s[right_hip], s[right_knee], s[right_ankle]);
  scale_ = template_legs / clip_legs;

  const std::vector<Eigen::Vector3d> first = clip.jointPositions (0);
  if (options.face_front_at_start) {
    const Eigen::Vector3d lateral = first[static_cast<std::size_t> (left_hip_)] - first[static_cast<std::size_t> (right_hip_)];
    Eigen::Vector3d forward = lateral.cross (Eigen::Vector3d::UnitY ());
    forward.y () = 0.0;
    if (forward.norm () > 0.0)
      heading_ = Eigen::Quaterniond::FromTwoVectors (forward, Eigen::Vector3d::UnitZ ());
  }
  origin_ = 0.5 * (first[static_cast<std::size_t> (left_hip_)] + first[static_cast<std::size_t> (right_hip_)]);
  origin_.y () = 0.0;

  // The floor: the lower quartile, over about 40 frames of the clip, of the feet's lowest
  // point. A foot is on the floor in most frames; the quartile ignores the few where the capture
  // pushes a toe through it (the template has no toe joint) or the body lies on the ground.
  const std::vector<int> part = poseable.dominantJoint ();
  std::vector<Eigen::Index> feet;
  for (Eigen::Index v = 0; v < poseable.restMesh ().numVertices (); ++v)
    if (part[static_cast<std::size_t> (v)] == left_ankle || part[static_cast<std::size_t> (v)] == right_ankle)
      feet.push_back (v);
  std::vector<double> lowest_feet;
  const int step = std::max (1, clip.numFrames () / 40);
  for (int f = 0; f < clip.numFrames (); f += step) {
    const TriangleMesh m = poseable.posed (unleveledPose (f));
    double lowest = std::numeric_limits<double>::infinity ();
    for (Eigen::Index v : feet)
      lowest = std::min (lowest, m.vertices (v, 1));
    lowest_feet.push_back (lowest);
  }
  const auto quartile = lowest_feet.begin () + static_cast<std::ptrdiff_t> (lowest_feet.size () / 4);
  std::nth_element (lowest_feet.begin (), quartile, lowest_feet.end ());
  floor_lift_ = poseable.restMesh ().vertices.col (1).minCoeff () - *quartile;
}

Pose
MotionRetargeter::unleveledPose (int frame) const
{
  const std::vector<Eigen::Quaterniond> clip_global = clip_.globalRotations (frame);
  const std::vector<Eigen::Vector3d> clip_x = clip_.jointPositions (frame);
  std::array<Eigen::Quaterniond, kNumSkinnedJoints> global;
  Pose pose;
  for (int j = 0; j < kNumSkinnedJoints; ++j) {
    global[static_cast<std::size_t> (j)] = heading_ * clip_global[static_cast<std::size_t> (driver_[static_cast<std::size_t> (j)])] *
                                           alignment_[static_cast<std::size_t> (j)];
    const int p = jointParent (j);
    pose.rotations[static_cast<std::size_t> (j)] =
        (p < 0 ? global[static_cast<std::size_t> (j)] : global[static_cast<std::size_t> (p)].conjugate () * global[static_cast<std::size_t> (j)]).normalized ();
  }
  // The template's hip midpoint follows the clip's: root + p + R (m - p) = target.
  const Skeleton& s = poseable_.skeleton ();
  const Eigen::Vector3d hips_rest = 0.5 * (s[left_hip] + s[right_hip]);
  const Eigen::Vector3d clip_hips = 0.5 * (clip_x[static_cast<std::size_t> (left_hip_)] + clip_x[static_cast<std::size_t> (right_hip_)]);
  const Eigen::Vector3d target = hips_rest + scale_ * (heading_ * (clip_hips - origin_));
  pose.root_translation = target - s[pelvis] - global[pelvis] * (hips_rest - s[pelvis]);
  return pose;
}

Pose
MotionRetargeter::pose (int frame) const
{
  Pose p = unleveledPose (frame);
  p.root_translation.y () += floor_lift_;
  return p;
}

} // namespace autopose

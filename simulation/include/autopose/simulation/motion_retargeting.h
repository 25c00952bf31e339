#pragma once

#include <autopose/simulation/motion_clip.h>
#include <autopose/simulation/poseable_template.h>

#include <array>
#include <string>

namespace autopose {

/** \brief One row of a joint mapping: the clip joint whose global rotation drives a template
  * joint, and the clip joint or end site that ends that bone in the clip's rest pose. */
struct RetargetJoint
{
  std::string driver;   ///< clip joint whose rotation the template joint takes
  std::string bone_end; ///< clip joint that gives the bone's rest direction (driver -> bone_end)
};

/** \brief Joint mapping of one clip skeleton convention onto the template's skinned joints. */
struct RetargetMapping
{
  std::string convention;                            ///< e.g. "CMU (cgspeed BVH)"
  std::array<RetargetJoint, kNumSkinnedJoints> joints; ///< indexed by JointId
};

/** \brief The known mappings: the CMU cgspeed BVH skeleton (Hips, LowerBack, Spine, Spine1,
  * Neck1, LeftShoulder = clavicle, LeftArm, LeftForeArm, LeftHand, LeftUpLeg, LeftLeg, LeftFoot,
  * LeftToeBase) and the MotionBuilder-style skeleton (Hips, Ab, Chest, Neck, Head, LeftCollar,
  * LeftShoulder = upper arm, LeftElbow, LeftWrist, LeftHip, LeftKnee, LeftAnkle, LeftToes).
  * doc/simulation.md lists them. */
const std::vector<RetargetMapping>&
knownRetargetMappings ();

/** \brief Options of MotionRetargeter. */
struct RetargetOptions
{
  /** Turns the whole clip about the vertical so that the pelvis faces +Z in frame 0 (the
    * template's and the "front" camera's axis); the motion's own turns are kept. */
  bool face_front_at_start = true;
};

/** \brief @b MotionRetargeter turns the frames of a motion clip into Poses of the poseable
  * template, joint by joint.
  *
  * Rest-pose offsets: the clip's rest pose (a T-pose for BVH) differs from the template's A-pose.
  * A rest alignment A_j is built once by aiming the template's bones, parent before child, at the
  * clip's rest bone directions (minimal rotations, so the elbow straightens about its hinge).
  * A frame's global rotation of a template joint is then G_j = C_j A_j, C_j the clip driver's
  * global rotation relative to its rest: every template bone points where its clip bone points,
  * with the clip's twist. Local rotations follow as G_parent^-1 G_j. The root follows the clip's
  * hip-joint midpoint, scaled by the ratio of the legs' lengths (hip-knee-ankle); the vertical
  * offset puts the feet's lowest point on the template's floor in the lower quartile of the
  * clip's frames (a jump leaves the floor). Construction poses ~40 frames (~0.5 s).
  * \ingroup simulation
  */
class MotionRetargeter
{
public:
  /** \throws InputError when no known mapping fits the clip's joint names (the message lists
    *         the missing names of the closest mapping) or the clip has no frame */
  MotionRetargeter (const PoseableTemplate& poseable, const MotionClip& clip,
                    const RetargetOptions& options = RetargetOptions ());

  /** \brief The template pose of frame f. \throws InputError when f is outside the clip */
  Pose
  pose (int frame) const;

  /** The mapping in use. */
  const RetargetMapping&
  mapping () const { return mapping_; }
  /** Template length per clip unit (ratio of the legs' lengths). */
  double
  scale () const { return scale_; }
  /** The clip. */
  const MotionClip&
  clip () const { return clip_; }

private:
  /** Pose without the floor offset (root_translation.y relative to an arbitrary level). */
  Pose
  unleveledPose (int frame) const;

  const PoseableTemplate& poseable_;
  const MotionClip& clip_;
  RetargetMapping mapping_;
  std::array<int, kNumSkinnedJoints> driver_{};                ///< clip joint index per template joint
  std::array<Eigen::Quaterniond, kNumSkinnedJoints> alignment_; ///< A_j (global rest alignment)
  Eigen::Quaterniond heading_ = Eigen::Quaterniond::Identity ();
  int left_hip_ = -1, right_hip_ = -1;                         ///< clip hip joints (root follows their midpoint)
  double scale_ = 1.0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero ();          ///< clip point mapped to the template's hip midpoint
  double floor_lift_ = 0.0;                                    ///< vertical offset putting the lowest feet on the floor
};

} // namespace autopose

#pragma once

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace autopose {

/** \brief A motion-capture clip: a joint hierarchy with rest offsets and, per frame, one local
  * rotation per joint plus the root's position (BVH semantics: the rest pose has every rotation
  * at identity; a joint's local motion is T(offset) R, the root's T(position) R).
  *
  * Lengths are in the file's own unit (CMU's cgspeed BVH: about 5.6 cm per unit; most other BVH:
  * centimetres); MotionRetargeter scales them to the template. End sites are joints without
  * rotation keys (always identity).
  * \ingroup simulation
  */
struct MotionClip
{
  std::string source;                        ///< the file it was read from
  double frame_time = 0.0;                   ///< seconds per frame
  std::vector<std::string> names;            ///< joint names, parent before child
  std::vector<int> parents;                  ///< parent index of each joint (-1 for the root)
  std::vector<Eigen::Vector3d> offsets;      ///< rest offset of each joint from its parent (file units)
  /** rotations[f][j]: local rotation of joint j in frame f (identity for end sites). */
  std::vector<std::vector<Eigen::Quaterniond>> rotations;
  std::vector<Eigen::Vector3d> root_positions; ///< root position in each frame (file units)

  /** Number of frames. */
  int
  numFrames () const { return static_cast<int> (rotations.size ()); }
  /** Number of joints, end sites included. */
  int
  numJoints () const { return static_cast<int> (names.size ()); }
  /** Index of the joint of this name, -1 if absent. */
  int
  find (const std::string& name) const;

  /** \brief Global rotation of every joint in frame f (the product of the local rotations from
    * the root down), relative to the rest pose.
    * \throws InputError when f is outside [0, numFrames ()) */
  std::vector<Eigen::Quaterniond>
  globalRotations (int frame) const;
  /** \brief World position of every joint in frame f (file units). \throws InputError as above */
  std::vector<Eigen::Vector3d>
  jointPositions (int frame) const;
  /** \brief World position of every joint in the rest pose, the root at the origin. */
  std::vector<Eigen::Vector3d>
  restPositions () const;
};

/** \brief Reads a BVH file (or any format Assimp reads with a node animation) into a MotionClip,
  * through Assimp: its node hierarchy gives the joints and offsets, its first animation's
  * channels the per-frame rotations and the root's positions.
  * \throws FileError naming the file when it cannot be read, holds no animation, or its channels
  *         do not have one key per frame */
MotionClip
loadMotionClip (const std::string& path);

} // namespace autopose

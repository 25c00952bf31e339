#pragma once

#include <autopose/common/triangle_mesh.h>

#include <Eigen/Core>

#include <array>
#include <string>

namespace autopose {

/** \brief Joints of the poseable template, in parent-before-child order.
  *
  * The first kNumSkinnedJoints joints carry skinning weights (each moves the body part between
  * it and its children); the last five are end sites (head top, hand tips, toe tips) that only
  * give the direction and length of their parent's bone. "left" is the person's own left
  * (+X on the default template, which faces +Z with Y up).
  * \ingroup simulation
  */
enum JointId : int
{
  pelvis = 0, spine, chest, neck, head,
  left_clavicle, left_shoulder, left_elbow, left_wrist,
  right_clavicle, right_shoulder, right_elbow, right_wrist,
  left_hip, left_knee, left_ankle,
  right_hip, right_knee, right_ankle,
  // end sites (no skinning weight)
  head_top, left_hand_tip, right_hand_tip, left_toe, right_toe
};

/** Joints that carry skinning weights (pelvis .. right_ankle). */
constexpr int kNumSkinnedJoints = 19;
/** All joints including the five end sites. */
constexpr int kNumJoints = 24;

/** \brief Parent of each joint (-1 for the pelvis, the root). */
int
jointParent (int joint);

/** \brief The child whose direction is a joint's bone direction (for joints with several
  * children, the one along the limb or spine); -1 for the end sites. */
int
jointBoneChild (int joint);

/** \brief Distance from p to the segment [a, b] (to a when a = b). */
double
segmentDistance (const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

/** \brief snake_case name of a joint ("left_elbow"). */
const char*
jointName (int joint);

/** \brief A joint layout: the rest position of every joint (mesh units). \ingroup simulation */
struct Skeleton
{
  std::array<Eigen::Vector3d, kNumJoints> positions; ///< rest position of each joint, indexed by JointId

  /** Position of joint j. */
  const Eigen::Vector3d&
  operator[] (int j) const { return positions[static_cast<std::size_t> (j)]; }
  /** Position of joint j, writable. */
  Eigen::Vector3d&
  operator[] (int j) { return positions[static_cast<std::size_t> (j)]; }
};

/** \brief The joint layout of the default template (MakeHuman base mesh, 13,380 vertices,
  * metres, Y up, facing +Z, A-pose). Measured once from the mesh's geometry (cross-section
  * centroids at the anatomical landmarks, see doc/simulation.md) and stored as data here.
  */
Skeleton
defaultTemplateSkeleton ();

/** \brief Named extremity vertices of a template: the five points the paper's squeezed GPS
  * embedding matches (head top, hand tips, foot tips). Vertex indices into the rest mesh; the
  * same indices are the exact ground truth on any posed copy. \ingroup simulation
  */
struct TemplateExtremities
{
  int head_top = -1;    ///< top of the head (crown)
  int left_hand = -1;   ///< tip of the person's own left hand (+X on the default template)
  int right_hand = -1;  ///< tip of the person's own right hand (-X on the default template)
  int left_foot = -1;   ///< toe tip of the person's own left foot
  int right_foot = -1;  ///< toe tip of the person's own right foot

  /** The five indices in the order head, left hand, right hand, left foot, right foot. */
  std::array<int, 5>
  asArray () const { return {head_top, left_hand, right_hand, left_foot, right_foot}; }
};

/** \brief Finds the extremity vertices of a mesh from its skeleton: for each end site, the
  * vertex farthest from the parent joint along the parent's bone direction, among the vertices
  * nearer to that bone than to any other.
  * \param[in] mesh the rest mesh
  * \param[in] skeleton its joint layout
  */
TemplateExtremities
findExtremities (const TriangleMesh& mesh, const Skeleton& skeleton);

} // namespace autopose

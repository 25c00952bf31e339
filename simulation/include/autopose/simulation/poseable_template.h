#pragma once

#include <autopose/common/triangle_mesh.h>
#include <autopose/simulation/skeleton.h>

#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

namespace autopose {

/** \brief A pose: one rotation per joint plus a translation of the whole body.
  *
  * rotations[j] turns the body part below joint j about the joint, expressed in the axes of the
  * rest pose (X = the person's left, Y = up, Z = forward on the default template), relative to
  * the parent: the global motion of joint j is G_j = G_parent(j) * T(p_j) R_j T(-p_j), and the
  * root translation is applied last. Identity everywhere is the rest pose.
  * \ingroup simulation
  */
struct Pose
{
  /** Local rotation R_j of each joint, indexed by JointId (exactly kNumJoints entries, normalised
    * before use); the end sites' entries move nothing (they have no weights and no children). */
  std::vector<Eigen::Quaterniond> rotations =
      std::vector<Eigen::Quaterniond> (kNumJoints, Eigen::Quaterniond::Identity ());
  Eigen::Vector3d root_translation = Eigen::Vector3d::Zero (); ///< body translation after the rotations (mesh units)
};

/** \brief Body-shape variation ("another person"): per-joint bone length and girth scales,
  * then an overall height scale about the floor point under the pelvis.
  * length_scale[j] scales the bones from joint j to its children; girth_scale[j] scales the
  * body part of joint j across its bone. All 1 = the template's own shape.
  * \ingroup simulation
  */
struct ShapeVariation
{
  /** Per joint (kNumJoints entries, > 0): scales joint j's body part along its bone (towards
    * jointBoneChild), which moves its children; the end sites' entries are unused. */
  std::vector<double> length_scale = std::vector<double> (kNumJoints, 1.0);
  /** Per joint (kNumJoints entries, > 0): scales joint j's body part across its bone; the end
    * sites' entries are unused. */
  std::vector<double> girth_scale = std::vector<double> (kNumJoints, 1.0);
  double height_scale = 1.0; ///< overall scale (> 0) about the floor under the pelvis, after the per-joint scales

  /** True when every scale is 1. */
  bool
  isIdentity () const;

  /** A seeded random person: length scales in 1 ± 0.08·amount (left/right symmetric), girth in
    * 1 ± 0.15·amount, height in 1 ± 0.08·amount. */
  static ShapeVariation
  random (std::uint64_t seed, double amount = 1.0);

  /** The fixed "another person" of the benchmark set: 6 % taller, longer legs, slimmer limbs,
    * wider torso. */
  static ShapeVariation
  anotherPerson ();
};

/** \brief How vertex motions are blended from the joints' motions. */
enum class SkinningMethod
{
  linear,         ///< linear blend skinning
  dual_quaternion ///< dual quaternion skinning (Kavan et al. 2007): no candy-wrapper collapse
};

/** \brief Options of the automatic skinning weights (bone heat, Baran & Popović 2007). */
struct SkinningOptions
{
  /** Heat strength c of H = c / d^2 (d: distance to the nearest bone); larger gives sharper
    * joints. Pinocchio's 1 poses every preset of the default template without a triangle
    * inversion (doc/simulation.md). */
  double heat_strength = 1.0;
  /** Weights below this are dropped and the rest renormalised (keeps the skinning sparse). */
  double min_weight = 1e-3;
};

/** \brief @b PoseableTemplate gives a template mesh a skeleton, automatic skinning weights and
  * poses, so that posed copies with exactly known vertex correspondence can be made.
  *
  * A posed mesh keeps the rest mesh's connectivity: vertex i of the rest mesh is vertex i of
  * every posed mesh (the exact ground truth). Weights are computed once in the constructor
  * (nearest-bone regions made connected on the surface, then heat diffusion with the cotangent
  * Laplacian): every weight is >= 0 and each vertex's weights sum to 1.
  * \author autopose simulation
  * \ingroup simulation
  */
class PoseableTemplate
{
public:
  /** \brief Builds from the default template (loadDefaultTemplate ()) and its measured skeleton.
    * \throws FileError when the default template is not installed */
  static PoseableTemplate
  fromDefaultTemplate (const SkinningOptions& options = SkinningOptions ());

  /** \brief Builds from any closed mesh and a joint layout inside it.
    * \param[in] mesh the rest mesh (closed, consistently oriented)
    * \param[in] skeleton its joints (rest pose)
    * \param[in] options skinning options
    * \throws InputError when the mesh is empty or a joint lies outside the mesh's bounding box */
  PoseableTemplate (const TriangleMesh& mesh, const Skeleton& skeleton,
                    const SkinningOptions& options = SkinningOptions ());

  /** The rest mesh. */
  const TriangleMesh&
  restMesh () const { return rest_; }
  /** The rest joint layout. */
  const Skeleton&
  skeleton () const { return skeleton_; }
  /** Skinning weights, V x kNumSkinnedJoints, rows sum to 1, entries >= 0. */
  const Eigen::MatrixXd&
  weights () const { return weights_; }
  /** The joint of largest weight of every vertex (a body-part segmentation). */
  std::vector<int>
  dominantJoint () const;
  /** Extremity vertices of the rest mesh (findExtremities). */
  const TemplateExtremities&
  extremities () const { return extremities_; }

  /** \brief Poses the template (after an optional shape variation).
    * \param[in] pose joint rotations and root translation
    * \param[in] shape body-shape variation applied in the rest pose first
    * \param[in] method blending method
    * \return a mesh with the rest mesh's faces; vertex i moves with template vertex i */
  TriangleMesh
  posed (const Pose& pose, const ShapeVariation& shape = ShapeVariation (),
         SkinningMethod method = SkinningMethod::dual_quaternion) const;

  /** \brief Global rigid motion of every joint (kNumJoints entries): maps a point of the shaped
    * rest body part of joint j to its posed position (the motions the skinning blends). */
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>
  jointTransforms (const Pose& pose, const ShapeVariation& shape = ShapeVariation ()) const;

  /** \brief The rest mesh after shape variation only (the "another person" in the rest pose). */
  TriangleMesh
  shaped (const ShapeVariation& shape) const;

  /** \brief Joint positions after shape variation and pose. */
  Skeleton
  posedSkeleton (const Pose& pose, const ShapeVariation& shape = ShapeVariation ()) const;

  /** \brief Names of the pose presets: rest, t_pose, arms_raised, walking, knee_raised,
    * arms_crossed, crouch. */
  static std::vector<std::string>
  presetNames ();

  /** \brief Names of the presets of issue 19's failure classes (contact, raised limbs, kneeling,
    * occlusion): arms_up, hands_joined_overhead, tree_pose, heel_to_buttock, kneeling_arms_raised,
    * deep_squat, lunge_arm_overhead, hands_on_hips, fighting_stance. Kept apart from presetNames ()
    * so that the existing benchmark sets stay as they are. */
  static std::vector<std::string>
  hardPresetNames ();

  /** \brief presetNames () followed by hardPresetNames (). */
  static std::vector<std::string>
  allPresetNames ();

  /** \brief A named pose preset for this skeleton (bone directions are aimed at fixed world
    * directions, so presets adapt to the joint layout). The feet stay on the rest floor.
    * \throws InputError naming the preset and listing the valid names when unknown */
  Pose
  presetPose (const std::string& name) const;

  /** \brief A seeded random pose within the joint limits (doc/simulation.md); poses whose
    * limbs would pass through the torso or each other (capsule test) are redrawn.
    * \param[in] seed random seed (same seed, same pose on every machine)
    * \param[in] amount 0..1, fraction of each joint's range used */
  Pose
  randomPose (std::uint64_t seed, double amount = 1.0) const;

private:
  void
  computeWeights (const SkinningOptions& options);

  /** Global joint motions of a pose applied to the shaped rest (one per joint). */
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>
  jointMotions (const Pose& pose, const Skeleton& shaped_rest) const;

  /** The rest mesh and skeleton after shape variation (no pose). */
  void
  applyShape (const ShapeVariation& shape, Eigen::MatrixX3d& vertices, Skeleton& skeleton) const;

  TriangleMesh rest_;
  Skeleton skeleton_;
  Eigen::MatrixXd weights_;
  TemplateExtremities extremities_;
};

} // namespace autopose

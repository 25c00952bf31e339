#pragma once

#include <autopose/common/triangle_mesh.h>
#include <autopose/surface/tetrahedral_mesh.h>

#include <Eigen/Core>

#include <array>
#include <vector>

namespace autopose {
namespace registration {

/** \brief Where a template's limbs bend, found from its surface alone (no rig): each limb's
  * joints at fixed fractions of its geodesic length from its extremity. A limb is a featureless
  * tube to the cloud springs, so a homogeneous material lets the fit bend, stretch or compress it
  * anywhere along its length; a material stiffer along the bones than at the joints puts the bend
  * where the body bends. \ingroup registration */
struct LimbJointParameters
{
  /** Stiffness of the bones' tets relative to the rest of the body (the torso, the head, the
    * joints). 1 (the default) turns the field off: the paper's homogeneous material. 16 halves the
    * arms' slide on real motion but folds a deep squat's knees worse (doc/posing.md). */
  double bone_stiffness = 1.0;
  /** Half width of a joint's soft band along the limb, as a fraction of the limb's length D
    * (about 3 cm on a 0.7 m arm: a joint's crease). */
  double joint_half_width = 0.04;
  /** Geodesic distance of the wrist, elbow and shoulder from the hand tip, as fractions of the hand
    * tip's geodesic distance to the head tip (D). Measured on the default template's rig
    * (autopose_benchmark_limb_error -fractions). */
  std::array<double, 3> arm_joints{{0.18, 0.36, 0.60}};
  /** Geodesic distance of the ankle, knee and hip from the toe tip, as fractions of the toe tip's
    * geodesic distance to the other foot's toe tip (D). Measured as arm_joints. */
  std::array<double, 3> leg_joints{{0.13, 0.32, 0.55}};
};

/** \brief The five extremities of a human template and the geodesic distance of every vertex
  * from each of the four limb tips. */
struct TemplateLimbs
{
  int head = -1;                               ///< head tip vertex
  std::array<int, 4> tips{{-1, -1, -1, -1}};   ///< limb tip vertices: the two hands, then the two feet
  std::array<double, 4> length{{0, 0, 0, 0}};  ///< D of each limb (LimbJointParameters)
  std::array<std::vector<double>, 4> geodesic; ///< per vertex, its geodesic distance from each tip
  /** True when the five extremities were found. */
  bool
  valid () const { return head >= 0; }
};

/** \brief Finds the five extremities as the peaks of geodesic distance (each the vertex farthest
  * from those found before, the first from an arbitrary vertex) and tells them apart by their
  * distances: the head is the tip nearest its two nearest tips (the hands), the feet the other two.
  * \return invalid (head -1) when the mesh has fewer than 5 vertices or faces, or is disconnected
  * so that a peak is unreachable */
TemplateLimbs
findTemplateLimbs (const TriangleMesh& mesh);

/** \brief The per-tet stiffness factor of a control volume (InvertibleFEM::setStiffnessScale):
  * bone_stiffness where a tet's nearest template vertex lies on a limb between its tip and its root
  * joint and outside every joint's band, 1 elsewhere.
  * \param[in] mesh the template, in the frame of volume
  * \param[in] limbs findTemplateLimbs (mesh)
  * \param[in] volume the control volume
  * \return one factor per tet; empty when limbs is invalid or bone_stiffness is 1 */
Eigen::VectorXd
limbStiffnessScale (const TriangleMesh& mesh, const TemplateLimbs& limbs, const TetrahedralMesh& volume,
                    const LimbJointParameters& parameters = LimbJointParameters ());

/** \brief limbStiffnessScale (mesh, findTemplateLimbs (mesh), volume, parameters), remembered for
  * the last template, volume and parameters (it depends on nothing else; thread-safe). */
Eigen::VectorXd
templateLimbStiffnessScale (const TriangleMesh& mesh, const TetrahedralMesh& volume,
                            const LimbJointParameters& parameters = LimbJointParameters ());

/** \brief The geodesic distance from a limb's tip at which its joint j (0 distal, 1 middle, 2
  * root) lies: the fraction of parameters times the limb's length. Limbs 0, 1 are arms, 2, 3 legs. */
double
limbJointDistance (const TemplateLimbs& limbs, int limb, int joint, const LimbJointParameters& parameters = LimbJointParameters ());

} // namespace registration
} // namespace autopose

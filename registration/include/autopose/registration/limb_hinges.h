#pragma once

#include <autopose/common/triangle_mesh.h>

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace autopose {
namespace registration {

/** \brief One hinge of the body (a knee or an elbow) on the template at rest: three bands of
  * vertices across the limb (above, at and below the joint) and the rest flexion axis. A hinge
  * bends one way only: a knee carries the heel backwards, an elbow the hand forwards. A body read
  * facing backwards reverses that: its bent knees and elbows bend against the template's joints
  * (doc/verification.md, "Front and back: knees and elbows bend one way"). \ingroup registration */
struct LimbHinge
{
  std::string name;                 ///< "left_knee", "right_knee", "left_elbow", "right_elbow"
  std::vector<int> upper, joint, lower; ///< template vertex indices of the three bands
  /** Unit axis at rest (template frame): rotating the lower segment about it by a positive angle is
    * flexion (a knee: left = up x forward; an elbow: the arm's direction x forward). */
  Eigen::Vector3d flexion_axis = Eigen::Vector3d::Zero ();
  double rest_angle = 0.0;          ///< the template's own flexion (radians; e.g. arms at rest with the elbows bent)
  /** False when a band found no vertex or the rest segments are degenerate (e.g. the template
    * has no toes pointing forward, so no front). */
  bool valid = false;
};

/** \brief Parts whose twist against each other a person's spine and neck limit: the chest and
  * the head (template vertex indices), with the template's up. The thighs are the knees' upper bands. */
struct TwistParts
{
  std::vector<int> chest, head;
  Eigen::Vector3d up = Eigen::Vector3d::Zero ();
};

/** \brief The four hinges of a template in its rest pose (upright along up, toes forward), and the
  * chest and head, located from the labelled tips and human proportions (fractions of the standing
  * height H, Winter's anthropometric table): the knee 0.285 H above the sole, on its foot's side of
  * the midline; the elbow 0.254 H (hand and forearm) along the arm's surface from the fingertips; bands
  * 0.085-0.165 H either side of a joint. The front is the toes' direction (each foot tip from the
  * mid-foot of its sole).
  * \param[in] rest the template at rest
  * \param[in] tips head, left hand, right hand, left foot, right foot tips (LabelledExtremities order)
  * \param[out] parts the chest and the head (partTwist)
  * \return left knee, right knee, left elbow, right elbow (a hinge is not valid when the template
  *         gives no front or a band is empty) */
std::array<LimbHinge, 4>
findLimbHinges (const TriangleMesh& rest, const std::array<Eigen::Vector3d, 5>& tips, TwistParts& parts);

/** \brief Signed flexion of a hinge in a posed copy of the template, in radians (0: the limb
  * straight, whatever the template's rest pose): positive = bent the way the joint bends, negative =
  * bent against it (a knee carrying the heel forwards). It is the angle between the upper band's
  * centroid to the joint band's and the joint band's to the lower band's, in the plane normal to the
  * flexion axis, which turns with the upper band (its best rigid fit from rest to posed). NaN when
  * the hinge is not valid.
  * \param[in] hinge from findLimbHinges
  * \param[in] rest the template's rest vertices
  * \param[in] posed the posed vertices (template vertex order) */
double
hingeFlexion (const LimbHinge& hinge, const Eigen::MatrixX3d& rest, const Eigen::MatrixX3d& posed);

/** \brief How far part b is twisted against part a about the body's up axis in a posed copy of the
  * template (radians, in [0, pi]): the twist of the relative rotation of their best rigid fits from
  * rest to posed (swing-twist decomposition about up). NaN when a part has fewer than 3 vertices. */
double
partTwist (const std::vector<int>& a, const std::vector<int>& b, const Eigen::Vector3d& up, const Eigen::MatrixX3d& rest,
           const Eigen::MatrixX3d& posed);

/** \brief The largest bend against its joint of a knee or an elbow in a trusted pose: 20 degrees.
  * People hyperextend a knee or an elbow by at most about 15 degrees (hypermobile joints; the
  * Beighton score counts 10), and a straight limb's band centroids are not quite in line, so the
  * limit leaves a few degrees beyond a person's reach (doc/benchmark_verification_motion.md gives
  * the least flexion of the simulator's ground-truth bodies). */
constexpr double kMaxHingeReversalDegrees = 20.0;

/** \brief The largest twist of the head or of a thigh against the chest in a trusted pose: 90
  * degrees. The neck turns the head by at most about 80 degrees; the spine turns the chest against
  * the pelvis by about 45 and the hip the thigh by about 45 more. A larger twist is a body posed with
  * one part facing backwards. */
constexpr double kMaxPartTwistDegrees = 90.0;

/** \brief What the template's front/back structure says about a posed copy of it. */
struct FrontBackCheck
{
  std::array<double, 4> flexion_degrees{{NAN, NAN, NAN, NAN}};  ///< hingeFlexion of left/right knee, left/right elbow
  double head_twist_degrees = NAN;                             ///< partTwist of the head against the chest
  std::array<double, 2> thigh_twist_degrees{{NAN, NAN}};       ///< partTwist of the left/right thigh against the chest
  /** The part that breaks the structure most, relative to its limit ("left_knee", "head", ...);
    * empty when none is beyond kMaxHingeReversalDegrees / kMaxPartTwistDegrees. */
  std::string reversed_part;
  std::string reason;  ///< a sentence naming reversed_part and its angle (empty when none)
};

/** \brief The front/back structure of a template at rest: its four hinges and its twist parts
  * (findLimbHinges). It depends on the template and its tips alone, so a caller posing many scans
  * computes it once (frontBackStructureOf caches it). */
struct FrontBackStructure
{
  std::array<LimbHinge, 4> hinges;  ///< left knee, right knee, left elbow, right elbow
  TwistParts parts;                 ///< the chest and the head, with the template's up
};

/** \brief findLimbHinges of the template at rest (upright, toes forward) and its five tips
  * (LabelledExtremities order). */
FrontBackStructure
findFrontBackStructure (const TriangleMesh& rest, const std::array<Eigen::Vector3d, 5>& tips);

/** \brief findFrontBackStructure, computed once per template: a process-wide cache keyed by the
  * content of the rest vertices and the tips (a few templates; safe from several threads). */
std::shared_ptr<const FrontBackStructure>
frontBackStructureOf (const TriangleMesh& rest, const std::array<Eigen::Vector3d, 5>& tips);

/** \brief Checks a posed copy of a template against the front/back structure of a body: no knee or
  * elbow bent against its joint by more than kMaxHingeReversalDegrees, no head or thigh twisted
  * against the chest by more than kMaxPartTwistDegrees (doc/verification.md). A body read facing
  * backwards breaks it wherever a knee or an elbow is bent, a body read half turned where the halves
  * meet; a mirrored body (left on right) keeps it.
  * \param[in] structure the template's (findFrontBackStructure or frontBackStructureOf)
  * \param[in] rest the template's rest vertices
  * \param[in] posed the posed vertices (template vertex order)
  * \return the angles and the reversed part (NaN angles and no reversed part where the structure
  *         has no valid hinge or part, e.g. a template without toes pointing forward) */
FrontBackCheck
checkFrontBack (const FrontBackStructure& structure, const Eigen::MatrixX3d& rest, const Eigen::MatrixX3d& posed);

/** \brief checkFrontBack of the template's structure, found anew (findFrontBackStructure).
  * \param[in] rest the template at rest (upright, toes forward)
  * \param[in] tips its five tips, LabelledExtremities order
  * \param[in] posed the posed vertices (template vertex order) */
FrontBackCheck
checkFrontBack (const TriangleMesh& rest, const std::array<Eigen::Vector3d, 5>& tips, const Eigen::MatrixX3d& posed);

} // namespace registration
} // namespace autopose

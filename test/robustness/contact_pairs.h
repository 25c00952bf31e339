#pragma once
// Two simulated people in contact (issue 23's "two people" class): side by side with a given gap
// between their surfaces, or one with a hand resting on the other's shoulder. The scene is scanned
// as one mesh (the cameras see both, each occluding the other), posed with autopose's defaults and
// judged against both people's ground truth: which person the template was posed to, and how much
// of it lies on the other one. Shared by test_robustness_contact and autopose_benchmark_contact.

#include <autopose/common/body_components.h>
#include <autopose/common/default_template.h>
#include <autopose/registration/mesh_distance.h>
#include <autopose/registration/posing_pipeline.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/scan_simulation.h>
#include <autopose/surface/template_bundle.h>

#include <pcl/kdtree/kdtree_flann.h>

#include "../common/synthetic_meshes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace autopose {
namespace test {

/** \brief One scene of two people. Lengths in metres (the default template's unit). */
struct ContactCase
{
  std::string name;
  bool hand_on_shoulder = false;    ///< false: side by side, arms down (pose_a, pose_b)
  double gap = 0.0;                 ///< side by side: the least distance between the two surfaces
  std::string pose_a = "rest";      ///< preset of the person on the left (-X); with hand_on_shoulder, the arm is set after it
  std::string pose_b = "rest";      ///< preset of the person on the right (+X)
  ShapeVariation shape_b;           ///< the second person's body
  Eigen::Vector3d arm_direction{1.0, -0.1, 0.0}; ///< hand_on_shoulder: the direction of A's left arm
  std::string cameras = "three";    ///< camera preset (scan_simulation.h)
  double sigma = 0.003;             ///< scan noise (3 mm: a good depth camera)
  std::size_t points = 20000;       ///< scan points (autopose_simulate's default)
  std::uint64_t seed = 1;           ///< the scan's seed
  bool held_out = false;            ///< kept out of every decision (reported apart)
  bool alone = false;               ///< A alone (a control: one person must still be posed)
};

/** Side by side: both people in pose, gap (m) between their surfaces, B of body shape_b. */
inline ContactCase
sideBySideCase (const std::string& name, double gap, const std::string& pose, const ShapeVariation& shape_b = ShapeVariation ())
{
  ContactCase c;
  c.name = name;
  c.gap = gap;
  c.pose_a = c.pose_b = pose;
  c.shape_b = shape_b;
  return c;
}

/** A's left hand on the right shoulder of B (body shape_b), A's left arm along arm_direction. */
inline ContactCase
handOnShoulderCase (const std::string& name, const Eigen::Vector3d& arm_direction, const ShapeVariation& shape_b)
{
  ContactCase c;
  c.name = name;
  c.hand_on_shoulder = true;
  c.arm_direction = arm_direction;
  c.shape_b = shape_b;
  return c;
}

/** A alone in pose: the control, one person scanned as the pairs are. */
inline ContactCase
aloneCase (const std::string& name, const std::string& pose)
{
  ContactCase c;
  c.name = name;
  c.alone = true;
  c.pose_a = pose;
  return c;
}

/** \brief A scene: both people's posed templates (the truth, template vertex order) and the scan. */
struct ContactScene
{
  TriangleMesh a, b;                  ///< person A (left) and B (right), as posed and placed
  pcl::PointCloud<pcl::PointXYZ> scan; ///< three cameras, 20,000 points
  double surface_gap = 0.0;           ///< the least distance between A's and B's surfaces (vertex to mesh)
};

/** The least distance between two meshes' surfaces (either's vertices to the other's triangles). */
inline double
surfaceGap (const TriangleMesh& a, const TriangleMesh& b)
{
  return std::min (registration::pointToMeshDistances (a, b.vertices).minCoeff (),
                   registration::pointToMeshDistances (b, a.vertices).minCoeff ());
}

/** Turns A's left arm (shoulder, elbow, wrist: straight) to point along dir; the rest pose's
  * parents are unrotated, so each bone's global rotation is the minimal one from its rest direction. */
inline void
aimLeftArm (const Skeleton& s, const Eigen::Vector3d& dir, Pose& pose)
{
  Eigen::Quaterniond parent = Eigen::Quaterniond::Identity ();
  for (int j : {left_shoulder, left_elbow, left_wrist}) {
    const Eigen::Quaterniond global = Eigen::Quaterniond::FromTwoVectors (s[jointBoneChild (j)] - s[j], dir.normalized ());
    pose.rotations[static_cast<std::size_t> (j)] = parent.conjugate () * global;
    parent = global;
  }
}

/** Places B (translates its mesh) so that the top of its right shoulder touches the palm of A's
  * left hand: B's shoulder joint under the palm's centre, its highest vertex there at the palm's lowest. */
inline void
placeUnderHand (const Skeleton& a_joints, const TriangleMesh& a, const Skeleton& b_joints, TriangleMesh& b)
{
  const Eigen::Vector3d palm = 0.5 * (a_joints[left_wrist] + a_joints[left_hand_tip]);
  const Eigen::Vector3d shoulder = b_joints[right_shoulder];
  const auto near = [] (const Eigen::Vector3d& v, const Eigen::Vector3d& c) {
    return std::hypot (v.x () - c.x (), v.z () - c.z ()) < 0.04; // within 4 cm across: the palm's, the shoulder's top
  };
  double palm_low = 1e30, shoulder_top = -1e30;
  for (Eigen::Index i = 0; i < a.numVertices (); ++i)
    // 10 cm up or down: the hand's own thickness, not the arm's other parts or the body below.
    if (near (a.vertices.row (i).transpose (), palm) && std::abs (a.vertices (i, 1) - palm.y ()) < 0.1)
      palm_low = std::min (palm_low, a.vertices (i, 1));
  const Eigen::Vector3d shift (palm.x () - shoulder.x (), 0.0, palm.z () - shoulder.z ());
  for (Eigen::Index i = 0; i < b.numVertices (); ++i)
    // Below 25 cm over the joint: the shoulder's top, never the head (it is farther across anyway).
    if (near (b.vertices.row (i).transpose () + shift, palm) && b.vertices (i, 1) < shoulder.y () + 0.25)
      shoulder_top = std::max (shoulder_top, b.vertices (i, 1));
  b.vertices.rowwise () += Eigen::RowVector3d (shift.x (), palm_low - shoulder_top, shift.z ());
}

/** Builds and scans the scene of c. */
inline ContactScene
makeContactScene (const PoseableTemplate& person, const ContactCase& c)
{
  ContactScene scene;
  scene.surface_gap = std::numeric_limits<double>::infinity ();
  Pose pose_a = person.presetPose (c.pose_a);
  if (c.hand_on_shoulder)
    aimLeftArm (person.skeleton (), c.arm_direction, pose_a);
  const Pose pose_b = person.presetPose (c.pose_b);
  scene.a = person.posed (pose_a);
  ScanOptions options;
  options.noise.sigma = c.sigma;
  options.seed = c.seed;
  options.point_count = c.points;
  if (c.alone) {
    scene.scan = *scanToCloud (simulateScan (scene.a, cameraPreset (c.cameras, scene.a), options));
    return scene;
  }
  scene.b = person.posed (pose_b, c.shape_b);
  if (c.hand_on_shoulder)
    placeUnderHand (person.posedSkeleton (pose_a), scene.a, person.posedSkeleton (pose_b, c.shape_b), scene.b);
  else {
    // B to A's left (+X): from the bounding boxes, then corrected by the true surface gap twice.
    scene.b.vertices.col (0).array () += scene.a.vertices.col (0).maxCoeff () - scene.b.vertices.col (0).minCoeff () + c.gap;
    for (int round = 0; round < 3; ++round)
      scene.b.vertices.col (0).array () += c.gap - surfaceGap (scene.a, scene.b);
  }
  scene.surface_gap = surfaceGap (scene.a, scene.b);
  const TriangleMesh both = merge (scene.a, scene.b);
  scene.scan = *scanToCloud (simulateScan (both, cameraPreset (c.cameras, both), options));
  return scene;
}

/** \brief How a posing of a contact scene came out, against both people's truth. */
struct ContactOutcome
{
  bool posed = false, uncertain = false;
  registration::PoseRefusal refusal = registration::PoseRefusal::none;
  std::string message;          ///< the reason, or the warnings
  int scan_pieces = 0;          ///< findSeparateBodies on the scan
  double compactness_ratio = 0.0, unexplained_region = 0.0, supported_fraction = 0.0;
  double median_scan_to_mesh = 0.0;  ///< metres
  /** Share of the scan points farther than 3 cm from the posed template: the other person's part
    * of the scan when only one was posed, about 0 for one person posed (noise is mm). */
  double scan_uncovered = 0.0;
  char person = '-';            ///< the person whose truth the posed template is nearer (mean vertex error)
  double mean_error = 0.0, max_error = 0.0;  ///< vertex error against that person's truth, metres
  /** Share of the posed vertices on the other person: within 3 cm of the other's surface (10 x the
    * scan's 3 mm noise: lying on it) and farther than 10 cm from their own true place (more than a
    * limb's thickness: a limb pulled onto the neighbour, not a fit error). */
  double on_other = 0.0;
  double width = 0.0, true_width = 0.0; ///< the posed template's and its person's X extent, metres

  /** Confident: written without a warning of uncertainty. */
  bool
  confident () const { return posed && !uncertain; }
};

/** Judges a posing of scene against its truth. */
inline ContactOutcome
judgeContact (const ContactScene& scene, const registration::PoseResult& r)
{
  ContactOutcome o;
  o.posed = r.status == registration::PoseStatus::posed;
  o.uncertain = r.uncertain;
  o.refusal = r.refusal;
  o.message = r.reason;
  for (const std::string& w : r.warnings)
    o.message += (o.message.empty () ? "" : "; ") + w;
  o.scan_pieces = findSeparateBodies (scene.scan).num_bodies;
  o.compactness_ratio = r.compactness_ratio;
  o.unexplained_region = r.unexplained_region;
  o.supported_fraction = r.supported_fraction;
  o.median_scan_to_mesh = r.median_scan_to_mesh;
  if (r.posed.numVertices () != scene.a.numVertices ())
    return o;
  if (r.scan_to_mesh.size () > 0)
    o.scan_uncovered = (r.scan_to_mesh.array () > 0.03).cast<double> ().mean ();
  const double err_a = (r.posed.vertices - scene.a.vertices).rowwise ().norm ().mean ();
  const bool alone = scene.b.numVertices () == 0;
  const double err_b = alone ? 1e30 : (r.posed.vertices - scene.b.vertices).rowwise ().norm ().mean ();
  o.person = err_a <= err_b ? 'A' : 'B';
  const TriangleMesh& own = err_a <= err_b ? scene.a : scene.b;
  const TriangleMesh& other = err_a <= err_b ? scene.b : scene.a;
  const Eigen::VectorXd error = (r.posed.vertices - own.vertices).rowwise ().norm ();
  o.mean_error = error.mean ();
  o.max_error = error.maxCoeff ();
  if (!alone) {
    const Eigen::VectorXd to_other = registration::pointToMeshDistances (other, r.posed.vertices);
    o.on_other = ((to_other.array () < 0.03) && (error.array () > 0.10)).cast<double> ().mean ();
  }
  o.width = r.posed.vertices.col (0).maxCoeff () - r.posed.vertices.col (0).minCoeff ();
  o.true_width = own.vertices.col (0).maxCoeff () - own.vertices.col (0).minCoeff ();
  return o;
}

/** The default template's bundle (cached as autopose_pose caches it). */
inline TemplateBundle
defaultBundle ()
{
  const TriangleMesh mesh = loadDefaultTemplate ();
  return loadOrBuildTemplateBundle (mesh, defaultTemplateBundleCachePath (mesh, TemplateBundleOptions ()));
}

} // namespace test
} // namespace autopose

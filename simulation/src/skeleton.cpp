#include <autopose/common/exceptions.h>
#include <autopose/simulation/skeleton.h>

#include <Eigen/Geometry>

#include <limits>
#include <string>

namespace autopose {

namespace {
constexpr int kParents[kNumJoints] = {
    -1, pelvis, spine, chest, neck,                                  // torso, head
    chest, left_clavicle, left_shoulder, left_elbow,                 // left arm
    chest, right_clavicle, right_shoulder, right_elbow,              // right arm
    pelvis, left_hip, left_knee,                                     // left leg
    pelvis, right_hip, right_knee,                                   // right leg
    head, left_wrist, right_wrist, left_ankle, right_ankle};         // end sites

const char* const kNames[kNumJoints] = {
    "pelvis", "spine", "chest", "neck", "head",
    "left_clavicle", "left_shoulder", "left_elbow", "left_wrist",
    "right_clavicle", "right_shoulder", "right_elbow", "right_wrist",
    "left_hip", "left_knee", "left_ankle",
    "right_hip", "right_knee", "right_ankle",
    "head_top", "left_hand_tip", "right_hand_tip", "left_toe", "right_toe"};

} // namespace

double
segmentDistance (const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b)
{
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm ();
  const double t = len2 > 0.0 ? std::min (1.0, std::max (0.0, (p - a).dot (ab) / len2)) : 0.0;
  return (a + t * ab - p).norm ();
}

int
jointParent (int joint)
{
  if (joint < 0 || joint >= kNumJoints)
    throw InputError ("jointParent: joint index " + std::to_string (joint) + " is outside [0, " +
                      std::to_string (kNumJoints) + ")");
  return kParents[joint];
}

int
jointBoneChild (int j)
{
  switch (j) {
  case pelvis: return spine;
  case spine: return chest;
  case chest: return neck;
  case neck: return head;
  case head: return head_top;
  case left_clavicle: return left_shoulder;
  case left_shoulder: return left_elbow;
  case left_elbow: return left_wrist;
  case left_wrist: return left_hand_tip;
  case right_clavicle: return right_shoulder;
  case right_shoulder: return right_elbow;
  case right_elbow: return right_wrist;
  case right_wrist: return right_hand_tip;
  case left_hip: return left_knee;
  case left_knee: return left_ankle;
  case left_ankle: return left_toe;
  case right_hip: return right_knee;
  case right_knee: return right_ankle;
  case right_ankle: return right_toe;
  default: return -1;
  }
}

const char*
jointName (int joint)
{
  if (joint < 0 || joint >= kNumJoints)
    throw InputError ("jointName: joint index " + std::to_string (joint) + " is outside [0, " +
                      std::to_string (kNumJoints) + ")");
  return kNames[joint];
}

Skeleton
defaultTemplateSkeleton ()
{
  // Measured once on the welded MakeHuman base mesh (metres, Y up, facing +Z, the person's left
  // at +X): each joint is the centroid of the mesh's cross-section through the joint (the
  // narrowest section for the wrist and the neck, the bend of the limb's centre line for elbow
  // and knee); hip joints sit 9 cm above the crotch, as in the pelvis anatomy; end sites are the
  // extreme points of the head, hands and toes. doc/simulation.md gives the procedure.
  Skeleton s;
  s[pelvis] = {0.0, 0.93, 0.015};
  s[spine] = {0.0, 1.06, 0.025};
  s[chest] = {0.0, 1.22, 0.03};
  s[neck] = {0.0, 1.41, 0.015};
  s[head] = {0.0, 1.475, 0.03};
  s[head_top] = {0.0, 1.66, 0.05};
  s[left_clavicle] = {0.03, 1.37, 0.03};
  s[left_shoulder] = {0.175, 1.315, 0.01};
  s[left_elbow] = {0.355, 1.11, 0.04};
  s[left_wrist] = {0.45, 1.017, 0.18};
  s[left_hand_tip] = {0.50, 0.91, 0.31};
  s[left_hip] = {0.09, 0.87, 0.02};
  s[left_knee] = {0.14, 0.47, 0.03};
  s[left_ankle] = {0.185, 0.075, 0.01};
  s[left_toe] = {0.19, 0.02, 0.20};
  // The mesh is mirror-symmetric in X: the right side is the left side mirrored.
  const int left[] = {left_clavicle, left_shoulder, left_elbow, left_wrist, left_hand_tip,
                      left_hip, left_knee, left_ankle, left_toe};
  const int right[] = {right_clavicle, right_shoulder, right_elbow, right_wrist, right_hand_tip,
                       right_hip, right_knee, right_ankle, right_toe};
  for (int k = 0; k < 9; ++k)
    s[right[k]] = s[left[k]].cwiseProduct (Eigen::Vector3d (-1.0, 1.0, 1.0));
  return s;
}

TemplateExtremities
findExtremities (const TriangleMesh& mesh, const Skeleton& skeleton)
{
  if (mesh.empty ())
    throw InputError ("findExtremities: the mesh is empty");
  // Nearest bone of every vertex (bones: joint -> each child).
  const Eigen::Index nv = mesh.numVertices ();
  std::vector<int> nearest (static_cast<std::size_t> (nv), -1);
  for (Eigen::Index i = 0; i < nv; ++i) {
    const Eigen::Vector3d p = mesh.vertices.row (i).transpose ();
    double best = std::numeric_limits<double>::infinity ();
    for (int c = 1; c < kNumJoints; ++c) {
      const double d = segmentDistance (p, skeleton[kParents[c]], skeleton[c]);
      if (d < best) {
        best = d;
        nearest[static_cast<std::size_t> (i)] = c;  // bone named by its child joint
      }
    }
  }
  auto extreme = [&] (int end_site) {
    const int parent = kParents[end_site];
    const Eigen::Vector3d dir = (skeleton[end_site] - skeleton[parent]).normalized ();
    int best_vertex = -1;
    double best = -std::numeric_limits<double>::infinity ();
    for (Eigen::Index i = 0; i < nv; ++i) {
      if (nearest[static_cast<std::size_t> (i)] != end_site)
        continue;
      const double t = (mesh.vertices.row (i).transpose () - skeleton[parent]).dot (dir);
      if (t > best) {
        best = t;
        best_vertex = static_cast<int> (i);
      }
    }
    if (best_vertex < 0)
      throw InputError (std::string ("findExtremities: no vertex is nearest to the bone ending at ") +
                        kNames[end_site] + "; the skeleton does not fit the mesh");
    return best_vertex;
  };
  TemplateExtremities e;
  e.head_top = extreme (head_top);
  e.left_hand = extreme (left_hand_tip);
  e.right_hand = extreme (right_hand_tip);
  e.left_foot = extreme (left_toe);
  e.right_foot = extreme (right_toe);
  return e;
}

} // namespace autopose

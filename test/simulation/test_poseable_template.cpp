// Tests of the poseable default template (issue 3): skeleton, weights, skinning, presets, shapes.
#include <gtest/gtest.h>

#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_validation.h>
#include <autopose/simulation/poseable_template.h>

#include <cstdio>
#include <memory>

namespace {

using autopose::PoseableTemplate;
using autopose::TriangleMesh;

// Built once: the bone-heat solve takes about a second.
const PoseableTemplate&
poseable ()
{
  static const std::unique_ptr<PoseableTemplate> t (new PoseableTemplate (PoseableTemplate::fromDefaultTemplate ()));
  return *t;
}

Eigen::Vector3d
faceNormal (const Eigen::MatrixX3d& v, const Eigen::MatrixX3i& f, Eigen::Index i, double* area = nullptr)
{
  const Eigen::Vector3d a = v.row (f (i, 0)), b = v.row (f (i, 1)), c = v.row (f (i, 2));
  const Eigen::Vector3d n = (b - a).cross (c - a);
  if (area)
    *area = 0.5 * n.norm ();
  return n.normalized ();
}

// Shape quality 4 sqrt(3) A / (sum of squared edges): 1 for equilateral, 0 for degenerate.
double
quality (const Eigen::MatrixX3d& v, const Eigen::MatrixX3i& f, Eigen::Index i)
{
  const Eigen::Vector3d a = v.row (f (i, 0)), b = v.row (f (i, 1)), c = v.row (f (i, 2));
  const double area = 0.5 * (b - a).cross (c - a).norm ();
  const double l2 = (b - a).squaredNorm () + (c - b).squaredNorm () + (a - c).squaredNorm ();
  return l2 > 0.0 ? 4.0 * std::sqrt (3.0) * area / l2 : 0.0;
}

// Rotation that the dual-quaternion skinning applies at each vertex (normalised blend of the
// joints' rotation quaternions), used to predict where each face normal must point.
std::vector<Eigen::Quaterniond>
vertexRotations (const PoseableTemplate& t, const autopose::Pose& pose)
{
  const auto g = t.jointTransforms (pose);
  std::vector<Eigen::Quaterniond> q (static_cast<std::size_t> (t.weights ().rows ()));
  for (Eigen::Index v = 0; v < t.weights ().rows (); ++v) {
    Eigen::Index dom;
    t.weights ().row (v).maxCoeff (&dom);
    const Eigen::Quaterniond pivot (g[static_cast<std::size_t> (dom)].linear ());
    Eigen::Vector4d sum = Eigen::Vector4d::Zero ();
    for (int j = 0; j < autopose::kNumSkinnedJoints; ++j) {
      const Eigen::Quaterniond r (g[static_cast<std::size_t> (j)].linear ());
      sum += t.weights () (v, j) * (r.coeffs ().dot (pivot.coeffs ()) < 0 ? -1.0 : 1.0) * r.coeffs ();
    }
    q[static_cast<std::size_t> (v)].coeffs () = sum.normalized ();
  }
  return q;
}

struct PoseCheck
{
  int inverted = 0;
  double worst_quality = 1.0;       // smallest triangle quality of the posed mesh
  double worst_quality_ratio = 1.0; // smallest posed / rest quality
  bool valid = false;
};

PoseCheck
checkPosed (const PoseableTemplate& t, const autopose::Pose& pose, const TriangleMesh& m)
{
  PoseCheck c;
  const TriangleMesh& rest = t.restMesh ();
  const auto rot = vertexRotations (t, pose);
  for (Eigen::Index f = 0; f < m.numFaces (); ++f) {
    Eigen::Vector4d s = Eigen::Vector4d::Zero ();
    for (int k = 0; k < 3; ++k) {
      const Eigen::Quaterniond& q = rot[static_cast<std::size_t> (m.faces (f, k))];
      s += (q.coeffs ().dot (rot[static_cast<std::size_t> (m.faces (f, 0))].coeffs ()) < 0 ? -1.0 : 1.0) * q.coeffs ();
    }
    Eigen::Quaterniond qf;
    qf.coeffs () = s.normalized ();
    const Eigen::Vector3d expected = qf * faceNormal (rest.vertices, rest.faces, f);
    if (faceNormal (m.vertices, m.faces, f).dot (expected) <= 0.0) {
      ++c.inverted;
      const Eigen::Vector3d p = rest.vertices.row (m.faces (f, 0));
      std::printf ("  inverted face %lld near rest (%.3f %.3f %.3f)\n", static_cast<long long> (f), p.x (), p.y (), p.z ());
    }
    const double q = quality (m.vertices, m.faces, f);
    c.worst_quality = std::min (c.worst_quality, q);
    c.worst_quality_ratio = std::min (c.worst_quality_ratio, q / quality (rest.vertices, rest.faces, f));
  }
  c.valid = autopose::validateMesh (m).isValidTemplate ();
  return c;
}

TEST (PoseableTemplate, SkeletonFitsTheDefaultTemplate)
{
  const auto& t = poseable ();
  ASSERT_EQ (t.restMesh ().numVertices (), 13380);
  const auto& s = t.skeleton ();
  // Facing +Z: toes are in front of the ankles, the nose tip (front-most head vertex) in front
  // of the neck; the person's left is +X.
  EXPECT_GT (s[autopose::left_toe].z (), s[autopose::left_ankle].z () + 0.1);
  const auto& v = t.restMesh ().vertices;
  double nose_z = -1e9;
  for (Eigen::Index i = 0; i < v.rows (); ++i)
    if (v (i, 1) > 1.5 && v (i, 1) < 1.56 && std::abs (v (i, 0)) < 0.01)
      nose_z = std::max (nose_z, v (i, 2));
  EXPECT_GT (nose_z, s[autopose::neck].z () + 0.08);
  // Extremities: head top is the highest vertex; the left hand and foot are at +X.
  const auto e = t.extremities ();
  EXPECT_DOUBLE_EQ (v (e.head_top, 1), v.col (1).maxCoeff ());
  EXPECT_GT (v (e.left_hand, 0), 0.4);
  EXPECT_LT (v (e.right_hand, 0), -0.4);
  EXPECT_GT (v (e.left_foot, 0), 0.1);
  EXPECT_LT (v (e.right_foot, 0), -0.1);
  EXPECT_GT (v (e.left_foot, 2), 0.15);  // toe tip, not heel
  EXPECT_LT (v (e.left_foot, 1), 0.05);
  // The hand tips are the vertices farthest from the wrists.
  const auto dom = t.dominantJoint ();
  for (int i = 0; i < v.rows (); ++i)
    if (dom[static_cast<std::size_t> (i)] == autopose::left_wrist) {
      EXPECT_LE ((v.row (i).transpose () - s[autopose::left_wrist]).dot (s[autopose::left_hand_tip] - s[autopose::left_wrist]),
               (v.row (e.left_hand).transpose () - s[autopose::left_wrist]).dot (s[autopose::left_hand_tip] - s[autopose::left_wrist]) + 1e-12)
        << i;
    }
}

TEST (PoseableTemplate, WeightsAreNonNegativeAndSumToOne)
{
  const auto& w = poseable ().weights ();
  ASSERT_EQ (w.cols (), autopose::kNumSkinnedJoints);
  EXPECT_GE (w.minCoeff (), 0.0);
  for (Eigen::Index v = 0; v < w.rows (); ++v)
    ASSERT_NEAR (w.row (v).sum (), 1.0, 1e-12) << "vertex " << v;
  // Every joint moves some part of the body.
  std::vector<int> count (autopose::kNumSkinnedJoints, 0);
  for (int j : poseable ().dominantJoint ())
    ++count[static_cast<std::size_t> (j)];
  for (int j = 0; j < autopose::kNumSkinnedJoints; ++j)
    EXPECT_GT (count[static_cast<std::size_t> (j)], 50) << autopose::jointName (j);
  // Hands are moved by the hand (wrist) joints, not by a thigh they hang beside.
  const auto dom = poseable ().dominantJoint ();
  const auto e = poseable ().extremities ();
  EXPECT_EQ (dom[static_cast<std::size_t> (e.left_hand)], autopose::left_wrist);
  EXPECT_EQ (dom[static_cast<std::size_t> (e.right_foot)], autopose::right_ankle);
}

TEST (PoseableTemplate, IdentityPoseReproducesTheTemplate)
{
  const auto& t = poseable ();
  const TriangleMesh m = t.posed (autopose::Pose ());
  EXPECT_TRUE (m.vertices == t.restMesh ().vertices);  // bit-exact (dual quaternions of identity)
  EXPECT_TRUE (m.faces == t.restMesh ().faces);
  const TriangleMesh lbs = t.posed (autopose::Pose (), autopose::ShapeVariation (), autopose::SkinningMethod::linear);
  // Linear blending multiplies by the weight sum, 1 up to round-off.
  EXPECT_LT ((lbs.vertices - t.restMesh ().vertices).cwiseAbs ().maxCoeff (), 1e-12);
  EXPECT_TRUE (t.posed (t.presetPose ("rest")).vertices == t.restMesh ().vertices);
}

TEST (PoseableTemplate, PresetsStayWatertightWithoutInversions)
{
  const auto& t = poseable ();
  for (const auto& name : PoseableTemplate::presetNames ()) {
    const autopose::Pose pose = t.presetPose (name);
    const TriangleMesh m = t.posed (pose);
    ASSERT_TRUE (m.faces == t.restMesh ().faces);
    const PoseCheck c = checkPosed (t, pose, m);
    std::printf ("preset %-13s inverted %d  worst quality %.3f  worst quality ratio %.3f\n", name.c_str (),
                 c.inverted, c.worst_quality, c.worst_quality_ratio);
    EXPECT_TRUE (c.valid) << name;
    EXPECT_EQ (c.inverted, 0) << name;
    // A triangle squashed 100-fold relative to its rest shape is a skinning failure.
    EXPECT_GT (c.worst_quality_ratio, 0.01) << name;
    // Feet on the floor.
    EXPECT_NEAR (m.vertices.col (1).minCoeff (), t.restMesh ().vertices.col (1).minCoeff (), 1e-9) << name;
  }
  EXPECT_THROW (t.presetPose ("moonwalk"), autopose::InputError);
}

TEST (PoseableTemplate, PresetsReachTheirTargets)
{
  const auto& t = poseable ();
  using namespace autopose;
  const Skeleton rest = t.skeleton ();
  const Skeleton tp = t.posedSkeleton (t.presetPose ("t_pose"));
  EXPECT_NEAR (tp[left_wrist].y (), tp[left_shoulder].y (), 0.01);      // arms horizontal
  EXPECT_GT (tp[left_hand_tip].x (), rest[left_hand_tip].x () + 0.2);
  const Skeleton up = t.posedSkeleton (t.presetPose ("arms_raised"));
  EXPECT_GT (up[left_hand_tip].y (), up[head_top].y () + 0.15);          // hands above the head
  EXPECT_GT (up[right_hand_tip].y (), up[head_top].y () + 0.15);
  const Skeleton kr = t.posedSkeleton (t.presetPose ("knee_raised"));
  EXPECT_GT (kr[left_knee].y (), kr[left_hip].y () - 0.15);              // thigh near horizontal
  const Skeleton cr = t.posedSkeleton (t.presetPose ("crouch"));
  EXPECT_LT (cr[pelvis].y (), rest[pelvis].y () - 0.2);
  const Skeleton wk = t.posedSkeleton (t.presetPose ("walking"));
  EXPECT_GT (wk[left_ankle].z () - wk[right_ankle].z (), 0.3);          // stride
}

// Distance from p to triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5).
double
pointTriangleDistance (const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c)
{
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot (ap), d2 = ac.dot (ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm ();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot (bp), d4 = ac.dot (bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm ();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (a + ab * (d1 / (d1 - d3)) - p).norm ();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot (cp), d6 = ac.dot (cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm ();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (a + ac * (d2 / (d2 - d6)) - p).norm ();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))) - p).norm ();
  const double denom = 1.0 / (va + vb + vc);
  return (a + ab * (vb * denom) + ac * (vc * denom) - p).norm ();
}

// Smallest distance between the vertices of part A and the triangles of part B, both ways.
double
partDistance (const TriangleMesh& m, const std::vector<int>& dom, const std::vector<int>& a, const std::vector<int>& b)
{
  auto in = [&] (int v, const std::vector<int>& set) { return std::find (set.begin (), set.end (), dom[static_cast<std::size_t> (v)]) != set.end (); };
  double best = 1e9;
  for (int pass = 0; pass < 2; ++pass) {
    const auto& pv = pass == 0 ? a : b;
    const auto& pf = pass == 0 ? b : a;
    std::vector<Eigen::Index> faces;
    for (Eigen::Index f = 0; f < m.numFaces (); ++f)
      if (in (m.faces (f, 0), pf) && in (m.faces (f, 1), pf) && in (m.faces (f, 2), pf))
        faces.push_back (f);
    for (Eigen::Index v = 0; v < m.numVertices (); ++v) {
      if (!in (static_cast<int> (v), pv))
        continue;
      const Eigen::Vector3d p = m.vertices.row (v);
      for (Eigen::Index f : faces)
        best = std::min (best, pointTriangleDistance (p, m.vertices.row (m.faces (f, 0)), m.vertices.row (m.faces (f, 1)),
                                                      m.vertices.row (m.faces (f, 2))));
    }
  }
  return best;
}

TEST (PoseableTemplate, CrossedArmsDoNotTouch)
{
  using namespace autopose;
  const auto& t = poseable ();
  const TriangleMesh m = t.posed (t.presetPose ("arms_crossed"));
  const auto dom = t.dominantJoint ();
  const std::vector<int> left = {left_elbow, left_wrist}, right = {right_elbow, right_wrist};
  const std::vector<int> torso = {pelvis, spine, chest, left_hip, right_hip};
  const double lr = partDistance (m, dom, left, right);
  const double lt = partDistance (m, dom, left, torso);
  const double rt = partDistance (m, dom, right, torso);
  std::printf ("arms_crossed clearance: left-right forearm %.1f mm, left-torso %.1f mm, right-torso %.1f mm\n",
               lr * 1e3, lt * 1e3, rt * 1e3);
  // "Without touching": a positive gap; 5 mm keeps the parts apart even in a 2 mm-noise scan.
  EXPECT_GT (lr, 0.005);
  EXPECT_GT (lt, 0.005);
  EXPECT_GT (rt, 0.005);
}

TEST (PoseableTemplate, RandomPosesAreSeededAndValid)
{
  const auto& t = poseable ();
  const autopose::Pose a = t.randomPose (11, 0.7), b = t.randomPose (11, 0.7), c = t.randomPose (12, 0.7);
  for (int j = 0; j < autopose::kNumJoints; ++j)
    EXPECT_EQ (a.rotations[static_cast<std::size_t> (j)].coeffs (), b.rotations[static_cast<std::size_t> (j)].coeffs ());
  EXPECT_FALSE (t.posed (a).vertices == t.posed (c).vertices);
  for (std::uint64_t seed = 0; seed < 6; ++seed) {
    const autopose::Pose pose = t.randomPose (seed, 0.7);
    const TriangleMesh m = t.posed (pose);
    const PoseCheck chk = checkPosed (t, pose, m);
    std::printf ("random %llu inverted %d  worst quality %.3f  worst ratio %.3f\n",
                 static_cast<unsigned long long> (seed), chk.inverted, chk.worst_quality, chk.worst_quality_ratio);
    EXPECT_TRUE (chk.valid);
    EXPECT_EQ (chk.inverted, 0) << "seed " << seed;
  }
  EXPECT_THROW (t.randomPose (1, 1.5), autopose::InputError);
}

TEST (PoseableTemplate, ShapeVariationMakesAnotherPerson)
{
  const auto& t = poseable ();
  EXPECT_TRUE (t.shaped (autopose::ShapeVariation ()).vertices == t.restMesh ().vertices);
  const autopose::ShapeVariation other = autopose::ShapeVariation::anotherPerson ();
  const TriangleMesh m = t.shaped (other);
  const double h0 = t.restMesh ().vertices.col (1).maxCoeff () - t.restMesh ().vertices.col (1).minCoeff ();
  const double h1 = m.vertices.col (1).maxCoeff () - m.vertices.col (1).minCoeff ();
  // 6 % overall, legs (about half the height) up to 8 % longer on top of that.
  EXPECT_GT (h1 / h0, 1.06);
  EXPECT_LT (h1 / h0, 1.06 * 1.08);
  EXPECT_NEAR (m.vertices.col (1).minCoeff (), t.restMesh ().vertices.col (1).minCoeff (), 1e-12);  // on the floor
  for (const auto& name : {"walking", "crouch"}) {
    const autopose::Pose pose = t.presetPose (name);
    const TriangleMesh p = t.posed (pose, other);
    EXPECT_TRUE (autopose::validateMesh (p).isValidTemplate ()) << name;
  }
  const autopose::ShapeVariation r1 = autopose::ShapeVariation::random (3), r2 = autopose::ShapeVariation::random (3);
  EXPECT_EQ (r1.length_scale, r2.length_scale);
  EXPECT_EQ (r1.height_scale, r2.height_scale);
  autopose::ShapeVariation bad;
  bad.height_scale = -1.0;
  EXPECT_THROW (t.shaped (bad), autopose::InputError);
}

} // namespace

#include <autopose/simulation/scan_simulation.h>

namespace {

// Self-occlusion on the body: with the arms crossed in front of the chest, the front camera must
// not see the chest behind the forearms. Checked independently of the renderer's pixel-box code:
// brute-force ray casting from the camera to each scan point against every triangle.
TEST (PoseableTemplate, ForearmsHideTheChestFromTheFrontCamera)
{
  using namespace autopose;
  const auto& t = poseable ();
  const TriangleMesh m = t.posed (t.presetPose ("arms_crossed"));
  const auto cams = cameraPreset ("front", m);
  ScanOptions opt;
  opt.point_count = 400;
  const SimulatedScan scan = simulateScan (m, cams, opt);
  const Eigen::Vector3d o = cams[0].centre ();
  for (std::size_t i = 0; i < scan.size (); ++i) {
    const Eigen::Vector3d p = scan.clean_points.row (static_cast<Eigen::Index> (i));
    const Eigen::Vector3d d = p - o;  // the point is at ray parameter 1
    for (Eigen::Index f = 0; f < m.numFaces (); ++f) {
      if (f == scan.locations[i].face)
        continue;
      const Eigen::Vector3d a = m.vertices.row (m.faces (f, 0)), b = m.vertices.row (m.faces (f, 1)),
                            c = m.vertices.row (m.faces (f, 2));
      const Eigen::Vector3d e1 = b - a, e2 = c - a, q = d.cross (e2);
      const double det = e1.dot (q);
      if (std::abs (det) < 1e-300)
        continue;
      const Eigen::Vector3d s = o - a;
      const double u = s.dot (q) / det;
      const Eigen::Vector3d r = s.cross (e1);
      const double v = d.dot (r) / det;
      const double tt = e2.dot (r) / det;
      // A hit clearly in front of the point (1e-9 of the ray length: shared edges and vertices of
      // the point's own neighbourhood hit at tt = 1 up to round-off).
      ASSERT_FALSE (u > 1e-9 && v > 1e-9 && u + v < 1.0 - 1e-9 && tt > 1e-6 && tt < 1.0 - 1e-9)
          << "scan point " << i << " (face " << scan.locations[i].face << ") is hidden by face " << f;
    }
  }
  // And the chest behind the forearms is indeed hidden: fewer chest points than in the rest pose.
  auto chest_points = [&] (const TriangleMesh& mesh) {
    ScanOptions all;
    all.point_count = 0;
    const SimulatedScan s = simulateScan (mesh, cameraPreset ("front", mesh), all);
    const auto dom = t.dominantJoint ();
    std::size_t n = 0;
    for (const auto& l : s.locations)
      n += dom[static_cast<std::size_t> (mesh.faces (l.face, 0))] == chest ? 1 : 0;
    return n;
  };
  const std::size_t crossed = chest_points (m), rest = chest_points (t.restMesh ());
  std::printf ("front-camera chest points: rest %zu, arms crossed %zu\n", rest, crossed);
  EXPECT_LT (crossed, rest);
}

} // namespace

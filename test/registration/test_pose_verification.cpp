// Tests of the pose verification (pose_verification.h, doc/verification.md): per-vertex support
// on simulated scans whose visibility is known, the evidence fields on a right and a wrongly
// moved pose, the confidence, and bad input.
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/triangle_mesh.h>
#include <autopose/registration/pose_verification.h>
#include <autopose/simulation/depth_camera.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/scan_simulation.h>

#include <gtest/gtest.h>

#include <pcl/PolygonMesh.h>
#include <pcl/io/ply_io.h>

#include <cstdio>
#include <cstring>

#include <cmath>
#include <limits>

using namespace autopose;
using registration::PoseVerification;
using registration::verifyPose;

namespace {

const PoseableTemplate&
poseable ()
{
  static const PoseableTemplate p = PoseableTemplate::fromDefaultTemplate ();
  return p;
}

/** The walking preset of the default template and a clean scan of it by the given cameras. */
struct Scene
{
  TriangleMesh person;
  SimulatedScan scan;
};

Scene
scene (const std::string& cameras)
{
  Scene s;
  s.person = poseable ().posed (poseable ().presetPose ("walking"));
  ScanOptions options;
  options.seed = 3;
  s.scan = simulateScan (s.person, cameraPreset (cameras, s.person), options);
  return s;
}

/** Share of the mesh's area around the flagged vertices (a third of each incident triangle each). */
double
areaShare (const TriangleMesh& mesh, const std::vector<bool>& flagged)
{
  double part = 0.0, total = 0.0;
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f)
  {
    const Eigen::Vector3d a = mesh.vertices.row (mesh.faces (f, 0)).transpose ();
    const double third = ((mesh.vertices.row (mesh.faces (f, 1)).transpose () - a)
                              .cross (mesh.vertices.row (mesh.faces (f, 2)).transpose () - a))
                             .norm () / 6.0;
    for (int j = 0; j < 3; ++j)
    {
      total += third;
      part += flagged[static_cast<std::size_t> (mesh.faces (f, j))] ? third : 0.0;
    }
  }
  return part / total;
}

} // namespace

TEST (PoseVerification, TheTruePoseOnACompleteScanIsSupportedEverywhere)
{
  const Scene s = scene ("complete");
  const PoseVerification v = verifyPose (s.person, s.scan.points, 1.0);
  // 20,000 area-uniform samples of a 1.7 m body are ~10 mm apart; the support distance is 20 mm.
  EXPECT_GT (v.supported_fraction, 0.99);
  EXPECT_GT (v.scan_covered, 0.999);
  EXPECT_LT (v.near_miss_fraction, 0.01);
  EXPECT_LT (v.scan_to_mesh, 1e-4);  // the samples lie on the surface (float rounding)
  // Normals of 12 neighbours on a smooth surface: within ~10 degrees (cos > 0.98) almost everywhere.
  EXPECT_GT (v.normal_agreement, 0.95);
  ASSERT_EQ (v.vertex_supported.size (), static_cast<std::size_t> (s.person.numVertices ()));
  EXPECT_EQ (v.vertex_scan_distance.size (), s.person.numVertices ());
}

TEST (PoseVerification, AFrontViewLeavesTheBackUnsupported)
{
  const Scene s = scene ("front");
  const PoseVerification v = verifyPose (s.person, s.scan.points, 1.0);
  // The front camera looks along -Z at the person (front = +Z): torso vertices whose normal faces
  // the camera are seen, those facing away are not (thin parts, a hand or a foot, are thinner
  // than the support distance: their backs count as supported).
  const std::vector<int> part = poseable ().dominantJoint ();
  Eigen::MatrixX3d normals;
  areaWeightedVertexNormals (s.person, normals);
  const Eigen::Vector3d to_camera = cameraPreset ("front", s.person).front ().camera_to_world.translation () - s.person.vertices.colwise ().mean ().transpose ();
  int facing = 0, facing_supported = 0, away = 0, away_supported = 0;
  for (Eigen::Index i = 0; i < s.person.numVertices (); ++i)
  {
    const int j = part[static_cast<std::size_t> (i)];
    if (j != pelvis && j != spine && j != chest)
      continue;
    const double c = normals.row (i).normalized ().dot (to_camera.normalized ());
    if (c > 0.7)
    {
      ++facing;
      facing_supported += v.vertex_supported[static_cast<std::size_t> (i)];
    }
    else if (c < -0.7)
    {
      ++away;
      away_supported += v.vertex_supported[static_cast<std::size_t> (i)];
    }
  }
  ASSERT_GT (facing, 300);
  ASSERT_GT (away, 300);
  EXPECT_GT (facing_supported, 0.9 * facing);  // seen, except a few occluded by the arms
  EXPECT_LT (away_supported, 0.1 * away);      // the back: only silhouette rims within 20 mm of a seen point
  EXPECT_LT (v.supported_fraction, 0.65);  // about half the surface faces the camera
  EXPECT_GT (v.scan_covered, 0.999);  // every scan point still lies on the true surface
}

TEST (PoseVerification, AWronglyPlacedArmLowersSupportAndCoverage)
{
  const Scene s = scene ("complete");
  // The right arm (dominant joints from the right shoulder down) moved 60 mm forward: the scan's
  // arm points have no surface near them, the moved arm hovers beside them.
  TriangleMesh wrong = s.person;
  const std::vector<int> part = poseable ().dominantJoint ();
  int moved = 0;
  std::vector<bool> flagged (static_cast<std::size_t> (wrong.numVertices ()), false);
  for (Eigen::Index i = 0; i < wrong.numVertices (); ++i)
  {
    const int j = part[static_cast<std::size_t> (i)];
    if (j == right_shoulder || j == right_elbow || j == right_wrist)
    {
      wrong.vertices (i, 2) += 0.06;
      ++moved;
      flagged[static_cast<std::size_t> (i)] = true;
    }
  }
  ASSERT_GT (moved, 300);
  // 60 mm is three support distances: the moved arm's surface is unsupported and near-miss,
  // except where it still passes near the torso's or its own old points.
  const double share = areaShare (wrong, flagged);
  ASSERT_GT (share, 0.03);
  const PoseVerification right = verifyPose (s.person, s.scan.points, 1.0);
  const PoseVerification v = verifyPose (wrong, s.scan.points, 1.0);
  EXPECT_LT (v.supported_fraction, right.supported_fraction - 0.5 * share);
  EXPECT_LT (v.scan_covered, right.scan_covered - 0.3 * share);  // area-uniform samples: the arm's share of the points, less those within 20 mm of the torso it hangs beside
  EXPECT_GT (v.near_miss_fraction, right.near_miss_fraction + 0.5 * share);
  EXPECT_GT (v.scan_to_mesh, right.scan_to_mesh + 0.001);
}

TEST (PoseVerification, ConfidenceFromTheCompetitorsScore)
{
  EXPECT_DOUBLE_EQ (registration::hypothesisConfidence (1.0, 4.0), 0.75);
  EXPECT_DOUBLE_EQ (registration::hypothesisConfidence (1.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ (registration::hypothesisConfidence (2.0, 1.0), 0.0);  // a kept worse than its competitor
  EXPECT_DOUBLE_EQ (registration::hypothesisConfidence (1.0, 0.0), 1.0);  // nothing competed
  EXPECT_DOUBLE_EQ (registration::hypothesisConfidence (1.0, std::numeric_limits<double>::infinity ()), 1.0);
  EXPECT_DOUBLE_EQ (registration::hypothesisConfidence (std::numeric_limits<double>::quiet_NaN (), 1.0), 0.0);
}

TEST (PoseVerification, RefusesEmptyOrNonFiniteInput)
{
  const Scene s = scene ("complete");
  EXPECT_THROW (verifyPose (TriangleMesh (), s.scan.points, 1.0), InputError);
  EXPECT_THROW (verifyPose (s.person, Eigen::MatrixX3d (5, 3).setZero (), 1.0), InputError);
  Eigen::MatrixX3d bad = s.scan.points;
  bad (7, 1) = std::numeric_limits<double>::quiet_NaN ();
  EXPECT_THROW (verifyPose (s.person, bad, 1.0), InputError);
}

TEST (PoseVerification, SupportIsWrittenAsPLYVertexPropertiesThatPCLAndLoadMeshRead)
{
  const Scene s = scene ("front");
  const PoseVerification v = verifyPose (s.person, s.scan.points, 1.0);
  Eigen::VectorXd flags (s.person.numVertices ());
  for (Eigen::Index i = 0; i < flags.size (); ++i)
    flags[i] = v.vertex_supported[static_cast<std::size_t> (i)];
  const std::string path = std::string (AUTOPOSE_BINARY_DIR) + "/test_pose_verification_support.ply";
  saveMeshPLYWithVertexProperties (path, s.person,
                                   {{"supported", flags, true}, {"scan_distance", v.vertex_scan_distance, false}});
  // PCL's reader (pcl_viewer's) keeps every vertex property as a cloud field.
  pcl::PolygonMesh read;
  ASSERT_EQ (pcl::io::loadPLYFile (path, read), 0);
  ASSERT_EQ (read.polygons.size (), static_cast<std::size_t> (s.person.numFaces ()));
  ASSERT_EQ (read.cloud.width * read.cloud.height, static_cast<std::uint32_t> (s.person.numVertices ()));
  const pcl::PCLPointField* supported = nullptr;
  const pcl::PCLPointField* distance = nullptr;
  for (const auto& f : read.cloud.fields)
  {
    if (f.name == "supported")
      supported = &f;
    if (f.name == "scan_distance")
      distance = &f;
  }
  ASSERT_TRUE (supported && distance);
  EXPECT_EQ (supported->datatype, pcl::PCLPointField::UINT8);
  int mismatches = 0;
  for (Eigen::Index i = 0; i < s.person.numVertices (); ++i)
  {
    const std::uint8_t* point = &read.cloud.data[static_cast<std::size_t> (i) * read.cloud.point_step];
    float d = 0.0f;
    std::memcpy (&d, point + distance->offset, sizeof (d));
    mismatches += point[supported->offset] != v.vertex_supported[static_cast<std::size_t> (i)] ||
                  std::abs (d - static_cast<float> (v.vertex_scan_distance[i])) > 1e-6f;
  }
  EXPECT_EQ (mismatches, 0);
  // Our own loader (a posed result used as a template or as -truth) reads the same mesh.
  const TriangleMesh back = loadMesh (path);
  EXPECT_EQ (back.numFaces (), s.person.numFaces ());
  EXPECT_LT ((back.vertices.colwise ().mean () - s.person.vertices.colwise ().mean ()).norm (), 1e-6);
  EXPECT_THROW (saveMeshPLYWithVertexProperties (path, s.person, {{"supported", Eigen::VectorXd (3), true}}), InputError);
  EXPECT_THROW (saveMeshPLYWithVertexProperties (path, s.person, {{"bad name", flags, true}}), InputError);
  std::remove (path.c_str ());
}

// Tests of the pose verification (pose_verification.h, doc/verification.md): per-vertex support
// on simulated scans whose visibility is known, the evidence fields on a right and a wrongly
// moved pose, the confidence, and bad input.
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/triangle_mesh.h>
#include <autopose/registration/pose_verification.h>
#include <autopose/registration/posing_pipeline.h>
#include <autopose/common/default_template.h>
#include <autopose/surface/template_bundle.h>
#include <autopose/simulation/depth_camera.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/scan_simulation.h>

#include <gtest/gtest.h>

#include "simulated_preset_scan.h"

#include <pcl/PolygonMesh.h>
#include <pcl/io/ply_io.h>

#include <cstdio>
#include <cstring>

#include <cmath>
#include <limits>
#include <memory>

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

TEST (PoseVerification, AnArmOffItsDataLeavesAnUnexplainedRegionThatNoiseDoesNot)
{
  const Scene s = scene ("complete");
  // The true pose on the clean scan: every scan point lies on the surface, no region is unexplained.
  const PoseVerification right = verifyPose (s.person, s.scan.points, 1.0);
  EXPECT_LT (right.unexplained_region_fraction, 1e-4);
  // The true pose on the same body scanned with sigma 8 mm noise: |N(0, 8 mm)| > 20 mm for ~1.2 % of
  // the points, each alone among its neighbours, so the raw uncovered share rises but no region does.
  ScanOptions noisy;
  noisy.seed = 3;
  noisy.noise.sigma = 0.008;
  const SimulatedScan scan8 = simulateScan (s.person, cameraPreset ("complete", s.person), noisy);
  const PoseVerification right8 = verifyPose (s.person, scan8.points, 1.0);
  EXPECT_GT (1.0 - right8.scan_covered, 0.005);
  EXPECT_LT (right8.unexplained_region_fraction, 0.1 * registration::kMaxUnexplainedRegion);
  // The right arm 60 mm forward (three support distances): its scan points, several percent of
  // the scan, form a region no posed part explains, above a hand's share.
  TriangleMesh wrong = s.person;
  const std::vector<int> part = poseable ().dominantJoint ();
  for (Eigen::Index i = 0; i < wrong.numVertices (); ++i)
  {
    const int j = part[static_cast<std::size_t> (i)];
    if (j == right_shoulder || j == right_elbow || j == right_wrist)
      wrong.vertices (i, 2) += 0.06;
  }
  EXPECT_GT (verifyPose (wrong, s.scan.points, 1.0).unexplained_region_fraction, registration::kMaxUnexplainedRegion);
  EXPECT_GT (verifyPose (wrong, scan8.points, 1.0).unexplained_region_fraction, registration::kMaxUnexplainedRegion);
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

namespace {

using Posing = test::SimulatedPosing;
using test::vertexErrorMean;

Posing
posing (const std::string& pose, const ShapeVariation& shape, std::uint64_t seed)
{
  return test::simulatedPosing (poseable ().posed (poseable ().presetPose (pose), shape), seed, "test_pose_verification_bundle.bin");
}

} // namespace

// Issue 19 class 5: kneeling with both arms raised, the toes point backwards and the labelling reads
// the body the wrong way round. The pipeline poses the readings, and the verification score keeps
// the right one by a clear margin.
TEST (PoseVerification, AKneelingBodyReadBackwardsIsPosedTheRightWayRoundAndConfident)
{
  const Posing p = posing ("kneeling_arms_raised", ShapeVariation::anotherPerson (), 5);
  const registration::PoseResult r = registration::poseTemplate (*p.bundle, *p.scan);
  ASSERT_EQ (r.status, registration::PoseStatus::posed) << r.reason;
  ASSERT_GE (r.choice.fits.size (), 2u);
  // Every posed reading against the truth: the kept one is the best, a wrong one was among them.
  double kept_error = 0.0, worst_error = 0.0;
  for (std::size_t h = 0; h < r.choice.outcomes.size (); ++h)
  {
    if (!r.choice.outcomes[h].posed)
      continue;
    const double e = vertexErrorMean (r.choice.outcomes[h].posed_template, p.truth);
    worst_error = std::max (worst_error, e);
    if (static_cast<int> (h) == r.choice.chosen)
      kept_error = e;
  }
  EXPECT_LT (kept_error, 0.030);   // the failure line
  EXPECT_GT (worst_error, 0.100);  // a reading with the labels the wrong way round was posed
  EXPECT_LT (vertexErrorMean (r.posed, p.truth), 0.030);
  EXPECT_GE (r.competitor_swap_mask, 0);
  EXPECT_GE (r.pose_confidence, registration::kMinPoseConfidence);
  // A complete scan supports the whole posed surface.
  ASSERT_EQ (r.vertex_supported.size (), static_cast<std::size_t> (r.posed.numVertices ()));
  EXPECT_GT (r.supported_fraction, 0.95);
  const std::string report = registration::poseReport (r, [] (double x) { return std::to_string (x); });
  EXPECT_NE (report.find ("pose confidence"), std::string::npos) << report;
  EXPECT_NE (report.find ("supported by the scan"), std::string::npos) << report;
}

// A decided labelling still gets the 180-degree reading as a competitor; when the competitor scores
// as well as the kept one (a scorer that cannot tell them apart), the pose is uncertain: returned
// with a warning, or refused with refuse_uncertain.
TEST (PoseVerification, TheTurnedReadingCompetesAndATieIsUncertain)
{
  const Posing p = posing ("walking", ShapeVariation (), 101);
  registration::PoseOptions options;
  options.scorer = [] (const registration::PoseHypothesis&, registration::HypothesisOutcome&, const Eigen::MatrixX3d&) {
    return 1.0;
  };
  const registration::PoseResult warned = registration::poseTemplate (*p.bundle, *p.scan, options);
  ASSERT_EQ (warned.choice.fits.size (), 2u);
  EXPECT_EQ (warned.choice.fits[1].swap_mask, 3);
  EXPECT_EQ (warned.status, registration::PoseStatus::posed);
  EXPECT_TRUE (warned.uncertain);
  ASSERT_FALSE (warned.warnings.empty ());
  EXPECT_NE (warned.warnings.back ().find ("UNCERTAIN"), std::string::npos) << warned.warnings.back ();
  options.acceptance.refuse_uncertain = true;
  const registration::PoseResult r = registration::poseTemplate (*p.bundle, *p.scan, options);
  EXPECT_EQ (r.status, registration::PoseStatus::refused);
  EXPECT_EQ (r.refusal, registration::PoseRefusal::uncertain);
  EXPECT_DOUBLE_EQ (r.pose_confidence, 0.0);
  EXPECT_NE (r.reason.find ("uncertain"), std::string::npos) << r.reason;
}

// Tests of the virtual depth cameras and the scan simulator (issue 3).
#include <gtest/gtest.h>

#include "../common/synthetic_meshes.h"

#include <autopose/common/exceptions.h>
#include <autopose/simulation/scan_simulation.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

namespace {

using autopose::DepthCamera;
using autopose::ScanOptions;
using autopose::SimulatedScan;
using autopose::TriangleMesh;

Eigen::Vector3d
faceNormal (const TriangleMesh& m, int f)
{
  const Eigen::Vector3d a = m.vertices.row (m.faces (f, 0)), b = m.vertices.row (m.faces (f, 1)),
                        c = m.vertices.row (m.faces (f, 2));
  return (b - a).cross (c - a).normalized ();
}

// Distance from point c to segment [a, b].
double
segmentDistance (const Eigen::Vector3d& c, const Eigen::Vector3d& a, const Eigen::Vector3d& b)
{
  const Eigen::Vector3d ab = b - a;
  const double t = std::min (1.0, std::max (0.0, (c - a).dot (ab) / ab.squaredNorm ()));
  return (a + t * ab - c).norm ();
}

std::string
readBytes (const std::string& path)
{
  std::ifstream in (path, std::ios::binary);
  return std::string (std::istreambuf_iterator<char> (in), std::istreambuf_iterator<char> ());
}

TEST (DepthCamera, LooksAtTarget)
{
  const DepthCamera cam = DepthCamera::lookingAt ({0, 1, 2.5}, {0, 1, 0});
  // The principal ray points at the target; image "right" is +X for a camera in front (+Z).
  EXPECT_LT ((cam.rayDirection (cam.cx, cam.cy) - Eigen::Vector3d (0, 0, -1)).norm (), 1e-12);
  EXPECT_GT (cam.rayDirection (cam.width, cam.cy).x (), 0.0);
  EXPECT_GT (cam.rayDirection (cam.cx, 0.0).y (), 0.0);  // top row looks up
  // Kinect-like field of view: 57 x 43 degrees between the image borders.
  const double h = std::acos (cam.rayDirection (0, cam.cy).dot (cam.rayDirection (cam.width, cam.cy)));
  const double v = std::acos (cam.rayDirection (cam.cx, 0).dot (cam.rayDirection (cam.cx, cam.height)));
  EXPECT_NEAR (h * 180.0 / M_PI, 57.0, 1e-9);
  EXPECT_NEAR (v * 180.0 / M_PI, 43.0, 1e-9);
  EXPECT_THROW (DepthCamera::lookingAt ({0, 0, 0}, {0, 0, 0}), autopose::InputError);
  EXPECT_THROW (DepthCamera::lookingAt ({0, 2, 0}, {0, 0, 0}), autopose::InputError);  // up parallel to view
}

TEST (DepthCamera, SphereBehindSphereIsHidden)
{
  const double r = 0.3;
  const TriangleMesh front = autopose::test::icosphere (4, r, {0, 1, 0});
  ASSERT_GT (autopose::signedVolume (front), 0.0);  // outward faces
  // Seen from 2.5 m the front sphere spans asin(0.3/2.5) = 6.9 deg, the back one at 4 m only
  // asin(0.3/4) = 4.3 deg on the same axis: it is wholly hidden.
  const TriangleMesh scene = autopose::test::merge (front, autopose::test::icosphere (4, r, {0, 1, -1.5}));
  const DepthCamera cam = DepthCamera::lookingAt ({0, 1, 2.5}, {0, 1, 0});
  ScanOptions opt;
  opt.point_count = 0;  // keep every measured pixel
  const SimulatedScan scan = autopose::simulateScan (scene, {cam}, opt);
  ASSERT_GT (scan.size (), 1000u);
  for (std::size_t i = 0; i < scan.size (); ++i) {
    const int f = scan.locations[i].face;
    ASSERT_LT (f, front.numFaces ()) << "point " << i << " lies on the hidden sphere";
    const Eigen::Vector3d p = scan.clean_points.row (static_cast<Eigen::Index> (i));
    EXPECT_LT (faceNormal (scene, f).dot (p - cam.centre ()), 0.0) << "back-facing point " << i;
  }
}

TEST (DepthCamera, PartlyHiddenSphereShowsOnlyUnoccludedPoints)
{
  const double r = 0.3;
  const Eigen::Vector3d c_front (0, 1, 0);
  const TriangleMesh front = autopose::test::icosphere (4, r, c_front);
  const TriangleMesh scene = autopose::test::merge (front, autopose::test::icosphere (4, r, {0.35, 1, -1.5}));
  const DepthCamera cam = DepthCamera::lookingAt ({0, 1, 2.5}, {0, 1, 0});
  ScanOptions opt;
  opt.point_count = 0;
  const SimulatedScan scan = autopose::simulateScan (scene, {cam}, opt);
  // The polyhedron lies between its inscribed radius and r; a line of sight passing closer to the
  // front centre than the inscribed radius must be blocked.
  double inscribed = r;
  for (Eigen::Index f = 0; f < front.numFaces (); ++f)
    inscribed = std::min (inscribed, std::abs (faceNormal (front, static_cast<int> (f))
                                                   .dot (front.vertices.row (front.faces (f, 0)).transpose () - c_front)));
  std::size_t back_points = 0;
  for (std::size_t i = 0; i < scan.size (); ++i) {
    const int f = scan.locations[i].face;
    const Eigen::Vector3d p = scan.clean_points.row (static_cast<Eigen::Index> (i));
    EXPECT_LT (faceNormal (scene, f).dot (p - cam.centre ()), 0.0);
    if (f >= front.numFaces ()) {
      ++back_points;
      EXPECT_GE (segmentDistance (c_front, cam.centre (), p), inscribed) << "occluded point " << i << " seen";
    }
  }
  EXPECT_GT (back_points, 100u);  // the part beside the front sphere is seen
}

TEST (DepthCamera, BoxShowsOnlyFacesTowardTheCamera)
{
  const TriangleMesh cube = autopose::test::box ({-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5});
  // From a corner direction exactly three faces (+X, +Y, +Z) face the camera.
  const DepthCamera cam = DepthCamera::lookingAt ({2, 2, 2}, {0, 0, 0});
  ScanOptions opt;
  opt.point_count = 0;
  const SimulatedScan scan = autopose::simulateScan (cube, {cam}, opt);
  std::vector<int> per_side (6, 0);
  for (std::size_t i = 0; i < scan.size (); ++i)
    ++per_side[static_cast<std::size_t> (scan.locations[i].face / 2)];
  // Faces 0-1: z = lo, 2-3: z = hi, 4-5: y = lo, 6-7: y = hi, 8-9: x = lo, 10-11: x = hi.
  EXPECT_EQ (per_side[0], 0);
  EXPECT_EQ (per_side[2], 0);
  EXPECT_EQ (per_side[4], 0);
  EXPECT_GT (per_side[1], 1000);
  EXPECT_GT (per_side[3], 1000);
  EXPECT_GT (per_side[5], 1000);
  // Straight on, only the facing side.
  const SimulatedScan front = autopose::simulateScan (cube, {DepthCamera::lookingAt ({0, 0, 3}, {0, 0, 0})}, opt);
  ASSERT_GT (front.size (), 1000u);
  for (const auto& l : front.locations)
    EXPECT_EQ (l.face / 2, 1);
}

TEST (ScanSimulation, PointsLieOnTheMeshAndFollowTheMotion)
{
  const TriangleMesh sphere = autopose::test::icosphere (4, 0.4, {0, 1, 0});
  ScanOptions opt;
  opt.point_count = 3000;
  opt.motion = autopose::randomRigidMotion (9);
  opt.seed = 4;
  const auto cams = autopose::cameraPreset ("three", sphere);
  ASSERT_EQ (cams.size (), 3u);
  const SimulatedScan scan = autopose::simulateScan (sphere, cams, opt);
  ASSERT_EQ (scan.size (), 3000u);
  EXPECT_GT (scan.visible_points, 3000u);
  const Eigen::MatrixX3d on_mesh = autopose::locationsToPoints (sphere, scan.locations);
  for (std::size_t i = 0; i < scan.size (); ++i) {
    const auto& l = scan.locations[i];
    EXPECT_GE (l.barycentric.minCoeff (), 0.0);
    EXPECT_NEAR (l.barycentric.sum (), 1.0, 1e-12);
    const Eigen::Index ii = static_cast<Eigen::Index> (i);
    // Clean (noise-free) scan = motion * ground-truth location, up to double round-off.
    EXPECT_LT ((opt.motion * on_mesh.row (ii).transpose () - scan.clean_points.row (ii).transpose ()).norm (), 1e-12);
    EXPECT_LT ((scan.points.row (ii) - scan.clean_points.row (ii)).norm (), 1e-12);  // no noise asked
  }
  // All three cameras contribute.
  for (int c = 0; c < 3; ++c)
    EXPECT_GT (std::count (scan.camera.begin (), scan.camera.end (), c), 500);
}

TEST (ScanSimulation, GaussianNoiseMatchesSigma)
{
  const TriangleMesh sphere = autopose::test::icosphere (4, 0.4, {0, 1, 0});
  for (double sigma : {0.002, 0.01}) {
    ScanOptions opt;
    opt.point_count = 20000;
    opt.noise.sigma = sigma;
    const SimulatedScan scan = autopose::simulateScan (sphere, {}, opt);  // complete sampling
    const Eigen::MatrixX3d d = scan.points - scan.clean_points;
    const double n = static_cast<double> (d.size ());
    const double mean = d.mean ();
    const double sd = std::sqrt ((d.array () - mean).square ().sum () / (n - 1));
    // The sample standard deviation of n normals has relative standard error 1/sqrt(2n):
    // 5 standard errors is 1.4 % here.
    EXPECT_NEAR (sd, sigma, 5.0 * sigma / std::sqrt (2.0 * n));
    EXPECT_NEAR (mean, 0.0, 5.0 * sigma / std::sqrt (n));
  }
}

TEST (ScanSimulation, DepthCameraNoiseIsAlongTheRayAndGrowsWithDepth)
{
  const TriangleMesh sphere = autopose::test::icosphere (4, 0.4, {0, 1, 0});
  ScanOptions opt;
  opt.point_count = 0;
  opt.noise.depth_camera = true;
  opt.noise.disparity_step = 0.0;  // measure the Gaussian part alone first
  const DepthCamera cam = DepthCamera::lookingAt ({0, 1, 2.5}, {0, 1, 0});
  const SimulatedScan scan = autopose::simulateScan (sphere, {cam}, opt);
  ASSERT_GT (scan.size (), 5000u);
  double sum_ratio2 = 0.0;
  const Eigen::Vector3d axis = cam.camera_to_world.linear ().col (2);
  for (std::size_t i = 0; i < scan.size (); ++i) {
    const Eigen::Index ii = static_cast<Eigen::Index> (i);
    const Eigen::Vector3d p = scan.points.row (ii), q = scan.clean_points.row (ii);
    const Eigen::Vector3d ray = (q - cam.centre ()).normalized ();
    // The displacement is along the pixel's ray (no lateral error).
    EXPECT_LT ((p - q).cross (ray).norm (), 1e-12);
    const double z = axis.dot (q - cam.centre ());
    const double dz = axis.dot (p - q);
    const double s = opt.noise.depth_sigma_constant + opt.noise.depth_sigma_quadratic * z * z;
    sum_ratio2 += (dz / s) * (dz / s);
  }
  // dz / sigma_z(z) is standard normal: its RMS is 1 within 5 / sqrt(2n).
  const double n = static_cast<double> (scan.size ());
  EXPECT_NEAR (std::sqrt (sum_ratio2 / n), 1.0, 5.0 / std::sqrt (2.0 * n));

  // With quantisation every depth is 1 / (k * step) for an integer k.
  opt.noise.disparity_step = 2.85e-3;
  const SimulatedScan q = autopose::simulateScan (sphere, {cam}, opt);
  for (std::size_t i = 0; i < q.size (); ++i) {
    const double z = axis.dot (q.points.row (static_cast<Eigen::Index> (i)).transpose () - cam.centre ());
    const double k = 1.0 / (z * opt.noise.disparity_step);
    EXPECT_NEAR (k, std::round (k), 1e-6);
  }
}

TEST (ScanSimulation, OutlierFractionAndDistance)
{
  const TriangleMesh sphere = autopose::test::icosphere (4, 0.4, {0, 1, 0});
  ScanOptions opt;
  opt.point_count = 20000;
  opt.noise.outlier_fraction = 0.05;
  opt.noise.outlier_distance = 0.2;
  const SimulatedScan scan = autopose::simulateScan (sphere, {}, opt);
  std::size_t count = 0;
  for (std::size_t i = 0; i < scan.size (); ++i) {
    const double d = (scan.points.row (static_cast<Eigen::Index> (i)) - scan.clean_points.row (static_cast<Eigen::Index> (i))).norm ();
    if (scan.outlier[i]) {
      ++count;
      EXPECT_LE (d, 0.2 + 1e-12);
    }
    else
      EXPECT_EQ (d, 0.0);
  }
  // Binomial(20000, 0.05): standard deviation 30.8; allow 5 of them.
  EXPECT_NEAR (static_cast<double> (count), 1000.0, 5.0 * std::sqrt (20000 * 0.05 * 0.95));
}

TEST (ScanSimulation, SameSeedSameBytes)
{
  const TriangleMesh sphere = autopose::test::icosphere (4, 0.4, {0, 1, 0});
  const auto cams = autopose::cameraPreset ("three", sphere);
  auto run = [&] (std::uint64_t seed, const std::string& path) {
    ScanOptions opt;
    opt.point_count = 2000;
    opt.seed = seed;
    opt.noise.sigma = 0.005;
    opt.noise.depth_camera = true;
    opt.noise.outlier_fraction = 0.01;
    opt.motion = autopose::randomRigidMotion (seed);
    const SimulatedScan scan = autopose::simulateScan (sphere, cams, opt);
    autopose::saveScanGroundTruth (path, scan);
    return scan;
  };
  const std::string dir = ::testing::TempDir ();
  const SimulatedScan a = run (7, dir + "/gt_a.txt");
  const SimulatedScan b = run (7, dir + "/gt_b.txt");
  const SimulatedScan c = run (8, dir + "/gt_c.txt");
  EXPECT_TRUE (a.points == b.points);
  EXPECT_FALSE (a.points == c.points);
  const std::string bytes_a = readBytes (dir + "/gt_a.txt");
  EXPECT_FALSE (bytes_a.empty ());
  EXPECT_EQ (bytes_a, readBytes (dir + "/gt_b.txt"));
  EXPECT_NE (bytes_a, readBytes (dir + "/gt_c.txt"));

  // The ground truth reads back.
  const SimulatedScan back = autopose::loadScanGroundTruth (dir + "/gt_a.txt");
  ASSERT_EQ (back.size (), a.size ());
  EXPECT_LT ((back.motion.matrix () - a.motion.matrix ()).cwiseAbs ().maxCoeff (), 1e-15);
  for (std::size_t i = 0; i < a.size (); ++i) {
    EXPECT_EQ (back.locations[i].face, a.locations[i].face);
    EXPECT_EQ (back.locations[i].barycentric, a.locations[i].barycentric);  // %.17g round-trips
    EXPECT_EQ (back.outlier[i], a.outlier[i]);
  }
}

TEST (ScanSimulation, RejectsBadInput)
{
  const TriangleMesh sphere = autopose::test::icosphere (1, 0.4, {0, 1, 0});
  ScanOptions opt;
  opt.noise.sigma = -1.0;
  EXPECT_THROW (autopose::simulateScan (sphere, {}, opt), autopose::InputError);
  opt.noise.sigma = 0.0;
  opt.noise.outlier_fraction = 1.5;
  EXPECT_THROW (autopose::simulateScan (sphere, {}, opt), autopose::InputError);
  EXPECT_THROW (autopose::simulateScan (TriangleMesh (), {}, ScanOptions ()), autopose::InputError);
  // A camera looking away sees nothing.
  EXPECT_THROW (autopose::simulateScan (sphere, {DepthCamera::lookingAt ({0, 1, 3}, {0, 1, 6})}, ScanOptions ()),
                autopose::InputError);
  EXPECT_THROW (autopose::cameraPreset ("four", sphere), autopose::InputError);
  EXPECT_THROW (autopose::loadScanGroundTruth ("/nonexistent/gt.txt"), autopose::FileError);
}

} // namespace

#include <autopose/simulation/dataset_manifest.h>

namespace {

TEST (DatasetManifest, RoundTrip)
{
  autopose::DatasetCase c;
  c.name = "walking_template_three_sigma5";
  c.pose = "walking";
  c.shape = "template";
  c.cameras = "three";
  c.noise = "gaussian";
  c.sigma = 0.005;
  c.points = 20000;
  c.cloud = "scans/a.pcd";
  c.posed_mesh = "meshes/a.ply";
  c.ground_truth = "truth/a_gt.txt";
  c.motion = autopose::randomRigidMotion (5);
  const std::string path = ::testing::TempDir () + "/manifest.tsv";
  autopose::saveDatasetManifest (path, {c, c});
  const auto back = autopose::loadDatasetManifest (path);
  ASSERT_EQ (back.size (), 2u);
  EXPECT_EQ (back[1].name, c.name);
  EXPECT_EQ (back[1].ground_truth, c.ground_truth);
  EXPECT_EQ (back[1].sigma, c.sigma);  // %.17g is lossless
  EXPECT_EQ (back[1].points, c.points);
  EXPECT_TRUE (back[1].motion.matrix () == c.motion.matrix ());
  EXPECT_THROW (autopose::loadDatasetManifest ("/nonexistent/manifest.tsv"), autopose::FileError);
  std::ofstream (::testing::TempDir () + "/bad.tsv") << "not a manifest\n";
  EXPECT_THROW (autopose::loadDatasetManifest (::testing::TempDir () + "/bad.tsv"), autopose::FileError);
}

} // namespace

namespace {

// The ground-truth location of each pixel is where its ray meets the surface: the point
// depth * ((u - cx) / fx, (v - cy) / fy, 1) in camera coordinates equals the barycentric
// interpolation on the hit triangle (up to double round-off), and lies in that triangle.
TEST (DepthCamera, PixelGroundTruthIsTheRayHit)
{
  const TriangleMesh sphere = autopose::test::icosphere (4, 0.4, {0.1, 1, 0.05});
  const DepthCamera cam = DepthCamera::lookingAt ({0.3, 1.4, 2.5}, {0, 1, 0});
  const autopose::DepthImage img = autopose::renderDepth (sphere, cam);
  std::size_t hits = 0;
  for (int v = 0; v < img.height; ++v)
    for (int u = 0; u < img.width; ++u) {
      const std::size_t k = img.index (u, v);
      if (img.face[k] < 0)
        continue;
      ++hits;
      const Eigen::Vector3d pc ((u + 0.5 - cam.cx) / cam.fx * img.depth[k], (v + 0.5 - cam.cy) / cam.fy * img.depth[k],
                                img.depth[k]);
      const Eigen::Vector3d ray_point = cam.camera_to_world * pc;
      const std::vector<autopose::SurfaceLocation> loc = {{img.face[k], img.barycentric[k]}};
      const Eigen::Vector3d on_mesh = autopose::locationsToPoints (sphere, loc).row (0).transpose ();
      ASSERT_LT ((ray_point - on_mesh).norm (), 1e-12) << "pixel " << u << " " << v;
      ASSERT_GE (img.barycentric[k].minCoeff (), 0.0);
      ASSERT_NEAR (img.barycentric[k].sum (), 1.0, 1e-12);
    }
  EXPECT_GT (hits, 5000u);
}

} // namespace

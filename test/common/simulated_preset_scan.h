#pragma once
// A simulated scan of the default template in a preset pose, with its truth: template vertex i in
// the scan's frame (the simulator's posed mesh moved by the scan's seeded rigid motion); and the
// set-up of the posing tests that pose such a scan with the default template's bundle.

#include <autopose/simulation/depth_camera.h>
#include <autopose/simulation/motion_clip.h>
#include <autopose/simulation/motion_retargeting.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/scan_simulation.h>
#include <autopose/common/default_template.h>
#include <autopose/surface/template_bundle.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>

namespace autopose {
namespace test {

struct PresetScan
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr scan;
  Eigen::MatrixX3d truth;
};

/** The posed person scanned by the camera preset, seed = scan sampling and rigid motion, sigma in
  * metres, points: the scan's size; the truth is the person's vertices moved by the scan's motion. */
inline PresetScan
simulatedScanOf (const TriangleMesh& person, const std::string& cameras, std::uint64_t seed, double sigma = 0.0,
                 std::size_t points = ScanOptions ().point_count)
{
  ScanOptions opt;
  opt.seed = seed;
  opt.point_count = points;
  opt.motion = randomRigidMotion (seed);
  opt.noise.sigma = sigma;
  const SimulatedScan sim = simulateScan (person, cameraPreset (cameras, person), opt);
  PresetScan s;
  s.scan = scanToCloud (sim);
  s.truth = ((sim.motion.linear () * person.vertices.transpose ()).colwise () + sim.motion.translation ()).transpose ();
  return s;
}

/** The preset pose scanned by the camera preset, seed = scan sampling and rigid motion, sigma in metres. */
inline PresetScan
simulatedPresetScan (const std::string& pose, const std::string& cameras, std::uint64_t seed, double sigma = 0.0,
                     std::size_t points = ScanOptions ().point_count)
{
  const PoseableTemplate poseable = PoseableTemplate::fromDefaultTemplate ();
  return simulatedScanOf (poseable.posed (poseable.presetPose (pose)), cameras, seed, sigma, points);
}

/** The default template's bundle, cached in the build folder as bundle_file (one file per test,
  * so that tests running at once never wait on each other's lock). */
inline std::shared_ptr<const TemplateBundle>
defaultTemplateBundle (const std::string& bundle_file)
{
  return std::make_shared<const TemplateBundle> (
      loadOrBuildTemplateBundle (loadDefaultTemplate (), std::string (AUTOPOSE_BINARY_DIR) + "/" + bundle_file));
}

/** A simulated scan, its truth and the default template's bundle: what a posing test poses. */
struct SimulatedPosing
{
  std::shared_ptr<const TemplateBundle> bundle;
  pcl::PointCloud<pcl::PointXYZ>::Ptr scan;
  Eigen::MatrixX3d truth;
};

/** The person's complete scan of 10,000 points (half the default: the same evidence, half the
  * flow's time), seed = scan sampling and rigid motion, with the default template's bundle cached
  * in the build folder as bundle_file. */
inline SimulatedPosing
simulatedPosing (const TriangleMesh& person, std::uint64_t seed, const std::string& bundle_file)
{
  const PresetScan s = simulatedScanOf (person, "complete", seed, 0.0, 10000);
  SimulatedPosing p;
  p.scan = s.scan;
  p.truth = s.truth;
  p.bundle = defaultTemplateBundle (bundle_file);
  return p;
}

/** The mean distance between the posed vertices and the truth (the input's unit). */
inline double
vertexErrorMean (const TriangleMesh& posed, const Eigen::MatrixX3d& truth)
{
  return (posed.vertices - truth).rowwise ().norm ().mean ();
}

/** Frame `frame` of a BVH clip retargeted onto the default template (as autopose_simulate -bvh). */
inline TriangleMesh
bvhFramePerson (const std::string& bvh_path, int frame)
{
  const PoseableTemplate poseable = PoseableTemplate::fromDefaultTemplate ();
  const MotionClip clip = loadMotionClip (bvh_path);
  const MotionRetargeter motion (poseable, clip);
  return poseable.posed (motion.pose (frame));
}

} // namespace test
} // namespace autopose

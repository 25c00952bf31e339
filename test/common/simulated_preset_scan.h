#pragma once
// A simulated scan of the default template in a preset pose, with its truth: template vertex i in
// the scan's frame (the simulator's posed mesh moved by the scan's seeded rigid motion).

#include <autopose/simulation/depth_camera.h>
#include <autopose/simulation/motion_clip.h>
#include <autopose/simulation/motion_retargeting.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/scan_simulation.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cstdint>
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

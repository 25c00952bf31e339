#pragma once

#include <autopose/common/triangle_mesh.h>
#include <autopose/simulation/depth_camera.h>
#include <autopose/surface/mesh_sampling.h>

#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

namespace autopose {

/** \brief Noise added to a simulated scan (lengths in mesh units: metres for the default
  * template). Several parts may be combined; each is seeded from the scan's seed.
  * \ingroup simulation
  */
struct NoiseModel
{
  /** Isotropic Gaussian noise: each coordinate gets N(0, sigma^2). 0 = none. */
  double sigma = 0.0;
  /** Depth-camera model on/off: noise along the viewing ray, sigma_z(z) = depth_sigma_constant +
    * depth_sigma_quadratic * z^2 (Kinect v1 axial noise, Nguyen, Izadi & Lovell 2012, with their
    * (z - 0.4)^2 simplified to z^2), then depth quantisation (disparity steps). Ignored for
    * "complete" scans (no camera). */
  bool depth_camera = false;
  double depth_sigma_constant = 0.0012;   ///< metres
  double depth_sigma_quadratic = 0.0019;  ///< metres per square metre
  /** Depth quantisation: 1/z is rounded to multiples of this step (1/m), so depth steps grow as
    * z^2 * step (2.85e-3 gives ~18 mm at 2.5 m, Kinect v1, Khoshelham & Elberink 2012). 0 = off. */
  double disparity_step = 2.85e-3;
  /** Fraction of points (0..1) displaced as outliers. */
  double outlier_fraction = 0.0;
  /** Outliers are displaced by a vector uniform in a ball of this radius. */
  double outlier_distance = 0.15;

  /** True when no noise part is enabled. */
  bool
  isClean () const { return sigma == 0.0 && !depth_camera && outlier_fraction == 0.0; }
};

/** \brief What to simulate besides the mesh and cameras. */
struct ScanOptions
{
  NoiseModel noise;  ///< noise added before the motion (default: none)
  /** Points in the output: the merged visible points are down-sampled to this many by a seeded
    * random subset (or area-uniform samples for a "complete" scan). 0 = keep all (a "complete"
    * scan then takes 20000 samples). */
  std::size_t point_count = 20000;
  /** Rigid motion applied to the whole scan after noise (scan = motion * simulated points). */
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity ();
  std::uint64_t seed = 1;  ///< seeds the down-sampling, the complete-scan samples and each noise part (own streams)
};

/** \brief A simulated scan and its per-point ground truth.
  *
  * For point i: locations[i] is where it came from on the source mesh (triangle + barycentric,
  * so locationsToPoints on any mesh of the same connectivity, e.g. the rest template of a posed
  * copy, gives its template location); clean_points.row (i) = motion * that source position
  * (noise-free); points.row (i) = what a scanner would report.
  * \ingroup simulation
  */
struct SimulatedScan
{
  Eigen::MatrixX3d points;             ///< N x 3 reported points: noise, then motion (scan frame)
  Eigen::MatrixX3d clean_points;       ///< N x 3 noise-free points: motion * source position (scan frame)
  std::vector<SurfaceLocation> locations; ///< source-mesh triangle and barycentric position of each point
  std::vector<int> camera;             ///< camera index of each point; -1 for a complete scan
  std::vector<std::uint8_t> outlier;   ///< 1 when the point was displaced as an outlier
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity (); ///< mesh frame -> scan frame
  std::size_t visible_points = 0;      ///< points seen by the cameras before down-sampling

  /** Number of points N (of locations: points is empty after loadScanGroundTruth). */
  std::size_t
  size () const { return locations.size (); }
};

/** \brief Simulates a scan of a mesh by virtual depth cameras (one point per pixel whose ray
  * meets a front-facing surface first; merged over the cameras), down-sampled, noised and
  * moved. With no camera, the whole surface is sampled area-uniformly. Deterministic: the same
  * inputs and seed give bit-identical output.
  * \param[in] mesh the source mesh (e.g. a posed template)
  * \param[in] cameras the cameras (empty: complete surface sampling)
  * \param[in] options noise, point count, rigid motion, seed
  * \throws InputError when the mesh is empty, the noise parameters are negative or the fraction is
  *         above 1, or no camera sees any surface (names the cameras' positions) */
SimulatedScan
simulateScan (const TriangleMesh& mesh, const std::vector<DepthCamera>& cameras,
              const ScanOptions& options = ScanOptions ());

/** \brief A seeded random rigid motion: rotation about +Y uniform in [-max_yaw, max_yaw]
  * degrees, then a tilt about a random horizontal axis up to max_tilt degrees, then a
  * translation uniform in [-max_translation, max_translation] on each axis. */
Eigen::Isometry3d
randomRigidMotion (std::uint64_t seed, double max_translation = 1.0, double max_yaw_deg = 180.0,
                   double max_tilt_deg = 10.0);

/** \brief Writes the ground truth of a scan as text (format in doc/simulation.md):
  * a header with the motion, then one line per point
  * "index face b0 b1 b2 camera outlier clean_x clean_y clean_z".
  * \throws FileError naming the file on failure */
void
saveScanGroundTruth (const std::string& path, const SimulatedScan& scan);

/** \brief Reads a ground-truth file written by saveScanGroundTruth (points are left empty;
  * clean_points, locations, camera, outlier and motion are filled).
  * \throws FileError naming the file and line when it is missing or malformed */
SimulatedScan
loadScanGroundTruth (const std::string& path);

/** \brief The scan's points as a PCL cloud (float). */
pcl::PointCloud<pcl::PointXYZ>::Ptr
scanToCloud (const SimulatedScan& scan);

} // namespace autopose

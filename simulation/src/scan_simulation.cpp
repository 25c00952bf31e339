#include <autopose/common/exceptions.h>
#include <autopose/simulation/scan_simulation.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

namespace autopose {

namespace {
constexpr double kPi = 3.14159265358979323846;

// std:: distributions are implementation-defined; these keep scans identical across standard
// libraries: 53 random bits -> [0, 1), Box-Muller for normals.
double
uniform01 (std::mt19937_64& rng)
{
  return static_cast<double> (rng () >> 11) * (1.0 / 9007199254740992.0);
}

double
normal01 (std::mt19937_64& rng)
{
  const double u1 = 1.0 - uniform01 (rng);  // (0, 1]
  const double u2 = uniform01 (rng);
  return std::sqrt (-2.0 * std::log (u1)) * std::cos (2.0 * kPi * u2);
}

// Independent streams for each random part, so that e.g. enabling outliers does not change the
// Gaussian noise of the other points.
std::mt19937_64
stream (std::uint64_t seed, std::uint64_t part)
{
  std::seed_seq seq {static_cast<std::uint32_t> (seed), static_cast<std::uint32_t> (seed >> 32),
                     static_cast<std::uint32_t> (part)};
  return std::mt19937_64 (seq);
}

void
checkNoise (const NoiseModel& n)
{
  auto bad = [] (const char* what, double v, const char* want) {
    std::ostringstream msg;
    msg << "simulateScan: noise parameter " << what << " = " << v << " is invalid; it must be " << want;
    throw InputError (msg.str ());
  };
  if (!(n.sigma >= 0.0) || !std::isfinite (n.sigma))
    bad ("sigma", n.sigma, ">= 0");
  if (!(n.depth_sigma_constant >= 0.0))
    bad ("depth_sigma_constant", n.depth_sigma_constant, ">= 0");
  if (!(n.depth_sigma_quadratic >= 0.0))
    bad ("depth_sigma_quadratic", n.depth_sigma_quadratic, ">= 0");
  if (!(n.disparity_step >= 0.0))
    bad ("disparity_step", n.disparity_step, ">= 0");
  if (!(n.outlier_fraction >= 0.0 && n.outlier_fraction <= 1.0))
    bad ("outlier_fraction", n.outlier_fraction, "in [0, 1]");
  if (!(n.outlier_distance >= 0.0))
    bad ("outlier_distance", n.outlier_distance, ">= 0");
}
} // namespace

SimulatedScan
simulateScan (const TriangleMesh& mesh, const std::vector<DepthCamera>& cameras, const ScanOptions& options)
{
  if (mesh.empty ())
    throw InputError ("simulateScan: the mesh is empty (no vertices or no faces)");
  checkNoise (options.noise);
  SimulatedScan scan;
  scan.motion = options.motion;

  if (cameras.empty ()) {
    // Complete scan: area-uniform samples of the whole surface.
    const std::size_t count = options.point_count > 0 ? options.point_count : 20000;
    MeshSamples s = sampleMeshUniform (mesh, count, options.seed);
    scan.locations = std::move (s.locations);
    scan.camera.assign (scan.locations.size (), -1);
    scan.visible_points = scan.locations.size ();
  }
  else {
    for (std::size_t c = 0; c < cameras.size (); ++c) {
      const DepthImage img = renderDepth (mesh, cameras[c]);
      for (std::size_t k = 0; k < img.face.size (); ++k)
        if (img.face[k] >= 0) {
          scan.locations.push_back ({img.face[k], img.barycentric[k]});
          scan.camera.push_back (static_cast<int> (c));
        }
    }
    scan.visible_points = scan.locations.size ();
    if (scan.locations.empty ()) {
      std::ostringstream msg;
      msg << "simulateScan: no camera sees the mesh (cameras at";
      for (const auto& cam : cameras)
        msg << " (" << cam.centre ().transpose () << ")";
      msg << "); aim the cameras at the mesh and keep it within their depth range";
      throw InputError (msg.str ());
    }
    // Down-sampling: a seeded random subset of the requested size, kept in camera/pixel order.
    if (options.point_count > 0 && scan.locations.size () > options.point_count) {
      std::mt19937_64 rng = stream (options.seed, 1);
      std::vector<std::size_t> idx (scan.locations.size ());
      for (std::size_t i = 0; i < idx.size (); ++i)
        idx[i] = i;
      for (std::size_t i = 0; i < options.point_count; ++i) {
        const std::size_t j = i + static_cast<std::size_t> (uniform01 (rng) * static_cast<double> (idx.size () - i));
        std::swap (idx[i], idx[std::min (j, idx.size () - 1)]);
      }
      idx.resize (options.point_count);
      std::sort (idx.begin (), idx.end ());
      std::vector<SurfaceLocation> loc;
      std::vector<int> cam;
      loc.reserve (idx.size ());
      cam.reserve (idx.size ());
      for (std::size_t i : idx) {
        loc.push_back (scan.locations[i]);
        cam.push_back (scan.camera[i]);
      }
      scan.locations.swap (loc);
      scan.camera.swap (cam);
    }
  }

  const Eigen::MatrixX3d clean = locationsToPoints (mesh, scan.locations);
  Eigen::MatrixX3d noisy = clean;
  const Eigen::Index n = clean.rows ();
  const NoiseModel& noise = options.noise;

  if (noise.depth_camera && !cameras.empty ()) {
    std::mt19937_64 rng = stream (options.seed, 2);
    for (Eigen::Index i = 0; i < n; ++i) {
      const DepthCamera& cam = cameras[static_cast<std::size_t> (scan.camera[static_cast<std::size_t> (i)])];
      const Eigen::Vector3d centre = cam.centre ();
      const Eigen::Vector3d p = noisy.row (i).transpose ();
      const double z = cam.camera_to_world.linear ().col (2).dot (p - centre);  // optical-axis depth
      double zn = z + (noise.depth_sigma_constant + noise.depth_sigma_quadratic * z * z) * normal01 (rng);
      if (noise.disparity_step > 0.0 && zn > 0.0)
        zn = 1.0 / (std::max (1.0, std::round (1.0 / zn / noise.disparity_step)) * noise.disparity_step);
      // Move along the pixel's ray: the camera measures depth, not the lateral position.
      noisy.row (i) = (centre + (p - centre) * (zn / z)).transpose ();
    }
  }
  if (noise.sigma > 0.0) {
    std::mt19937_64 rng = stream (options.seed, 3);
    for (Eigen::Index i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k)
        noisy (i, k) += noise.sigma * normal01 (rng);
  }
  scan.outlier.assign (static_cast<std::size_t> (n), 0);
  if (noise.outlier_fraction > 0.0) {
    std::mt19937_64 rng = stream (options.seed, 4);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double u = uniform01 (rng);
      // Direction and radius are always drawn, so the draws do not depend on the fraction.
      const double cz = 2.0 * uniform01 (rng) - 1.0, phi = 2.0 * kPi * uniform01 (rng);
      const double r = noise.outlier_distance * std::cbrt (uniform01 (rng));
      if (u < noise.outlier_fraction) {
        const double sz = std::sqrt (std::max (0.0, 1.0 - cz * cz));
        noisy.row (i) += r * Eigen::RowVector3d (sz * std::cos (phi), sz * std::sin (phi), cz);
        scan.outlier[static_cast<std::size_t> (i)] = 1;
      }
    }
  }

  scan.points.resize (n, 3);
  scan.clean_points.resize (n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    scan.points.row (i) = (options.motion * noisy.row (i).transpose ()).transpose ();
    scan.clean_points.row (i) = (options.motion * clean.row (i).transpose ()).transpose ();
  }
  return scan;
}

Eigen::Isometry3d
randomRigidMotion (std::uint64_t seed, double max_translation, double max_yaw_deg, double max_tilt_deg)
{
  std::mt19937_64 rng = stream (seed, 5);
  const double yaw = (2.0 * uniform01 (rng) - 1.0) * max_yaw_deg * kPi / 180.0;
  const double tilt_axis = 2.0 * kPi * uniform01 (rng);
  const double tilt = (2.0 * uniform01 (rng) - 1.0) * max_tilt_deg * kPi / 180.0;
  Eigen::Vector3d t;
  for (int k = 0; k < 3; ++k)
    t[k] = (2.0 * uniform01 (rng) - 1.0) * max_translation;
  const Eigen::Vector3d axis (std::cos (tilt_axis), 0.0, std::sin (tilt_axis));
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity ();
  m.linear () = (Eigen::AngleAxisd (tilt, axis) * Eigen::AngleAxisd (yaw, Eigen::Vector3d::UnitY ())).toRotationMatrix ();
  m.translation () = t;
  return m;
}

void
saveScanGroundTruth (const std::string& path, const SimulatedScan& scan)
{
  const std::string tmp = path + ".tmp";
  FILE* f = std::fopen (tmp.c_str (), "wb");
  if (!f)
    throw FileError ("saveScanGroundTruth: cannot open '" + tmp + "' for writing");
  std::fprintf (f, "# autopose scan ground truth v1\n");
  std::fprintf (f, "points %zu\n", scan.size ());
  std::fprintf (f, "visible_points %zu\n", scan.visible_points);
  const Eigen::Matrix4d m = scan.motion.matrix ();
  std::fprintf (f, "motion");
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      std::fprintf (f, " %.17g", m (r, c));
  std::fprintf (f, "\n# index face b0 b1 b2 camera outlier clean_x clean_y clean_z\n");
  for (std::size_t i = 0; i < scan.size (); ++i) {
    const auto& l = scan.locations[i];
    const Eigen::Index ii = static_cast<Eigen::Index> (i);
    std::fprintf (f, "%zu %d %.17g %.17g %.17g %d %d %.9g %.9g %.9g\n", i, l.face, l.barycentric[0],
                  l.barycentric[1], l.barycentric[2], scan.camera[i], static_cast<int> (scan.outlier[i]),
                  scan.clean_points (ii, 0), scan.clean_points (ii, 1), scan.clean_points (ii, 2));
  }
  const bool ok = std::fflush (f) == 0 && !std::ferror (f);
  std::fclose (f);
  if (!ok || std::rename (tmp.c_str (), path.c_str ()) != 0) {
    std::remove (tmp.c_str ());
    throw FileError ("saveScanGroundTruth: cannot write '" + path + "' (disk full or no permission?)");
  }
}

SimulatedScan
loadScanGroundTruth (const std::string& path)
{
  std::ifstream in (path);
  if (!in)
    throw FileError ("loadScanGroundTruth: cannot open '" + path + "'");
  SimulatedScan scan;
  std::string line;
  std::size_t lineno = 0, count = 0;
  bool have_count = false, have_motion = false;
  std::vector<Eigen::Vector3d> clean;
  auto fail = [&] (const std::string& what) {
    throw FileError ("loadScanGroundTruth: '" + path + "' line " + std::to_string (lineno) + ": " + what +
                     " (expected the format written by autopose_simulate, see doc/simulation.md)");
  };
  while (std::getline (in, line)) {
    ++lineno;
    if (line.empty () || line[0] == '#')
      continue;
    std::istringstream ls (line);
    if (!have_count || !have_motion || line.compare (0, 14, "visible_points") == 0) {
      std::string key;
      ls >> key;
      if (key == "points") {
        if (!(ls >> count))
          fail ("bad point count");
        have_count = true;
        scan.locations.reserve (count);
        continue;
      }
      if (key == "visible_points") {
        if (!(ls >> scan.visible_points))
          fail ("bad visible point count");
        continue;
      }
      if (key == "motion") {
        Eigen::Matrix4d m = Eigen::Matrix4d::Identity ();
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 4; ++c)
            if (!(ls >> m (r, c)))
              fail ("the motion needs 12 numbers (3 x 4, row-major)");
        scan.motion.matrix () = m;
        have_motion = true;
        continue;
      }
      fail ("unexpected header line '" + line + "'");
    }
    std::size_t idx;
    SurfaceLocation l;
    int cam, out;
    Eigen::Vector3d p;
    if (!(ls >> idx >> l.face >> l.barycentric[0] >> l.barycentric[1] >> l.barycentric[2] >> cam >> out >> p[0] >>
          p[1] >> p[2]))
      fail ("a point line needs 10 fields: index face b0 b1 b2 camera outlier x y z");
    if (idx != scan.locations.size ())
      fail ("point index " + std::to_string (idx) + " out of order");
    scan.locations.push_back (l);
    scan.camera.push_back (cam);
    scan.outlier.push_back (static_cast<std::uint8_t> (out != 0));
    clean.push_back (p);
  }
  if (!have_count || !have_motion)
    fail ("missing 'points' or 'motion' header");
  if (scan.locations.size () != count)
    fail ("the header says " + std::to_string (count) + " points but " + std::to_string (scan.locations.size ()) +
          " were read (truncated file?)");
  scan.clean_points.resize (static_cast<Eigen::Index> (clean.size ()), 3);
  for (std::size_t i = 0; i < clean.size (); ++i)
    scan.clean_points.row (static_cast<Eigen::Index> (i)) = clean[i].transpose ();
  return scan;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr
scanToCloud (const SimulatedScan& scan)
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud (new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize (static_cast<std::size_t> (scan.points.rows ()));
  for (Eigen::Index i = 0; i < scan.points.rows (); ++i)
    (*cloud)[static_cast<std::size_t> (i)].getVector3fMap () = scan.points.row (i).transpose ().cast<float> ();
  cloud->width = static_cast<std::uint32_t> (cloud->size ());
  cloud->height = 1;
  cloud->is_dense = true;
  return cloud;
}

} // namespace autopose

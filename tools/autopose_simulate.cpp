// autopose_simulate: poses the default template (preset, seeded random pose, body-shape
// variation) or takes any mesh, scans it with virtual depth cameras (noise, outliers, rigid
// motion, down-sampling) and writes the cloud (binary PCD), the posed mesh (PLY) and the
// per-point ground truth (text, doc/simulation.md). -vis / -screenshot show mesh, frusta, points.

#include <autopose/common/tool_main.h>
#include <autopose/common/command_line.h>
#include <autopose/common/cloud_io.h>
#include <autopose/common/default_template.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/units.h>
#include <autopose/simulation/motion_retargeting.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/scan_simulation.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>
#include <pcl/visualization/pcl_visualizer.h>

#include "display_check.h"
#include "visualizer_teardown.h"

#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

using namespace pcl::console;

namespace {

void
printHelp (const char* name)
{
  print_error ("Syntax is: %s output.pcd <options>\n", name);
  print_info ("  Simulates a depth-camera scan with per-point ground truth. Writes output.pcd (binary),\n"
              "  output_gt.txt (ground truth: triangle + barycentric on the scanned mesh, see doc/simulation.md)\n"
              "  and, when posing, output_posed.ply (the posed template: vertex i = template vertex i) and\n"
              "  output_truth.ply (the same moved by the scan's rigid motion: the truth for autopose_pose -truth).\n");
  print_info ("  where options are:\n");
  print_info ("     -i mesh         = scan this mesh instead of the default template (no posing then)\n");
  print_info ("     -pose name      = pose preset: rest t_pose arms_raised walking knee_raised arms_crossed crouch,\n"
              "                       issue 19's classes: arms_up hands_joined_overhead tree_pose heel_to_buttock\n"
              "                       kneeling_arms_raised deep_squat lunge_arm_overhead hands_on_hips fighting_stance,\n"
              "                       random (with -pose_seed), or all / hard (with -vis/-screenshot: the first seven /\n"
              "                       the nine of issue 19 side by side)\n");
  print_info ("     -bvh file.bvh   = pose from a motion-capture clip instead (retargeted onto the template's rig,\n"
              "                       doc/simulation.md), e.g. /usr/share/assimp/models/BVH/01_01.bvh\n");
  print_info ("     -frame n        = frame of -bvh, 0-based (default: "); print_value ("0"); print_info (")\n");
  print_info ("     -frames \"a b c\" = with -bvh and -vis/-screenshot: those frames side by side\n");
  print_info ("     -pose_seed n    = seed of -pose random (default: "); print_value ("1"); print_info (")\n");
  print_info ("     -pose_amount a  = fraction of the joint ranges for -pose random, 0..1 (default: "); print_value ("0.7"); print_info (")\n");
  print_info ("     -shape s        = body shape: template, another (another person), random (default: "); print_value ("template"); print_info (")\n");
  print_info ("     -shape_seed n   = seed of -shape random (default: "); print_value ("1"); print_info (")\n");
  print_info ("     -cameras c      = front (1 camera), three (120 deg apart), complete (whole surface) (default: "); print_value ("front"); print_info (")\n");
  print_info ("     -distance d     = minimum camera distance in metres (default: "); print_value ("2.5"); print_info (")\n");
  print_info ("     -points n       = points in the output, 0 = all visible (default: "); print_value ("20000"); print_info (")\n");
  print_info ("     -sigma mm       = isotropic Gaussian noise sigma in millimetres (default: "); print_value ("0"); print_info (")\n");
  print_info ("     -depth_noise 0/1 = Kinect-like depth noise along the rays + depth quantisation (default: "); print_value ("0"); print_info (")\n");
  print_info ("     -outliers f     = fraction of points displaced as outliers, 0..1 (default: "); print_value ("0"); print_info (")\n");
  print_info ("     -outlier_distance mm = largest outlier displacement (default: "); print_value ("150"); print_info (")\n");
  print_info ("     -motion m       = none, random (with -motion_seed), or \"r00 r01 r02 tx r10 ... tz\" (3x4, metres) (default: "); print_value ("none"); print_info (")\n");
  print_info ("     -motion_seed n  = seed of -motion random (default: "); print_value ("1"); print_info (")\n");
  print_info ("     -seed n         = seed of sampling and noise (default: "); print_value ("1"); print_info (")\n");
  print_info ("     -unit m/cm/mm   = length unit of the input mesh (default: "); print_value ("m"); print_info (")\n");
  print_info ("     -vis            = show the mesh, the camera frusta and the simulated points\n");
  print_info ("     -screenshot f.png = render that view to f.png and exit (needs a display: xvfb-run -a)\n");
  print_info ("     -h              = this help\n");
}

std::string
stem (const std::string& path)
{
  const std::size_t dot = path.rfind ('.');
  return dot == std::string::npos ? path : path.substr (0, dot);
}

// One camera frustum as 8 lines from the centre to the image corners at depth d, and the rim.
void
addFrustum (pcl::visualization::PCLVisualizer& v, const autopose::DepthCamera& cam, const Eigen::Isometry3d& motion,
            double depth, const std::string& id)
{
  const double us[4] = {0, static_cast<double> (cam.width), static_cast<double> (cam.width), 0};
  const double vs[4] = {0, 0, static_cast<double> (cam.height), static_cast<double> (cam.height)};
  pcl::PointXYZ corner[4];
  const Eigen::Vector3d c = motion * cam.centre ();
  const pcl::PointXYZ apex (static_cast<float> (c.x ()), static_cast<float> (c.y ()), static_cast<float> (c.z ()));
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d pc ((us[k] - cam.cx) / cam.fx * depth, (vs[k] - cam.cy) / cam.fy * depth, depth);
    const Eigen::Vector3d p = motion * (cam.camera_to_world * pc);
    corner[k] = pcl::PointXYZ (static_cast<float> (p.x ()), static_cast<float> (p.y ()), static_cast<float> (p.z ()));
  }
  for (int k = 0; k < 4; ++k) {
    v.addLine (apex, corner[k], 0.1, 0.3, 0.9, id + "_ray" + std::to_string (k));
    v.addLine (corner[k], corner[(k + 1) % 4], 0.1, 0.3, 0.9, id + "_rim" + std::to_string (k));
  }
}

void
addMesh (pcl::visualization::PCLVisualizer& v, const autopose::TriangleMesh& mesh, const std::string& id, double opacity)
{
  pcl::PolygonMesh pm;
  autopose::toPolygonMesh (mesh, pm);
  v.addPolygonMesh (pm, id);
  v.setPointCloudRenderingProperties (pcl::visualization::PCL_VISUALIZER_COLOR, 0.85, 0.75, 0.65, id);
  v.setPointCloudRenderingProperties (pcl::visualization::PCL_VISUALIZER_OPACITY, opacity, id);
}

} // namespace

/** The tool; main runs it through autopose::runToolMain (any exception: a sentence, exit 1). */
static int
runTool (int argc, char** argv)
{
  if (argc < 2 || find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help")) {
    printHelp (argv[0]);
    return (argc < 2 ? 1 : 0);
  }
  static const autopose::CommandLineOptions command_line{{"-bvh", "-cameras", "-depth_noise", "-frame", "-frames", "-distance", "-i", "-motion", "-motion_seed", "-outlier_distance", "-outliers", "-points", "-pose", "-pose_amount", "-pose_seed", "-screenshot", "-seed", "-shape", "-shape_seed", "-sigma", "-unit"}, {"-vis"}};
  if (const std::string bad = autopose::checkCommandLine (argc, argv, command_line); !bad.empty ()) {
    pcl::console::print_error ("%s\n", bad.c_str ());
    return 1;
  }
  const std::vector<int> pcd = parse_file_extension_argument (argc, argv, ".pcd");
  std::string input, pose_name, shape_name = "template", cameras_name = "front", motion_arg = "none", unit_name = "m";
  std::string screenshot, bvh, frames_arg;
  int frame = 0;
  int pose_seed = 1, shape_seed = 1, motion_seed = 1, seed = 1, points = 20000, depth_noise = 0;
  double pose_amount = 0.7, distance = 2.5, sigma_mm = 0.0, outliers = 0.0, outlier_mm = 150.0;
  parse_argument (argc, argv, "-i", input);
  parse_argument (argc, argv, "-pose", pose_name);
  parse_argument (argc, argv, "-bvh", bvh);
  autopose::parseOption (argc, argv, "-frame", frame, 0, 10000000);
  parse_argument (argc, argv, "-frames", frames_arg);
  autopose::parseOption (argc, argv, "-pose_seed", pose_seed, 0, 2147483647);
  autopose::parseOption (argc, argv, "-pose_amount", pose_amount, 0.0, 1.0);
  parse_argument (argc, argv, "-shape", shape_name);
  autopose::parseOption (argc, argv, "-shape_seed", shape_seed, 0, 2147483647);
  parse_argument (argc, argv, "-cameras", cameras_name);
  autopose::parseOption (argc, argv, "-distance", distance, 0.1, 100.0);
  autopose::parseOption (argc, argv, "-points", points, 100, 2000000);
  autopose::parseOption (argc, argv, "-sigma", sigma_mm, 0.0, 500.0);
  autopose::parseOption (argc, argv, "-depth_noise", depth_noise, 0, 1);
  autopose::parseOption (argc, argv, "-outliers", outliers, 0.0, 1.0);
  autopose::parseOption (argc, argv, "-outlier_distance", outlier_mm, 0.0, 10000.0);
  parse_argument (argc, argv, "-motion", motion_arg);
  autopose::parseOption (argc, argv, "-motion_seed", motion_seed, 0, 2147483647);
  autopose::parseOption (argc, argv, "-seed", seed, 0, 2147483647);
  parse_argument (argc, argv, "-unit", unit_name);
  parse_argument (argc, argv, "-screenshot", screenshot);
  const bool vis = find_switch (argc, argv, "-vis") || !screenshot.empty ();
  if (!autopose::tools::displayAvailable (vis || !screenshot.empty ()))
    return 1;
  if (!bvh.empty () && !pose_name.empty ()) {
    print_error ("-bvh and -pose both choose the pose; give one.\n");
    return 1;
  }
  if (!frames_arg.empty () && bvh.empty ()) {
    print_error ("-frames needs -bvh file.bvh.\n");
    return 1;
  }
  std::vector<int> gallery_frames;
  {
    std::istringstream in (frames_arg);
    int f;
    while (in >> f)
      gallery_frames.push_back (f);
    if (!frames_arg.empty () && (gallery_frames.empty () || !in.eof ())) {
      print_error ("-frames needs frame numbers separated by spaces, e.g. \"0 500 1000\" (got '%s').\n", frames_arg.c_str ());
      return 1;
    }
  }
  const bool all_poses = pose_name == "all" || pose_name == "hard" || !gallery_frames.empty ();
  if (pcd.size () != 1 && !all_poses) {
    print_error ("Need exactly one output file ending in .pcd (got %zu).\n", pcd.size ());
    printHelp (argv[0]);
    return 1;
  }
  if (all_poses && !vis) {
    print_error ("-pose all / hard and -frames only make a picture: add -vis or -screenshot f.png.\n");
    return 1;
  }
  if (points < 0 || pose_seed < 0 || shape_seed < 0 || motion_seed < 0 || seed < 0) {
    print_error ("-points and the seeds must be >= 0.\n");
    return 1;
  }
  if (!(pose_amount >= 0.0 && pose_amount <= 1.0)) {
    print_error ("-pose_amount must be in [0, 1] (got %g).\n", pose_amount);
    return 1;
  }
  if (!(sigma_mm >= 0.0) || !(outlier_mm >= 0.0) || !(outliers >= 0.0 && outliers <= 1.0) || !(distance > 0.0)) {
    print_error ("-sigma and -outlier_distance must be >= 0, -outliers in [0, 1], -distance > 0.\n");
    return 1;
  }

  try {
    const autopose::LengthUnit unit = autopose::parseLengthUnit (unit_name);
    const double mm = 1.0 / unit.to_millimetres;  // one millimetre in mesh units
    TicToc tt;
    tt.tic ();
    autopose::TriangleMesh mesh;
    bool posed = false;
    std::vector<autopose::TriangleMesh> gallery;  // -pose all, -frames
    std::vector<std::string> gallery_names;
    if (!input.empty ()) {
      if (!pose_name.empty () || !bvh.empty () || shape_name != "template") {
        print_error ("-pose, -bvh and -shape need the default template (it has the skeleton); drop -i %s.\n", input.c_str ());
        return 1;
      }
      mesh = autopose::loadMesh (input);
    }
    else if (pose_name.empty () && bvh.empty () && shape_name == "template")
      mesh = autopose::loadDefaultTemplate ();
    else {
      const autopose::PoseableTemplate poseable = autopose::PoseableTemplate::fromDefaultTemplate ();
      autopose::ShapeVariation shape;
      if (shape_name == "another")
        shape = autopose::ShapeVariation::anotherPerson ();
      else if (shape_name == "random")
        shape = autopose::ShapeVariation::random (static_cast<std::uint64_t> (shape_seed));
      else if (shape_name != "template") {
        print_error ("Unknown -shape '%s'; use template, another or random.\n", shape_name.c_str ());
        return 1;
      }
      std::unique_ptr<autopose::MotionClip> clip;
      std::unique_ptr<autopose::MotionRetargeter> motion;
      if (!bvh.empty ()) {
        clip = std::make_unique<autopose::MotionClip> (autopose::loadMotionClip (bvh));
        motion = std::make_unique<autopose::MotionRetargeter> (poseable, *clip);
        print_info ("Motion "); print_value ("%s", bvh.c_str ()); print_info (": "); print_value ("%d", clip->numFrames ());
        print_info (" frames, "); print_value ("%s", motion->mapping ().convention.c_str ());
        print_info (", scale %.4f\n", motion->scale ());
        for (int f : gallery_frames.empty () ? std::vector<int>{frame} : gallery_frames)
          if (f < 0 || f >= clip->numFrames ()) {
            print_error ("-frame %d is outside the clip's frames 0 .. %d (%s).\n", f, clip->numFrames () - 1, bvh.c_str ());
            return 1;
          }
      }
      if (all_poses && motion) {
        for (int f : gallery_frames) {
          gallery.push_back (poseable.posed (motion->pose (f), shape));
          gallery_names.push_back ("frame " + std::to_string (f));
        }
      }
      else if (all_poses) {
        gallery_names = pose_name == "hard" ? autopose::PoseableTemplate::hardPresetNames () : autopose::PoseableTemplate::presetNames ();
        for (const auto& name : gallery_names)
          gallery.push_back (poseable.posed (poseable.presetPose (name), shape));
      }
      else {
        autopose::Pose pose;
        if (motion)
          pose = motion->pose (frame);
        else if (pose_name == "random")
          pose = poseable.randomPose (static_cast<std::uint64_t> (pose_seed), pose_amount);
        else if (!pose_name.empty ())
          pose = poseable.presetPose (pose_name);
        mesh = poseable.posed (pose, shape);
        posed = true;
      }
    }

    if (all_poses) {
      autopose::tools::quietVtkWarnings ();
      pcl::visualization::PCLVisualizer viewer ("autopose_simulate: pose presets");
      const autopose::tools::VisualizerTeardown teardown (viewer);
      viewer.setBackgroundColor (1, 1, 1);
      const auto& names = gallery_names;
      for (std::size_t k = 0; k < gallery.size (); ++k) {
        autopose::TriangleMesh m = gallery[k];
        // Side by side: each body's box centred on its slot (a clip's frames wander about).
        const Eigen::RowVector3d centre = 0.5 * (m.vertices.colwise ().minCoeff () + m.vertices.colwise ().maxCoeff ());
        m.vertices.col (0).array () += 1.3 * static_cast<double> (k) - centre.x ();
        m.vertices.col (2).array () -= centre.z ();
        addMesh (viewer, m, "pose_" + names[k], 1.0);
        const Eigen::Vector3d lo = m.vertices.colwise ().minCoeff ().transpose ();
        viewer.addText3D (names[k], pcl::PointXYZ (static_cast<float> (1.3 * k - 0.35), -0.15f, 0.0f), 0.08, 0.1, 0.1, 0.1,
                          "label_" + names[k]);
        (void) lo;
      }
      const double cx = 1.3 * (static_cast<double> (gallery.size ()) - 1) / 2.0;
      viewer.setSize (1800, 560);
      viewer.setCameraPosition (cx, 0.9, 7.2, cx, 0.9, 0.0, 0.0, 1.0, 0.0);
      if (!screenshot.empty ()) {
        viewer.spinOnce (100);
        viewer.saveScreenshot (screenshot);
        print_info ("Wrote "); print_value ("%s\n", screenshot.c_str ());
      }
      else
        viewer.spin ();
      return 0;
    }

    const std::vector<autopose::DepthCamera> cameras = autopose::cameraPreset (cameras_name, mesh, distance * 1000.0 * mm);
    autopose::ScanOptions options;
    options.point_count = static_cast<std::size_t> (points);
    options.seed = static_cast<std::uint64_t> (seed);
    options.noise.sigma = sigma_mm * mm;
    options.noise.depth_camera = depth_noise != 0;
    options.noise.outlier_fraction = outliers;
    options.noise.outlier_distance = outlier_mm * mm;
    if (motion_arg == "random")
      options.motion = autopose::randomRigidMotion (static_cast<std::uint64_t> (motion_seed), 1000.0 * mm);
    else if (motion_arg != "none") {
      std::istringstream in (motion_arg);
      Eigen::Matrix4d m = Eigen::Matrix4d::Identity ();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c)
          if (!(in >> m (r, c))) {
            print_error ("-motion needs none, random, or 12 numbers \"r00 r01 r02 tx r10 r11 r12 ty r20 r21 r22 tz\" (got '%s').\n",
                         motion_arg.c_str ());
            return 1;
          }
      const Eigen::Matrix3d r = m.topLeftCorner<3, 3> ();
      if (!((r * r.transpose () - Eigen::Matrix3d::Identity ()).cwiseAbs ().maxCoeff () < 1e-6) || !(r.determinant () > 0.0)) {
        print_error ("-motion: the 3x3 part is not a rotation (orthonormal, determinant +1).\n");
        return 1;
      }
      options.motion.matrix () = m;
    }
    const autopose::SimulatedScan scan = autopose::simulateScan (mesh, cameras, options);

    const std::string out = argv[pcd[0]];
    autopose::saveCloudPCD (out, *autopose::scanToCloud (scan));
    autopose::saveScanGroundTruth (stem (out) + "_gt.txt", scan);
    if (posed) {
      autopose::saveMeshPLY (stem (out) + "_posed.ply", mesh);
      // The same mesh moved like the scan: where every template vertex truly lies in the scan's
      // frame, ready for autopose_pose -truth.
      autopose::TriangleMesh truth = mesh;
      for (Eigen::Index i = 0; i < truth.numVertices (); ++i)
        truth.vertices.row (i) = (scan.motion * mesh.vertices.row (i).transpose ()).transpose ();
      autopose::saveMeshPLY (stem (out) + "_truth.ply", truth);
    }

    print_info ("Scanned "); print_value ("%lld", static_cast<long long> (mesh.numVertices ()));
    print_info (" vertices with "); print_value ("%zu", cameras.size ()); print_info (" camera(s)");
    if (!cameras.empty ())
      print_info (" at distance %.0f mm", (cameras[0].centre () - 0.5 * (mesh.vertices.colwise ().minCoeff () + mesh.vertices.colwise ().maxCoeff ()).transpose ()).norm () * unit.to_millimetres);
    print_info ("\n  visible points "); print_value ("%zu", scan.visible_points);
    print_info (", written "); print_value ("%zu", scan.size ());
    print_info (", outliers "); print_value ("%zu", static_cast<std::size_t> (std::count (scan.outlier.begin (), scan.outlier.end (), 1)));
    const Eigen::AngleAxisd aa (scan.motion.linear ());
    print_info ("\n  rigid motion: rotation "); print_value ("%.1f deg", aa.angle () * 180.0 / M_PI);
    print_info (", translation "); print_value ("%.0f %.0f %.0f mm", scan.motion.translation ().x () * unit.to_millimetres,
                                                 scan.motion.translation ().y () * unit.to_millimetres,
                                                 scan.motion.translation ().z () * unit.to_millimetres);
    print_info ("\n  wrote "); print_value ("%s", out.c_str ()); print_info (", "); print_value ("%s_gt.txt", stem (out).c_str ());
    if (posed) {
      print_info (", "); print_value ("%s_posed.ply", stem (out).c_str ());
      print_info (", "); print_value ("%s_truth.ply", stem (out).c_str ());
    }
    print_info (" in "); print_value ("%.0f ms\n", tt.toc ());

    if (vis) {
      autopose::tools::quietVtkWarnings ();
      pcl::visualization::PCLVisualizer viewer ("autopose_simulate");
      const autopose::tools::VisualizerTeardown teardown (viewer);
      viewer.setBackgroundColor (1, 1, 1);
      autopose::TriangleMesh moved = mesh;
      for (Eigen::Index i = 0; i < moved.numVertices (); ++i)
        moved.vertices.row (i) = (scan.motion * mesh.vertices.row (i).transpose ()).transpose ();
      addMesh (viewer, moved, "mesh", 0.35);
      const auto cloud = autopose::scanToCloud (scan);
      viewer.addPointCloud<pcl::PointXYZ> (cloud, pcl::visualization::PointCloudColorHandlerCustom<pcl::PointXYZ> (cloud, 220, 30, 30), "scan");
      viewer.setPointCloudRenderingProperties (pcl::visualization::PCL_VISUALIZER_POINT_SIZE, 2, "scan");
      for (std::size_t c = 0; c < cameras.size (); ++c)
        addFrustum (viewer, cameras[c], scan.motion, 0.6 * 1000.0 * mm, "camera" + std::to_string (c));
      // View from the front and above, far enough to see the cameras.
      const Eigen::Vector3d centre = scan.motion * (0.5 * (mesh.vertices.colwise ().minCoeff () + mesh.vertices.colwise ().maxCoeff ()).transpose ());
      // One camera: from the side, so that the unseen back shows as bare mesh.
      const Eigen::Vector3d front = scan.motion.linear () * (cameras.size () == 1 ? Eigen::Vector3d (1.0, 0.0, 0.6)
                                                                                 : Eigen::Vector3d (0.35, 0.0, 1.0)).normalized ();
      const double back = cameras.size () > 1 ? 7.0 : 5.0;
      const Eigen::Vector3d eye = centre + back * 1000.0 * mm * front + scan.motion.linear () * Eigen::Vector3d (0, 2.5 * 1000.0 * mm, 0);
      const Eigen::Vector3d up = scan.motion.linear () * Eigen::Vector3d::UnitY ();
      viewer.setSize (1280, 960);
      viewer.setCameraPosition (eye.x (), eye.y (), eye.z (), centre.x (), centre.y (), centre.z (), up.x (), up.y (), up.z ());
      if (!screenshot.empty ()) {
        viewer.spinOnce (100);
        viewer.saveScreenshot (screenshot);
        print_info ("Wrote "); print_value ("%s\n", screenshot.c_str ());
      }
      else
        viewer.spin ();
    }
  }
  catch (const pcl::PCLException& e) {
    print_error ("%s\n", e.what ());
    return 1;
  }
  return 0;
}

int
main (int argc, char** argv)
{
  return autopose::runToolMain (argc, argv, runTool);
}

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
#include "simulate_view.h"
#include "tool_run.h"

#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

using namespace pcl::console;
using autopose::tools::kGoOn;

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

/** The command line once parsed. */
struct Arguments
{
  std::string input, pose_name, shape_name = "template", cameras_name = "front", motion_arg = "none", unit_name = "m";
  std::string screenshot, bvh, frames_arg, out;
  std::vector<double> motion_values;  ///< -motion's 12 numbers, row-major 3x4
  int frame = 0;
  int pose_seed = 1, shape_seed = 1, motion_seed = 1, seed = 1, points = 20000, depth_noise = 0;
  double pose_amount = 0.7, distance = 2.5, sigma_mm = 0.0, outliers = 0.0, outlier_mm = 150.0;
  bool vis = false;
  bool all_poses = false;           ///< -pose all / hard or -frames: a picture of several bodies
  std::vector<int> gallery_frames;  ///< -frames
};

/** Reads and checks the command line. \return kGoOn, or the exit code (help, or a message printed) */
int
parseArguments (int argc, char** argv, Arguments& a)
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
  parse_argument (argc, argv, "-i", a.input);
  parse_argument (argc, argv, "-pose", a.pose_name);
  parse_argument (argc, argv, "-bvh", a.bvh);
  autopose::parseOption (argc, argv, "-frame", a.frame, 0, 10000000);
  parse_argument (argc, argv, "-frames", a.frames_arg);
  autopose::parseOption (argc, argv, "-pose_seed", a.pose_seed, 0, 2147483647);
  autopose::parseOption (argc, argv, "-pose_amount", a.pose_amount, 0.0, 1.0);
  parse_argument (argc, argv, "-shape", a.shape_name);
  autopose::parseOption (argc, argv, "-shape_seed", a.shape_seed, 0, 2147483647);
  parse_argument (argc, argv, "-cameras", a.cameras_name);
  autopose::parseOption (argc, argv, "-distance", a.distance, 0.1, 100.0);
  // 0 keeps every visible point (the help's "0 = all visible"); below 100 a scan is no body.
  if (autopose::parseOption (argc, argv, "-points", a.points, 0, 2000000) && a.points > 0 && a.points < 100) {
    print_error ("The option -points is %d: give 0 (every visible point) or a count in 100..2000000.\n", a.points);
    return 1;
  }
  autopose::parseOption (argc, argv, "-sigma", a.sigma_mm, 0.0, 500.0);
  autopose::parseOption (argc, argv, "-depth_noise", a.depth_noise, 0, 1);
  autopose::parseOption (argc, argv, "-outliers", a.outliers, 0.0, 1.0);
  autopose::parseOption (argc, argv, "-outlier_distance", a.outlier_mm, 0.0, 10000.0);
  parse_argument (argc, argv, "-motion", a.motion_arg);
  // 12 numbers, each within 1e4 units: farther, a float coordinate's step exceeds 1 mm of a metre scan.
  try {
    if (a.motion_arg != "none" && a.motion_arg != "random")
      autopose::parseRealListOption (argc, argv, "-motion", a.motion_values, 12, -1e4, 1e4);
  }
  catch (const autopose::InputError& e) {
    print_error ("%s -motion is none, random, or \"r00 r01 r02 tx r10 r11 r12 ty r20 r21 r22 tz\".\n", e.what ());
    return 1;
  }
  autopose::parseOption (argc, argv, "-motion_seed", a.motion_seed, 0, 2147483647);
  autopose::parseOption (argc, argv, "-seed", a.seed, 0, 2147483647);
  parse_argument (argc, argv, "-unit", a.unit_name);
  parse_argument (argc, argv, "-screenshot", a.screenshot);
  a.vis = find_switch (argc, argv, "-vis") || !a.screenshot.empty ();
  if (!autopose::tools::displayAvailable (a.vis || !a.screenshot.empty ()))
    return 1;
  if (!a.bvh.empty () && !a.pose_name.empty ()) {
    print_error ("-bvh and -pose both choose the pose; give one.\n");
    return 1;
  }
  if (!a.frames_arg.empty () && a.bvh.empty ()) {
    print_error ("-frames needs -bvh file.bvh.\n");
    return 1;
  }
  std::istringstream in (a.frames_arg);
  int f;
  while (in >> f)
    a.gallery_frames.push_back (f);
  if (!a.frames_arg.empty () && (a.gallery_frames.empty () || !in.eof ())) {
    print_error ("-frames needs frame numbers separated by spaces, e.g. \"0 500 1000\" (got '%s').\n", a.frames_arg.c_str ());
    return 1;
  }
  a.all_poses = a.pose_name == "all" || a.pose_name == "hard" || !a.gallery_frames.empty ();
  if (pcd.size () != 1 && !a.all_poses) {
    print_error ("Need exactly one output file ending in .pcd (got %zu).\n", pcd.size ());
    printHelp (argv[0]);
    return 1;
  }
  if (!pcd.empty ())
    a.out = argv[pcd[0]];
  if (a.all_poses && !a.vis) {
    print_error ("-pose all / hard and -frames only make a picture: add -vis or -screenshot f.png.\n");
    return 1;
  }
  if (a.points < 0 || a.pose_seed < 0 || a.shape_seed < 0 || a.motion_seed < 0 || a.seed < 0) {
    print_error ("-points and the seeds must be >= 0.\n");
    return 1;
  }
  if (!(a.pose_amount >= 0.0 && a.pose_amount <= 1.0)) {
    print_error ("-pose_amount must be in [0, 1] (got %g).\n", a.pose_amount);
    return 1;
  }
  if (!(a.sigma_mm >= 0.0) || !(a.outlier_mm >= 0.0) || !(a.outliers >= 0.0 && a.outliers <= 1.0) || !(a.distance > 0.0)) {
    print_error ("-sigma and -outlier_distance must be >= 0, -outliers in [0, 1], -distance > 0.\n");
    return 1;
  }
  return kGoOn;
}

/** What is scanned: one mesh (posed or not), or the bodies of a gallery picture. */
struct Bodies
{
  autopose::TriangleMesh mesh;
  bool posed = false;                         ///< mesh is the default template posed (its truth is written)
  std::vector<autopose::TriangleMesh> gallery;  ///< -pose all / hard, -frames
  std::vector<std::string> gallery_names;
};

/** The motion clip of -bvh retargeted onto the template, with its frames checked.
  * \return kGoOn, or 1 with a message */
int
loadMotion (const Arguments& a, const autopose::PoseableTemplate& poseable, std::unique_ptr<autopose::MotionClip>& clip,
            std::unique_ptr<autopose::MotionRetargeter>& motion)
{
  clip = std::make_unique<autopose::MotionClip> (autopose::loadMotionClip (a.bvh));
  motion = std::make_unique<autopose::MotionRetargeter> (poseable, *clip);
  print_info ("Motion "); print_value ("%s", a.bvh.c_str ()); print_info (": "); print_value ("%d", clip->numFrames ());
  print_info (" frames, "); print_value ("%s", motion->mapping ().convention.c_str ());
  print_info (", scale %.4f\n", motion->scale ());
  for (int f : a.gallery_frames.empty () ? std::vector<int>{a.frame} : a.gallery_frames)
    if (f < 0 || f >= clip->numFrames ()) {
      print_error ("-frame %d is outside the clip's frames 0 .. %d (%s).\n", f, clip->numFrames () - 1, a.bvh.c_str ());
      return 1;
    }
  return kGoOn;
}

/** The default template posed by -pose, -bvh and -shape (one body, or the gallery's).
  * \return kGoOn, or 1 with a message */
int
poseTemplate (const Arguments& a, Bodies& bodies)
{
  const autopose::PoseableTemplate poseable = autopose::PoseableTemplate::fromDefaultTemplate ();
  autopose::ShapeVariation shape;
  if (a.shape_name == "another")
    shape = autopose::ShapeVariation::anotherPerson ();
  else if (a.shape_name == "random")
    shape = autopose::ShapeVariation::random (static_cast<std::uint64_t> (a.shape_seed));
  else if (a.shape_name != "template") {
    print_error ("Unknown -shape '%s'; use template, another or random.\n", a.shape_name.c_str ());
    return 1;
  }
  std::unique_ptr<autopose::MotionClip> clip;
  std::unique_ptr<autopose::MotionRetargeter> motion;
  if (!a.bvh.empty ())
    if (const int stop = loadMotion (a, poseable, clip, motion); stop != kGoOn)
      return stop;
  if (a.all_poses && motion) {
    for (int f : a.gallery_frames) {
      bodies.gallery.push_back (poseable.posed (motion->pose (f), shape));
      bodies.gallery_names.push_back ("frame " + std::to_string (f));
    }
  }
  else if (a.all_poses) {
    bodies.gallery_names = a.pose_name == "hard" ? autopose::PoseableTemplate::hardPresetNames () : autopose::PoseableTemplate::presetNames ();
    for (const auto& name : bodies.gallery_names)
      bodies.gallery.push_back (poseable.posed (poseable.presetPose (name), shape));
  }
  else {
    autopose::Pose pose;
    if (motion)
      pose = motion->pose (a.frame);
    else if (a.pose_name == "random")
      pose = poseable.randomPose (static_cast<std::uint64_t> (a.pose_seed), a.pose_amount);
    else if (!a.pose_name.empty ())
      pose = poseable.presetPose (a.pose_name);
    bodies.mesh = poseable.posed (pose, shape);
    bodies.posed = true;
  }
  return kGoOn;
}

/** The mesh of -i, the default template, or the template posed. \return kGoOn, or 1 with a message */
int
makeBodies (const Arguments& a, Bodies& bodies)
{
  if (!a.input.empty ()) {
    if (!a.pose_name.empty () || !a.bvh.empty () || a.shape_name != "template") {
      print_error ("-pose, -bvh and -shape need the default template (it has the skeleton); drop -i %s.\n", a.input.c_str ());
      return 1;
    }
    bodies.mesh = autopose::loadMesh (a.input);
    return kGoOn;
  }
  if (a.pose_name.empty () && a.bvh.empty () && a.shape_name == "template") {
    bodies.mesh = autopose::loadDefaultTemplate ();
    return kGoOn;
  }
  return poseTemplate (a, bodies);
}

/** The scan's options: count, seed, noise, and the rigid motion of -motion.
  * \param[in] mm one millimetre in mesh units \return kGoOn, or 1 with a message */
int
scanOptions (const Arguments& a, double mm, autopose::ScanOptions& options)
{
  options.point_count = static_cast<std::size_t> (a.points);
  options.seed = static_cast<std::uint64_t> (a.seed);
  options.noise.sigma = a.sigma_mm * mm;
  options.noise.depth_camera = a.depth_noise != 0;
  options.noise.outlier_fraction = a.outliers;
  options.noise.outlier_distance = a.outlier_mm * mm;
  if (a.motion_arg == "random") {
    options.motion = autopose::randomRigidMotion (static_cast<std::uint64_t> (a.motion_seed), 1000.0 * mm);
    return kGoOn;
  }
  if (a.motion_arg == "none")
    return kGoOn;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity ();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      m (r, c) = a.motion_values[static_cast<std::size_t> (4 * r + c)];
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3> ();
  if (!((r * r.transpose () - Eigen::Matrix3d::Identity ()).cwiseAbs ().maxCoeff () < 1e-6) || !(r.determinant () > 0.0)) {
    print_error ("-motion: the 3x3 part is not a rotation (orthonormal, determinant +1).\n");
    return 1;
  }
  options.motion.matrix () = m;
  return kGoOn;
}

/** The cloud, its ground truth and, for a posed template, the posed mesh and its truth (the same
  * mesh moved like the scan: where every template vertex truly lies in the scan's frame, ready for
  * autopose_pose -truth). */
void
writeOutputs (const std::string& out, const Bodies& bodies, const autopose::SimulatedScan& scan)
{
  autopose::saveCloudPCD (out, *autopose::scanToCloud (scan));
  autopose::saveScanGroundTruth (stem (out) + "_gt.txt", scan);
  if (!bodies.posed)
    return;
  autopose::saveMeshPLY (stem (out) + "_posed.ply", bodies.mesh);
  autopose::TriangleMesh truth = bodies.mesh;
  for (Eigen::Index i = 0; i < truth.numVertices (); ++i)
    truth.vertices.row (i) = (scan.motion * bodies.mesh.vertices.row (i).transpose ()).transpose ();
  autopose::saveMeshPLY (stem (out) + "_truth.ply", truth);
}

/** What was scanned and written, lengths in millimetres. \param[in] ms the time taken */
void
printReport (const std::string& out, const Bodies& bodies, const autopose::SimulatedScan& scan,
             const std::vector<autopose::DepthCamera>& cameras, const autopose::LengthUnit& unit, double ms)
{
  const autopose::TriangleMesh& mesh = bodies.mesh;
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
  if (bodies.posed) {
    print_info (", "); print_value ("%s_posed.ply", stem (out).c_str ());
    print_info (", "); print_value ("%s_truth.ply", stem (out).c_str ());
  }
  print_info (" in "); print_value ("%.0f ms\n", ms);
}

/** The tool once its arguments are checked: the bodies, then their picture, or their scan written
  * and reported (and shown). */
int
simulate (const Arguments& a)
{
  const autopose::LengthUnit unit = autopose::parseLengthUnit (a.unit_name);
  const double mm = 1.0 / unit.to_millimetres;  // one millimetre in mesh units
  TicToc tt;
  tt.tic ();
  Bodies bodies;
  if (const int stop = makeBodies (a, bodies); stop != kGoOn)
    return stop;
  if (a.all_poses) {
    autopose::tools::showGallery (bodies.gallery, bodies.gallery_names, a.screenshot);
    return 0;
  }
  const std::vector<autopose::DepthCamera> cameras = autopose::cameraPreset (a.cameras_name, bodies.mesh, a.distance * 1000.0 * mm);
  autopose::ScanOptions options;
  if (const int stop = scanOptions (a, mm, options); stop != kGoOn)
    return stop;
  const autopose::SimulatedScan scan = autopose::simulateScan (bodies.mesh, cameras, options);
  writeOutputs (a.out, bodies, scan);
  printReport (a.out, bodies, scan, cameras, unit, tt.toc ());
  if (a.vis)
    autopose::tools::showScan (bodies.mesh, scan, cameras, mm, a.screenshot);
  return 0;
}

} // namespace

int
main (int argc, char** argv)
{
  // Every exception the tool lets out becomes a sentence, exit 1.
  return autopose::runToolMain (argc, argv, [] (int argc, char** argv) {
    return autopose::tools::parseThenRun<Arguments> (argc, argv, parseArguments, simulate);
  });
}

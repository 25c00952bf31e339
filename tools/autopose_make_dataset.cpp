// autopose_make_dataset: regenerates the benchmark set of simulated scans with exact ground
// truth (doc/simulation.md): the default template in every pose preset and in 20 seeded random
// poses, "another person" by shape variation, one and three cameras, clean and Gaussian noise,
// a rigid motion on every case. Deterministic: the same build writes the same bytes.

#include <autopose/common/tool_main.h>
#include <autopose/common/command_line.h>
#include <autopose/common/cloud_io.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/progress.h>
#include <autopose/simulation/dataset_manifest.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/scan_simulation.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>

#include "tool_run.h"

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

using namespace pcl::console;
using autopose::tools::kGoOn;

namespace {

void
printHelp (const char* name)
{
  print_error ("Syntax is: %s out_dir <options>\n", name);
  print_info ("  Writes the simulated benchmark set into out_dir: manifest.tsv (one line per case), template.ply,\n"
              "  template_extremities.txt, meshes/*.ply (posed meshes), scans/*.pcd (binary clouds),\n"
              "  truth/*_gt.txt (per-point ground truth). Format: doc/simulation.md.\n");
  print_info ("  where options are:\n");
  print_info ("     -points n   = points per scan (default: "); print_value ("20000"); print_info (")\n");
  print_info ("     -random n   = number of seeded random poses (default: "); print_value ("20"); print_info (")\n");
  print_info ("     -hard 0/1   = add issue 19's nine presets (PoseableTemplate::hardPresetNames) x {template,\n"
              "                   another person} x {front, three} x {clean, 5 mm} (default: "); print_value ("0"); print_info (": the set as before)\n");
  print_info ("     -h          = this help\n");
}

struct Group
{
  std::string pose;   // preset name or randomK
  std::string shape;  // template or another_person
  autopose::Pose value;
  std::vector<std::string> cameras;       // camera presets scanned
  std::vector<double> sigmas_three;       // noise levels (metres) with three cameras
  std::vector<double> sigmas_front;       // noise levels with the front camera
};

std::string
sigmaName (double sigma)
{
  if (sigma == 0.0)
    return "clean";
  char buf[32];
  std::snprintf (buf, sizeof (buf), "sigma%g", sigma * 1000.0);
  return buf;
}

/** The command line once parsed. */
struct Arguments
{
  std::string out;  ///< the dataset folder
  int points = 20000, random_poses = 20, hard = 0;
};

/** Reads and checks the command line. \return kGoOn, or the exit code (help, or a message printed) */
int
parseArguments (int argc, char** argv, Arguments& a)
{
  if (argc < 2 || find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help")) {
    printHelp (argv[0]);
    return (argc < 2 ? 1 : 0);
  }
  static const autopose::CommandLineOptions command_line{{"-hard", "-points", "-random"}, {}};
  if (const std::string bad = autopose::checkCommandLine (argc, argv, command_line); !bad.empty ()) {
    pcl::console::print_error ("%s\n", bad.c_str ());
    return 1;
  }
  const std::vector<std::string> files = autopose::positionalArguments (argc, argv, command_line);
  if (files.size () != 1) {
    print_error ("Expected one output folder (got %zu file arguments); see -h.\n", files.size ());
    return 1;
  }
  a.out = files[0];
  autopose::parseOption (argc, argv, "-hard", a.hard, 0, 1);
  autopose::parseOption (argc, argv, "-points", a.points, 100, 2000000);
  autopose::parseOption (argc, argv, "-random", a.random_poses, 0, 10000);
  if (a.points <= 0 || a.random_poses < 0) {
    print_error ("-points must be > 0 and -random >= 0 (got %d, %d).\n", a.points, a.random_poses);
    return 1;
  }
  return kGoOn;
}

namespace fs = std::filesystem;

/** The dataset folder and its meshes/, scans/ and truth/. \return false (with a message) when one
  * cannot be made */
bool
makeFolders (const std::string& out)
{
  std::error_code ec;
  for (const char* sub : {"", "meshes", "scans", "truth"}) {
    fs::create_directories (fs::path (out) / sub, ec);
    if (ec) {
      print_error ("Cannot create folder %s: %s\n", (fs::path (out) / sub).string ().c_str (), ec.message ().c_str ());
      return false;
    }
  }
  return true;
}

/** template.ply and the vertex indices of its five extremities. */
void
writeTemplate (const std::string& out, const autopose::PoseableTemplate& poseable)
{
  autopose::saveMeshPLY ((fs::path (out) / "template.ply").string (), poseable.restMesh ());
  FILE* f = std::fopen ((fs::path (out) / "template_extremities.txt").string ().c_str (), "wb");
  if (!f)
    throw autopose::FileError ("cannot write template_extremities.txt in " + out);
  const auto e = poseable.extremities ();
  std::fprintf (f, "# vertex indices (0-based) of the five extremities of template.ply; left = the person's own left (+X)\n");
  std::fprintf (f, "head_top %d\nleft_hand %d\nright_hand %d\nleft_foot %d\nright_foot %d\n", e.head_top, e.left_hand,
                e.right_hand, e.left_foot, e.right_foot);
  std::fclose (f);
}

/** The posed bodies and how each is scanned (doc/simulation.md): presets x {front, three} x
  * {clean, 2, 5, 10, 20 mm, depth camera}; another person: presets x {front, three} x {clean,
  * 5 mm}; random poses: three x {clean, 5 mm} and front x clean; -hard: issue 19's presets, both
  * shapes, x {front, three} x {clean, 5 mm}. */
std::vector<Group>
datasetGroups (const autopose::PoseableTemplate& poseable, int random_poses, bool hard)
{
  const std::vector<double> all_sigmas = {0.0, 0.002, 0.005, 0.010, 0.020};
  std::vector<Group> groups;
  for (const auto& name : autopose::PoseableTemplate::presetNames ())
    groups.push_back ({name, "template", poseable.presetPose (name), {"front", "three"}, all_sigmas, all_sigmas});
  for (const auto& name : autopose::PoseableTemplate::presetNames ())
    groups.push_back ({name, "another_person", poseable.presetPose (name), {"front", "three"}, {0.0, 0.005}, {0.0, 0.005}});
  for (int k = 0; k < random_poses; ++k)
    groups.push_back ({"random" + std::to_string (k), "template", poseable.randomPose (1000u + static_cast<std::uint64_t> (k), 0.7),
                       {"front", "three"}, {0.0, 0.005}, {0.0}});
  if (hard)
    for (const char* shape : {"template", "another_person"})
      for (const auto& name : autopose::PoseableTemplate::hardPresetNames ())
        groups.push_back ({name, shape, poseable.presetPose (name), {"front", "three"}, {0.0, 0.005}, {0.0, 0.005}});
  return groups;
}

/** One posed body: its mesh, and per camera setup its noise series of scans (one ground truth
  * for the series) added to cases. group_seed counts the camera setups of the whole dataset. */
void
scanGroup (const std::string& out, const autopose::PoseableTemplate& poseable, const Group& grp, int points,
           std::uint64_t& group_seed, std::vector<autopose::DatasetCase>& cases)
{
  const autopose::TriangleMesh mesh =
      poseable.posed (grp.value, grp.shape == "another_person" ? autopose::ShapeVariation::anotherPerson () : autopose::ShapeVariation ());
  const std::string mesh_name = "meshes/" + grp.pose + "_" + grp.shape + ".ply";
  autopose::saveMeshPLY ((fs::path (out) / mesh_name).string (), mesh);
  for (const auto& cam_name : grp.cameras) {
    ++group_seed;
    const auto cameras = autopose::cameraPreset (cam_name, mesh);
    autopose::ScanOptions options;
    options.point_count = static_cast<std::size_t> (points);
    options.seed = 7919u * group_seed;
    // A person anywhere within 1 m of the origin, facing any way, slightly tilted.
    options.motion = autopose::randomRigidMotion (options.seed);
    const std::string base = grp.pose + "_" + grp.shape + "_" + cam_name;
    const std::string gt_name = "truth/" + base + "_gt.txt";
    bool wrote_truth = false;
    std::vector<double> levels = cam_name == "three" ? grp.sigmas_three : grp.sigmas_front;
    // Presets of the template also get the Kinect-like depth-camera model (coded as -1).
    if (grp.shape == "template" && grp.pose.compare (0, 6, "random") != 0)
      levels.push_back (-1.0);
    for (double level : levels) {
      const bool depth = level < 0.0;
      const double sigma = depth ? 0.0 : level;
      options.noise = autopose::NoiseModel ();
      options.noise.sigma = sigma;
      options.noise.depth_camera = depth;
      const autopose::SimulatedScan scan = autopose::simulateScan (mesh, cameras, options);
      // Noise does not change which surface points are drawn (separate random streams), so
      // one ground-truth file serves the whole noise series of a pose and camera setup.
      if (!wrote_truth) {
        autopose::saveScanGroundTruth ((fs::path (out) / gt_name).string (), scan);
        wrote_truth = true;
      }
      autopose::DatasetCase c;
      c.name = base + "_" + (depth ? std::string ("depth_camera") : sigmaName (sigma));
      c.pose = grp.pose;
      c.shape = grp.shape;
      c.cameras = cam_name;
      c.noise = depth ? "depth_camera" : sigma == 0.0 ? "clean" : "gaussian";
      c.sigma = sigma;
      c.cloud = "scans/" + c.name + ".pcd";
      c.posed_mesh = mesh_name;
      c.ground_truth = gt_name;
      c.motion = scan.motion;
      c.points = scan.size ();
      autopose::saveCloudPCD ((fs::path (out) / c.cloud).string (), *autopose::scanToCloud (scan));
      cases.push_back (c);
    }
  }
}

/** The tool once its arguments are checked: folders, template, every body scanned, manifest. */
int
makeDataset (const Arguments& a)
{
  TicToc tt;
  tt.tic ();
  if (!makeFolders (a.out))
    return 1;
  const autopose::PoseableTemplate poseable = autopose::PoseableTemplate::fromDefaultTemplate ();
  writeTemplate (a.out, poseable);
  const std::vector<Group> groups = datasetGroups (poseable, a.random_poses, a.hard != 0);
  std::vector<autopose::DatasetCase> cases;
  std::uint64_t group_seed = 0;
  autopose::Progress progress ("autopose_make_dataset");
  progress.stage ("posing and scanning " + std::to_string (groups.size ()) + " bodies");
  for (std::size_t g = 0; g < groups.size (); ++g) {
    progress.fraction (static_cast<double> (g) / static_cast<double> (groups.size ()), groups[g].pose + " " + groups[g].shape);
    scanGroup (a.out, poseable, groups[g], a.points, group_seed, cases);
  }
  progress.finish ("all " + std::to_string (groups.size ()) + " bodies scanned");
  autopose::saveDatasetManifest ((fs::path (a.out) / "manifest.tsv").string (), cases);
  print_info ("Wrote "); print_value ("%zu", cases.size ()); print_info (" cases ("); print_value ("%zu", groups.size ());
  print_info (" posed meshes) to "); print_value ("%s/manifest.tsv", a.out.c_str ());
  print_info (" in "); print_value ("%.1f s\n", tt.toc () / 1000.0);
  return 0;
}

} // namespace

int
main (int argc, char** argv)
{
  // Every exception the tool lets out becomes a sentence, exit 1.
  return autopose::runToolMain (argc, argv, [] (int argc, char** argv) {
    return autopose::tools::parseThenRun<Arguments> (argc, argv, parseArguments, makeDataset);
  });
}

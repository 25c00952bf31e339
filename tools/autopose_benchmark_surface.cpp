// autopose_benchmark_surface: figures of the surface stage (paper §3.1, issue 21) on every test
// template (tools/benchmark_surface_templates.h: the default template, refined unevenly and
// evenly up to 1M triangles, reposed to a T-pose and to an A-pose with the hands near the thighs,
// HUMAN.blend, the closed meshes of ../shared/data): control mesh triangles / tets,
// self-intersections, inverted tets, MVC reconstruction error, bundle build time and peak memory
// (each bundle is built in a child process), the up axis found by -up auto, and whether a
// simulated scan of the template then poses (autopose_simulate + autopose_pose). Prints a table
// and writes it as Markdown (default doc/benchmark_surface.md).

#include <autopose/common/tool_main.h>
#include <autopose/common/command_line.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/mesh_validation.h>
#include <autopose/common/progress.h>
#include <autopose/common/units.h>
#include <autopose/registration/template_check.h>
#include <autopose/surface/control_mesh.h>
#include <autopose/surface/template_bundle.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include "benchmark_surface_templates.h"

#include <omp.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

using namespace pcl::console;

namespace {

// Figures of one template (plain values: sent from the child process through a pipe).
struct Figures
{
  long tv = 0, tf = 0, cv = 0, cf = 0, tets = 0, inverted = 0, self_intersections = -1;
  int attempts = 0, extremities = 0, up_axis = -1, up_sign = 0;
  double height = 0, mvc_max = 0, mvc_mean = 0;  // MVC error in the template's unit
  double t_check = 0, t_control = 0, t_volume = 0, t_weights = 0;
  double peak_mb = 0, cpu_s = 0;  // of the child process (all threads)
  bool ok = false;
  char error[512] = {0};
};

struct Pose
{
  bool run = false, posed = false;
  double vertex_mean = -1, scan_mean = -1;
  std::string note;
};

double
since (std::chrono::steady_clock::time_point t)
{
  return std::chrono::duration<double> (std::chrono::steady_clock::now () - t).count ();
}

// In the child: load the template as autopose_pose does, check it, build its bundle, measure,
// and leave the bundle in autopose_pose's cache.
Figures
buildAndMeasure (const std::string& path, const autopose::TemplateBundleOptions& options)
{
  Figures f;
  autopose::TriangleMesh mesh = autopose::loadMesh (path);
  autopose::requireTemplateMesh (mesh, path);
  f.tv = mesh.numVertices ();
  f.tf = mesh.numFaces ();
  f.height = autopose::boundingBoxExtent (mesh.vertices).maxCoeff ();
  auto start = std::chrono::steady_clock::now ();
  const autopose::registration::TemplateShapeCheck shape = autopose::registration::checkTemplateShape (mesh);
  f.t_check = since (start);
  f.extremities = shape.extremities;
  f.up_axis = shape.up_axis;
  f.up_sign = shape.up_sign;
  autopose::TemplateBundleTimings timings;
  const autopose::TemplateBundle b = autopose::buildTemplateBundle (mesh, options, &timings);
  f.t_control = timings.control_mesh;
  f.t_volume = timings.volume;
  f.t_weights = timings.weights;
  f.cv = b.control_mesh.numVertices ();
  f.cf = b.control_mesh.numFaces ();
  f.tets = b.volume.numTetrahedra ();
  f.inverted = autopose::computeTetrahedralQuality (b.volume).non_positive;
  f.self_intersections = autopose::countSelfIntersections (b.control_mesh);
  Eigen::MatrixX3d out;
  b.weights.apply (b.volume.vertices, out);
  const Eigen::VectorXd e = (out - mesh.vertices).rowwise ().norm ();
  f.mvc_max = e.maxCoeff ();
  f.mvc_mean = e.mean ();
  autopose::saveTemplateBundle (autopose::defaultTemplateBundleCachePath (mesh, options), b,
                                autopose::templateBundleKey (mesh, options));
  f.ok = true;
  return f;
}

// Builds in a fresh process (this tool again with -child: a fork alone would inherit the
// OpenMP thread pool, which libgomp does not support) and reads its figures and peak memory.
Figures
inChild (const std::string& self, const std::string& path, const std::string& figures_file, int faces)
{
  Figures f;
  std::remove (figures_file.c_str ());
  const pid_t pid = ::fork ();
  if (pid == 0) {
    const std::string f = std::to_string (faces);
    ::execl (self.c_str (), self.c_str (), "-child", path.c_str (), figures_file.c_str (), f.c_str (),
             static_cast<char*> (nullptr));
    ::_exit (127);
  }
  int status = 0;
  struct rusage usage;
  ::wait4 (pid, &status, 0, &usage);
  std::ifstream in (figures_file, std::ios::binary);
  if (!in.read (reinterpret_cast<char*> (&f), sizeof (f))) {
    f = Figures ();
    std::snprintf (f.error, sizeof (f.error), "the build crashed (status %d)", status);
  }
  f.peak_mb = usage.ru_maxrss / 1024.0;
  f.cpu_s = usage.ru_utime.tv_sec + 1e-6 * usage.ru_utime.tv_usec + usage.ru_stime.tv_sec + 1e-6 * usage.ru_stime.tv_usec;
  return f;
}

// The -child side: figures of one template written to a file.
int
childMain (const std::string& path, const std::string& figures_file, const autopose::TemplateBundleOptions& options)
{
  Figures c;
  try {
    c = buildAndMeasure (path, options);
  }
  catch (const std::exception& e) {
    std::snprintf (c.error, sizeof (c.error), "%s", e.what ());
  }
  std::ofstream out (figures_file, std::ios::binary);
  out.write (reinterpret_cast<const char*> (&c), sizeof (c));
  return out ? 0 : 1;
}

std::string
run (const std::string& command)
{
  std::string out;
  if (std::FILE* p = ::popen ((command + " 2>&1").c_str (), "r")) {
    char buf[4096];
    while (std::fgets (buf, sizeof (buf), p))
      out += buf;
    ::pclose (p);
  }
  static const std::regex ansi ("\x1b\\[[0-9;]*m");
  return std::regex_replace (out, ansi, "");
}

double
figureAfter (const std::string& text, const std::string& marker)
{
  const std::size_t at = text.find (marker);
  if (at == std::string::npos)
    return -1.0;
  std::smatch m;
  const std::string rest = text.substr (at);
  static const std::regex mean ("mean ([0-9.]+) mm");
  return std::regex_search (rest, m, mean) ? std::stod (m[1]) : -1.0;
}

// A scan of the template's truth (posed or rest, randomly moved, three cameras, sigma 5 mm) and
// autopose_pose's result against that truth.
Pose
poseCheck (const autopose::tools::SurfaceTestTemplate& t, const Figures& f, const std::string& bin, const std::string& dir)
{
  Pose p;
  p.run = true;
  const std::string stem = dir + "/" + std::regex_replace (t.name, std::regex ("[^A-Za-z0-9_.]"), "_");
  std::string scan_input = t.scan_mesh;
  bool same_scale = f.height >= 1.0 && f.height <= 2.5;
  if (!t.scan_mesh.empty () && !same_scale) {
    // Scanned at a person's size in metres; the template keeps its unit (autopose_pose's
    // similarity finds the scale).
    autopose::TriangleMesh m = autopose::loadMesh (t.scan_mesh);
    autopose::requireTemplateMesh (m, t.scan_mesh);
    m.vertices *= 1.7 / autopose::boundingBoxExtent (m.vertices).maxCoeff ();
    scan_input = stem + "_scan_source.ply";
    autopose::saveMeshPLY (scan_input, m);
  }
  const std::string sim = bin + "/autopose_simulate " + stem + "_scan.pcd " +
                          (scan_input.empty () ? "-pose " + t.scan_pose : "-i " + scan_input) +
                          " -cameras three -sigma 5 -motion random -motion_seed 7 -points 20000 -seed 7";
  run (sim);
  const std::string truth = stem + "_scan_truth.ply";
  if (!scan_input.empty () && !std::ifstream (truth).good ()) {
    // autopose_simulate -i writes the motion (3 x 4, row-major) in its ground truth, not a truth mesh.
    std::ifstream gt (stem + "_scan_gt.txt");
    std::string line;
    Eigen::Matrix<double, 3, 4> motion;
    bool found = false;
    while (!found && std::getline (gt, line))
      if (line.rfind ("motion ", 0) == 0) {
        std::istringstream in (line.substr (7));
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 4; ++c)
            in >> motion (r, c);
        found = static_cast<bool> (in);
      }
    if (found) {
      autopose::TriangleMesh m = autopose::loadMesh (scan_input);
      m.vertices = ((m.vertices * motion.leftCols<3> ().transpose ()).rowwise () + motion.col (3).transpose ()).eval ();
      autopose::saveMeshPLY (truth, m);
    }
  }
  const std::string pose = bin + "/autopose_pose " + t.path + " " + stem + "_scan.pcd " + stem + "_posed.ply" +
                           (same_scale ? " -rigid" : "") + " -up auto -truth " + truth;
  const std::string out = run (pose);
  p.scan_mean = figureAfter (out, "Fit (");
  p.vertex_mean = figureAfter (out, "Vertex error");
  p.posed = p.vertex_mean >= 0.0 && p.vertex_mean <= 30.0 && p.scan_mean >= 0.0 && p.scan_mean <= 10.0;
  if (p.vertex_mean < 0.0) {
    const std::size_t at = out.find ("Refused");
    const std::size_t err = out.find ("The template");
    p.note = at != std::string::npos ? "refused" : err != std::string::npos ? "template refused" : "no result";
  }
  return p;
}

std::string
cell (double v, const char* format)
{
  if (v < 0.0)
    return "—";
  char buf[64];
  std::snprintf (buf, sizeof (buf), format, v);
  return buf;
}

std::string
table (const std::vector<autopose::tools::SurfaceTestTemplate>& list, const std::vector<Figures>& rows,
       const std::vector<Pose>& poses, bool held_out)
{
  std::ostringstream s;
  s << "| template | V / F | control V / F | tets | self-intersections | inverted tets | MVC error max / mean | "
       "extremities, up auto | control mesh | TetGen | MVC | bundle total (child CPU) | peak memory | posed: vertex / scan→mesh mean |\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < rows.size (); ++i) {
    if (list[i].held_out != held_out)
      continue;
    const Figures& f = rows[i];
    const Pose& p = poses[i];
    if (!f.ok) {
      s << "| " << list[i].name << " | | **build failed**: " << f.error << " | | | | | | | | | | | |\n";
      continue;
    }
    const autopose::LengthUnit unit = autopose::guessLengthUnit (f.height);
    const bool up_right = f.up_axis >= 0 && std::string (1, static_cast<char> ('x' + f.up_axis)) == list[i].up &&
                          f.up_sign > 0;
    char buf[1024];
    std::snprintf (buf, sizeof (buf),
                   "| %s | %ld / %ld | %ld / %ld | %ld | %ld | %ld | %s / %s | %d, %s%c%s | %.2f s | %.2f s | %.2f s | "
                   "**%.2f s** (%.1f s) | %.0f MB | %s |\n",
                   list[i].name.c_str (), f.tv, f.tf, f.cv, f.cf, f.tets, f.self_intersections, f.inverted,
                   autopose::formatLength (f.mvc_max, unit, 4).c_str (), autopose::formatLength (f.mvc_mean, unit, 4).c_str (),
                   f.extremities, f.up_sign < 0 ? "-" : "+", f.up_axis >= 0 ? static_cast<char> ('x' + f.up_axis) : '?',
                   up_right ? " (right)" : " (**wrong**)", f.t_control, f.t_volume, f.t_weights,
                   f.t_control + f.t_volume + f.t_weights, f.cpu_s, f.peak_mb,
                   !p.run ? "not run"
                          : (p.note.empty () ? (cell (p.vertex_mean, "%.1f mm") + " / " + cell (p.scan_mean, "%.1f mm") +
                                                (p.posed ? "" : " **failed**"))
                                             : "**" + p.note + "**")
                                .c_str ());
    s << buf;
  }
  return s.str ();
}

void
printHelp (const char* name)
{
  print_error ("Syntax is: %s <options>\n", name);
  print_info ("  Benchmarks the surface stage on every test template (generated in -work, never committed).\n");
  print_info ("  where options are:\n");
  print_info ("     -data dir    = the shared data folder (default: ");
  print_value ("%s", AUTOPOSE_DATA_DIR);
  print_info (")\n");
  print_info ("     -work dir    = folder for the generated templates and scans (default: ");
  print_value ("benchmark_surface");
  print_info (" in the current folder)\n");
  print_info ("     -out file.md = Markdown output (default: ");
  print_value ("%s/doc/benchmark_surface.md", AUTOPOSE_SOURCE_DIR);
  print_info (")\n");
  print_info ("     -faces n     = control mesh triangles (default: ");
  print_value ("1000");
  print_info (")\n");
  print_info ("     -only names  = comma-separated template names to run (default: all)\n");
  print_info ("     -no_pose     = skip the posing check\n");
  print_info ("     -h           = this help\n");
}

} // namespace

/** The tool; main runs it through autopose::runToolMain (any exception: a sentence, exit 1). */
static int
runTool (int argc, char** argv)
{
  if (find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help")) {
    printHelp (argv[0]);
    return 0;
  }
  if (argc == 5 && std::string (argv[1]) == "-child") {
    autopose::TemplateBundleOptions child;
    child.control_faces = std::atoi (argv[4]);
    return childMain (argv[2], argv[3], child);
  }
  static const autopose::CommandLineOptions command_line{{"-data", "-faces", "-out", "-work", "-only"}, {"-no_pose"}};
  if (const std::string bad = autopose::checkCommandLine (argc, argv, command_line); !bad.empty ()) {
    pcl::console::print_error ("%s\n", bad.c_str ());
    return 1;
  }
  std::string data = AUTOPOSE_DATA_DIR, work = "benchmark_surface", only;
  std::string out = std::string (AUTOPOSE_SOURCE_DIR) + "/doc/benchmark_surface.md";
  autopose::TemplateBundleOptions options;
  parse_argument (argc, argv, "-data", data);
  parse_argument (argc, argv, "-out", out);
  parse_argument (argc, argv, "-work", work);
  parse_argument (argc, argv, "-only", only);
  autopose::parseOption (argc, argv, "-faces", options.control_faces, 8, 50000);
  const bool pose = !find_switch (argc, argv, "-no_pose");
  if (options.control_faces < 8) {
    print_error ("-faces must be >= 8 (got %d).\n", options.control_faces);
    return 1;
  }
  ::mkdir (work.c_str (), 0755);
  std::string bin = argv[0];
  bin = bin.find ('/') == std::string::npos ? "." : bin.substr (0, bin.rfind ('/'));
  try {
    print_highlight ("Generating the test templates in %s ...\n", work.c_str ());
    std::vector<autopose::tools::SurfaceTestTemplate> all = autopose::tools::makeSurfaceTestTemplates (
        work, data, [] (const std::string& line) { print_info ("  %s\n", line.c_str ()); });
    std::vector<autopose::tools::SurfaceTestTemplate> list;
    for (const auto& t : all)
      if (only.empty () || ("," + only + ",").find ("," + t.name + ",") != std::string::npos)
        list.push_back (t);
    std::vector<Figures> rows;
    std::vector<Pose> poses;
    autopose::Progress progress ("autopose_benchmark_surface");
    for (std::size_t k = 0; k < list.size (); ++k) {
      const auto& t = list[k];
      const int number = static_cast<int> (k) + 1, count = static_cast<int> (list.size ());
      progress.stage (t.name + ": building the bundle", number, count);
      rows.push_back (inChild (argv[0], t.path, work + "/figures.bin", options.control_faces));
      poses.emplace_back ();
      if (rows.back ().ok && pose) {
        progress.stage (t.name + ": posing a simulated scan of it", number, count);
        poses.back () = poseCheck (t, rows.back (), bin, work);
      }
      else if (!rows.back ().ok) {
        progress.clear ();
        print_warn ("  %s: %s\n", t.name.c_str (), rows.back ().error);
      }
    }
    progress.finish ("every template measured");
    const std::string development = table (list, rows, poses, false), held_out = table (list, rows, poses, true);
    std::printf ("\nDevelopment templates\n%s\nHeld-out templates\n%s\n", development.c_str (), held_out.c_str ());
    std::string notes;
    for (const auto& t : list)
      notes += "- **" + t.name + "**" + (t.held_out ? " (held out)" : "") + ": " + t.note + "; scan: " +
               (t.scan_mesh.empty () ? "the default template posed '" + t.scan_pose + "'"
                                     : t.scan_pose == "walking" ? "the template posed 'walking' (midpoints replayed)"
                                                                : t.scan_pose == "other frame" ? "another frame of the same mesh"
                                                                                                : "the template itself (rest, rigidly moved)") +
               ".\n";
    double load[3] = {0, 0, 0};
    if (std::FILE* f = std::fopen ("/proc/loadavg", "r")) {
      if (std::fscanf (f, "%lf %lf %lf", &load[0], &load[1], &load[2]) != 3)
        load[0] = -1;
      std::fclose (f);
    }
    std::ofstream md (out);
    if (!md) {
      print_error ("Cannot write '%s'.\n", out.c_str ());
      return 1;
    }
    md << "# Surface stage benchmark (paper §3.1, issue 21)\n\n"
       << "Written by `autopose_benchmark_surface` (Release build; " << omp_get_max_threads ()
       << " OpenMP threads; load average " << load[0]
       << " at the end of the run on a machine shared by several builds, so wall times are pessimistic). "
       << "Control mesh target " << options.control_faces << " triangles; TetGen -"
       << autopose::tetgen::switchesFor (options.volume) << ". Each bundle is built in its own child process: "
       << "peak memory is that process's maximum resident set (template, bundle and MVC weights included). "
       << "Child CPU: user + system time of that process over all threads (the extremity check and the "
       << "measurements included), the better measure on a loaded machine. MVC error: |W · control − template| in "
       << "the rest pose (float weights). \"extremities, up auto\": the posing's extremity detection on 20000 "
       << "samples (a person has 5) and the up axis `-up auto` gives. Posed: a three-camera σ = 5 mm scan "
       << "(autopose_simulate, random rigid motion seed 7) posed by autopose_pose -up auto (-rigid when the template is "
       << "in metres) and compared with the scan's truth; failed = vertex error > 30 mm or scan→mesh > 10 mm.\n\n"
       << "Targets (issue 21): self-intersections 0, bundle ≤ 10 s for 100K vertices and ≤ 40 s for 500K on 2 "
       << "cores, every template builds and poses.\n\n"
       << "## Development templates (looked at while choosing the method)\n\n" << development
       << "\n## Held-out templates (run once, after the method was fixed)\n\n" << held_out << "\n## Templates\n\n" << notes
       << "\nCommand: `autopose_benchmark_surface` (from the build folder's `tools/`; templates and scans go to "
       << "`-work`, default `./benchmark_surface`).\n";
    print_highlight ("Wrote ");
    print_value ("%s\n", out.c_str ());
  }
  catch (const std::exception& e) {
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

// autopose_benchmark_surface: figures of the surface stage (paper §3.1) for the default template
// and ama_bouncing/source.obj: control mesh / tet counts, template <-> control distances, tet
// quality, the time of each step, cache save/load and MVC apply. Prints a table and writes it as
// Markdown (default doc/benchmark_surface.md).

#include <autopose/common/tool_main.h>
#include <autopose/common/command_line.h>
#include <autopose/common/default_template.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/mesh_validation.h>
#include <autopose/surface/control_mesh.h>
#include <autopose/surface/template_bundle.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace pcl::console;

namespace {

struct Row
{
  std::string name;
  long tv = 0, tf = 0, cv = 0, cf = 0, tets = 0, steiner = 0;
  int genus_t = -1, genus_c = -1;
  double max_tc = 0, mean_tc = 0, max_ct = 0, outside = 0;
  double min_dihedral = 0, max_radius_edge = 0;
  double t_control = 0, t_volume = 0, t_weights = 0, t_save = 0, t_load = 0, t_apply = 0;
  double linear_precision = 0;
  double cpu_build = 0, cpu_apply = 0;  // process CPU seconds (all threads)
};

double
seconds (std::chrono::steady_clock::time_point t)
{
  return std::chrono::duration<double> (std::chrono::steady_clock::now () - t).count ();
}

Row
measure (const std::string& name, const autopose::TriangleMesh& mesh, const autopose::TemplateBundleOptions& options,
         const std::string& cache, int apply_runs)
{
  Row r;
  r.name = name;
  print_highlight ("%s: ", name.c_str ());
  print_info ("building ...\n");
  autopose::TemplateBundleTimings timings;
  std::clock_t cpu = std::clock ();
  const autopose::TemplateBundle b = autopose::buildTemplateBundle (mesh, options, &timings);
  r.cpu_build = static_cast<double> (std::clock () - cpu) / CLOCKS_PER_SEC;
  r.t_control = timings.control_mesh;
  r.t_volume = timings.volume;
  r.t_weights = timings.weights;
  print_info ("  measuring distances ...\n");
  autopose::ControlMeshReport report;
  autopose::measureControlMesh (mesh, b.control_mesh, report);
  const autopose::TetrahedralQuality q = autopose::computeTetrahedralQuality (b.volume);
  r.tv = mesh.numVertices ();
  r.tf = mesh.numFaces ();
  r.cv = b.control_mesh.numVertices ();
  r.cf = b.control_mesh.numFaces ();
  r.tets = b.volume.numTetrahedra ();
  r.steiner = b.volume.numVertices () - b.volume.num_surface_vertices;
  r.genus_t = report.template_genus;
  r.genus_c = report.control_genus;
  r.max_tc = report.max_template_to_control * 1000.0;  // inputs are in metres
  r.mean_tc = report.mean_template_to_control * 1000.0;
  r.max_ct = report.max_control_to_template * 1000.0;
  r.outside = 100.0 * report.fraction_outside;
  r.min_dihedral = q.min_dihedral_angle;
  r.max_radius_edge = q.max_radius_edge_ratio;

  print_info ("  cache save/load ...\n");
  const std::uint64_t key = autopose::templateBundleKey (mesh, options);
  auto start = std::chrono::steady_clock::now ();
  autopose::saveTemplateBundle (cache, b, key);
  r.t_save = seconds (start);
  autopose::TemplateBundle loaded;
  std::string why;
  start = std::chrono::steady_clock::now ();
  if (!autopose::loadTemplateBundle (cache, key, loaded, &why))
    throw autopose::FileError (why);
  r.t_load = seconds (start);
  std::remove (cache.c_str ());

  print_info ("  apply x %d ...\n", apply_runs);
  Eigen::MatrixX3d out;
  b.weights.apply (b.volume.vertices, out);  // warm-up, sizes out
  r.linear_precision = (out - mesh.vertices).rowwise ().norm ().maxCoeff () * 1000.0;
  start = std::chrono::steady_clock::now ();
  cpu = std::clock ();
  for (int i = 0; i < apply_runs; ++i)
    b.weights.apply (b.volume.vertices, out);
  r.t_apply = seconds (start) / apply_runs;
  r.cpu_apply = static_cast<double> (std::clock () - cpu) / CLOCKS_PER_SEC / apply_runs;
  return r;
}

std::string
table (const std::vector<Row>& rows)
{
  std::ostringstream s;
  char buf[512];
  s << "| template | template V / F | control V / F | genus | tets (interior V) | max template→control | "
       "mean | max control→template | template V outside | min dihedral | worst radius-edge | "
       "control mesh | TetGen | weights | total build (CPU) | cache save | cache load | apply (CPU) | linear precision |\n";
  s << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    std::snprintf (buf, sizeof (buf),
                   "| %s | %ld / %ld | %ld / %ld | %d → %d | %ld (%ld) | %.1f mm | %.2f mm | %.1f mm | %.1f %% | "
                   "%.2f° | %.1f | %.3f s | %.3f s | %.3f s | %.3f s (%.3f s) | %.3f s | %.3f s | %.2f ms (%.2f ms) | %.4f mm |\n",
                   r.name.c_str (), r.tv, r.tf, r.cv, r.cf, r.genus_t, r.genus_c, r.tets, r.steiner, r.max_tc,
                   r.mean_tc, r.max_ct, r.outside, r.min_dihedral, r.max_radius_edge, r.t_control, r.t_volume,
                   r.t_weights, r.t_control + r.t_volume + r.t_weights, r.cpu_build, r.t_save, r.t_load,
                   1000.0 * r.t_apply, 1000.0 * r.cpu_apply, r.linear_precision);
    s << buf;
  }
  return s.str ();
}

void
printHelp (const char* name)
{
  print_error ("Syntax is: %s <options>\n", name);
  print_info ("  Benchmarks the surface stage on the default template and ama_bouncing/source.obj.\n");
  print_info ("  where options are:\n");
  print_info ("     -data dir    = the shared data folder (default: ");
  print_value ("%s", AUTOPOSE_DATA_DIR);
  print_info (")\n");
  print_info ("     -out file.md = Markdown output (default: ");
  print_value ("%s/doc/benchmark_surface.md", AUTOPOSE_SOURCE_DIR);
  print_info (")\n");
  print_info ("     -faces n     = control mesh triangles (default: ");
  print_value ("1000");
  print_info (")\n");
  print_info ("     -runs n      = apply repetitions (default: ");
  print_value ("50");
  print_info (")\n");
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
  static const autopose::CommandLineOptions command_line{{"-data", "-faces", "-out", "-runs"}, {}};
  if (const std::string bad = autopose::checkCommandLine (argc, argv, command_line); !bad.empty ()) {
    pcl::console::print_error ("%s\n", bad.c_str ());
    return 1;
  }
  std::string data = AUTOPOSE_DATA_DIR;
  std::string out = std::string (AUTOPOSE_SOURCE_DIR) + "/doc/benchmark_surface.md";
  int runs = 50;
  autopose::TemplateBundleOptions options;
  parse_argument (argc, argv, "-data", data);
  parse_argument (argc, argv, "-out", out);
  autopose::parseOption (argc, argv, "-faces", options.control_faces, 8, 50000);
  autopose::parseOption (argc, argv, "-runs", runs, 1, 10000);
  if (runs < 1 || options.control_faces < 8) {
    print_error ("-runs must be >= 1 and -faces >= 8 (got %d, %d).\n", runs, options.control_faces);
    return 1;
  }
  const std::string ama = data + "/ama_bouncing/source.obj";
  if (!std::ifstream (ama).good ()) {
    print_error ("Data file '%s' not found: pass the shared data folder with -data (it holds "
                 "ama_bouncing/source.obj).\n", ama.c_str ());
    return 1;
  }
  try {
    const std::string cache = "/tmp/autopose_benchmark_surface_" + std::to_string (::getpid ()) + ".bin";
    std::vector<Row> rows;
    rows.push_back (measure ("default (MakeHuman)", autopose::loadDefaultTemplate (), options, cache, runs));
    autopose::TriangleMesh m = autopose::loadMesh (ama);
    autopose::requireTemplateMesh (m, ama);
    rows.push_back (measure ("ama_bouncing/source.obj", m, options, cache, runs));
    const std::string t = table (rows);
    std::printf ("\n%s\n", t.c_str ());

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
    md << "# Surface stage benchmark (paper §3.1)\n\n"
       << "Written by `autopose_benchmark_surface` (Release build; " << omp_get_max_threads ()
       << " OpenMP threads; load average " << load[0]
       << " at the end of the run on a machine shared by several builds, so wall times are pessimistic). "
       << "Control mesh target " << options.control_faces << " triangles; TetGen -"
       << autopose::tetgen::switchesFor (options.volume) << ". Distances are vertex-to-surface in mm "
       << "(inputs in metres). \"linear precision\" is the largest |W · control − template| in the rest pose "
       << "(float weights). Apply: mean of " << runs << " runs of `MeanValueWeights::apply`. Times are wall "
       << "clock; (CPU) is the process CPU time summed over threads, the better measure on a loaded machine "
       << "(the build's TetGen child process is not counted).\n\n"
       << "The paper reports about 1K control triangles and 3.5K tets for its SCAPE template; "
       << "goals of issue 6: whole surface stage ≤ 2 s once for a 13K-vertex template, apply ≤ 10 ms.\n\n"
       << t << "\nCommand: `autopose_benchmark_surface` (defaults: -faces 1000 -runs 50).\n";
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

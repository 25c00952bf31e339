// autopose_benchmark_gps: Laplacian build and eigen-solve time and peak memory of the GPS
// embedding for 5K ... 100K samples of the default template, with the growth rate. Each size runs
// in a child process (this binary with -child N) so that its peak memory is its own.
// Prints a table and writes it as Markdown.

#include <autopose/common/tool_main.h>
#include <autopose/common/command_line.h>
#include <autopose/common/default_template.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/progress.h>
#include <autopose/features/spectral_embedding.h>
#include <autopose/surface/mesh_sampling.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <unistd.h>

using namespace pcl::console;

namespace {

void
printHelp (const char* name)
{
  print_error ("Syntax is: %s <options>\n", name);
  print_info ("  Times the GPS embedding (graph build, eigen-solve) and its peak memory on samples of the default template.\n");
  print_info ("  where options are:\n");
  print_info ("     -sizes a,b,...  = sample counts (default: ");
  print_value ("5000,10000,25000,50000,100000");
  print_info (")\n");
  print_info ("     -repeat r       = runs per size, the fastest is reported (default: ");
  print_value ("3");
  print_info (")\n");
  print_info ("     -out f.md       = Markdown table (default: ");
  print_value ("%s/doc/benchmark_gps.md", AUTOPOSE_SOURCE_DIR);
  print_info (")\n");
  print_info ("     -h              = this help\n");
}

/** A "VmHWM" / "VmRSS" line of /proc/self/status in MiB. */
double
procStatusMiB (const char* key)
{
  std::ifstream f ("/proc/self/status");
  std::string line;
  while (std::getline (f, line))
    if (line.rfind (key, 0) == 0) {
      std::istringstream s (line.substr (line.find (':') + 1));
      double kb = 0.0;
      s >> kb;
      return kb / 1024.0;
    }
  return std::nan ("");
}

double
cpuSeconds ()
{
  rusage u;
  getrusage (RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

/** Child: one size; prints "build solve cpu rss_before hwm_after lambda1" on stdout. */
int
child (int n, int repeat)
{
  const autopose::TriangleMesh mesh = autopose::loadDefaultTemplate ();
  const autopose::MeshSamples samples = autopose::sampleMeshUniform (mesh, n, 42);
  // Reset the high-water mark (Linux >= 4.0) so that VmHWM below is the embedding's own peak
  // above what loading and sampling left resident.
  std::ofstream ("/proc/self/clear_refs") << "5";
  const double rss_before = procStatusMiB ("VmRSS");
  double best_build = 1e300, best_solve = 1e300, best_cpu = 1e300, lambda1 = 0.0;
  for (int r = 0; r < repeat; ++r) {
    const double c0 = cpuSeconds ();
    const autopose::SpectralEmbedding e = autopose::computeSpectralEmbedding (samples.points);
    const double cpu = cpuSeconds () - c0;
    if (e.build_seconds + e.solve_seconds < best_build + best_solve) {
      best_build = e.build_seconds;
      best_solve = e.solve_seconds;
    }
    best_cpu = std::min (best_cpu, cpu);
    lambda1 = e.eigenvalues[0];
  }
  std::printf ("%.6f %.6f %.6f %.3f %.3f %.6f\n", best_build, best_solve, best_cpu, rss_before,
               procStatusMiB ("VmHWM"), lambda1);
  return 0;
}

struct Row
{
  int n = 0;
  double build = 0, solve = 0, cpu = 0, rss_before = 0, hwm = 0, lambda1 = 0;
};

} // namespace

/** The tool; main runs it through autopose::runToolMain (any exception: a sentence, exit 1). */
static int
runTool (int argc, char** argv)
{
  if (find_switch (argc, argv, "-h")) {
    printHelp (argv[0]);
    return 0;
  }
  static const autopose::CommandLineOptions command_line{{"-child", "-out", "-repeat", "-sizes"}, {}};
  if (const std::string bad = autopose::checkCommandLine (argc, argv, command_line); !bad.empty ()) {
    pcl::console::print_error ("%s\n", bad.c_str ());
    return 1;
  }
  int repeat = 3;
  autopose::parseOption (argc, argv, "-repeat", repeat, 1, 100);
  int child_n = 0;
  if (autopose::parseOption (argc, argv, "-child", child_n, 1, 1000000)) {
    try {
      return child (child_n, std::max (1, repeat));
    }
    catch (const pcl::PCLException& e) {
      std::fprintf (stderr, "%s\n", e.what ());
      return 1;
    }
  }
  std::vector<int> sizes = {5000, 10000, 25000, 50000, 100000};
  std::string sizes_arg;
  if (parse_argument (argc, argv, "-sizes", sizes_arg) > 0) {
    sizes.clear ();
    std::istringstream s (sizes_arg);
    std::string item;
    while (std::getline (s, item, ','))
      sizes.push_back (std::atoi (item.c_str ()));
    for (const int n : sizes)
      if (n < 100) {
        print_error ("-sizes: '%s' holds %d; every size must be a count >= 100.\n", sizes_arg.c_str (), n);
        return 1;
      }
  }
  if (repeat < 1) {
    print_error ("-repeat is %d; it must be >= 1.\n", repeat);
    return 1;
  }
  std::string out = std::string (AUTOPOSE_SOURCE_DIR) + "/doc/benchmark_gps.md";
  parse_argument (argc, argv, "-out", out);

  char exe[4096];
  const ssize_t len = readlink ("/proc/self/exe", exe, sizeof (exe) - 1);
  if (len <= 0) {
    print_error ("Cannot find this program's own path (/proc/self/exe).\n");
    return 1;
  }
  exe[len] = '\0';
  double load[3] = {0, 0, 0};
  getloadavg (load, 3);

  std::vector<Row> rows;
  autopose::Progress progress ("autopose_benchmark_gps");
  for (std::size_t k = 0; k < sizes.size (); ++k) {
    const int n = sizes[k];
    progress.stage (std::to_string (n) + " samples", static_cast<int> (k) + 1, static_cast<int> (sizes.size ()));
    const std::string cmd = std::string (exe) + " -child " + std::to_string (n) + " -repeat " + std::to_string (repeat);
    FILE* pipe = popen (cmd.c_str (), "r");
    Row r;
    r.n = n;
    if (!pipe || std::fscanf (pipe, "%lf %lf %lf %lf %lf %lf", &r.build, &r.solve, &r.cpu, &r.rss_before, &r.hwm, &r.lambda1) != 6) {
      if (pipe)
        pclose (pipe);
      progress.finish ("failed");
      print_error ("The run with %d samples failed (see its message above).\n", n);
      return 1;
    }
    pclose (pipe);
    rows.push_back (r);
  }
  progress.finish ("every size measured");

  std::ostringstream md;
  md << "# GPS embedding: time and memory\n\n"
     << "`autopose_benchmark_gps` (Release), samples of the default template (`loadDefaultTemplate`, "
     << "`sampleMeshUniform`, seed 42), default parameters (r from the 20th neighbour, h = r^2/36, edge "
     << "weight cutoff 0.01, 3 eigenpairs). Fastest of " << repeat << " runs per size, each size in its own "
     << "process. Machine: 2 cores shared with other jobs; load average at start " << load[0] << ", "
     << load[1] << ", " << load[2] << " (wall times include that contention; CPU time is the process's "
     << "user + system time, summed over both threads of the graph build).\n\n"
     << "| samples | graph build (s) | eigen-solve (s) | total wall (s) | total CPU (s) | growth exponent (wall) | growth exponent (CPU) | peak RSS (MiB) | growth of RSS (MiB) | lambda~_1 |\n"
     << "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  print_info ("%9s %10s %10s %10s %10s %8s %10s %10s %10s\n", "samples", "build s", "solve s", "wall s", "cpu s",
              "growth", "peak MiB", "delta MiB", "lambda1");
  for (std::size_t i = 0; i < rows.size (); ++i) {
    const Row& r = rows[i];
    const double wall = r.build + r.solve;
    std::string growth = "-", growth_cpu = "-";
    if (i > 0) {
      const double dn = std::log (double (r.n) / rows[i - 1].n);
      char buf[32];
      std::snprintf (buf, sizeof (buf), "%.2f", std::log (wall / (rows[i - 1].build + rows[i - 1].solve)) / dn);
      growth = buf;
      std::snprintf (buf, sizeof (buf), "%.2f", std::log (r.cpu / rows[i - 1].cpu) / dn);
      growth_cpu = buf;
    }
    print_info ("%9d %10.3f %10.3f %10.3f %10.3f %8s %10.1f %10.1f %10.3f\n", r.n, r.build, r.solve, wall, r.cpu,
                growth.c_str (), r.hwm, r.hwm - r.rss_before, r.lambda1);
    char line[512];
    std::snprintf (line, sizeof (line), "| %d | %.3f | %.3f | %.3f | %.3f | %s | %s | %.1f | %.1f | %.3f |\n", r.n,
                   r.build, r.solve, wall, r.cpu, growth.c_str (), growth_cpu.c_str (), r.hwm, r.hwm - r.rss_before,
                   r.lambda1);
    md << line;
  }
  if (rows.size () >= 2) {
    const Row& a = rows.front ();
    const Row& b = rows.back ();
    const double e = std::log ((b.build + b.solve) / (a.build + a.solve)) / std::log (double (b.n) / a.n);
    const double ec = std::log (b.cpu / a.cpu) / std::log (double (b.n) / a.n);
    md << "\nOverall growth exponent (time ~ N^e from " << a.n << " to " << b.n << "): wall e = " << e
       << ", CPU e = " << ec << ".\n";
    print_info ("Overall growth exponent: ");
    print_value ("%.2f\n", e);
  }
  md << "\nGrowth exponent between consecutive sizes: log(t2/t1) / log(N2/N1). Peak RSS is the child's VmHWM "
        "during the embeddings (reset through /proc/self/clear_refs after loading and sampling); the growth "
        "column is that peak minus VmRSS before the first embedding, i.e. the memory of the kd-tree, graph, "
        "factorisation and eigenvectors. lambda~_1 is "
        "the first eigenvalue of the body scaled to unit area: it must not drift with the sample count.\n"
        "\nReproduce: `build/tools/autopose_benchmark_gps` (writes this file).\n";
  std::ofstream f (out);
  if (!(f << md.str ())) {
    print_error ("Cannot write '%s'.\n", out.c_str ());
    return 1;
  }
  print_info ("Wrote ");
  print_value ("%s\n", out.c_str ());
  return 0;
}

int
main (int argc, char** argv)
{
  return autopose::runToolMain (argc, argv, runTool);
}

// autopose_benchmark_solver: the posing energy's two minimisers (GradientFlowParameters::solver,
// Newton and the paper's explicit flow) on the same scans in one run: whole-pose time, time per
// hypothesis, iterations, final energy, accuracy against the simulator's truth, inverted tets,
// time against scan size, peak memory. Prints the tables and writes them to doc/benchmark_solver.md.
#include <autopose/common/cloud_io.h>
#include <autopose/common/command_line.h>
#include <autopose/common/default_template.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/progress.h>
#include <autopose/common/text_io.h>
#include <autopose/common/triangle_mesh.h>
#include <autopose/registration/posing_pipeline.h>
#include <autopose/simulation/depth_camera.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/scan_simulation.h>
#include <autopose/surface/template_bundle.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include "tool_run.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

using namespace pcl::console;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using autopose::registration::PoseSolver;

namespace {

/** Parameter overrides of the Newton runs (experiments; < 0: the library's default). */
struct NewtonOverrides
{
  double youngs = -1.0, cloud_pairs = -1.0, max_step = -1.0;
  int first_stage = -1;
} newton_overrides;

/** A simulated scan of the default template (doc/simulation.md). */
struct Case
{
  std::string name;
  std::string pose;          ///< preset, or "random"
  std::uint64_t pose_seed = 0;
  bool another_person = false;
  std::string cameras = "complete";
  double sigma_mm = 5.0;
  std::size_t points = 20000;
  std::uint64_t seed = 1;
  bool held_out = false;     ///< not looked at while choosing the solver's defaults
};

/** One solver's outcome on one case. */
struct Run
{
  bool ok = false;
  std::string error;
  double whole_ms = 0.0, pose_ms = 0.0;
  double cpu_ms = 0.0;  ///< process CPU time of the whole pose (the wall times count other processes' load)  ///< sampling + correspondences + posing; posing (flow + MVC + detail)
  int hypotheses = 0, iterations = 0, inverted = 0;
  double vertex_mean_mm = NAN, scan_mesh_mm = NAN, final_energy = NAN;
  double first_cpu_ms = NAN;   ///< CPU of the first primary reading (with its alternatives)
  double extra_cpu_ms = NAN;   ///< CPU of the other primaries together (NAN: none)
  int extra = 0;               ///< how many other primaries
  int chosen_mask = -1;        ///< the kept reading's swap mask
  double confidence = NAN;     ///< PoseResult::pose_confidence
  bool uncertain = false;
  std::string readings;        ///< rows of the readings table (early and final scores of every primary)
};

/** -hypotheses full|race (default: the library's). */
autopose::registration::HypothesisSchedule schedule = autopose::registration::PoseOptions ().race.schedule;

struct Scan
{
  Cloud::Ptr cloud;
  autopose::TriangleMesh truth;  ///< template vertex i where it is in the scan frame
};

Scan
simulate (const Case& c)
{
  static const autopose::PoseableTemplate poseable = autopose::PoseableTemplate::fromDefaultTemplate ();
  const autopose::Pose pose = c.pose == "random" ? poseable.randomPose (c.pose_seed, 0.7) : poseable.presetPose (c.pose);
  const autopose::TriangleMesh person =
      poseable.posed (pose, c.another_person ? autopose::ShapeVariation::anotherPerson () : autopose::ShapeVariation ());
  autopose::ScanOptions opt;
  opt.point_count = c.points;
  opt.noise.sigma = c.sigma_mm / 1000.0;
  opt.seed = c.seed;
  opt.motion = autopose::randomRigidMotion (c.seed);
  const autopose::SimulatedScan sim = autopose::simulateScan (person, autopose::cameraPreset (c.cameras, person), opt);
  Scan s;
  s.cloud = autopose::scanToCloud (sim);
  s.truth = person;
  s.truth.vertices = ((sim.motion.linear () * person.vertices.transpose ()).colwise () + sim.motion.translation ()).transpose ();
  return s;
}

using Clock = std::chrono::steady_clock;
double
msSince (Clock::time_point t)
{
  return std::chrono::duration<double, std::milli> (Clock::now () - t).count ();
}

std::string
fmt (double v, int digits = 1);

/** Per primary reading: CPU, and its early and final scores against the best (the race's evidence). */
void
readingFigures (const autopose::registration::PoseResult& result, Run& run)
{
  const auto& fits = result.choice.fits;
  run.chosen_mask = result.chosenSwapMask ();
  run.confidence = result.pose_confidence;
  run.uncertain = result.uncertain;
  if (fits.empty ())
    return;
  run.first_cpu_ms = fits[0].cpu_ms;
  double best[2] = {INFINITY, INFINITY};
  for (std::size_t h = 0; h < fits.size (); ++h)
  {
    if (h > 0)
    {
      run.extra_cpu_ms = (std::isnan (run.extra_cpu_ms) ? 0.0 : run.extra_cpu_ms) + fits[h].cpu_ms;
      ++run.extra;
    }
    for (int c = 0; c < 2; ++c)
      if (fits[h].posed && fits[h].checkpoint_scores[c] > 0.0)
        best[c] = std::min (best[c], fits[h].checkpoint_scores[c]);
  }
  const autopose::registration::CorrespondenceHypothesisFit* kept = result.chosenFit ();
  if (fits.size () < 2 || !kept)
    return;
  for (std::size_t h = 0; h < fits.size (); ++h)
  {
    const auto& f = fits[h];
    const auto ratio = [&f, &best] (int c) { return f.checkpoint_scores[c] > 0.0 ? fmt (f.checkpoint_scores[c] / best[c], 2) : std::string ("–"); };
    run.readings += " | " + std::to_string (f.swap_mask) + " | " +
                    (f.posed ? ratio (0) + " | " + ratio (1) + " | " + fmt (f.score / kept->score, 2) : std::string ("not posed | – | –")) +
                    " | " + (f.raced_out ? "raced out (estimated)" : static_cast<int> (h) == result.choice.chosen_primary ? "kept" : "posed") +
                    " | " + fmt (f.cpu_ms, 0) + " |\n";
  }
}

/** The whole pose as autopose_pose runs it (poseTemplate: samples, correspondences, hypotheses,
  * flows, choice, surface detail, acceptance), with the given solver. */
Run
pose (const std::shared_ptr<const autopose::TemplateBundle>& bundle, const Scan& scan, PoseSolver solver, int rounds)
{
  Run run;
  autopose::registration::PoseOptions options;
  autopose::registration::GradientFlowParameters& gp = options.flow;
  gp.solver = solver;
  if (rounds >= 0)
    gp.plastic.rounds = rounds;
  if (solver == PoseSolver::Newton)
  {
    if (newton_overrides.youngs > 0.0)
      gp.material.youngs_modulus = newton_overrides.youngs;
    if (newton_overrides.cloud_pairs >= 0.0)
      gp.springs.correspondence_weight_in_cloud_stage = newton_overrides.cloud_pairs;
    if (newton_overrides.max_step > 0.0)
      gp.newton.max_step = newton_overrides.max_step;
    if (newton_overrides.first_stage >= 0)
      gp.newton.first_stage = newton_overrides.first_stage;
  }
  options.race.schedule = schedule;
  options.race.measure_both = true;  // the race's evidence: every fully posed reading scored at both checkpoints
  options.max_scan_points = std::max<std::size_t> (options.max_scan_points, scan.cloud->size ());  // posed as given
  const Clock::time_point t0 = Clock::now ();
  const std::clock_t c0 = std::clock ();
  const autopose::registration::PoseResult result = autopose::registration::poseTemplate (*bundle, *scan.cloud, options);
  run.whole_ms = msSince (t0);
  run.cpu_ms = 1000.0 * static_cast<double> (std::clock () - c0) / CLOCKS_PER_SEC;
  for (const auto& stage : result.stage_times)
    if (stage.name == "gradient flow + MVC")
      run.pose_ms = stage.ms;
  if (result.status != autopose::registration::PoseStatus::posed)
  {
    run.error = "refused: " + result.reason;
    return run;
  }
  run.ok = true;
  run.hypotheses = std::max<int> (1, static_cast<int> (result.choice.hypotheses.size ()));
  run.iterations = result.flow.iterations[0] + result.flow.iterations[1];
  run.inverted = result.flow.inverted_tetrahedra;
  run.final_energy = result.flow.final_energy;
  if (scan.truth.numVertices () == result.posed.numVertices ())
    run.vertex_mean_mm = 1000.0 * (result.posed.vertices - scan.truth.vertices).rowwise ().norm ().mean ();
  run.scan_mesh_mm = 1000.0 * result.scan_to_mesh.mean ();
  readingFigures (result, run);
  return run;
}

double
percentile (std::vector<double> v, double q)
{
  if (v.empty ())
    return NAN;
  std::sort (v.begin (), v.end ());
  const std::size_t i = std::min (v.size () - 1, static_cast<std::size_t> (std::ceil (q * v.size ())) - (q > 0.0 ? 1 : 0));
  return v[i];
}

std::vector<Case>
cases ()
{
  std::vector<Case> out;
  for (const std::string& p : autopose::PoseableTemplate::presetNames ())
  {
    Case c;
    c.name = p + ", complete, σ 5 mm";
    c.pose = p;
    out.push_back (c);
  }
  for (const char* cams : {"three", "front"})
  {
    Case c;
    c.name = std::string ("walking, ") + cams + ", σ 5 mm";
    c.pose = "walking";
    c.cameras = cams;
    out.push_back (c);
  }
  {
    Case c;
    c.name = "another person, walking, complete, σ 5 mm";
    c.pose = "walking";
    c.another_person = true;
    out.push_back (c);
  }
  for (std::uint64_t seed : {201, 202, 203, 204})
  {
    Case c;
    c.name = "random pose " + std::to_string (seed) + ", three, σ 5 mm (held out)";
    c.pose = "random";
    c.pose_seed = seed;
    c.cameras = "three";
    c.seed = seed;
    c.held_out = true;
    out.push_back (c);
  }
  return out;
}

std::string
fmt (double v, int digits)
{
  if (std::isnan (v))
    return "–";
  char b[64];
  std::snprintf (b, sizeof (b), "%.*f", digits, v);
  return b;
}

void
printHelp (const char* name)
{
  print_info ("Usage: %s [-out doc/benchmark_solver.md] [-sizes 5000,20000,80000,320000] [-quick] [-rounds n] [-only text]\n"
              "Poses simulated 20,000-point scans of the default template (13,380 vertices) with both solvers\n"
              "(Newton, explicit) and writes the comparison as Markdown. -quick: three cases, no size sweep; -rounds: plastic\n"
              "rounds (default: the library's); -only: the cases whose name contains the text (no size sweep then).\n"
              "Newton's parameters for experiments: -newton_youngs E, -newton_cloud_pairs w, -newton_max_step s,\n"
              "-newton_first_stage n (GradientFlowParameters material.youngs_modulus, springs.correspondence_weight_in_cloud_stage,\n"
              "newton.max_step, newton.first_stage: 0 = every stage by Newton, 3 = the plastic rounds);\n"
              "-solvers newton|explicit|both (default both: the table compares them);\n"
              "-hypotheses full|race (PoseOptions::race: every left/right reading posed to the end, or raced; default: the library's).\n",
              name);
}

const PoseSolver kSolvers[2] = {PoseSolver::Newton, PoseSolver::Explicit};
const char* const kSolverNames[2] = {"Newton", "explicit"};

/** The command line, read and checked before the template is loaded. */
struct Arguments
{
  std::string out_path = std::string (AUTOPOSE_SOURCE_DIR) + "/doc/benchmark_solver.md";
  std::string sizes_text = "5000,20000,80000,320000";
  bool quick = false;
  int rounds = -1;
  std::string only;
  std::string solvers_text = "both";
  bool run_solver[2] = {true, true};  ///< Newton, explicit (-solvers)
  std::string hypotheses_text;
  bool sweep = false;  ///< the size sweep: neither -quick nor -only
  std::vector<std::size_t> sizes;
};

/** Reads and checks the command line into a (the Newton overrides and the hypothesis schedule go
  * to their globals). \return autopose::tools::kGoOn, or the exit code (help, or a message printed) */
int
parseArguments (int argc, char** argv, Arguments& a)
{
  if (find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help"))
  {
    printHelp (argv[0]);
    return 0;
  }
  const autopose::CommandLineOptions options{{"-out", "-sizes", "-rounds", "-only", "-newton_youngs", "-newton_cloud_pairs", "-newton_max_step", "-newton_first_stage", "-solvers", "-hypotheses"}, {"-quick", "-h", "--help"}};
  const std::string bad = autopose::checkCommandLine (argc, argv, options);
  if (!bad.empty ())
  {
    print_error ("%s\n", bad.c_str ());
    return 1;
  }
  parse_argument (argc, argv, "-out", a.out_path);
  parse_argument (argc, argv, "-sizes", a.sizes_text);
  a.quick = find_switch (argc, argv, "-quick");
  parse_argument (argc, argv, "-rounds", a.rounds);
  parse_argument (argc, argv, "-only", a.only);
  parse_argument (argc, argv, "-newton_youngs", newton_overrides.youngs);
  parse_argument (argc, argv, "-newton_cloud_pairs", newton_overrides.cloud_pairs);
  parse_argument (argc, argv, "-newton_max_step", newton_overrides.max_step);
  parse_argument (argc, argv, "-newton_first_stage", newton_overrides.first_stage);
  parse_argument (argc, argv, "-solvers", a.solvers_text);
  if (a.solvers_text != "both" && a.solvers_text != "newton" && a.solvers_text != "explicit")
  {
    print_error ("-solvers: '%s' is not newton, explicit or both\n", a.solvers_text.c_str ());
    return 1;
  }
  a.run_solver[0] = a.solvers_text != "explicit";
  a.run_solver[1] = a.solvers_text != "newton";
  a.hypotheses_text = schedule == autopose::registration::HypothesisSchedule::race ? "race" : "full";
  parse_argument (argc, argv, "-hypotheses", a.hypotheses_text);
  if (a.hypotheses_text != "full" && a.hypotheses_text != "race")
  {
    print_error ("-hypotheses: '%s' is not full or race\n", a.hypotheses_text.c_str ());
    return 1;
  }
  schedule = a.hypotheses_text == "race" ? autopose::registration::HypothesisSchedule::race : autopose::registration::HypothesisSchedule::full;
  a.sweep = !a.quick && a.only.empty ();
  std::stringstream ss (a.sizes_text);
  std::string item;
  while (std::getline (ss, item, ','))
  {
    const long v = std::atol (item.c_str ());
    if (v < 1000)
    {
      print_error ("-sizes: '%s' is not a point count of at least 1000 (e.g. -sizes 5000,20000)\n", item.c_str ());
      return 1;
    }
    a.sizes.push_back (static_cast<std::size_t> (v));
  }
  if (const std::string e = autopose::checkOutputPath (a.out_path); !e.empty ())
  {
    print_error ("%s\n", e.c_str ());
    return 1;
  }
  return autopose::tools::kGoOn;
}

/** What the case table gathers for the tables after it: the readings' rows, the per-solver times
  * and the largest accuracy differences between the solvers. */
struct Totals
{
  std::string readings;
  std::vector<double> extra_cpu[2];
  std::vector<double> whole[2], wall_ms[2];
  double worst_vertex = -1e9, worst_scan = -1e9;
  std::string worst_vertex_case, worst_scan_case;
};

/** The report's introduction and the case table's header, describing how the run was made. */
void
writeIntroduction (std::ostringstream& md, const autopose::TriangleMesh& mesh, const autopose::TemplateBundle& bundle, const Arguments& a)
{
  md << "# Benchmark: the posing energy's minimisers (Newton against the explicit flow)\n\n"
     << "Generated by `autopose_benchmark_solver` (tools/autopose_benchmark_solver.cpp): the default template ("
     << mesh.numVertices () << " vertices; control volume " << bundle.volume.numVertices () << " vertices, "
     << bundle.volume.numTetrahedra () << " tets, bundle cached), simulated scans in memory, the whole pose as "
     << "`autopose_pose` runs it (`poseTemplate`: 20,000 template samples, correspondences, hypotheses, posing, MVC, "
     << "surface detail, acceptance); the simulation itself is not timed. Both solvers on the same scans in one run, on a shared 2-core "
     << "machine: the wall times include other processes' load, the CPU times (std::clock of this process) do not. "
     << "Hypothesis schedule: `-hypotheses " << a.hypotheses_text << "` (doc/posing.md \"Racing the readings\"); "
     << "\"first reading\" is the CPU of the first primary reading (the labels as found, with its alternatives), "
     << "\"each other\" the mean CPU of every other primary (the 180-degree turn, side swaps).\n\n";
  md << "| case | solver | whole pose CPU ms | whole pose wall ms | posing wall ms | hypotheses | first reading CPU ms | "
        "each other CPU ms | kept reading | confidence | iterations | final energy | "
        "vertex mean mm | scan→mesh mm | inverted tets |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
}

/** Prints one solver's run of a case and adds its row, its readings and its times to md and totals. */
void
recordRun (const Case& c, int s, const Run& r, std::ostringstream& md, Totals& totals)
{
  if (s == 0)
    print_highlight ("%s\n", c.name.c_str ());
  print_info ("  %-8s %s CPU %.0f ms, whole %.0f ms, posing %.0f ms, %d hypotheses, %d iterations, vertex %.1f mm, scan->mesh %.2f mm, "
              "%d inverted\n",
              kSolverNames[s], r.ok ? "" : r.error.c_str (), r.cpu_ms, r.whole_ms, r.pose_ms, r.hypotheses, r.iterations,
              r.vertex_mean_mm, r.scan_mesh_mm, r.inverted);
  md << "| " << c.name << " | " << kSolverNames[s] << " | " << (r.ok ? fmt (r.cpu_ms, 0) : r.error.substr (0, 60) + " …") << " | "
     << fmt (r.whole_ms, 0) << " | " << fmt (r.pose_ms, 0) << " | " << r.hypotheses << " | "
     << fmt (r.first_cpu_ms, 0) << " | " << (r.extra > 0 ? fmt (r.extra_cpu_ms / r.extra, 0) : std::string ("–")) << " | "
     << (r.ok ? std::to_string (r.chosen_mask) : std::string ("–")) << " | "
     << (r.ok ? fmt (r.confidence, 2) + (r.uncertain ? " (uncertain)" : "") : std::string ("–")) << " | "
     << r.iterations << " | " << fmt (r.final_energy * 1e6, 3) << "e-6 | " << fmt (r.vertex_mean_mm) << " | "
     << fmt (r.scan_mesh_mm, 2) << " | " << r.inverted << " |\n";
  std::istringstream rows (r.readings);
  for (std::string row; std::getline (rows, row);)
    totals.readings += "| " + c.name + " | " + kSolverNames[s] + row + "\n";
  if (r.ok && r.extra > 0)
    totals.extra_cpu[s].push_back (r.extra_cpu_ms / r.extra);
  if (r.ok)
  {
    totals.whole[s].push_back (r.cpu_ms);
    totals.wall_ms[s].push_back (r.whole_ms);
  }
}

/** Keeps the case where Newton is furthest behind the explicit flow (vertex mean, scan→mesh) when both posed it. */
void
compareSolvers (const Case& c, const Run (&runs)[2], Totals& totals)
{
  if (!runs[0].ok || !runs[1].ok)
    return;
  const double dv = runs[0].vertex_mean_mm - runs[1].vertex_mean_mm;
  const double ds = runs[0].scan_mesh_mm - runs[1].scan_mesh_mm;
  if (dv > totals.worst_vertex)
  {
    totals.worst_vertex = dv;
    totals.worst_vertex_case = c.name;
  }
  if (ds > totals.worst_scan)
  {
    totals.worst_scan = ds;
    totals.worst_scan_case = c.name;
  }
}

/** Poses every case with the chosen solvers, the case table's rows into md, the rest into totals. */
void
poseCases (const Arguments& a, const std::shared_ptr<const autopose::TemplateBundle>& bundle, const std::vector<Case>& list,
           autopose::Progress& progress, std::ostringstream& md, Totals& totals)
{
  int case_number = 0;
  for (const Case& c : list)
  {
    progress.stage (c.name, ++case_number, static_cast<int> (list.size ()));
    const Scan scan = simulate (c);
    Run runs[2];
    for (int s = 0; s < 2; ++s)
    {
      if (!a.run_solver[s])
        continue;
      runs[s] = pose (bundle, scan, kSolvers[s], a.rounds);
      progress.clear ();
      recordRun (c, s, runs[s], md, totals);
    }
    compareSolvers (c, runs, totals);
  }
}

/** The tables after the case table: the per-solver medians, every primary reading, the largest differences. */
void
writeSummaries (const Totals& totals, std::ostringstream& md)
{
  md << "\n| solver | median whole pose CPU ms | 95th percentile CPU ms | median CPU ms of each extra hypothesis | median whole pose wall ms |\n|---|---|---|---|---|\n";
  for (int s = 0; s < 2; ++s)
    md << "| " << kSolverNames[s] << " | " << fmt (percentile (totals.whole[s], 0.5), 0) << " | " << fmt (percentile (totals.whole[s], 0.95), 0)
       << " | " << fmt (percentile (totals.extra_cpu[s], 0.5), 0) << " | " << fmt (percentile (totals.wall_ms[s], 0.5), 0) << " |\n";
  md << "\n## Every primary reading: its score at the race's checkpoints and at the end\n\n"
     << "Stage 1 / cloud stage: the reading's score at the end of the initial alignment (stage 1, the correspondence springs) "
     << "and at the end of the first cloud stage, over the best such score of the case (– : not reached, a reading raced out earlier); "
     << "final: its score at the end over the kept reading's (a raced-out reading's final is estimated: its early ratio to the kept reading to the "
     << "power HypothesisRace::final_exponent). Mask: 0 the labels as found, 1 hands swapped, 2 feet swapped, 3 turned 180 degrees.\n\n"
     << "| case | solver | mask | stage 1 / best | cloud stage / best | final / kept | reading | CPU ms |\n|---|---|---|---|---|---|---|---|\n"
     << totals.readings;
  md << "\nLargest accuracy differences, Newton minus explicit: vertex mean " << fmt (totals.worst_vertex) << " mm ("
     << totals.worst_vertex_case << "), scan→mesh " << fmt (totals.worst_scan, 2) << " mm (" << totals.worst_scan_case << ").\n";
}

/** The size sweep (walking, complete, σ 5 mm at each -sizes point count), its table into md. */
void
sizeSweep (const Arguments& a, const std::shared_ptr<const autopose::TemplateBundle>& bundle, autopose::Progress& progress,
           std::ostringstream& md)
{
  md << "\n## Time against scan size (walking, complete, σ 5 mm; the scan posed as given, no down-sampling)\n\n"
     << "| points | solver | whole pose CPU ms | whole pose wall ms | iterations | scan→mesh mm |\n|---|---|---|---|---|---|\n";
  for (std::size_t n : a.sizes)
  {
    Case c;
    c.pose = "walking";
    c.points = n;
    progress.stage ("walking, " + std::to_string (n) + " points");
    const Scan scan = simulate (c);
    for (int s = 0; s < 2; ++s)
    {
      if (!a.run_solver[s])
        continue;
      const Run r = pose (bundle, scan, kSolvers[s], a.rounds);
      progress.clear ();
      if (s == 0)
        print_highlight ("walking, %zu points\n", n);
      print_info ("  %-8s whole %.0f ms, posing %.0f ms\n", kSolverNames[s], r.whole_ms, r.pose_ms);
      md << "| " << n << " | " << kSolverNames[s] << " | " << (r.ok ? fmt (r.cpu_ms, 0) : r.error) << " | "
         << fmt (r.whole_ms, 0) << " | " << r.iterations << " | " << fmt (r.scan_mesh_mm, 2) << " |\n";
    }
  }
}

/** The benchmark once the arguments are checked: the template loaded, the cases posed, the sweep,
  * the report printed and written. */
void
runBenchmark (const Arguments& a)
{
  const autopose::TriangleMesh mesh = autopose::loadDefaultTemplate ();
  autopose::TemplateBundleOptions bundle_options;
  const auto bundle = std::make_shared<const autopose::TemplateBundle> (autopose::loadOrBuildTemplateBundle (
      mesh, autopose::defaultTemplateBundleCachePath (mesh, bundle_options), bundle_options));
  std::vector<Case> list = cases ();
  if (a.quick)
    list.resize (3);
  if (!a.only.empty ())
    list.erase (std::remove_if (list.begin (), list.end (), [&] (const Case& c) { return c.name.find (a.only) == std::string::npos; }),
                list.end ());
  std::ostringstream md;
  writeIntroduction (md, mesh, *bundle, a);
  Totals totals;
  autopose::Progress progress ("autopose_benchmark_solver");
  poseCases (a, bundle, list, progress, md, totals);
  writeSummaries (totals, md);
  if (a.sweep)
    sizeSweep (a, bundle, progress, md);
  progress.finish ("every case posed by both solvers");
  struct rusage usage;
  getrusage (RUSAGE_SELF, &usage);
  md << "\nPeak memory of the whole run (both solvers, every case): " << usage.ru_maxrss / 1024 << " MB.\n";
  const std::string text = md.str ();
  std::printf ("\n%s", text.c_str ());
  autopose::saveTextFile (a.out_path, text);
  print_info ("Written %s\n", a.out_path.c_str ());
}

} // namespace

int
main (int argc, char** argv)
{
  Arguments a;
  if (const int stop = parseArguments (argc, argv, a); stop != autopose::tools::kGoOn)
    return stop;
  try
  {
    runBenchmark (a);
  }
  catch (const std::exception& e)
  {
    print_error ("autopose_benchmark_solver: %s\n", e.what ());
    return 1;
  }
  return 0;
}

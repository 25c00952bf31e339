// autopose_benchmark_correspondence: accuracy and speed of the extremity / correspondence stage
// (ExtremaMatcher, the core of ExtremaCorrespondenceEstimation) on real scans with ground truth
// and on simulated scans of the poseable default template. Prints a table and writes Markdown.

#include <autopose/common/tool_main.h>
#include <autopose/common/command_line.h>
#include <autopose/common/cloud_io.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/progress.h>
#include <autopose/features/spectral_embedding.h>
#include <autopose/registration/correspondence_rejection_extrema.h>
#include <autopose/registration/extrema_matcher.h>
#include <autopose/registration/extrema_noise.h>
#include <autopose/simulation/depth_camera.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/scan_simulation.h>
#include <autopose/surface/mesh_sampling.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include "correspondence_case_evaluation.h"

#include <algorithm>
#include <array>
#include <limits>
#include <chrono>
#include <ctime>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

using namespace pcl::console;
using autopose::registration::ExtremaMatcher;
using autopose::registration::ExtremaPair;
using autopose::tools::CaseResult;
using autopose::tools::Condition;
using autopose::tools::evaluate;

namespace {

void
printHelp (const char* name)
{
  print_error ("Syntax is: %s <options>\n", name);
  print_info ("  Runs the extremity and correspondence stage on every benchmark condition and writes the table.\n");
  print_info ("  where options are:\n");
  print_info ("     -data dir   = real data folder (default: ");
  print_value ("%s", AUTOPOSE_DATA_DIR);
  print_info (")\n");
  print_info ("     -out f.md   = Markdown table (default: ");
  print_value ("doc/benchmark_correspondence.md");
  print_info (" under the source tree)\n");
  print_info ("     -random n   = random poses per simulated condition (default: ");
  print_value ("20");
  print_info (")\n");
  print_info ("     -quick      = presets only, no random poses (a smoke run)\n");
  print_info ("     -gps        = also give both GPS embeddings to the stage (slow: two eigensolves per case)\n");
  print_info ("     -nodes n    = graph nodes per body (default: ");
  print_value ("4000");
  print_info (")\n");
  print_info ("     -hidden     = also the hidden-extremity sets: each preset with one extremity cut out (the points\n"
              "                   within 12, 18, 25 %% of height of its tip), 35 scans each\n");
  print_info ("     -hard       = also every simulated condition on issue 19's presets (PoseableTemplate::hardPresetNames:\n"
              "                   raised limbs, joined hands, folded legs, kneeling, one-camera occlusion), in rows of their own\n");
  print_info ("     -no_joined_hands = refuse joined hands (ExtremaParameters::allow_joined_hands off)\n");
  print_info ("     -max_truncation t = the truncated-limb threshold (default: ");
  print_value ("0.10");
  print_info ("; 0 = off)\n");
  print_info ("     -no_partial = refuse every scan without five extremities (ExtremaParameters::allow_one_missing off)\n");
  print_info ("     -partial_error e, -partial_side c, -partial_margin d = the partial-labelling thresholds (defaults: ");
  print_value ("0.06, 0.5, 0.02");
  print_info ("; to measure their distributions)\n");
  print_info ("     -no_two_missing = refuse the head and both feet with both hands missing (ExtremaParameters::allow_two_missing\n"
              "                   off; on by default; -two_missing = on, the default); -two_missing_error e, -two_missing_margin d =\n"
              "                   its thresholds (defaults: ");
  print_value ("%g, %g", autopose::registration::ExtremaParameters ().max_two_missing_geodesic_error,
               autopose::registration::ExtremaParameters ().min_two_missing_margin);
  print_info (")\n");
  print_info ("     -min_strength s, -min_persistence p = candidate thresholds (defaults: ");
  print_value ("%g, %g", autopose::registration::ExtremaParameters ().min_labelled_strength,
               autopose::registration::ExtremaParameters ().min_persistence);
  print_info ("; to measure their distributions)\n");
  print_info ("     -side c     = the five-labelling side-confidence threshold (default: ");
  print_value ("%g", autopose::registration::ExtremaParameters ().min_side_confidence);
  print_info ("; 0 = gate open, to measure the distribution)\n");
  print_info ("     -refine f   = graph refinement factor for bodies with fewer than four strong candidates (default: ");
  print_value ("%g", autopose::registration::ExtremaParameters ().refine_factor);
  print_info ("; 1 = off)\n");
  print_info ("     -max_edge f = graph edges longer than f x the median are cut (default: ");
  print_value ("%g", autopose::registration::BodyGraphParameters ().max_edge_factor);
  print_info (")\n");
  print_info ("     -contact g  = the contact retry's midpoint gap, x the voxel (default: ");
  print_value ("%g", autopose::registration::ExtremaParameters ().contact_retry_gap);
  print_info ("; 0 = off)\n");
  print_info ("     -finer_retry = also the finer-graph retry of an incomplete labelling (doc/correspondence.md step 13b;\n"
              "                   off by default since the contact retry, step 15)\n");
  print_info ("     -only a,b   = only the conditions whose name contains one of these (comma separated, e.g.\n"
              "                   \"sigma 10,one camera\"); prints those rows, writes no file unless -out is given\n");
  print_info ("     -repeat n   = run each scan's stage n times and time the fastest run (default: 1; the\n"
              "                   results are the same every run; less disturbed by other processes)\n");
  print_info ("     -threads n  = threads for the stage's candidate fields and descriptor matching (default: 1)\n");
  print_info ("     -dump f.txt = write every case's labelled extremities and pairs (to compare two builds)\n");
  print_info ("     -v          = print every case that is not fully right (-vv: every case)\n");
  print_info ("     -h          = this help\n");
}

Eigen::MatrixXd
embedding (const Eigen::MatrixX3d& points)
{
  const autopose::SpectralEmbedding e =
      autopose::computeSpectralEmbedding (points, autopose::registration::noiseAdaptedEmbeddingParameters (points));
  return e.gps;
}

/** Process CPU time (all threads), ms: unlike wall time, barely affected by other processes. */
double
cpu_ms ()
{
  return 1000.0 * static_cast<double> (std::clock ()) / CLOCKS_PER_SEC;
}

double
now_ms ()
{
  return std::chrono::duration<double, std::milli> (std::chrono::steady_clock::now ().time_since_epoch ()).count ();
}

/** The stage run repeat times on the same input (the same result every time): wall and CPU time
  * of the fastest run, so that another process's burst does not count. */
template <typename Stage>
bool
timedStage (int repeat, const Stage& stage, double& ms, double& cpu)
{
  bool ok = false;
  ms = cpu = std::numeric_limits<double>::infinity ();
  for (int r = 0; r < std::max (1, repeat); ++r) {
    const double t0 = now_ms (), c0 = cpu_ms ();
    ok = stage ();
    const double wall = now_ms () - t0, used = cpu_ms () - c0;
    if (wall < ms) {
      ms = wall;
      cpu = used;
    }
  }
  return ok;
}

/** One case in the -dump file: the labelled extremities (scan point per Extremity, -1 missing)
  * and every pair (template point, scan point, label), so two builds can be compared exactly. */
void
dumpCase (std::ofstream* dump, const std::string& condition, const std::string& name, bool ok, const ExtremaMatcher& m,
          const std::vector<ExtremaPair>& pairs)
{
  if (!dump)
    return;
  const auto& r = m.getScanExtremities ();
  *dump << condition << " | " << name << " | ok " << ok << " complete " << r.complete << " nodes " << m.getScanAnalysis ().graph.size ()
        << " | extremities";
  for (int i : r.index)
    *dump << " " << i;
  *dump << " | " << r.message << "\n";
  for (const auto& p : pairs)
    *dump << "  " << p.source << " " << p.target << " " << p.label << "\n";
}

/** The command line once parsed. */
struct Arguments
{
  std::string data = AUTOPOSE_DATA_DIR;
  std::string out = std::string (AUTOPOSE_SOURCE_DIR) + "/doc/benchmark_correspondence.md";
  bool out_given = false;
  int random = 20, repeat = 1;
  std::unique_ptr<std::ofstream> dump_file;  ///< -dump, or none
  bool quick = false, gps = false, hidden = false, hard = false, verbose = false, verbose_all = false;
  autopose::registration::ExtremaParameters parameters;
  std::string only_list;          ///< -only as given
  std::vector<std::string> only;  ///< -only split at the commas

  std::ofstream*
  dump () const
  {
    return dump_file.get ();
  }

  /** Whether -only lets the condition of this name run (every one without -only). */
  bool
  selected (const std::string& name) const
  {
    if (only.empty ())
      return true;
    for (const auto& o : only)
      if (name.find (o) != std::string::npos)
        return true;
    return false;
  }
};

constexpr int kGoOn = -1;  ///< parseArguments: no reason to stop, run the tool

/** The stage's parameters from the command line (the development thresholds among them, to
  * measure their right and wrong distributions). \return kGoOn, or 1 with a message */
int
parseStageParameters (int argc, char** argv, autopose::registration::ExtremaParameters& parameters)
{
  autopose::parseOption (argc, argv, "-nodes", parameters.graph.target_nodes, 100, 100000);
  autopose::parseOption (argc, argv, "-partial_error", parameters.max_partial_geodesic_error, 0.0, 10.0);
  autopose::parseOption (argc, argv, "-partial_side", parameters.min_partial_side_confidence, 0.0, 1.0);
  autopose::parseOption (argc, argv, "-partial_margin", parameters.min_partial_margin, 0.0, 10.0);
  autopose::parseOption (argc, argv, "-two_missing_error", parameters.max_two_missing_geodesic_error, 0.0, 10.0);
  autopose::parseOption (argc, argv, "-two_missing_margin", parameters.min_two_missing_margin, 0.0, 10.0);
  if (find_switch (argc, argv, "-two_missing"))
    parameters.allow_two_missing = true;
  if (find_switch (argc, argv, "-no_two_missing"))
    parameters.allow_two_missing = false;
  if (find_switch (argc, argv, "-no_joined_hands"))
    parameters.allow_joined_hands = false;
  autopose::parseOption (argc, argv, "-max_truncation", parameters.max_truncation, 0.0, 10.0);
  autopose::parseOption (argc, argv, "-min_strength", parameters.min_labelled_strength, 0.0, 10.0);
  autopose::parseOption (argc, argv, "-max_edge", parameters.graph.max_edge_factor, 0.0, 100.0);
  autopose::parseOption (argc, argv, "-refine", parameters.refine_factor, 0.0, 100.0);
  autopose::parseOption (argc, argv, "-contact", parameters.contact_retry_gap, 0.0, 100.0);
  autopose::parseOption (argc, argv, "-side", parameters.min_side_confidence, 0.0, 1.0);
  autopose::parseOption (argc, argv, "-threads", parameters.threads, 1, 256);
  if (parameters.threads < 1) {
    print_error ("-threads %d: the stage's thread count must be at least 1.\n", parameters.threads);
    return 1;
  }
  autopose::parseOption (argc, argv, "-min_persistence", parameters.min_persistence, 0.0, 100.0);
  if (find_switch (argc, argv, "-finer_retry"))
    parameters.finer_retry = true;
  if (find_switch (argc, argv, "-no_partial"))
    parameters.allow_one_missing = false;
  return kGoOn;
}

/** Reads and checks the command line. \return kGoOn, or the exit code (help, or a message printed) */
int
parseArguments (int argc, char** argv, Arguments& a)
{
  if (find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help")) {
    printHelp (argv[0]);
    return 0;
  }
  static const autopose::CommandLineOptions command_line{
      {"-contact", "-data", "-dump", "-max_edge", "-max_truncation", "-min_persistence", "-min_strength", "-nodes", "-only", "-out", "-partial_error", "-partial_margin", "-partial_side", "-random", "-two_missing_error", "-two_missing_margin", "-refine", "-repeat", "-side", "-threads"},
      {"-gps", "-hard", "-hidden", "-finer_retry", "-no_joined_hands", "-no_partial", "-no_two_missing", "-quick", "-two_missing", "-v", "-vv"}};
  if (const std::string bad = autopose::checkCommandLine (argc, argv, command_line); !bad.empty ()) {
    pcl::console::print_error ("%s\n", bad.c_str ());
    return 1;
  }
  parse_argument (argc, argv, "-data", a.data);
  a.out_given = parse_argument (argc, argv, "-out", a.out) >= 0;
  autopose::parseOption (argc, argv, "-random", a.random, 0, 10000);
  autopose::parseOption (argc, argv, "-repeat", a.repeat, 1, 100);
  if (a.repeat < 1) {
    print_error ("-repeat %d: the number of timed runs per scan must be at least 1.\n", a.repeat);
    return 1;
  }
  std::string dump_path;
  if (parse_argument (argc, argv, "-dump", dump_path) >= 0) {
    a.dump_file.reset (new std::ofstream (dump_path));
    if (!*a.dump_file) {
      print_error ("-dump %s: cannot write this file (a writable path is needed).\n", dump_path.c_str ());
      return 1;
    }
  }
  a.quick = find_switch (argc, argv, "-quick");
  a.gps = find_switch (argc, argv, "-gps");
  a.hidden = find_switch (argc, argv, "-hidden");
  a.hard = find_switch (argc, argv, "-hard");
  a.verbose = find_switch (argc, argv, "-v") || find_switch (argc, argv, "-vv");
  a.verbose_all = find_switch (argc, argv, "-vv");
  if (const int stop = parseStageParameters (argc, argv, a.parameters); stop != kGoOn)
    return stop;
  parse_argument (argc, argv, "-only", a.only_list);
  std::stringstream ss (a.only_list);
  std::string item;
  while (std::getline (ss, item, ','))
    if (!item.empty ())
      a.only.push_back (item);
  if (a.quick)
    a.random = 0;
  if (a.random < 0) {
    print_error ("-random must be >= 0 (got %d).\n", a.random);
    return 1;
  }
  return kGoOn;
}

/** One real scan with ground truth (vertex i of the source lands on vertex i of truth_path),
  * matched after a seeded rigid motion: its condition of one case. */
void
measureRealScan (const Arguments& a, autopose::Progress& progress, const std::string& name, const std::string& source_path,
                 const std::string& target_path, const std::string& truth_path, std::vector<Condition>& conditions)
{
  if (!a.selected (name))
    return;
  progress.stage (name);
  const autopose::TriangleMesh source = autopose::loadMesh (source_path);
  const autopose::TriangleMesh truth = autopose::loadMesh (truth_path);
  auto cloud = autopose::loadCloud (target_path);
  Eigen::MatrixX3d scan (static_cast<Eigen::Index> (cloud->size ()), 3);
  for (std::size_t i = 0; i < cloud->size (); ++i)
    scan.row (static_cast<Eigen::Index> (i)) = (*cloud)[i].getVector3fMap ().cast<double> ().transpose ();
  const double height = source.vertices.col (1).maxCoeff () - source.vertices.col (1).minCoeff ();
  ExtremaMatcher m;
  m.setParameters (a.parameters);
  Eigen::MatrixXd se, te;
  if (a.gps) {
    se = embedding (source.vertices);
    te = embedding (scan);
  }
  if (!m.setTemplate (source.vertices, a.gps ? &se : nullptr))
    throw autopose::InputError (source_path + ": " + m.getMessage ());
  // A rigid motion of the scan changes nothing but the frame: apply one and its inverse to the truth.
  const Eigen::Isometry3d motion = autopose::randomRigidMotion (7);
  Eigen::MatrixX3d moved = (scan * motion.linear ().transpose ()).rowwise () + motion.translation ().transpose ();
  Eigen::MatrixX3d truth_moved =
      (truth.vertices * motion.linear ().transpose ()).rowwise () + motion.translation ().transpose ();
  std::vector<ExtremaPair> pairs;
  double ms, cpu;
  const bool ok = timedStage (a.repeat, [&] { return m.match (moved, a.gps ? &te : nullptr, pairs); }, ms, cpu);
  dumpCase (a.dump (), name, "scan", ok, m, pairs);
  Condition c;
  c.name = name;
  c.cases.push_back (evaluate (m, ok, pairs, truth_moved, moved, height, ms, source.vertices, moved));
  c.cases.back ().cpu = cpu;
  if (!ok)
    print_warn ("    refused: %s\n", m.getScanExtremities ().message.c_str ());
  else if (!m.getScanExtremities ().complete)
    print_info ("    %s (side confidence %.2f, %s)\n", m.getScanExtremities ().message.c_str (),
                m.getScanExtremities ().side_confidence, c.cases.back ().right ? "right" : "WRONG");
  conditions.push_back (c);
}

/** The poseable default template, its samples and the matcher analysed on them: what every
  * simulated condition matches against. */
struct SimulatedTemplate
{
  autopose::PoseableTemplate pt = autopose::PoseableTemplate::fromDefaultTemplate ();
  autopose::MeshSamples samples = autopose::sampleMeshUniform (pt.restMesh (), 20000, 42);
  double rest_height = pt.restMesh ().vertices.col (1).maxCoeff () - pt.restMesh ().vertices.col (1).minCoeff ();
  ExtremaMatcher m;
  Eigen::MatrixXd embedding;  ///< -gps: the samples' embedding
};

/** Analyses the template for the matcher and prints its tip areas and how far the rest-pose rule's
  * extremities lie from the template's named vertices (person's own left = +X). */
void
prepareTemplate (const Arguments& a, SimulatedTemplate& t)
{
  t.m.setParameters (a.parameters);
  if (a.gps)
    t.embedding = embedding (t.samples.points);
  if (!t.m.setTemplate (t.samples.points, a.gps ? &t.embedding : nullptr))
    throw autopose::InputError ("default template: " + t.m.getMessage ());
  const auto& ta = t.m.getTemplateBody ().tip_area;
  print_info ("    template tip areas (head, hands, feet): %.2f %.2f %.2f %.2f %.2f\n", ta[0], ta[1], ta[2], ta[3], ta[4]);
  const auto te = t.m.getTemplateExtremities ();
  const auto named = t.pt.extremities ().asArray ();
  for (int e = 0; e < 5; ++e) {
    const double d = (t.pt.restMesh ().vertices.row (named[static_cast<std::size_t> (e)]) - t.samples.points.row (te.index[static_cast<std::size_t> (e)])).norm ();
    print_info ("    rest-pose rule: %-10s %.1f mm from the named vertex\n", autopose::registration::extremityName (e), d * 1000.0);
  }
}

using NamedPoses = std::vector<std::pair<std::string, autopose::Pose>>;

/** A simulated condition: the cameras, the noise and the body shape of its scans. */
struct SimCondition
{
  std::string name;
  std::string cameras;
  double sigma;  ///< noise, metres
  bool another;  ///< another person's shape
};

/** The simulated conditions on the presets and random poses, then (-hard) the same on issue 19's presets. */
std::vector<SimCondition>
simulatedConditions (bool hard, std::size_t& plain)
{
  const std::vector<SimCondition> sims = {
      {"simulated complete, clean", "complete", 0.0, false},
      {"simulated complete, another person", "complete", 0.0, true},
      {"simulated complete, sigma 2 mm", "complete", 0.002, false},
      {"simulated complete, sigma 5 mm", "complete", 0.005, false},
      {"simulated complete, sigma 10 mm", "complete", 0.010, false},
      {"simulated complete, sigma 20 mm", "complete", 0.020, false},
      {"simulated three cameras, clean", "three", 0.0, false},
      {"simulated one camera, clean", "front", 0.0, false},
  };
  plain = sims.size ();
  std::vector<SimCondition> runs = sims;
  if (hard)
    for (const SimCondition& sc : sims)
      runs.push_back ({sc.name + ", issue 19 presets", sc.cameras, sc.sigma, sc.another});
  return runs;
}

/** -vv: the head's embedding fit and offset from its truth, the tips' hollowness and shortfall. */
void
printSimulatedCaseDetail (const ExtremaMatcher& m, const std::string& pose, const CaseResult& r,
                          const autopose::SimulatedScan& scan, const Eigen::MatrixX3d& truth, double height)
{
  const auto& sb = m.getScanBody ();
  const Eigen::Vector3d up = sb.up, fw = sb.forward, left = up.cross (fw);
  const Eigen::Vector3d off = (scan.clean_points.row (m.getScanExtremities ().index[0]) -
                               truth.row (m.getTemplateExtremities ().index[0])).transpose ();
  print_info ("    %s embedding fit %.3f other %.3f confidence %.3f\n", pose.c_str (),
              m.getScanExtremities ().embedding_error, m.getScanExtremities ().embedding_other_error,
              m.getScanExtremities ().confidence);
  const double nearest_to_truth =
      (scan.clean_points.rowwise () - truth.row (m.getTemplateExtremities ().index[0])).rowwise ().norm ().minCoeff () / height;
  print_info ("    %s head error %.3f (nearest scan point to its truth %.3f), offset / height: up %+.3f forward %+.3f left %+.3f\n",
              pose.c_str (), r.label_error[0], nearest_to_truth, off.dot (up) / height, off.dot (fw) / height,
              off.dot (left) / height);
  const auto& sf = m.getScanExtremities ().shortfall;
  const auto hollow = autopose::tools::tipHollowness (m);
  print_info ("    %s hollow %.2f %.2f %.2f %.2f %.2f\n", pose.c_str (), hollow[0], hollow[1], hollow[2], hollow[3], hollow[4]);
  print_info ("    %s shortfall %.3f %.3f %.3f %.3f %.3f (label errors %.3f %.3f %.3f %.3f %.3f)\n", pose.c_str (),
              sf[0], sf[1], sf[2], sf[3], sf[4], r.label_error[0], r.label_error[1], r.label_error[2], r.label_error[3],
              r.label_error[4]);
}

/** -v: one case's acceptance, label errors, fit, coverage and stage time. */
void
printCaseSummary (const ExtremaMatcher& m, const std::string& pose, bool ok, const CaseResult& r)
{
  const auto& se = m.getScanExtremities ();
  print_info ("    %s: accepted %d%s%s visible %d sides %d errors %.3f %.3f %.3f %.3f %.3f fit %+.3f %+.3f %+.3f %+.3f %+.3f cov %.2f %.2f %.2f %.2f %.2f geo %.3f side %.2f nodes %d stage %.0f ms wall %.0f ms CPU %s\n", pose.c_str (), ok,
              r.partial ? " partial, missing " : "", r.partial ? r.missing_names.c_str () : "", r.visible, r.sides_right,
              r.label_error[0], r.label_error[1], r.label_error[2], r.label_error[3], r.label_error[4],
              se.extremity_error[0], se.extremity_error[1], se.extremity_error[2], se.extremity_error[3], se.extremity_error[4],
              se.extremity_coverage[0], se.extremity_coverage[1], se.extremity_coverage[2], se.extremity_coverage[3],
              se.extremity_coverage[4], se.geodesic_error, se.side_confidence, m.getScanAnalysis ().graph.size (), r.ms, r.cpu,
              se.message.c_str ());
}

/** One simulated condition: every pose posed, scanned with a seeded noise and rigid motion, and
  * matched; truth of each template sample on a scan is its location on the posed mesh, moved. */
Condition
measureSimulatedCondition (const Arguments& a, autopose::Progress& progress, SimulatedTemplate& t, const SimCondition& sc,
                           const NamedPoses& poses)
{
  Condition c;
  c.name = sc.name;
  progress.stage (sc.name + " (" + std::to_string (poses.size ()) + " poses)");
  const autopose::ShapeVariation shape =
      sc.another ? autopose::ShapeVariation::anotherPerson () : autopose::ShapeVariation ();
  const double height = t.rest_height * shape.height_scale;
  for (std::size_t k = 0; k < poses.size (); ++k) {
    progress.fraction (static_cast<double> (k) / static_cast<double> (poses.size ()), poses[k].first);
    const autopose::TriangleMesh posed = t.pt.posed (poses[k].second, shape);
    autopose::ScanOptions options;
    options.noise.sigma = sc.sigma;
    options.point_count = 20000;
    options.seed = 100 + k;
    options.motion = autopose::randomRigidMotion (200 + k);
    const auto cameras = autopose::cameraPreset (sc.cameras, posed);
    autopose::SimulatedScan scan;
    try {
      scan = autopose::simulateScan (posed, cameras, options);
    }
    catch (const autopose::InputError& e) {
      print_warn ("    %s: %s\n", poses[k].first.c_str (), e.what ());
      continue;
    }
    Eigen::MatrixX3d truth = autopose::locationsToPoints (posed, t.samples.locations);
    truth = (truth * scan.motion.linear ().transpose ()).rowwise () + scan.motion.translation ().transpose ();
    Eigen::MatrixXd scan_embedding;
    if (a.gps)
      scan_embedding = embedding (scan.points);
    std::vector<ExtremaPair> pairs;
    double ms, cpu;
    const bool ok = timedStage (a.repeat, [&] { return t.m.match (scan.points, a.gps ? &scan_embedding : nullptr, pairs); }, ms, cpu);
    dumpCase (a.dump (), sc.name, poses[k].first, ok, t.m, pairs);
    c.cases.push_back (evaluate (t.m, ok, pairs, truth, scan.clean_points, height, ms, t.samples.points, scan.points));
    c.cases.back ().cpu = cpu;
    if (a.verbose_all && ok)
      printSimulatedCaseDetail (t.m, poses[k].first, c.cases.back (), scan, truth, height);
    if (a.verbose && (!c.cases.back ().all_five || a.verbose_all))
      printCaseSummary (t.m, poses[k].first, ok, c.cases.back ());
  }
  return c;
}

/** -hidden, one radius: every preset x every extremity, the points within radius x height of that
  * extremity's true tip removed from a clean complete scan (a hand or foot out of the view, a head
  * without its top); right = the hidden one named missing (or its stump never labelled more than
  * 5 % off) and the rest right. */
Condition
measureHiddenCondition (const Arguments& a, autopose::Progress& progress, SimulatedTemplate& t, double radius,
                        const std::string& name)
{
  Condition c;
  c.name = name;
  progress.stage (name);
  const auto presets = autopose::PoseableTemplate::presetNames ();
  for (std::size_t k = 0; k < presets.size (); ++k) {
    progress.fraction (static_cast<double> (k) / static_cast<double> (presets.size ()), presets[k]);
    const autopose::TriangleMesh posed = t.pt.posed (t.pt.presetPose (presets[k]));
    autopose::ScanOptions options;
    options.point_count = 20000;
    options.seed = 100 + k;
    options.motion = autopose::randomRigidMotion (200 + k);
    const autopose::SimulatedScan scan = autopose::simulateScan (posed, autopose::cameraPreset ("complete", posed), options);
    Eigen::MatrixX3d truth = autopose::locationsToPoints (posed, t.samples.locations);
    truth = (truth * scan.motion.linear ().transpose ()).rowwise () + scan.motion.translation ().transpose ();
    for (int e = 0; e < 5; ++e) {
      const Eigen::RowVector3d tip = truth.row (t.m.getTemplateExtremities ().index[static_cast<std::size_t> (e)]);
      Eigen::MatrixX3d points (scan.points.rows (), 3), clean (scan.points.rows (), 3);
      Eigen::Index n = 0;
      for (Eigen::Index i = 0; i < scan.points.rows (); ++i)
        if ((scan.clean_points.row (i) - tip).norm () > radius * t.rest_height) {
          points.row (n) = scan.points.row (i);
          clean.row (n++) = scan.clean_points.row (i);
        }
      points.conservativeResize (n, 3);
      clean.conservativeResize (n, 3);
      std::vector<ExtremaPair> pairs;
      double ms, cpu;
      const bool ok = timedStage (a.repeat, [&] { return t.m.match (points, nullptr, pairs); }, ms, cpu);
      const std::string case_name = presets[k] + " without " + autopose::registration::extremityName (e);
      dumpCase (a.dump (), c.name, case_name, ok, t.m, pairs);
      c.cases.push_back (evaluate (t.m, ok, pairs, truth, clean, t.rest_height, ms, t.samples.points, points));
      c.cases.back ().cpu = cpu;
      const CaseResult& r = c.cases.back ();
      if (a.verbose_all && ok) {
        const auto& sf = t.m.getScanExtremities ().shortfall;
        const auto hollow = autopose::tools::tipHollowness (t.m);
        print_info ("    %s: hollow %.2f %.2f %.2f %.2f %.2f\n", case_name.c_str (), hollow[0], hollow[1], hollow[2], hollow[3],
                    hollow[4]);
        print_info ("    %s: shortfall %.3f %.3f %.3f %.3f %.3f (label errors %.3f %.3f %.3f %.3f %.3f)\n", case_name.c_str (),
                    sf[0], sf[1], sf[2], sf[3], sf[4], r.label_error[0], r.label_error[1], r.label_error[2],
                    r.label_error[3], r.label_error[4]);
      }
      if (a.verbose && (ok && !r.right))
        print_info ("    %s: accepted wrong%s (errors %.3f %.3f %.3f %.3f %.3f) %s\n", case_name.c_str (),
                    r.partial ? " (partial)" : "", r.label_error[0], r.label_error[1], r.label_error[2], r.label_error[3],
                    r.label_error[4], t.m.getScanExtremities ().message.c_str ());
    }
  }
  return c;
}

/** Every condition -only selects: the real scans, the simulated conditions, the hidden sets. */
void
measureConditions (const Arguments& a, autopose::Progress& progress, std::vector<Condition>& conditions)
{
  const std::string b = a.data + "/ama_bouncing/", j = a.data + "/ama_jumping_noise/";
  measureRealScan (a, progress, "AMA bouncing, full target", b + "source.obj", b + "whole_target.obj", b + "whole_target.obj", conditions);
  measureRealScan (a, progress, "AMA bouncing, partial cloud", b + "source.obj", b + "target_pc.obj", b + "whole_target.obj", conditions);
  measureRealScan (a, progress, "AMA jumping, dense noise", j + "mesh_0000_source.obj", j + "mesh_0011_target_densenoise03.obj",
                   j + "mesh_0011_target_densenoise03.obj", conditions);
  measureRealScan (a, progress, "AMA jumping, sparse outliers", j + "mesh_0000_source.obj", j + "mesh_0018_target_sparsenoise005.obj",
                   j + "mesh_0018_target_sparsenoise005.obj", conditions);

  progress.stage ("building the poseable default template");
  SimulatedTemplate t;
  prepareTemplate (a, t);
  NamedPoses poses, hard_poses;
  for (const auto& n : autopose::PoseableTemplate::presetNames ())
    poses.emplace_back (n, t.pt.presetPose (n));
  for (int s = 0; s < a.random; ++s)
    poses.emplace_back ("random" + std::to_string (s), t.pt.randomPose (static_cast<std::uint64_t> (1000 + s)));
  for (const auto& n : autopose::PoseableTemplate::hardPresetNames ())
    hard_poses.emplace_back (n, t.pt.presetPose (n));
  std::size_t plain = 0;
  const std::vector<SimCondition> runs = simulatedConditions (a.hard, plain);
  for (std::size_t run = 0; run < runs.size (); ++run)
    if (a.selected (runs[run].name))
      conditions.push_back (measureSimulatedCondition (a, progress, t, runs[run], run < plain ? poses : hard_poses));

  for (double radius : a.hidden ? std::vector<double>{0.12, 0.18, 0.25} : std::vector<double> ()) {
    char name[128];
    std::snprintf (name, sizeof (name), "simulated complete, one extremity hidden (%.0f %% of height)", 100.0 * radius);
    if (a.selected (name))
      conditions.push_back (measureHiddenCondition (a, progress, t, radius, name));
  }
}

/** One condition's row of the table (and, when some truths had no scan points near them, the
  * rows of its visible cases). */
std::string
conditionRows (const Condition& c)
{
  int n = static_cast<int> (c.cases.size ()), refused = 0, five = 0, sides = 0, visible = 0, five_visible = 0,
      wrong_visible = 0, wrong_hidden = 0, partial_right = 0, partial_wrong = 0, wrong = 0;
  std::vector<double> e_mm, e_pct, ms, cpu, rej_pct, rec_pct, nb_pct;
  for (const CaseResult& r : c.cases) {
    refused += !r.complete;
    five += r.all_five;
    partial_right += r.complete && r.partial && r.right;
    partial_wrong += r.complete && r.partial && !r.right;
    wrong += r.complete && !r.right;
    sides += r.complete && r.sides_right;
    visible += r.visible;
    five_visible += r.visible && r.all_five;
    wrong_visible += r.visible && r.complete && !r.right;
    wrong_hidden += !r.visible && r.complete && !r.right;
    ms.push_back (r.ms);
    cpu.push_back (r.cpu);
    for (double e : r.rejected_error_m)
      rej_pct.push_back (100.0 * e / r.height);
    for (double e : r.reciprocal_error_m)
      rec_pct.push_back (100.0 * e / r.height);
    for (double e : r.neighbour_error_m)
      nb_pct.push_back (100.0 * e / r.height);
    for (double e : r.ext_error_m) {
      e_mm.push_back (e * 1000.0);
      e_pct.push_back (100.0 * e / r.height);
    }
  }
  using autopose::tools::percentile;
  char line[512];
  const double pc = n > 0 ? 100.0 / n : 0.0;
  const int accepted = n - refused;
  std::snprintf (line, sizeof (line),
                 "| %s | %d | %.0f %% | %.0f %% | %d / %d | %d | %.0f %% | %.0f (%.1f %%) | %.0f (%.1f %%) | %.0f / %.0f, %.0f / %.0f | %.0f, %.1f %% | %.0f, %.1f %% | %.0f, %.1f %%, %.1f %% |\n",
                 c.name.c_str (), n, refused * pc, five * pc, partial_right, partial_wrong, wrong, sides * pc, percentile (e_mm, 0.5),
                 percentile (e_pct, 0.5), percentile (e_mm, 0.9), percentile (e_pct, 0.9), percentile (ms, 0.5),
                 percentile (cpu, 0.5), percentile (ms, 1.0), percentile (cpu, 1.0), accepted > 0 ? static_cast<double> (rej_pct.size ()) / accepted : 0.0,
                 percentile (rej_pct, 0.9), accepted > 0 ? static_cast<double> (rec_pct.size ()) / accepted : 0.0,
                 percentile (rec_pct, 0.9), accepted > 0 ? static_cast<double> (nb_pct.size ()) / accepted : 0.0,
                 percentile (nb_pct, 0.5), percentile (nb_pct, 0.9));
  std::string rows = line;
  if (visible < n) {
    std::snprintf (line, sizeof (line),
                   "| ... of which all five visible | %d | | %.0f %% | | | | | | | | | |\n| ... wrong labellings: all visible / some hidden "
                   "| %d / %d | | | | | | | | | | | |\n",
                   visible, visible > 0 ? 100.0 * five_visible / visible : 0.0, wrong_visible, wrong_hidden);
    rows += line;
  }
  return rows;
}

/** The Markdown table of every condition. */
std::string
conditionTable (const std::vector<Condition>& conditions)
{
  std::ostringstream md;
  md << "| condition | cases | refused | all five within 5 % | partial (4 or 3 of 5): right / wrong | accepted but wrong | left/right right | ext. median mm (% h) | ext. p90 mm (% h) | "
        "stage ms wall / CPU: median, max | after rejector: pairs, p90 % h | reciprocal: pairs, p90 % h | neighbourhood rejector: pairs, median, p90 % h |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Condition& c : conditions)
    md << conditionRows (c);
  return md.str ();
}

/** The table under a header saying how it was made (the command line, what each column means).
  * \return the exit code */
int
writeTable (const Arguments& a, const std::string& table)
{
  const auto& parameters = a.parameters;
  std::ofstream f (a.out);
  f << "# Benchmark: extremity correspondences\n\n"
    << "Written by `autopose_benchmark_correspondence" << (a.quick ? " -quick" : "") << (a.gps ? " -gps" : "") << (a.hidden ? " -hidden" : "")
    << (a.repeat > 1 ? " -repeat " + std::to_string (a.repeat) : std::string ())
    << (parameters.allow_two_missing ? "" : " -no_two_missing") << (a.hard ? " -hard" : "")
    << (parameters.allow_joined_hands ? "" : " -no_joined_hands")
    << (parameters.threads > 1 ? " -threads " + std::to_string (parameters.threads) : std::string ())
    << "` (Release, this machine). Every scan gets a seeded rigid motion. \"all five within 5 %\": every labelled\n"
    << "extremity lies within 5 % of body height of its true position (left/right included). \"left/right right\": of all\n"
    << "cases, those accepted with each hand and foot nearer its own truth than the other side's. Extended errors: distance\n"
    << "between the matched scan point and where the template sample truly lies, over all extended pairs of accepted\n"
    << "cases. Stage time: matching one scan to the analysed template (" << (a.gps ? "embeddings given" : "no embeddings")
    << "), without loading, on " << parameters.threads << " thread(s); wall time and process CPU time (all threads; less affected by the\n"
    << "other processes of a shared machine)" << (a.repeat > 1 ? ", of the fastest of " + std::to_string (a.repeat) + " runs per scan" : std::string ())
    << "; median and maximum over the condition's cases.\n\n"
    << table;
  if (!f) {
    print_error ("Cannot write %s.\n", a.out.c_str ());
    return 1;
  }
  print_highlight ("Wrote ");
  print_value ("%s\n", a.out.c_str ());
  return 0;
}

} // namespace

/** The tool; main runs it through autopose::runToolMain (any exception: a sentence, exit 1). */
static int
runTool (int argc, char** argv)
{
  Arguments a;
  if (const int stop = parseArguments (argc, argv, a); stop != kGoOn)
    return stop;
  std::vector<Condition> conditions;
  autopose::Progress progress ("autopose_benchmark_correspondence");
  try {
    measureConditions (a, progress, conditions);
  }
  catch (const pcl::PCLException& e) {
    progress.finish ("failed");
    print_error ("%s\n", e.what ());
    return 1;
  }
  progress.finish ("all conditions measured");
  const std::string table = conditionTable (conditions);
  std::cout << "\n" << table;
  if (!a.only.empty () && conditions.empty ()) {
    print_error ("-only %s matches no condition (names as in the table, e.g. \"sigma 10\", \"one camera\", \"AMA\").\n",
                 a.only_list.c_str ());
    return 1;
  }
  if (!a.only.empty () && !a.out_given) {
    print_info ("Subset (-only): nothing written (give -out f.md to write it).\n");
    return 0;
  }
  return writeTable (a, table);
}

int
main (int argc, char** argv)
{
  return autopose::runToolMain (argc, argv, runTool);
}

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

namespace {

/** Development measure (-vv): per labelled extremity, how hollow its tip's plateau is: the nodes of
  * the tip region (within 0.06 x head-foot of the tip) whose distance from the body centre lies
  * within 1.5 voxels of the tip's; the distance from their centroid to the nearest node, in voxels.
  * A closed tip's plateau is a small patch (centroid on the surface); the open rim of a cut limb is
  * a ring (centroid in the hollow). */
std::array<double, 5>
tipHollowness (const ExtremaMatcher& m)
{
  std::array<double, 5> out{{-1, -1, -1, -1, -1}};
  const auto& g = m.getScanAnalysis ().graph;
  const auto& b = m.getScanBody ();
  if (m.getScanAnalysis ().centre < 0 || b.node[0] < 0 || b.node[3] < 0)
    return out;
  std::vector<double> from_centre;
  autopose::registration::geodesicDistances (g, m.getScanAnalysis ().centre, from_centre);
  const double length = b.distance[0][static_cast<std::size_t> (b.node[3])];
  for (int e = 0; e < 5; ++e) {
    const int tip = b.node[static_cast<std::size_t> (e)];
    if (tip < 0)
      continue;
    const double top = from_centre[static_cast<std::size_t> (tip)];
    Eigen::Vector3d c = Eigen::Vector3d::Zero ();
    int count = 0;
    for (int v = 0; v < g.size (); ++v)
      if (b.distance[static_cast<std::size_t> (e)][static_cast<std::size_t> (v)] < 0.06 * length &&
          from_centre[static_cast<std::size_t> (v)] > top - 1.5 * g.voxel_size) {
        c += g.nodes.row (v).transpose ();
        ++count;
      }
    c /= count;
    double nearest = std::numeric_limits<double>::infinity ();
    for (int v = 0; v < g.size (); ++v)
      nearest = std::min (nearest, (g.nodes.row (v).transpose () - c).norm ());
    out[static_cast<std::size_t> (e)] = nearest / g.voxel_size;
  }
  return out;
}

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

struct CaseResult
{
  bool complete = false;      // accepted: five labelled, or four with one missing
  bool partial = false;       // accepted with one extremity missing
  int missing = -1;           // the missing one of a partial labelling
  std::string missing_names;  // all missing ones (two: the head and feet labelled, both hands missing)
  bool right = false;         // every labelled extremity within 5 % of height of its truth, sides right
  bool all_five = false;      // five labelled and right
  bool sides_right = false;   // labelled hands and feet each nearer their own truth than the other side's
  bool visible = true;        // all five truths have scan points nearby (partial views)
  std::vector<double> ext_error_m;  // extended pairs, metres
  std::vector<double> rejected_error_m;    // extended pairs kept by CorrespondenceRejectorExtremaResidual
  std::vector<double> reciprocal_error_m;  // extended pairs kept by the reciprocal check
  std::vector<double> neighbour_error_m;   // extended pairs kept by CorrespondenceRejectorExtremaNeighbourhood
  double height = 1.0;
  double ms = 0.0;
  double cpu = 0.0;
  double label_error[5] = {0, 0, 0, 0, 0};  // fraction of height
};

struct Condition
{
  std::string name;
  std::vector<CaseResult> cases;
};

double
percentile (std::vector<double> v, double q)
{
  if (v.empty ())
    return std::numeric_limits<double>::quiet_NaN ();
  std::sort (v.begin (), v.end ());
  const std::size_t i = std::min (v.size () - 1, static_cast<std::size_t> (q * (v.size () - 1) + 0.5));
  return v[i];
}

/** Evaluates pairs. truth_of_source (S x 3): where each template point truly is on the scan's
  * body (scan frame); truth_of_scan (M x 3): noise-free scan points. */
CaseResult
evaluate (const ExtremaMatcher& m, bool ok, const std::vector<ExtremaPair>& pairs, const Eigen::MatrixX3d& truth_of_source,
          const Eigen::MatrixX3d& truth_of_scan, double height, double ms, const Eigen::MatrixX3d& source_points,
          const Eigen::MatrixX3d& scan_points)
{
  CaseResult r;
  r.height = height;
  r.ms = ms;
  r.complete = ok;
  const auto& te = m.getTemplateExtremities ();
  // Visible: some scan point within 5 % of height of each true extremity.
  for (int e = 0; e < 5; ++e) {
    const Eigen::RowVector3d t = truth_of_source.row (te.index[static_cast<std::size_t> (e)]);
    const double d = (truth_of_scan.rowwise () - t).rowwise ().norm ().minCoeff ();
    if (d > 0.05 * height)
      r.visible = false;
  }
  if (!ok)
    return r;
  const auto& se = m.getScanExtremities ();
  r.partial = !se.complete;
  auto labelled = [&] (int label) { return se.index[static_cast<std::size_t> (label)] >= 0; };
  auto err = [&] (int label, int truth) {
    if (!labelled (label))
      return 0.0;  // a missing extremity (partial labelling) is not an error
    return (truth_of_scan.row (se.index[static_cast<std::size_t> (label)]) -
            truth_of_source.row (te.index[static_cast<std::size_t> (truth)]))
        .norm ();
  };
  r.right = true;
  for (int e = 0; e < 5; ++e) {
    if (!labelled (e))
    {
      r.missing = e;
      r.missing_names += std::string (r.missing_names.empty () ? "" : " ") + autopose::registration::extremityName (e);
    }
    r.label_error[e] = err (e, e) / height;
    r.right = r.right && err (e, e) <= 0.05 * height;
  }
  // Each labelled hand and foot nearer its own truth than the other side's (a partial labelling's
  // single hand or foot included). Joined hands share one point, which cannot be nearer both
  // truths: they are right when each lies within 5 % of its own truth (above).
  r.sides_right = true;
  for (const auto& pair : {std::make_pair (1, 2), std::make_pair (2, 1), std::make_pair (3, 4), std::make_pair (4, 3)})
    if (labelled (pair.first) && !(se.hands_joined && pair.first <= 2))
      r.sides_right = r.sides_right && err (pair.first, pair.first) < err (pair.first, pair.second);
  r.right = r.right && r.sides_right;
  r.all_five = r.right && !r.partial;
  for (const auto& p : pairs)
    if (p.label < 0)
      r.ext_error_m.push_back ((truth_of_scan.row (p.target) - truth_of_source.row (p.source)).norm ());
  // The same pairs through the rejector the posing stage may use, and through the reciprocal check.
  pcl::CorrespondencesPtr all (new pcl::Correspondences);
  for (const auto& p : pairs)
    all->emplace_back (p.source, p.target, static_cast<float> (p.residual * p.residual));
  autopose::registration::CorrespondenceRejectorExtremaResidual rejector;
  rejector.setInputCorrespondences (all);
  pcl::Correspondences kept;
  rejector.getCorrespondences (kept);
  for (const auto& c : kept)
    if (c.distance > 0.0f)
      r.rejected_error_m.push_back ((truth_of_scan.row (c.index_match) - truth_of_source.row (c.index_query)).norm ());
  {
    autopose::registration::CorrespondenceRejectorExtremaNeighbourhood nr;  // defaults: k = 4, 0.3
    nr.setSourceMatrix (source_points);
    nr.setTargetMatrix (scan_points);
    nr.setInputCorrespondences (all);
    pcl::Correspondences nk;
    nr.getCorrespondences (nk);
    for (const auto& c : nk)
      if (c.distance > 0.0f)
        r.neighbour_error_m.push_back ((truth_of_scan.row (c.index_match) - truth_of_source.row (c.index_query)).norm ());
  }
  const std::vector<char> reciprocal = m.reciprocalFlags (pairs);
  for (std::size_t i = 0; i < pairs.size (); ++i)
    if (pairs[i].label < 0 && reciprocal[i])
      r.reciprocal_error_m.push_back ((truth_of_scan.row (pairs[i].target) - truth_of_source.row (pairs[i].source)).norm ());
  return r;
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

} // namespace

/** The tool; main runs it through autopose::runToolMain (any exception: a sentence, exit 1). */
static int
runTool (int argc, char** argv)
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
  std::string data = AUTOPOSE_DATA_DIR;
  std::string out = std::string (AUTOPOSE_SOURCE_DIR) + "/doc/benchmark_correspondence.md";
  int random = 20;
  parse_argument (argc, argv, "-data", data);
  const bool out_given = parse_argument (argc, argv, "-out", out) >= 0;
  autopose::parseOption (argc, argv, "-random", random, 0, 10000);
  int repeat = 1;
  autopose::parseOption (argc, argv, "-repeat", repeat, 1, 100);
  if (repeat < 1) {
    print_error ("-repeat %d: the number of timed runs per scan must be at least 1.\n", repeat);
    return 1;
  }
  std::string dump_path;
  std::unique_ptr<std::ofstream> dump_file;
  if (parse_argument (argc, argv, "-dump", dump_path) >= 0) {
    dump_file.reset (new std::ofstream (dump_path));
    if (!*dump_file) {
      print_error ("-dump %s: cannot write this file (a writable path is needed).\n", dump_path.c_str ());
      return 1;
    }
  }
  std::ofstream* dump = dump_file.get ();
  const bool quick = find_switch (argc, argv, "-quick");
  const bool gps = find_switch (argc, argv, "-gps");
  const bool hidden = find_switch (argc, argv, "-hidden");
  const bool hard = find_switch (argc, argv, "-hard");
  const bool verbose = find_switch (argc, argv, "-v") || find_switch (argc, argv, "-vv");
  const bool verbose_all = find_switch (argc, argv, "-vv");
  autopose::registration::ExtremaParameters parameters;
  autopose::parseOption (argc, argv, "-nodes", parameters.graph.target_nodes, 100, 100000);
  // Development: the partial-labelling thresholds (to measure right and wrong distributions).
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
  std::string only_list;
  parse_argument (argc, argv, "-only", only_list);
  std::vector<std::string> only;
  {
    std::stringstream ss (only_list);
    std::string item;
    while (std::getline (ss, item, ','))
      if (!item.empty ())
        only.push_back (item);
  }
  auto selected = [&only] (const std::string& name) {
    if (only.empty ())
      return true;
    for (const auto& o : only)
      if (name.find (o) != std::string::npos)
        return true;
    return false;
  };
  if (quick)
    random = 0;
  if (random < 0) {
    print_error ("-random must be >= 0 (got %d).\n", random);
    return 1;
  }
  std::vector<Condition> conditions;
  autopose::Progress progress ("autopose_benchmark_correspondence");

  try {
    // ---- real data: vertex i of the source lands on vertex i of the target ----
    auto real = [&] (const std::string& name, const std::string& source_path, const std::string& target_path,
                     const std::string& truth_path) {
      if (!selected (name))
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
      m.setParameters (parameters);
      Eigen::MatrixXd se, te;
      if (gps) {
        se = embedding (source.vertices);
        te = embedding (scan);
      }
      if (!m.setTemplate (source.vertices, gps ? &se : nullptr))
        throw autopose::InputError (source_path + ": " + m.getMessage ());
      // A rigid motion of the scan changes nothing but the frame: apply one and its inverse to the truth.
      const Eigen::Isometry3d motion = autopose::randomRigidMotion (7);
      Eigen::MatrixX3d moved = (scan * motion.linear ().transpose ()).rowwise () + motion.translation ().transpose ();
      Eigen::MatrixX3d truth_moved =
          (truth.vertices * motion.linear ().transpose ()).rowwise () + motion.translation ().transpose ();
      std::vector<ExtremaPair> pairs;
      double ms, cpu;
      const bool ok = timedStage (repeat, [&] { return m.match (moved, gps ? &te : nullptr, pairs); }, ms, cpu);
      dumpCase (dump, name, "scan", ok, m, pairs);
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
    };
    const std::string b = data + "/ama_bouncing/", j = data + "/ama_jumping_noise/";
    real ("AMA bouncing, full target", b + "source.obj", b + "whole_target.obj", b + "whole_target.obj");
    real ("AMA bouncing, partial cloud", b + "source.obj", b + "target_pc.obj", b + "whole_target.obj");
    real ("AMA jumping, dense noise", j + "mesh_0000_source.obj", j + "mesh_0011_target_densenoise03.obj",
          j + "mesh_0011_target_densenoise03.obj");
    real ("AMA jumping, sparse outliers", j + "mesh_0000_source.obj", j + "mesh_0018_target_sparsenoise005.obj",
          j + "mesh_0018_target_sparsenoise005.obj");

    // ---- simulated scans of the poseable default template ----
    progress.stage ("building the poseable default template");
    const autopose::PoseableTemplate pt = autopose::PoseableTemplate::fromDefaultTemplate ();
    const autopose::TriangleMesh& rest = pt.restMesh ();
    const autopose::MeshSamples samples = autopose::sampleMeshUniform (rest, 20000, 42);
    const double rest_height = rest.vertices.col (1).maxCoeff () - rest.vertices.col (1).minCoeff ();
    ExtremaMatcher m;
    m.setParameters (parameters);
    Eigen::MatrixXd template_embedding;
    if (gps)
      template_embedding = embedding (samples.points);
    if (!m.setTemplate (samples.points, gps ? &template_embedding : nullptr))
      throw autopose::InputError ("default template: " + m.getMessage ());
    // The rest-pose rule against the template's named extremity vertices (person's own left = +X).
    {
      const auto& ta = m.getTemplateBody ().tip_area;
      print_info ("    template tip areas (head, hands, feet): %.2f %.2f %.2f %.2f %.2f\n", ta[0], ta[1], ta[2], ta[3], ta[4]);
      const auto te = m.getTemplateExtremities ();
      const auto named = pt.extremities ().asArray ();
      for (int e = 0; e < 5; ++e) {
        const double d = (rest.vertices.row (named[static_cast<std::size_t> (e)]) - samples.points.row (te.index[static_cast<std::size_t> (e)])).norm ();
        print_info ("    rest-pose rule: %-10s %.1f mm from the named vertex\n", autopose::registration::extremityName (e), d * 1000.0);
      }
    }

    std::vector<std::pair<std::string, autopose::Pose>> poses;
    for (const auto& n : autopose::PoseableTemplate::presetNames ())
      poses.emplace_back (n, pt.presetPose (n));
    for (int s = 0; s < random; ++s)
      poses.emplace_back ("random" + std::to_string (s), pt.randomPose (static_cast<std::uint64_t> (1000 + s)));

    struct SimCondition
    {
      std::string name;
      std::string cameras;
      double sigma;
      bool another;
    };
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
    std::vector<std::pair<std::string, autopose::Pose>> hard_poses;
    for (const auto& n : autopose::PoseableTemplate::hardPresetNames ())
      hard_poses.emplace_back (n, pt.presetPose (n));
    std::vector<SimCondition> runs = sims;
    if (hard)
      for (const SimCondition& sc : sims)
        runs.push_back ({sc.name + ", issue 19 presets", sc.cameras, sc.sigma, sc.another});
    for (std::size_t run = 0; run < runs.size (); ++run) {
      const SimCondition& sc = runs[run];
      const std::vector<std::pair<std::string, autopose::Pose>>& poses_of_run = run < sims.size () ? poses : hard_poses;
      if (!selected (sc.name))
        continue;
      Condition c;
      c.name = sc.name;
      progress.stage (sc.name + " (" + std::to_string (poses_of_run.size ()) + " poses)");
      const autopose::ShapeVariation shape =
          sc.another ? autopose::ShapeVariation::anotherPerson () : autopose::ShapeVariation ();
      for (std::size_t k = 0; k < poses_of_run.size (); ++k) {
        progress.fraction (static_cast<double> (k) / static_cast<double> (poses_of_run.size ()), poses_of_run[k].first);
        const autopose::TriangleMesh posed = pt.posed (poses_of_run[k].second, shape);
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
          print_warn ("    %s: %s\n", poses_of_run[k].first.c_str (), e.what ());
          continue;
        }
        // Truth of each template sample on this scan: its location on the posed mesh, moved.
        Eigen::MatrixX3d truth = autopose::locationsToPoints (posed, samples.locations);
        truth = (truth * scan.motion.linear ().transpose ()).rowwise () + scan.motion.translation ().transpose ();
        Eigen::MatrixXd scan_embedding;
        if (gps)
          scan_embedding = embedding (scan.points);
        std::vector<ExtremaPair> pairs;
        double ms, cpu;
        const bool ok = timedStage (repeat, [&] { return m.match (scan.points, gps ? &scan_embedding : nullptr, pairs); }, ms, cpu);
        dumpCase (dump, sc.name, poses_of_run[k].first, ok, m, pairs);
        c.cases.push_back (evaluate (m, ok, pairs, truth, scan.clean_points, rest_height * shape.height_scale, ms, samples.points, scan.points));
        c.cases.back ().cpu = cpu;
        if (verbose_all && ok) {
          const auto& sb = m.getScanBody ();
          const Eigen::Vector3d up = sb.up, fw = sb.forward, left = up.cross (fw);
          const Eigen::Vector3d off = (scan.clean_points.row (m.getScanExtremities ().index[0]) -
                                       truth.row (m.getTemplateExtremities ().index[0])).transpose ();
          print_info ("    %s embedding fit %.3f other %.3f confidence %.3f\n", poses_of_run[k].first.c_str (),
                      m.getScanExtremities ().embedding_error, m.getScanExtremities ().embedding_other_error,
                      m.getScanExtremities ().confidence);
          const double nearest_to_truth =
              (scan.clean_points.rowwise () - truth.row (m.getTemplateExtremities ().index[0])).rowwise ().norm ().minCoeff () /
              (rest_height * shape.height_scale);
          print_info ("    %s head error %.3f (nearest scan point to its truth %.3f), offset / height: up %+.3f forward %+.3f left %+.3f\n",
                      poses_of_run[k].first.c_str (), c.cases.back ().label_error[0], nearest_to_truth,
                      off.dot (up) / (rest_height * shape.height_scale), off.dot (fw) / (rest_height * shape.height_scale),
                      off.dot (left) / (rest_height * shape.height_scale));
        }
        if (verbose_all && ok) {
          const auto& sf = m.getScanExtremities ().shortfall;
          const auto hollow = tipHollowness (m);
          print_info ("    %s hollow %.2f %.2f %.2f %.2f %.2f\n", poses_of_run[k].first.c_str (), hollow[0], hollow[1], hollow[2], hollow[3], hollow[4]);
          print_info ("    %s shortfall %.3f %.3f %.3f %.3f %.3f (label errors %.3f %.3f %.3f %.3f %.3f)\n", poses_of_run[k].first.c_str (),
                      sf[0], sf[1], sf[2], sf[3], sf[4], c.cases.back ().label_error[0], c.cases.back ().label_error[1],
                      c.cases.back ().label_error[2], c.cases.back ().label_error[3], c.cases.back ().label_error[4]);
        }
        if (verbose && (!c.cases.back ().all_five || verbose_all))
          print_info ("    %s: accepted %d%s%s visible %d sides %d errors %.3f %.3f %.3f %.3f %.3f fit %+.3f %+.3f %+.3f %+.3f %+.3f cov %.2f %.2f %.2f %.2f %.2f geo %.3f side %.2f nodes %d stage %.0f ms wall %.0f ms CPU %s\n", poses_of_run[k].first.c_str (), ok,
                      c.cases.back ().partial ? " partial, missing " : "",
                      c.cases.back ().partial ? c.cases.back ().missing_names.c_str () : "",
                      c.cases.back ().visible, c.cases.back ().sides_right, c.cases.back ().label_error[0],
                      c.cases.back ().label_error[1], c.cases.back ().label_error[2], c.cases.back ().label_error[3],
                      c.cases.back ().label_error[4], m.getScanExtremities ().extremity_error[0],
                      m.getScanExtremities ().extremity_error[1], m.getScanExtremities ().extremity_error[2],
                      m.getScanExtremities ().extremity_error[3], m.getScanExtremities ().extremity_error[4],
                      m.getScanExtremities ().extremity_coverage[0], m.getScanExtremities ().extremity_coverage[1],
                      m.getScanExtremities ().extremity_coverage[2], m.getScanExtremities ().extremity_coverage[3],
                      m.getScanExtremities ().extremity_coverage[4], m.getScanExtremities ().geodesic_error,
                      m.getScanExtremities ().side_confidence, m.getScanAnalysis ().graph.size (), c.cases.back ().ms, c.cases.back ().cpu,
                      m.getScanExtremities ().message.c_str ());
      }
      conditions.push_back (c);
    }

    // ---- hidden extremities (-hidden): one extremity cut out of a clean complete scan ----
    // The points within r x height of one extremity's true tip removed (a hand or foot out of the
    // view, a head without its top), every preset x every extremity; right = the hidden one named
    // missing (or its stump never labelled more than 5 % off) and the rest right.
    for (double radius : hidden ? std::vector<double>{0.12, 0.18, 0.25} : std::vector<double> ()) {
      Condition c;
      char name[128];
      std::snprintf (name, sizeof (name), "simulated complete, one extremity hidden (%.0f %% of height)", 100.0 * radius);
      c.name = name;
      if (!selected (c.name))
        continue;
      progress.stage (name);
      const auto presets = autopose::PoseableTemplate::presetNames ();
      for (std::size_t k = 0; k < presets.size (); ++k) {
        progress.fraction (static_cast<double> (k) / static_cast<double> (presets.size ()), presets[k]);
        const autopose::TriangleMesh posed = pt.posed (pt.presetPose (presets[k]));
        autopose::ScanOptions options;
        options.point_count = 20000;
        options.seed = 100 + k;
        options.motion = autopose::randomRigidMotion (200 + k);
        const autopose::SimulatedScan scan = autopose::simulateScan (posed, autopose::cameraPreset ("complete", posed), options);
        Eigen::MatrixX3d truth = autopose::locationsToPoints (posed, samples.locations);
        truth = (truth * scan.motion.linear ().transpose ()).rowwise () + scan.motion.translation ().transpose ();
        for (int e = 0; e < 5; ++e) {
          const Eigen::RowVector3d tip = truth.row (m.getTemplateExtremities ().index[static_cast<std::size_t> (e)]);
          Eigen::MatrixX3d points (scan.points.rows (), 3), clean (scan.points.rows (), 3);
          Eigen::Index n = 0;
          for (Eigen::Index i = 0; i < scan.points.rows (); ++i)
            if ((scan.clean_points.row (i) - tip).norm () > radius * rest_height) {
              points.row (n) = scan.points.row (i);
              clean.row (n++) = scan.clean_points.row (i);
            }
          points.conservativeResize (n, 3);
          clean.conservativeResize (n, 3);
          std::vector<ExtremaPair> pairs;
          double ms, cpu;
          const bool ok = timedStage (repeat, [&] { return m.match (points, nullptr, pairs); }, ms, cpu);
          dumpCase (dump, c.name, presets[k] + " without " + autopose::registration::extremityName (e), ok, m, pairs);
          c.cases.push_back (evaluate (m, ok, pairs, truth, clean, rest_height, ms, samples.points, points));
          c.cases.back ().cpu = cpu;
          if (verbose_all && ok) {
            const auto& sf = m.getScanExtremities ().shortfall;
            const auto hollow = tipHollowness (m);
            print_info ("    %s without %s: hollow %.2f %.2f %.2f %.2f %.2f\n", presets[k].c_str (), autopose::registration::extremityName (e),
                        hollow[0], hollow[1], hollow[2], hollow[3], hollow[4]);
            print_info ("    %s without %s: shortfall %.3f %.3f %.3f %.3f %.3f (label errors %.3f %.3f %.3f %.3f %.3f)\n",
                        presets[k].c_str (), autopose::registration::extremityName (e), sf[0], sf[1], sf[2], sf[3], sf[4],
                        c.cases.back ().label_error[0], c.cases.back ().label_error[1], c.cases.back ().label_error[2],
                        c.cases.back ().label_error[3], c.cases.back ().label_error[4]);
          }
          if (verbose && (ok && !c.cases.back ().right))
            print_info ("    %s without %s: accepted wrong%s (errors %.3f %.3f %.3f %.3f %.3f) %s\n", presets[k].c_str (),
                        autopose::registration::extremityName (e), c.cases.back ().partial ? " (partial)" : "",
                        c.cases.back ().label_error[0], c.cases.back ().label_error[1], c.cases.back ().label_error[2],
                        c.cases.back ().label_error[3], c.cases.back ().label_error[4], m.getScanExtremities ().message.c_str ());
        }
      }
      conditions.push_back (c);
    }
  }
  catch (const pcl::PCLException& e) {
    progress.finish ("failed");
    print_error ("%s\n", e.what ());
    return 1;
  }
  progress.finish ("all conditions measured");

  // ---- table ----
  std::ostringstream md;
  md << "| condition | cases | refused | all five within 5 % | partial (4 or 3 of 5): right / wrong | accepted but wrong | left/right right | ext. median mm (% h) | ext. p90 mm (% h) | "
        "stage ms wall / CPU: median, max | after rejector: pairs, p90 % h | reciprocal: pairs, p90 % h | neighbourhood rejector: pairs, median, p90 % h |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Condition& c : conditions) {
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
    md << line;
    if (visible < n) {
      std::snprintf (line, sizeof (line),
                     "| ... of which all five visible | %d | | %.0f %% | | | | | | | | | |\n| ... wrong labellings: all visible / some hidden "
                     "| %d / %d | | | | | | | | | | | |\n",
                     visible, visible > 0 ? 100.0 * five_visible / visible : 0.0, wrong_visible, wrong_hidden);
      md << line;
    }
  }
  std::cout << "\n" << md.str ();
  if (!only.empty () && conditions.empty ()) {
    print_error ("-only %s matches no condition (names as in the table, e.g. \"sigma 10\", \"one camera\", \"AMA\").\n",
                 only_list.c_str ());
    return 1;
  }
  if (!only.empty () && !out_given) {
    print_info ("Subset (-only): nothing written (give -out f.md to write it).\n");
    return 0;
  }
  std::ofstream f (out);
  f << "# Benchmark: extremity correspondences\n\n"
    << "Written by `autopose_benchmark_correspondence" << (quick ? " -quick" : "") << (gps ? " -gps" : "") << (hidden ? " -hidden" : "")
    << (repeat > 1 ? " -repeat " + std::to_string (repeat) : std::string ())
    << (parameters.allow_two_missing ? "" : " -no_two_missing") << (hard ? " -hard" : "")
    << (parameters.allow_joined_hands ? "" : " -no_joined_hands")
    << (parameters.threads > 1 ? " -threads " + std::to_string (parameters.threads) : std::string ())
    << "` (Release, this machine). Every scan gets a seeded rigid motion. \"all five within 5 %\": every labelled\n"
    << "extremity lies within 5 % of body height of its true position (left/right included). \"left/right right\": of all\n"
    << "cases, those accepted with each hand and foot nearer its own truth than the other side's. Extended errors: distance\n"
    << "between the matched scan point and where the template sample truly lies, over all extended pairs of accepted\n"
    << "cases. Stage time: matching one scan to the analysed template (" << (gps ? "embeddings given" : "no embeddings")
    << "), without loading, on " << parameters.threads << " thread(s); wall time and process CPU time (all threads; less affected by the\n"
    << "other processes of a shared machine)" << (repeat > 1 ? ", of the fastest of " + std::to_string (repeat) + " runs per scan" : std::string ())
    << "; median and maximum over the condition's cases.\n\n"
    << md.str ();
  if (!f) {
    print_error ("Cannot write %s.\n", out.c_str ());
    return 1;
  }
  print_highlight ("Wrote ");
  print_value ("%s\n", out.c_str ());
  return 0;
}

int
main (int argc, char** argv)
{
  return autopose::runToolMain (argc, argv, runTool);
}

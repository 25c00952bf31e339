// autopose_pose: poses a template mesh to a scan of a person (the whole method of the paper, the
// library's poseTemplate): parses, calls, reports; with -o, a batch of scans (pose_batch.h).
#include <autopose/common/tool_main.h>
#include <autopose/common/cloud_io.h>
#include <autopose/common/command_line.h>
#include <autopose/registration/posing_pipeline.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>
#include <pcl/visualization/pcl_visualizer.h>

#include "display_check.h"
#include "pose_batch.h"
#include "pose_tool_arguments.h"
#include "pose_tool_figures.h"
#include "pose_tool_outputs.h"
#include "pose_tool_template.h"
#include "pose_tool_view.h"
#include "troubleshooting.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

using namespace pcl::console;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
namespace reg = autopose::registration;
using autopose::tools::ToolArguments;

namespace {

void
printHelp (const char* name)
{
  const reg::PoseOptions d;
  print_error ("Syntax is: %s [template] scan out.ply <options>\n       %s [template|default] scans... -o outdir <options>\n",
               name, name);
  print_info (
      "  Poses the template (a watertight mesh in its rest pose, Y up; default: the default template)\n"
      "  to the scan (.pcd .ply .obj .xyz, a cloud or a mesh) and writes the posed template to out.ply\n"
      "  (the template's vertex order and faces). Exit 1, nothing written, when the scan does not show\n"
      "  the five extremities (head, hands, feet), or four of them with the fifth clearly missing. When\n"
      "  the five are found but left and right cannot be told apart (e.g. the toes are not seen), every\n"
      "  left/right variant the evidence cannot exclude, and the body turned 180 degrees, is posed and the\n"
      "  best kept (least verification score, doc/verification.md); the per-vertex support is written as the\n"
      "  PLY vertex properties 'supported' and 'scan_distance'. Exit 3: written, but uncertain (see below).\n"
      "  where options are:\n"
      "     -k stiffness     = alignment stiffness, the shape-vs-fit knob (default: %g)\n"
      "     -n count         = correspondences including the 5 extremities (default: %d)\n"
      "     -samples count   = template surface samples for the correspondences (default: %d)\n"
      "     -max_points n    = larger scans are voxel-down-sampled to about n points (default: %zu)\n"
      "     -gps             = also use the squeezed GPS embeddings for the extremities\n"
      "     -no_two_missing  = refuse a labelling of the head and both feet with both hands missing (accepted by\n"
      "                        default: ExtremaParameters::allow_two_missing, doc/correspondence.md)\n"
      "     -keep_unplaced   = write the pose even when a missing limb the scan shows could not be placed\n"
      "                        (refused by default: that limb's pose is a guess; doc/troubleshooting.md)\n"
      "     -refuse_uncertain = refuse a pose that a competing left/right reading explains almost as well (pose\n"
      "                        confidence below %.2f), that leaves a region of the scan larger than a hand unexplained,\n"
      "                        or whose knees, elbows, head or thighs face the wrong way (posed backwards);\n"
      "                        by default it is written with a warning and exit code 3; doc/verification.md)\n"
      "     -rigid           = rigid instead of similarity pre-alignment (same-size person)\n"
      "     -scale s         = similarity with this scale (scan per template length; default: the extremity\n"
      "                        geodesics' ratio, pose-invariant)\n"
      "     -umeyama         = similarity with Umeyama's least-squares scale (biased low by wrong pairs)\n"
      "     -rounds n        = plastic rounds after the cloud stage, 0 = the paper's single stage (default: %d)\n"
      "     -anchor_points k = each mesh->cloud spring pulls to the mean of the k nearest scan points; 8 helps on\n"
      "                        scans with 10 mm of noise or more, hurts on clean ones (default: %d)\n"
      "     -detail n        = rounds of the final normal offset onto the scan, 0 = the cage's MVC image alone (default: %d)\n"
      "     -solver s        = newton (default: Newton in the plastic rounds) or explicit (the paper's gradient flow throughout; doc/posing.md \"Solvers\")\n"
      "     -hypotheses h    = full: every left/right reading posed to the end; race: the others only to the first\n"
      "                        cloud stage, and on when close (doc/posing.md \"Racing the readings\"; default: %s)\n"
      "     -bone_stiffness s = stiffness of the limbs' bones against the joints and torso, 1 = homogeneous\n"
      "                        (default: 1; 16 measured better on real motion, doc/posing.md \"Stiff bones, soft joints\")\n"
      "     -recheck_across  = the re-check drops a pair by its residual across the posed surface, not along it\n"
      "                        (arms on real motion; doc/posing.md \"Re-check across the surface\")\n"
      "     -unit m/cm/mm    = unit of the inputs for the mm figures (default: guessed from the height)\n"
      "     -up x|y|z|auto   = the template's up axis; auto = head minus feet from its extremities (default: y)\n"
      "     -truth mesh      = the scan's ground truth (vertex i = template vertex i): report vertex errors\n"
      "     -corr out.txt    = write the correspondences ('<template vertex> <scan point>')\n"
      "     -control out.ply = write the posed control mesh\n"
      "     -no_cache        = build the template bundle without reading or writing the cache\n"
      "     -vis             = show the control mesh evolving over the scan, then the result by distance\n"
      "     -screenshot f.png = render the result to f.png: coloured by distance to the scan, with the labelled\n"
      "                        extremities, and by vertex error beside it with -truth (needs a display: xvfb-run -a)\n"
      "     -h               = this help\n%s",
      d.flow.springs.alignment_stiffness, d.extrema.num_correspondences, d.template_samples, d.max_scan_points,
      d.acceptance.min_pose_confidence, d.flow.plastic.rounds, d.flow.springs.cloud_neighbours, d.detail.rounds,
      d.race.schedule == reg::HypothesisSchedule::race ? "race" : "full", autopose::tools::batchHelpText ());
}

/** Parses and checks the command line; false (message printed) when it is wrong. */
bool
parseArguments (int argc, char** argv, ToolArguments& a)
{
  static autopose::CommandLineOptions command_line{
      {"-k", "-n", "-rounds", "-scale", "-detail", "-anchor_points", "-samples", "-max_points", "-unit", "-up", "-truth",
       "-corr", "-control", "-screenshot", "-solver", "-hypotheses", "-bone_stiffness"},
      {"-gps", "-rigid", "-umeyama", "-no_cache", "-vis", "-two_missing", "-no_two_missing", "-keep_unplaced", "-refuse_uncertain", "-recheck_across"}};
  for (const std::string& option : autopose::tools::batchOptionsWithValue ())  // batch mode (pose_batch.h)
    command_line.with_value.push_back (option);
  for (const std::string& option : autopose::tools::batchSwitches ())
    command_line.switches.push_back (option);
  const std::string bad_option = autopose::checkCommandLine (argc, argv, command_line);
  if (!bad_option.empty ())
  {
    print_error ("%s\n", bad_option.c_str ());
    return false;
  }
  const std::vector<std::string> positional = autopose::positionalArguments (argc, argv, command_line);
  const bool batch = find_argument (argc, argv, "-o") >= 0;
  if (const std::string lone = autopose::tools::batchOptionWithoutOutdir (argc, argv); !lone.empty ())
    return print_error ("%s is for a batch: give the output folder with -o (see -h).\n", lone.c_str ()), false;
  if (batch && !autopose::tools::parseBatchArguments (argc, argv, positional, a))
    return false;
  if (!batch && (positional.size () < 2 || positional.size () > 3))
  {
    printHelp (argv[0]);
    print_error ("Expected [template] scan out.ply, got %zu file arguments.\n", positional.size ());
    return false;
  }
  if (!batch)
  {
    a.template_path = positional.size () == 3 ? positional[0] : "default";
    a.scan_path = positional[positional.size () - 2];
    a.out_path = positional.back ();
  }
  reg::PoseOptions& o = a.options;
  double k = o.flow.springs.alignment_stiffness, fixed_scale = 0.0;
  int n = o.extrema.num_correspondences, samples = o.template_samples, max_points = static_cast<int> (o.max_scan_points);
  int rounds = o.flow.plastic.rounds, detail_rounds = o.detail.rounds, anchor_points = o.flow.springs.cloud_neighbours;
  autopose::parseOption (argc, argv, "-k", k, 1e-3, 1e3);
  autopose::parseOption (argc, argv, "-n", n, 5, 1000);
  autopose::parseOption (argc, argv, "-rounds", rounds, 0, 20);
  autopose::parseOption (argc, argv, "-detail", detail_rounds, 0, 20);
  autopose::parseOption (argc, argv, "-anchor_points", anchor_points, 1, 64);
  autopose::parseOption (argc, argv, "-scale", fixed_scale, 1e-3, 1e3);
  autopose::parseOption (argc, argv, "-bone_stiffness", o.flow.material.limb_joints.bone_stiffness, 1.0, 100.0);
  if (find_switch (argc, argv, "-recheck_across"))
    o.flow.rejection.recheck_across_surface = true;
  std::string solver = o.flow.solver == reg::PoseSolver::Newton ? "newton" : "explicit";
  parse_argument (argc, argv, "-solver", solver);
  if (solver != "explicit" && solver != "newton")
  {
    print_error ("-solver must be explicit or newton, got '%s'.\n", solver.c_str ());
    return false;
  }
  o.flow.solver = solver == "newton" ? reg::PoseSolver::Newton : reg::PoseSolver::Explicit;
  std::string hypotheses = o.race.schedule == reg::HypothesisSchedule::race ? "race" : "full";
  parse_argument (argc, argv, "-hypotheses", hypotheses);
  if (hypotheses != "full" && hypotheses != "race")
  {
    print_error ("-hypotheses must be full or race, got '%s'.\n", hypotheses.c_str ());
    return false;
  }
  o.race.schedule = hypotheses == "race" ? reg::HypothesisSchedule::race : reg::HypothesisSchedule::full;
  if (parse_argument (argc, argv, "-scale", fixed_scale) >= 0 && !(fixed_scale > 0.0 && std::isfinite (fixed_scale)))
  {
    const int at = find_argument (argc, argv, "-scale") + 1;
    print_error ("-scale must be a positive number (scan length per template length, e.g. 1.05), got '%s'.\n",
                 at < argc ? argv[at] : "");
    return false;
  }
  autopose::parseOption (argc, argv, "-samples", samples, 1000, 200000);
  autopose::parseOption (argc, argv, "-max_points", max_points, 1000, 200000);
  parse_argument (argc, argv, "-unit", a.unit_name);
  parse_argument (argc, argv, "-up", a.up);
  parse_argument (argc, argv, "-truth", a.truth_path);
  parse_argument (argc, argv, "-corr", a.corr_path);
  parse_argument (argc, argv, "-control", a.control_path);
  parse_argument (argc, argv, "-screenshot", a.screenshot);
  if (!autopose::tools::knownUnitName (a.unit_name))
    return false;
  a.vis = find_switch (argc, argv, "-vis");
  a.no_cache = find_switch (argc, argv, "-no_cache");
  if (!autopose::tools::displayAvailable (a.vis || !a.screenshot.empty ()))
    return false;
  if (!(k > 0.0) || n < 5 || samples < 1000 || max_points < 1000 || rounds < 0 || rounds > 20 || detail_rounds < 0 ||
      detail_rounds > 20 || anchor_points < 1 || anchor_points > 64)
  {
    print_error ("-k must be > 0 (got %g), -n >= 5 (got %d), -samples >= 1000 (got %d), -max_points >= 1000 (got %d), "
                 "-rounds in [0, 20] (got %d), -detail in [0, 20] (got %d), -anchor_points in [1, 64] (got %d).\n",
                 k, n, samples, max_points, rounds, detail_rounds, anchor_points);
    return false;
  }
  if (!batch && (a.out_path.size () < 4 || a.out_path.substr (a.out_path.size () - 4) != ".ply"))
  {
    print_error ("The output %s must be a .ply file.\n", a.out_path.c_str ());
    return false;
  }
  // Fail before the long work, not after it, when an output cannot be written.
  const std::pair<const char*, const std::string*> outputs[] = {
      {"out.ply", &a.out_path}, {"-corr", &a.corr_path}, {"-control", &a.control_path}, {"-screenshot", &a.screenshot}};
  for (const auto& [name, output] : outputs)
  {
    if (const std::string why = output->empty () ? std::string () : autopose::checkOutputPath (*output); !why.empty ())
      return print_error ("%s: %s\n", name, why.c_str ()), false;
  }
  // Every input before the work (a missing -truth fails before out.ply is written); no output is an input.
  for (const auto& [what, path] : {std::make_pair ("The template", a.template_path == "default" ? std::string () : a.template_path),
                                   std::make_pair ("The scan", a.scan_path), std::make_pair ("The -truth mesh", a.truth_path)})
    if (const std::string why = path.empty () ? std::string () : autopose::checkInputFile (path, what); !why.empty ())
      return print_error ("%s\n", why.c_str ()), false;
  if (const std::string why = autopose::checkOutputPaths ({a.out_path, a.corr_path, a.control_path, a.screenshot},
                                                          {a.template_path, a.scan_path, a.truth_path});
      !why.empty ())
    return print_error ("%s\n", why.c_str ()), false;
  o.flow.springs.alignment_stiffness = k;
  o.extrema.num_correspondences = n;
  o.template_samples = samples;
  o.max_scan_points = static_cast<std::size_t> (max_points);
  o.flow.plastic.rounds = rounds;
  o.detail.rounds = detail_rounds;
  o.flow.springs.cloud_neighbours = anchor_points;
  o.use_embeddings = find_switch (argc, argv, "-gps");
  o.extrema.allow_two_missing = !find_switch (argc, argv, "-no_two_missing");  // -two_missing: the default, kept for scripts
  o.acceptance.refuse_unplaced_limbs = !find_switch (argc, argv, "-keep_unplaced");
  o.acceptance.refuse_uncertain = find_switch (argc, argv, "-refuse_uncertain");
  o.flow.pre_alignment.estimate_scale = !find_switch (argc, argv, "-rigid");
  o.scale = fixed_scale > 0.0 ? reg::PreAlignmentScale::fixed
            : find_switch (argc, argv, "-umeyama") ? reg::PreAlignmentScale::umeyama
                                                   : reg::PreAlignmentScale::extremities;
  o.fixed_scale = fixed_scale > 0.0 ? fixed_scale : 1.0;
  o.template_name = a.template_path;
  o.scan_name = a.scan_path;
  return true;
}

} // namespace

/** The tool; main runs it through autopose::runToolMain (any exception: a sentence, exit 1). */
static int
runTool (int argc, char** argv)
{
  if (find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help"))
  {
    printHelp (argv[0]);
    return 0;
  }
  ToolArguments a;
  if (!parseArguments (argc, argv, a))
    return 1;
  try
  {
    TicToc total, tt;
    total.tic ();
    print_highlight ("Loading ");
    print_info ("%s and %s\n", a.template_path.c_str (), a.outdir.empty () ? a.scan_path.c_str () : "the batch's scans");
    if (!a.outdir.empty ())
      return autopose::tools::runPoseBatch (a, autopose::tools::loadPosingTemplate (a).bundle);  // pose_batch.h
    tt.tic ();
    const Cloud::Ptr scan = autopose::loadCloud (a.scan_path);
    const double scan_ms = tt.toc ();
    const autopose::tools::PosingTemplate t = autopose::tools::loadPosingTemplate (a);
    const autopose::TemplateBundle& bundle = t.bundle;
    const double load_ms = scan_ms + t.load_ms, bundle_ms = t.bundle_ms;

    print_highlight ("Posing ");
    print_info ("(%d template samples, %zu scan points) ...\n", a.options.template_samples, scan->size ());
    pcl::visualization::PCLVisualizer::Ptr viewer = a.vis ? autopose::tools::newViewer () : nullptr;
    a.options.on_iteration = autopose::tools::flowProgress (viewer, scan, bundle);
    const reg::PoseResult r = reg::poseTemplate (bundle, *scan, a.options);
    if (static_cast<Eigen::Index> (r.scan_points_given) != r.scan.rows () && r.scan.rows () > 0)
      print_info ("  the scan has %zu points: voxel-down-sampled to %ld (-max_points %zu)\n", r.scan_points_given,
                  static_cast<long> (r.scan.rows ()), a.options.max_scan_points);
    const autopose::tools::ReportLengths length (a.unit_name, r.posed_height);
    print_info ("%s", reg::poseReport (r, length).c_str ());
    if (r.status != reg::PoseStatus::posed)
    {
      print_error ("\n%s Nothing written.%s See %s\n", r.reason.c_str (),
                   r.refusal == reg::PoseRefusal::unplaced_limbs ? " -keep_unplaced writes the pose anyway."
                   : r.refusal == reg::PoseRefusal::uncertain    ? " Without -refuse_uncertain it is written with a warning (exit code 3)."
                                                                 : "",
                   autopose::tools::troubleshootingSection (r.refusal));
      return 1;
    }
    if (!length.known)
      print_info ("  the scan's unit is unknown (posed height %g): lengths in its units (-unit m/cm/mm to say)\n",
                  r.posed_height);
    tt.tic ();
    autopose::tools::writePoseOutputs (a, r, t.mesh);  // pose_tool_outputs.h
    const double write_ms = tt.toc ();
    const autopose::tools::PoseFigureTexts texts =
        autopose::tools::printPoseFigures (r, length, {load_ms, bundle_ms, write_ms, total.toc ()}, a.truth_path);
    print_highlight ("Wrote ");
    print_value ("%s\n", a.out_path.c_str ());
    if (a.vis || !a.screenshot.empty ())
      autopose::tools::showPosingResult (
          r, length.known ? length.unit.to_millimetres : 1700.0 / r.posed_height,  // unknown unit: mm of a 1.7 m body
          texts.truth_error, texts.truth_text, texts.fit_text, a.screenshot, a.vis, viewer);
    if (r.uncertain)
    {
      // Written, and said loudly, with its own exit code for scripts (-refuse_uncertain refuses instead).
      std::string why = "a competing reading explains the scan almost as well";
      for (const std::string& w : r.warnings)
        if (w.rfind ("the pose is UNCERTAIN: ", 0) == 0)
          why = w.substr (std::strlen ("the pose is UNCERTAIN: "));
      print_warn ("\nWARNING: this pose is UNCERTAIN (confidence %.2f): %s. Exit code 3 (-refuse_uncertain: refuse such "
                  "a pose).\n",
                  r.pose_confidence, why.c_str ());
      return 3;
    }
  }
  catch (const pcl::PCLException& e)
  {
    print_error ("%s\n", e.what ());
    return 1;
  }
  // Anything else (std::bad_alloc...): autopose::runToolMain says it in a sentence.
  return 0;
}

int
main (int argc, char** argv)
{
  return autopose::runToolMain (argc, argv, runTool);
}

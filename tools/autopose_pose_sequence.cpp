// autopose_pose_sequence: poses the template to every frame of a captured motion, each frame started
// from the previous frame's pose (tracking), the whole pipeline on the first frame, where tracking
// is judged lost and every -reinit_every frames; resumable (doc/sequence.md).
#include <autopose/common/cloud_io.h>
#include <autopose/common/command_line.h>
#include <autopose/common/default_template.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/mesh_validation.h>
#include <autopose/common/text_io.h>
#include <autopose/common/tool_main.h>
#include <autopose/common/units.h>
#include <autopose/registration/posing_pipeline.h>
#include <autopose/surface/template_bundle.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include "autopose_pose_sequence_tracking.h"
#include "batch/batch_outputs.h"
#include "batch/batch_progress.h"
#include "batch/frame_list.h"
#include "batch/item_selection.h"
#include "batch/jsonl_report.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>

using namespace pcl::console;
namespace reg = autopose::registration;
namespace tools = autopose::tools;

namespace {

void
printHelp (const char* name)
{
  const tools::LostTrackingRules rules;
  print_error ("Syntax is: %s [template] frames... -o outdir <options>\n", name);
  print_info (
      "  Poses the template (default: the default template; with two or more file arguments the first is the\n"
      "  template, 'default' names the default one) to every frame of a captured motion, in order. Frames: files,\n"
      "  a numbered pattern (scan_%%04d.ply: every match in number order), a glob (scans/*.pcd, natural order) or\n"
      "  @list.txt (one path a line). The first frame is posed by the whole pipeline (extremities, hypotheses);\n"
      "  each later one starts from the previous frame's posed control volume (tracking). Tracking is judged\n"
      "  lost when the tracked pose is refused, leaves %.0f %% more of the scan unexplained than the frame the\n"
      "  pipeline last posed, or its elastic energy jumps to %.0f x that of the last tracked frames\n"
      "  (doc/sequence.md); the whole pipeline then poses the frame. A frame the pipeline refuses while\n"
      "  tracking holds is posed by tracking and marked so in the report.\n"
      "  Writes outdir/<frame>.ply (the template's vertex order, per-vertex support as in autopose_pose),\n"
      "  outdir/state/<frame>.txt (what the next frame starts from) and a JSON-lines report (one line per\n"
      "  frame: time, fit, confidence, mode tracked/pipeline and why, warnings). A rerun skips the frames whose\n"
      "  outputs exist and continues the tracking from the last one (-redo: pose them again); each frame's\n"
      "  outputs are written whole or not at all, so an interrupted run loses at most the frame in flight.\n"
      "  Exit 0: every frame posed or skipped; 2: some frames refused or failed (the others written); 1: bad input.\n"
      "  where options are:\n"
      "     -o outdir         = output folder (made when missing; required)\n"
      "     -report file      = the JSON-lines report, appended to (default: outdir/report.jsonl)\n"
      "     -reinit_every n   = also pose every n-th frame since the pipeline last posed one with the whole\n"
      "                         pipeline, as a check; it is kept unless it explains the scan clearly worse than\n"
      "                         the tracked pose (0: only the first and lost frames; default: 30, 1 s at 30 fps)\n"
      "     -independent      = no tracking: every frame by the whole pipeline (for comparison)\n"
      "     -frames a:b       = only frames a (0-based, included) to b (excluded) of the list\n"
      "     -shard i/n        = only chunk i of n of those (for parallel runs); the chunk starts with the whole\n"
      "                         pipeline -overlap frames before its first, whose results are discarded\n"
      "     -overlap n        = frames posed before a chunk to start its tracking (default: 3)\n"
      "     -redo             = pose frames whose outputs exist again\n"
      "     -k stiffness      = alignment stiffness, the shape-vs-fit knob (default: %g)\n"
      "     -rigid            = rigid instead of similarity pre-alignment on pipeline frames\n"
      "     -max_points n     = larger frames are voxel-down-sampled to about n points (default: %zu)\n"
      "     -unit m/cm/mm     = unit of the frames for the mm figures (default: guessed from the height)\n"
      "     -no_cache         = build the template bundle without reading or writing the cache\n"
      "     -h                = this help\n",
      100.0 * rules.max_uncovered_rise, rules.max_elastic_jump, reg::PoseOptions ().flow.springs.alignment_stiffness,
      reg::PoseOptions ().max_scan_points);
}

struct Arguments
{
  std::string template_path = "default", outdir, report_path, frames_range, shard, unit_name;
  std::vector<std::string> frames;
  int reinit_every = 30, overlap = 3;
  bool redo = false, no_cache = false, independent = false;
  reg::PoseOptions options;
};

/** Parses and checks the command line; false (message printed) when it is wrong. */
bool
parseArguments (int argc, char** argv, Arguments& a)
{
  static const autopose::CommandLineOptions command_line{
      {"-o", "-report", "-reinit_every", "-frames", "-shard", "-overlap", "-k", "-max_points", "-unit"},
      {"-redo", "-no_cache", "-rigid", "-independent"}};
  if (const std::string bad = autopose::checkCommandLine (argc, argv, command_line); !bad.empty ())
    return print_error ("%s\n", bad.c_str ()), false;
  std::vector<std::string> positional = autopose::positionalArguments (argc, argv, command_line);
  if (positional.empty ())
  {
    printHelp (argv[0]);
    return print_error ("Expected [template] frames... -o outdir: no frame given.\n"), false;
  }
  if (positional.size () >= 2)
  {
    a.template_path = positional.front ();
    positional.erase (positional.begin ());
  }
  parse_argument (argc, argv, "-o", a.outdir);
  if (a.outdir.empty ())
    return print_error ("-o outdir is required: the folder the posed frames and the report go to.\n"), false;
  a.report_path = a.outdir + "/report.jsonl";
  parse_argument (argc, argv, "-report", a.report_path);
  parse_argument (argc, argv, "-frames", a.frames_range);
  parse_argument (argc, argv, "-shard", a.shard);
  parse_argument (argc, argv, "-unit", a.unit_name);
  if (!a.unit_name.empty ())
    autopose::parseLengthUnit (a.unit_name);  // throws InputError naming -unit
  autopose::parseOption (argc, argv, "-reinit_every", a.reinit_every, 0, 1000000);
  autopose::parseOption (argc, argv, "-overlap", a.overlap, 0, 1000);
  double k = a.options.flow.springs.alignment_stiffness;
  int max_points = static_cast<int> (a.options.max_scan_points);
  autopose::parseOption (argc, argv, "-k", k, 1e-3, 1e3);
  autopose::parseOption (argc, argv, "-max_points", max_points, 1000, 200000);
  a.options.flow.springs.alignment_stiffness = k;
  a.options.max_scan_points = static_cast<std::size_t> (max_points);
  a.options.flow.pre_alignment.estimate_scale = !find_switch (argc, argv, "-rigid");
  a.redo = find_switch (argc, argv, "-redo");
  a.no_cache = find_switch (argc, argv, "-no_cache");
  a.independent = find_switch (argc, argv, "-independent");
  if (a.template_path != "default")
    if (const std::string why = autopose::checkInputFile (a.template_path, "The template (the first of several file arguments)");
        !why.empty ())
      return print_error ("%s\n", why.c_str ()), false;
  a.frames = tools::expandFrameArguments (positional);  // throws InputError naming the argument
  a.options.template_name = a.template_path;
  return true;
}

std::string
readFile (const std::string& path)
{
  std::ifstream in (path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf ();
  return s.str ();
}

/** The frames a run poses (the chunk) and the files they write. */
struct SequenceOutputs
{
  tools::SequenceChunk chunk;
  std::vector<std::string> meshes, states;  ///< per frame of a.frames
};

SequenceOutputs
sequenceOutputs (const Arguments& a)
{
  const tools::ItemRange range = a.frames_range.empty () ? tools::ItemRange{0, a.frames.size ()}
                                                         : tools::parseFrameRange (a.frames_range, a.frames.size ());
  const tools::Shard shard = a.shard.empty () ? tools::Shard () : tools::parseShard (a.shard);
  SequenceOutputs o;
  o.chunk = tools::sequenceChunk (range, shard, a.independent ? 0 : static_cast<std::size_t> (a.overlap));
  o.meshes = tools::outputPathsIn (a.outdir, a.frames, ".ply");
  o.states = tools::outputPathsIn (a.outdir + "/state", a.frames, ".txt");
  return o;
}

/** Makes the output folders and checks, before any work, that every output of the chunk can be
  * written and none is an input (e.g. -report on a frame); a refusal removes the folders it made. */
void
prepareOutputs (const Arguments& a, const SequenceOutputs& o)
{
  const bool outdir_made = !std::filesystem::exists (a.outdir);
  tools::makeOutputFolder (a.outdir);
  tools::makeOutputFolder (a.outdir + "/state");
  const std::size_t begin = o.chunk.run_begin, end = o.chunk.kept.end;
  std::vector<std::string> outputs (o.meshes.begin () + begin, o.meshes.begin () + end);
  outputs.insert (outputs.end (), o.states.begin () + begin, o.states.begin () + end);
  outputs.push_back (a.report_path);
  std::vector<std::string> inputs (a.frames.begin () + begin, a.frames.begin () + end);
  inputs.push_back (a.template_path == "default" ? std::string () : a.template_path);
  if (const std::string why = autopose::checkOutputPaths (outputs, inputs); !why.empty ()) {
    std::error_code ec;
    std::filesystem::remove (a.outdir + "/state", ec);  // only an empty folder is removed
    if (outdir_made)
      std::filesystem::remove (a.outdir, ec);
    throw autopose::InputError (why);
  }
}

/** Runs the selected frames; returns the number refused or failed. */
int
runSequence (const Arguments& a, const autopose::TemplateBundle& bundle, const SequenceOutputs& o)
{
  const tools::SequenceChunk& chunk = o.chunk;
  const std::vector<std::string>& meshes = o.meshes;
  const std::vector<std::string>& states = o.states;
  tools::JsonLinesReport report (a.report_path);
  tools::BatchProgress progress ("autopose_pose_sequence", chunk.kept.end - chunk.run_begin);
  std::optional<tools::TrackingState> state;
  std::string no_state_why = chunk.overlap () > 0 || chunk.run_begin == 0 ? "first frame" : "first frame of the chunk";
  std::string done_state;  // the state file of the last frame skipped as done
  int bad = 0;
  for (std::size_t i = chunk.run_begin; i < chunk.kept.end; ++i)
  {
    const bool kept = i >= chunk.kept.begin;
    progress.start (a.frames[i]);
    tools::ReportItem item;
    item.input = a.frames[i];
    item.number_fields.emplace_back ("frame", static_cast<double> (i));
    if (kept && !a.redo && tools::outputsDone ({meshes[i], states[i]}))
    {
      item.output = meshes[i];
      item.status = "skipped";
      report.append (item);
      done_state = states[i];
      state.reset ();
      progress.done (true);
      continue;
    }
    if (!state && !done_state.empty () && !a.independent)
    {
      // The frame before was done by an earlier run: continue from its saved state.
      tools::TrackingState saved;
      std::string why;
      if (tools::parseTrackingState (readFile (done_state), bundle.volume.numVertices (), saved, why))
        state = saved;
      else
        no_state_why = "the saved state " + done_state + " is not usable: " + why;
    }
    done_state.clear ();
    const auto start = std::chrono::steady_clock::now ();
    tools::FrameOutcome out;
    try
    {
      const pcl::PointCloud<pcl::PointXYZ>::Ptr scan = autopose::loadCloud (a.frames[i]);
      reg::PoseOptions options = a.options;
      options.scan_name = a.frames[i];  // named in refusals
      out = tools::poseFrame (bundle, *scan, options, a.reinit_every, a.independent ? std::nullopt : state,
                       a.independent ? "-independent" : no_state_why);
    }
    catch (const pcl::PCLException& e)
    {
      out.result.status = reg::PoseStatus::refused;
      out.result.reason.clear ();
      item.status = "failed";
      item.warnings.push_back (e.what ());
    }
    item.time_s = std::chrono::duration<double> (std::chrono::steady_clock::now () - start).count ();
    const reg::PoseResult& r = out.result;
    const bool posed = r.status == reg::PoseStatus::posed;
    if (item.status.empty ())
      item.status = posed ? (r.uncertain ? "uncertain" : "posed") : "refused";
    if (!posed && !r.reason.empty ())
      item.warnings.push_back (r.reason);
    item.warnings.insert (item.warnings.end (), r.warnings.begin (), r.warnings.end ());
    item.warnings.insert (item.warnings.end (), out.notes.begin (), out.notes.end ());
    item.text_fields.emplace_back ("mode", item.status == "failed" ? "none" : out.by_pipeline ? "pipeline" : "tracked");
    item.text_fields.emplace_back ("why", out.why);
    item.text_fields.emplace_back ("start", out.by_pipeline || !state ? "pipeline" : out.predicted ? "predicted" : "previous");
    if (posed)
    {
      const autopose::LengthUnit unit =
          a.unit_name.empty () ? autopose::guessLengthUnit (r.posed_height) : autopose::parseLengthUnit (a.unit_name);
      item.fit_mm = r.scan_to_mesh.mean () * unit.to_millimetres;
      item.number_fields.emplace_back ("median_mm", r.median_scan_to_mesh * unit.to_millimetres);
      item.number_fields.emplace_back ("uncovered", tools::uncoveredShare (r));
      item.number_fields.emplace_back ("elastic_energy", r.flow.elastic_energy);
      item.number_fields.emplace_back ("iterations", r.flow.iterations[0] + r.flow.iterations[1]);
      if (out.by_pipeline)
        item.confidence = r.pose_confidence;
      tools::TrackingState next = tools::nextTrackingState (out, state);
      if (kept)
      {
        const std::string text = tools::trackingStateText (next);
        autopose::writeFilesAtomically (
            {{meshes[i], [&r] (const std::string& temp) { return reg::savePosedTemplatePLY (temp, r), true; }},
             {states[i], [&text] (const std::string& temp) { return autopose::saveTextFile (temp, text), true; }}});
        item.output = meshes[i];
      }
      state = std::move (next);
    }
    else
    {
      state.reset ();  // the next frame starts from the whole pipeline
      no_state_why = "the frame before was not posed";
    }
    if (kept)
    {
      report.append (item);
      bad += posed ? 0 : 1;
    }
    progress.done (false);
    if (!posed)
      print_warn ("\n%s: %s %s\n", a.frames[i].c_str (), item.status.c_str (), item.warnings.empty () ? "" : item.warnings.front ().c_str ());
  }
  progress.finish ();
  return bad;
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
  Arguments a;
  if (!parseArguments (argc, argv, a))
    return 1;
  const SequenceOutputs outputs = sequenceOutputs (a);
  prepareOutputs (a, outputs);
  autopose::TriangleMesh mesh = a.template_path == "default" ? autopose::loadDefaultTemplate () : autopose::loadMesh (a.template_path);
  autopose::requireTemplateMesh (mesh, a.template_path);
  autopose::TemplateBundleOptions bundle_options;
  const std::string cache = a.no_cache ? std::string () : autopose::defaultTemplateBundleCachePath (mesh, bundle_options);
  const autopose::TemplateBundle bundle = autopose::loadOrBuildTemplateBundle (mesh, cache, bundle_options);
  print_info ("Template %s, %zu frame(s), output in %s, report %s\n", a.template_path.c_str (), a.frames.size (), a.outdir.c_str (),
              a.report_path.c_str ());
  const int bad = runSequence (a, bundle, outputs);
  if (bad > 0)
  {
    print_warn ("%d frame(s) refused or failed: see %s\n", bad, a.report_path.c_str ());
    return 2;
  }
  return 0;
}

int
main (int argc, char** argv)
{
  return autopose::runToolMain (argc, argv, runTool);
}

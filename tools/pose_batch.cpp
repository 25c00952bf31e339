#include "pose_batch.h"

#include <autopose/common/cloud_io.h>
#include <autopose/common/command_line.h>
#include <autopose/common/text_io.h>
#include <autopose/registration/mesh_distance.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>

#include "batch/batch_outputs.h"
#include "batch/batch_progress.h"
#include "batch/frame_list.h"
#include "batch/item_selection.h"
#include "batch/jsonl_report.h"
#include "pose_tool_view.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>

namespace autopose {
namespace tools {
namespace {

namespace reg = registration;
using namespace pcl::console;

/** Poses one scan of the batch and writes its output; the report line says how it went. */
ReportItem
poseBatchScan (const ToolArguments& a, const TemplateBundle& bundle, const std::string& scan_path, const std::string& out)
{
  ReportItem item;
  item.input = scan_path;
  const pcl::PointCloud<pcl::PointXYZ>::Ptr scan = loadCloud (scan_path);
  reg::PoseOptions options = a.options;
  options.scan_name = scan_path;
  options.on_iteration = nullptr;  // the batch's progress line is the one shown
  const reg::PoseResult r = reg::poseTemplate (bundle, *scan, options);
  const ReportLengths length (a.unit_name, r.posed_height);
  item.warnings = r.warnings;  // the pipeline's, e.g. an uncertain pose or an unplaced limb kept
  item.number_fields = {{"scan_points", static_cast<double> (r.scan_points_given)},
                        {"supported_fraction", r.supported_fraction}};
  if (r.status != reg::PoseStatus::posed) {
    item.status = "refused";
    item.warnings.insert (item.warnings.begin (), r.reason);
    return item;
  }
  if (r.scan_to_mesh.size () > 0) {
    const double mean = reg::summarizeDistances (r.scan_to_mesh, length.within).mean;
    if (length.known)
      item.fit_mm = mean * length.unit.to_millimetres;
    else
      item.number_fields.emplace_back ("fit_scan_units", mean);
  }
  if (!length.known)
    item.warnings.push_back ("the scan's unit is unknown: fit_mm is null, fit_scan_units in its own units (-unit to say)");
  item.confidence = r.pose_confidence;  // of a posed scan only: a refused one may never have been verified
  writeFilesAtomically ({{out, [&] (const std::string& temp) { return reg::savePosedTemplatePLY (temp, r), true; }}});
  item.output = out;
  item.status = r.uncertain ? "uncertain" : "posed";
  return item;
}

/** One line per scan on stdout (after the progress line on a terminal is blanked). */
void
printItem (const ReportItem& item, std::size_t position, std::size_t count)
{
  if (::isatty (STDERR_FILENO))
    std::fputs ("\r\033[K", stderr);
  std::printf ("[%zu/%zu] %s: %s", position, count, item.input.c_str (), item.status.c_str ());
  if (std::isfinite (item.fit_mm))
    std::printf (", fit %.1f mm", item.fit_mm);
  if (std::isfinite (item.confidence))
    std::printf (", confidence %.2f", item.confidence);
  if (std::isfinite (item.time_s))
    std::printf (", %.1f s", item.time_s);
  if (!item.output.empty ())
    std::printf (" -> %s", item.output.c_str ());
  if ((item.status == "refused" || item.status == "failed") && !item.warnings.empty ())
    std::printf ("\n    %s", item.warnings.front ().c_str ());
  std::printf ("\n");
  std::fflush (stdout);
}

} // namespace

const char*
batchHelpText ()
{
  return "  Batch: [template|default] scans... -o outdir poses every scan to outdir/<scan name>.ply with the template\n"
         "  loaded once (the first file is the template; 'default' for the default template). Scans: files, a\n"
         "  quoted glob ('scans/*.pcd', natural order), a numbered pattern (scan_%04d.ply) or @list.txt (a path a line).\n"
         "  A JSON line per scan (input, output, status, time_s, fit_mm, confidence, warnings) is appended to the\n"
         "  report; a refused scan is reported and the batch goes on. Exit 0: all posed or skipped; 1: one was\n"
         "  refused or failed; 3: none refused, one uncertain. Scale-out recipes: doc/scale_out.md.\n"
         "     -o outdir        = batch mode: the output folder (made when missing)\n"
         "     -report f.jsonl  = the report (default: outdir/report.jsonl; appended, so a rerun continues it)\n"
         "     -redo            = pose scans whose output exists too (by default they are skipped: outputs are\n"
         "                        written whole or not at all, so an existing one is finished)\n"
         "     -frames a:b      = only the scans at positions a (from 0) to b (excluded) of the expanded list\n"
         "     -shard i/n       = only chunk i (1..n) of n equal contiguous chunks (after -frames), for GNU\n"
         "                        Parallel or a Slurm array: doc/scale_out.md\n";
}

std::vector<std::string>
batchOptionsWithValue ()
{
  return {"-o", "-report", "-frames", "-shard"};
}

std::vector<std::string>
batchSwitches ()
{
  return {"-redo"};
}

std::string
batchOptionWithoutOutdir (int argc, char** argv)
{
  if (find_argument (argc, argv, "-o") >= 0)
    return std::string ();
  for (const char* option : {"-report", "-frames", "-shard", "-redo"})
    if (find_argument (argc, argv, option) >= 0)
      return option;
  return std::string ();
}

bool
parseBatchArguments (int argc, char** argv, const std::vector<std::string>& positional, ToolArguments& a)
{
  parse_argument (argc, argv, "-o", a.outdir);
  if (positional.size () < 2)
    return print_error ("Batch mode (-o %s): expected [template|default] scans..., got %zu file arguments (the first "
                        "file is the template; give 'default' for the default template).\n",
                        a.outdir.c_str (), positional.size ()), false;
  for (const char* single : {"-corr", "-control", "-screenshot", "-truth", "-vis"})
    if (find_argument (argc, argv, single) >= 0)
      return print_error ("%s is for one scan (autopose_pose [template] scan out.ply %s ...), not for a batch (-o).\n",
                          single, single), false;
  a.template_path = positional[0];
  if (const std::string ext = std::filesystem::path (a.template_path).extension ().string (); ext == ".pcd" || ext == ".xyz")
    return print_error ("Batch mode: the first file, %s, is the template and must be a mesh; put the template (or "
                        "'default') before the scans.\n", a.template_path.c_str ()), false;
  if (const std::string why = a.template_path == "default" ? std::string () : checkInputFile (a.template_path, "The template");
      !why.empty ())
    return print_error ("%s\n", why.c_str ()), false;
  a.scans = expandFrameArguments (std::vector<std::string> (positional.begin () + 1, positional.end ()));
  a.outputs = outputPathsIn (a.outdir, a.scans, ".ply");
  ItemRange range{0, a.scans.size ()};
  std::string text;
  if (parse_argument (argc, argv, "-frames", text) >= 0)
    range = parseFrameRange (text, a.scans.size ());
  if (parse_argument (argc, argv, "-shard", text) >= 0)
    range = shardOf (range, parseShard (text));
  a.first = range.begin;
  a.last = range.end;
  a.redo = find_switch (argc, argv, "-redo");
  const bool outdir_made = !std::filesystem::exists (a.outdir);
  makeOutputFolder (a.outdir);
  a.report_path = (std::filesystem::path (a.outdir) / "report.jsonl").string ();
  parse_argument (argc, argv, "-report", a.report_path);
  // Before any work: every output writable, none of them an input (-o beside the scans with .ply scans).
  std::vector<std::string> outputs (a.outputs.begin () + range.begin, a.outputs.begin () + range.end);
  std::vector<std::string> inputs (a.scans.begin () + range.begin, a.scans.begin () + range.end);
  outputs.push_back (a.report_path);
  inputs.push_back (a.template_path == "default" ? std::string () : a.template_path);
  if (const std::string why = checkOutputPaths (outputs, inputs); !why.empty ()) {
    std::error_code ec;
    if (outdir_made)
      std::filesystem::remove (a.outdir, ec);  // refused: leave no folder behind (removes only an empty one)
    return print_error ("%s\n", why.c_str ()), false;
  }
  return true;
}

int
runPoseBatch (const ToolArguments& a, const TemplateBundle& bundle)
{
  JsonLinesReport report (a.report_path);
  const std::size_t count = a.last - a.first;
  print_highlight ("Batch ");
  print_info ("%zu of the %zu scans given (positions %zu to %zu), report %s\n", count, a.scans.size (), a.first, a.last,
              a.report_path.c_str ());
  BatchProgress progress ("autopose_pose batch", count);
  std::size_t posed = 0, uncertain = 0, refused = 0, failed = 0, skipped = 0;
  for (std::size_t i = a.first; i < a.last; ++i) {
    progress.start (a.scans[i]);
    ReportItem item;
    const bool skip = !a.redo && outputsDone ({a.outputs[i]});
    if (skip) {
      item.input = a.scans[i];
      item.output = a.outputs[i];
      item.status = "skipped";
    }
    else {
      TicToc tt;
      tt.tic ();
      try {
        item = poseBatchScan (a, bundle, a.scans[i], a.outputs[i]);
      }
      catch (const std::exception& e) {  // a bad scan file, out of memory...: said, and the batch goes on
        item = ReportItem ();
        item.input = a.scans[i];
        item.status = "failed";
        item.warnings = {e.what ()};
      }
      item.time_s = tt.toc () / 1000.0;
    }
    report.append (item);
    progress.done (skip);
    printItem (item, i - a.first + 1, count);
    posed += item.status == "posed";
    uncertain += item.status == "uncertain";
    refused += item.status == "refused";
    failed += item.status == "failed";
    skipped += skip;
  }
  progress.finish ();
  print_highlight ("Batch done ");
  print_info ("%zu posed, %zu uncertain, %zu refused, %zu failed, %zu skipped (done before; -redo to pose them "
              "again); report %s\n", posed, uncertain, refused, failed, skipped, a.report_path.c_str ());
  return refused + failed > 0 ? 1 : uncertain > 0 ? 3 : 0;
}

} // namespace tools
} // namespace autopose

#pragma once
// autopose_pose's command line once parsed: shared by the one-scan flow (autopose_pose.cpp) and the
// batch loop (pose_batch.cpp).

#include <autopose/registration/posing_pipeline.h>

#include <string>
#include <vector>

namespace autopose {
namespace tools {

/** The command line: file paths, switches of the tool itself, and the library's options. */
struct ToolArguments
{
  std::string template_path, scan_path, out_path;
  std::string unit_name, truth_path, corr_path, control_path, screenshot, up = "y";
  bool no_cache = false, vis = false;
  registration::PoseOptions options;
  // Batch mode (-o outdir): every scan of scans[selected] posed to outputs[i] (batch/ helpers).
  std::string outdir;                ///< -o: empty for one scan
  std::string report_path;           ///< -report (default outdir/report.jsonl)
  bool redo = false;                 ///< -redo: pose scans whose output already exists
  std::vector<std::string> scans;    ///< every scan given, expanded (lists, globs, patterns)
  std::vector<std::string> outputs;  ///< outdir/<scan stem>.ply for each of scans
  std::size_t first = 0, last = 0;   ///< the positions this process poses (-frames, -shard): [first, last)
};

} // namespace tools
} // namespace autopose

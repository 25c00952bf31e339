#pragma once
// autopose_pose's figures for one posed scan: the stage times, the fit to the scan and, with
// -truth, the vertex error; the texts the result view shows beside them.

#include <autopose/registration/mesh_distance.h>
#include <autopose/registration/posing_pipeline.h>

#include <pcl/console/print.h>

#include "pose_tool_view.h"

#include <cstdio>
#include <string>

namespace autopose {
namespace tools {

/** Times of the tool's own steps around the pipeline's stages, ms. */
struct ToolTimes
{
  double load = 0.0, bundle = 0.0, write = 0.0, total = 0.0;
};

/** What the result view shows beside the figures. */
struct PoseFigureTexts
{
  Eigen::VectorXd truth_error;  ///< per vertex (empty without -truth)
  std::string truth_text, fit_text;
};

inline void
printStage (const char* name, double ms)
{
  pcl::console::print_info ("  %-22s ", name);
  pcl::console::print_value ("%8.0f", ms);
  pcl::console::print_info (" ms\n");
}

/** Prints the stage times, the fit and (truth_path given) the vertex error of r. */
inline PoseFigureTexts
printPoseFigures (const registration::PoseResult& r, const ReportLengths& length, const ToolTimes& times,
                  const std::string& truth_path)
{
  using namespace pcl::console;
  print_highlight ("Stage times\n");
  printStage ("load", times.load);
  printStage ("template bundle", times.bundle);
  for (const registration::StageTime& s : r.stage_times)
    printStage (s.name.c_str (), s.ms);
  printStage ("write", times.write);
  printStage ("total", times.total);
  const auto fit = registration::summarizeDistances (r.scan_to_mesh, length.within);
  char within_text[48];
  std::snprintf (within_text, sizeof (within_text), "%.1f %%", 100.0 * fit.fraction_within);
  print_highlight ("Fit ");
  print_info ("(scan -> posed template, %ld points)\n  mean %s, 95th percentile %s, %s %s, inverted tets %d\n",
              static_cast<long> (r.scan.rows ()), length (fit.mean).c_str (), length (fit.p95).c_str (),
              length.within_label.c_str (), within_text, r.flow.inverted_tetrahedra);
  PoseFigureTexts texts;
  texts.fit_text = "scan -> mesh mean " + length (fit.mean) + ", 95th percentile " + length (fit.p95) + ", " + within_text +
                   " " + length.within_label;
  texts.truth_error = vertexError (truth_path, r.posed);
  if (texts.truth_error.size () > 0)
  {
    const auto v = registration::summarizeDistances (texts.truth_error, length.within);
    texts.truth_text = "vertex error mean " + length (v.mean) + ", RMS " + length (v.rms) + ", 95th percentile " + length (v.p95);
    print_highlight ("Vertex error ");
    print_info ("against %s: mean %s, RMS %s, 95th percentile %s\n", truth_path.c_str (), length (v.mean).c_str (),
                length (v.rms).c_str (), length (v.p95).c_str ());
  }
  return texts;
}

} // namespace tools
} // namespace autopose

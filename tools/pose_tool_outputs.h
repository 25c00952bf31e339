#pragma once
// autopose_pose's outputs for one scan: the posed template, and the -control mesh and -corr pairs
// when asked for, written as one set.

#include <autopose/common/mesh_io.h>
#include <autopose/common/text_io.h>
#include <autopose/registration/posing_pipeline.h>

#include "pose_tool_arguments.h"

#include <sstream>
#include <string>
#include <vector>

namespace autopose {
namespace tools {

/** The posed template, and what -control and -corr ask for, each whole or not at all. */
inline void
writePoseOutputs (const ToolArguments& a, const registration::PoseResult& r, const TriangleMesh& mesh)
{
  // As a set: all whole, or none (writeFilesAtomically); the posed template with its per-vertex
  // support (doc/verification.md).
  std::vector<OutputWriter> outputs = {
      {a.out_path, [&] (const std::string& temp) { return registration::savePosedTemplatePLY (temp, r), true; }}};
  if (!a.control_path.empty ())
    outputs.emplace_back (a.control_path, [&] (const std::string& temp) { return saveMeshPLY (temp, r.posed_control), true; });
  std::ostringstream out;
  if (!a.corr_path.empty ())
  {
    out << "# autopose_pose correspondences: <template vertex> <scan point>\n";
    for (const auto& c : r.correspondences)
      out << r.samples->nearestVertex (mesh, static_cast<std::size_t> (c.index_query)) << " " << c.index_match << "\n";
    outputs.emplace_back (a.corr_path, [&] (const std::string& temp) { return saveTextFile (temp, out.str ()), true; });
  }
  writeFilesAtomically (outputs);
}

} // namespace tools
} // namespace autopose

#pragma once
// Runs of the autopose_* tools for the robustness tests: exit code and output, and the check that
// a refused run names the problem and leaves no output and no temporary file behind.

#include "robustness_inputs.h"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace autopose {
namespace test {

inline std::string tool_dir;  ///< the folder of the autopose_* binaries (set by main)

struct ToolRun
{
  int exit_code = -1;  ///< -1: killed by a signal (a crash)
  std::string output;  ///< stdout and stderr
};

inline ToolRun
runTool (const std::string& tool, const std::string& args, const std::string& dir)
{
  const std::string log = dir + "/run.log";
  const std::string command = "cd '" + dir + "' && '" + tool_dir + "/autopose_" + tool + "' " + args + " > '" + log + "' 2>&1";
  const int status = std::system (command.c_str ());
  ToolRun run;
  run.exit_code = WIFEXITED (status) ? WEXITSTATUS (status) : -1;
  run.output = readAll (log);
  std::filesystem::remove (log);
  return run;
}

/** Files in dir whose name holds ".tmp." (a temporary left behind). */
inline std::vector<std::string>
strayTemporaries (const std::string& dir)
{
  std::vector<std::string> stray;
  for (const auto& entry : std::filesystem::directory_iterator (dir))
    if (entry.path ().filename ().string ().find (".tmp.") != std::string::npos)
      stray.push_back (entry.path ().string ());
  return stray;
}

/** Expects tool args to be refused: exit 1, output matching every expected piece, none of the
  * outputs created, no temporary left. Returns the output for further checks. */
inline std::string
expectRefused (const std::string& tool, const std::string& args, const std::vector<std::string>& expected,
               const std::string& dir, const std::vector<std::string>& outputs)
{
  SCOPED_TRACE ("autopose_" + tool + " " + args);
  for (const std::string& out : outputs)
    std::filesystem::remove (dir + "/" + out);
  const ToolRun run = runTool (tool, args, dir);
  EXPECT_EQ (run.exit_code, 1) << run.output;
  for (const std::string& piece : expected)
    EXPECT_NE (run.output.find (piece), std::string::npos) << "expected '" << piece << "' in:\n" << run.output;
  EXPECT_EQ (run.output.find ("terminate called"), std::string::npos) << run.output;
  EXPECT_EQ (run.output.find ("std::"), std::string::npos) << run.output;
  for (const std::string& out : outputs)
    EXPECT_FALSE (std::filesystem::exists (dir + "/" + out)) << out << " was written";
  EXPECT_TRUE (strayTemporaries (dir).empty ()) << strayTemporaries (dir).front ();
  return run.output;
}

} // namespace test
} // namespace autopose

#pragma once
// Runs a command-line tool as a child process for the tool smoke tests.

#include <cstdlib>
#include <string>
#include <sys/wait.h>

namespace autopose {
namespace test {

/** Runs "tool args" through the shell with stdout and stderr discarded.
  * \return the tool's exit code, or -1 when it did not exit normally (killed by a signal: a crash
  * must never pass for the exit code 0 or 1 a test expects) */
inline int
runTool (const std::string& tool, const std::string& args)
{
  const int status = std::system ((tool + " " + args + " > /dev/null 2>&1").c_str ());
  return WIFEXITED (status) ? WEXITSTATUS (status) : -1;
}

} // namespace test
} // namespace autopose

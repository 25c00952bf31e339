#pragma once
// Runs a command-line tool as a child process for the tool smoke tests, and reads the tool's path
// that such a test executable takes on its command line.

#include <gtest/gtest.h>

#include <cstdio>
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

/** The first argument left after GoogleTest's own (call testing::InitGoogleTest first): the path of
  * the tool, or of the tools' folder, that a tools test runs. Not needed when only the list of
  * tests is asked for (--gtest_list_tests).
  * \param[in] what the argument's meaning, for the usage line (e.g. "path of autopose_gps")
  * \param[out] path the argument
  * \return false, with the usage printed, when it is missing */
inline bool
readToolArgument (int argc, char** argv, const char* what, std::string& path)
{
  if (GTEST_FLAG_GET (list_tests))
    return true;
  if (argc < 2)
  {
    std::fprintf (stderr, "usage: %s <%s>\n", argv[0], what);
    return false;
  }
  path = argv[1];
  return true;
}

} // namespace test
} // namespace autopose

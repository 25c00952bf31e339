#pragma once
// The shared-data skip convention: tests that read the real scans (AUTOPOSE_DATA_DIR, default
// ../shared/data beside the repository; research-only, so a public user does not have it) skip,
// with one line naming the folder, when the folder is missing. With the environment variable
// AUTOPOSE_REQUIRE_DATA=1 (CI sets it) a missing folder is a failure instead. A folder that exists
// but lacks a file the test names is always a failure: that is a wrong path or a broken copy.
//
// Usage, first statement of a TEST body (or of a fixture's SetUp):
//   AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/target_pc.obj");
//   const std::string path = autopose::test::sharedDataPath ("ama_bouncing/source.obj");
// An executable with a skipped test exits with kSkipExitCode (suiteExitCode, called by
// autopose_gtest_main.cpp and by the tests with their own main), so that ctest lists it as skipped.

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <string>

namespace autopose {
namespace test {

/** Exit code of a test executable that skipped a test and failed none (ctest SKIP_RETURN_CODE). */
constexpr int kSkipExitCode = 77;

/** True when AUTOPOSE_REQUIRE_DATA=1: a missing shared data folder fails instead of skipping. */
inline bool
sharedDataRequired ()
{
  const char* value = std::getenv ("AUTOPOSE_REQUIRE_DATA");
  return value != nullptr && std::string (value) == "1";
}

/** The shared data folder (AUTOPOSE_DATA_DIR, shared_data_dir.h: configured, or the environment's). */
inline std::filesystem::path
sharedDataDir ()
{
  return std::filesystem::path (AUTOPOSE_DATA_DIR);
}

/** Path of a file of the shared data folder, e.g. "ama_bouncing/source.obj". */
inline std::string
sharedDataPath (const std::string& relative)
{
  return (sharedDataDir () / relative).string ();
}

/** Why the shared data cannot be used: empty when the folder and every file exist. */
struct SharedDataProblem
{
  std::string message;        ///< one line naming the folder (and the file), empty when all is there
  bool folder_missing = false;  ///< true: the whole folder is absent (a skip unless required)
};

inline SharedDataProblem
checkSharedData (std::initializer_list<const char*> relative_files)
{
  SharedDataProblem problem;
  const std::filesystem::path dir = sharedDataDir ();
  if (!std::filesystem::is_directory (dir)) {
    problem.folder_missing = true;
    problem.message = "shared data folder " + dir.string () + " is missing (AUTOPOSE_DATA_DIR; research-only "
                      "scans, see README.md): test skipped; AUTOPOSE_REQUIRE_DATA=1 makes this a failure";
    return problem;
  }
  for (const char* file : relative_files)
    if (!std::filesystem::exists (dir / file)) {
      problem.message = "shared data folder " + dir.string () + " has no " + file +
                        " (a wrong path or an incomplete copy of the folder)";
      return problem;
    }
  return problem;
}

/** RUN_ALL_TESTS's result as the executable's exit code: kSkipExitCode when a test was skipped
  * and none failed (ctest then reports the executable as skipped, not passed). */
inline int
suiteExitCode (int run_all_tests_result)
{
  const testing::UnitTest& unit = *testing::UnitTest::GetInstance ();
  if (run_all_tests_result != 0 || unit.skipped_test_count () == 0)
    return run_all_tests_result;
  std::printf ("[autopose] %d of %d tests skipped, %d passed: reported to ctest as skipped (exit %d)\n",
               unit.skipped_test_count (), unit.test_to_run_count (), unit.successful_test_count (),
               kSkipExitCode);
  return kSkipExitCode;
}

} // namespace test
} // namespace autopose

/** Skips the current test (or fails it, see the header comment) when the shared data is missing. */
#define AUTOPOSE_SKIP_WITHOUT_DATA(...)                                                                       \
  do {                                                                                                       \
    const ::autopose::test::SharedDataProblem autopose_data_problem_ =                                       \
        ::autopose::test::checkSharedData ({__VA_ARGS__});                                                   \
    if (!autopose_data_problem_.message.empty ()) {                                                          \
      if (autopose_data_problem_.folder_missing && !::autopose::test::sharedDataRequired ())                 \
        GTEST_SKIP () << autopose_data_problem_.message;                                                     \
      else                                                                                                   \
        GTEST_FAIL () << autopose_data_problem_.message;                                                     \
    }                                                                                                        \
  } while (false)

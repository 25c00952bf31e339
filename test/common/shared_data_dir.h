#pragma once
// Force-included into every test source (-include, autopose_test_support in test/CMakeLists.txt):
// AUTOPOSE_DATA_DIR is the shared data folder, the configured one (AUTOPOSE_DATA_DIR_DEFAULT, the
// CMake cache variable) unless the environment variable AUTOPOSE_DATA_DIR names another at run time.
// CI's second run points it at a missing folder, so that every data read of a test that does not
// skip (shared_data.h) fails there instead of quietly reading the real scans.

#include <cstdlib>
#include <string>

namespace autopose {
namespace test {

/** The shared data folder for this run (see the file comment). */
inline const char*
sharedDataDirName ()
{
  static const std::string dir = [] {
    const char* override_dir = std::getenv ("AUTOPOSE_DATA_DIR");
    return std::string (override_dir != nullptr && override_dir[0] != '\0' ? override_dir : AUTOPOSE_DATA_DIR_DEFAULT);
  }();
  return dir.c_str ();
}

} // namespace test
} // namespace autopose

#define AUTOPOSE_DATA_DIR (::autopose::test::sharedDataDirName ())

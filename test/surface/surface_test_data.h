#pragma once
// Real data for the surface tests: AUTOPOSE_DATA_DIR (compile definition), never copied here.

#include "shared_data.h"

#include <autopose/common/mesh_io.h>

#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace autopose {
namespace test {

/** Path of a file under AUTOPOSE_DATA_DIR; the test starts with AUTOPOSE_SKIP_WITHOUT_DATA (a missing
  * folder skips it). Fails the test with a clear message when the file is absent. */
inline std::string
dataFile (const std::string& relative)
{
  const std::string path = sharedDataPath (relative);
  if (!std::ifstream (path).good ())
    ADD_FAILURE () << "test data missing: " << path << " (the folder of real scans is configured by the "
                   << "CMake cache variable AUTOPOSE_DATA_DIR, default ../shared/data beside the project)";
  return path;
}

} // namespace test
} // namespace autopose

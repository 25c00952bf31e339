#pragma once
// Real data for the surface tests: AUTOPOSE_DATA_DIR (compile definition), never copied here.

#include <autopose/common/mesh_io.h>

#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace autopose {
namespace test {

/** Path of a file under AUTOPOSE_DATA_DIR; fails the test with a clear message when absent. */
inline std::string
dataFile (const std::string& relative)
{
  const std::string path = std::string (AUTOPOSE_DATA_DIR) + "/" + relative;
  if (!std::ifstream (path).good ())
    ADD_FAILURE () << "test data missing: " << path << " (the folder of real scans is configured by the "
                   << "CMake cache variable AUTOPOSE_DATA_DIR, default ../shared/data beside the project)";
  return path;
}

} // namespace test
} // namespace autopose

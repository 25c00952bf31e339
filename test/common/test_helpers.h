#pragma once
// Helpers shared by the autopose_common tests: crafted meshes and a scratch folder in the build tree.

#include "shared_data.h"      // AUTOPOSE_SKIP_WITHOUT_DATA, sharedDataPath
#include "synthetic_meshes.h"  // icosphere, torus, box, merge

#include <autopose/common/triangle_mesh.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace autopose {
namespace test {

/** A fresh folder under the build tree for files a test writes (never the source tree). */
inline std::string
scratchDir (const std::string& name)
{
  const std::filesystem::path dir = std::filesystem::path (AUTOPOSE_BINARY_DIR) / "test_scratch" / name;
  std::filesystem::remove_all (dir);
  std::filesystem::create_directories (dir);
  return dir.string ();
}

inline void
writeText (const std::string& path, const std::string& text)
{
  std::ofstream out (path, std::ios::binary);
  out << text;
}

/** First n bytes of src written to dst: a truncated copy. */
inline void
truncateCopy (const std::string& src, const std::string& dst, std::uintmax_t n)
{
  std::ifstream in (src, std::ios::binary);
  std::string data ((std::istreambuf_iterator<char> (in)), std::istreambuf_iterator<char> ());
  writeText (dst, data.substr (0, static_cast<std::size_t> (n)));
}

/** Regular tetrahedron-like closed mesh, outward (counter-clockwise from outside), genus 0. */
inline TriangleMesh
tetrahedron (const Eigen::Vector3d& offset = Eigen::Vector3d::Zero ())
{
  TriangleMesh m;
  m.vertices.resize (4, 3);
  m.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  m.vertices.rowwise () += offset.transpose ();
  m.faces.resize (4, 3);
  m.faces << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  return m;
}

/** Unit cube of 8 vertices and 12 outward triangles. */
inline TriangleMesh
cube ()
{
  TriangleMesh m;
  m.vertices.resize (8, 3);
  m.vertices << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1;
  m.faces.resize (12, 3);
  m.faces << 0, 2, 1, 0, 3, 2,  // bottom (z = 0), normal -z
      4, 5, 6, 4, 6, 7,         // top, +z
      0, 1, 5, 0, 5, 4,         // y = 0, -y
      2, 3, 7, 2, 7, 6,         // y = 1, +y
      1, 2, 6, 1, 6, 5,         // x = 1, +x
      0, 4, 7, 0, 7, 3;         // x = 0, -x
  return m;
}

/** Path to a file of the shared data folder. The test starts with AUTOPOSE_SKIP_WITHOUT_DATA
  * (shared_data.h); a test that forgot it fails here instead of reading a missing folder. */
inline std::string
dataFile (const std::string& relative)
{
  EXPECT_TRUE (std::filesystem::is_directory (sharedDataDir ()))
      << "The shared data folder '" << sharedDataDir ().string () << "' is missing and the test does not "
      << "start with AUTOPOSE_SKIP_WITHOUT_DATA (test/common/shared_data.h).";
  return sharedDataPath (relative);
}

} // namespace test
} // namespace autopose

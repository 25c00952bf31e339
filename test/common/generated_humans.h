#pragma once
// The public suite's humans, for the tests that also run on ../shared's research-only scans: every
// one comes with the Debian packages scripts/install_deps.sh installs, so a missing one is a
// failure (a broken installation), never a skip.
//  - HUMAN.blend of assimp-testmodels: a second person, Z up, ~10.7 units tall;
//  - a frame of the CMU clip 01_01.bvh (assimp-testmodels) retargeted onto the default template
//    (autopose_simulate -bvh ... -frame N does the same).

#include <gtest/gtest.h>

#include <autopose/common/mesh_io.h>
#include <autopose/common/triangle_mesh.h>

#include <fstream>
#include <string>

namespace autopose {
namespace test {

/** assimp-testmodels' HUMAN.blend (Z up): another body than the default template. */
inline const std::string kHumanBlendPath = "/usr/share/assimp/models/BLEND/HUMAN.blend";

/** assimp-testmodels' CMU clip 01_01 (a jump; 2,751 frames at 120 Hz). */
inline const std::string kBvhClipPath = "/usr/share/assimp/models/BVH/01_01.bvh";

/** HUMAN.blend loaded as a template; fails the current test when the package is missing. */
inline TriangleMesh
loadHumanBlend ()
{
  if (!std::ifstream (kHumanBlendPath).good ())
    ADD_FAILURE () << kHumanBlendPath << " is missing: install assimp-testmodels (scripts/install_deps.sh)";
  return loadMesh (kHumanBlendPath);
}

} // namespace test
} // namespace autopose

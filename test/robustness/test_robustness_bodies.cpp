// Scans that are no one person (issue 23's silent garbage): a Gaussian blob, two people side by
// side, a body scaled to a subnormal size. Each must be refused with its reason, exit code 1 and
// nothing written; a scan of one person, noisy, must still pass the same checks.
// Usage: test_robustness_bodies <folder of the autopose_* binaries>.

#include "robustness_inputs.h"
#include "tool_runs.h"
#include "../common/test_helpers.h"
#include "../common/tool_runner.h"

#include <autopose/common/cloud_io.h>

#include <pcl/common/common.h>

#include <gtest/gtest.h>

using namespace autopose::test;
namespace fs = std::filesystem;

namespace {

/** n points of an isotropic Gaussian of sigma metres about (0, 0.9, 0) (seeded). */
pcl::PointCloud<pcl::PointXYZ>
gaussianBlob (int n, float sigma, unsigned seed)
{
  std::mt19937 rng (seed);
  std::normal_distribution<float> normal (0.0f, sigma);
  pcl::PointCloud<pcl::PointXYZ> blob;
  for (int i = 0; i < n; ++i)
    blob.push_back (pcl::PointXYZ (normal (rng), 0.9f + normal (rng), normal (rng)));
  return blob;
}

/** A simulated three-camera scan of the default template (walking, sigma mm noise) in dir. */
std::string
simulatedScan (const std::string& dir, const std::string& name, int sigma_mm, int points)
{
  const ToolRun run = runTool ("simulate", name + " -pose walking -cameras three -points " + std::to_string (points) +
                                               " -sigma " + std::to_string (sigma_mm),
                               dir);
  EXPECT_EQ (run.exit_code, 0) << run.output;
  return dir + "/" + name;
}

} // namespace

// A blob's points fill a volume, and its geodesic extremities are no limbs' tips: no body,
// whatever its density (the 8,000 points, and 50,000 whose outskirts form thin tendrils).
TEST (RobustnessBodies, GaussianBlobIsRefusedAsNoBody)
{
  const std::string dir = scratchDir ("robustness_bodies_blob");
  writeAll (dir + "/blob.xyz", xyzText (gaussianBlob (8000, 0.3f, 4)));
  writeAll (dir + "/dense_blob.xyz", xyzText (gaussianBlob (50000, 0.3f, 5)));
  for (const char* blob : {"blob.xyz", "dense_blob.xyz"}) {
    const std::string out = expectRefused ("correspond", std::string ("default ") + blob + " out.txt",
                                           {"fill a volume, not a surface"}, dir, {});
    // The refused labelling's report says so (it is written by design, as '# refused').
    EXPECT_NE (readAll (dir + "/out.txt").find ("# refused: the points fill a volume"), std::string::npos);
    EXPECT_NE (readAll (dir + "/out.txt").find ("# missing: head left_hand right_hand left_foot right_foot"), std::string::npos);
  }
  expectRefused ("pose", "default blob.xyz out.ply", {"blob.xyz", "fill a volume, not a surface"}, dir, {"out.ply"});
}

// The same checks pass a person: a noisy (sigma 20 mm, the benchmark's worst) three-camera scan
// is labelled with all five extremities.
TEST (RobustnessBodies, NoisyScanOfOnePersonPassesTheBodyChecks)
{
  const std::string dir = scratchDir ("robustness_bodies_person");
  simulatedScan (dir, "person.pcd", 20, 10000);
  const ToolRun run = runTool ("correspond", "default person.pcd out.txt", dir);
  EXPECT_EQ (run.exit_code, 0) << run.output;
  const std::string report = readAll (dir + "/out.txt");
  EXPECT_EQ (report.find ("# refused"), std::string::npos) << report.substr (0, 600);
  EXPECT_EQ (report.find ("# missing"), std::string::npos) << report.substr (0, 600);
}

// Two people 0.5 m apart (their arms overlap): labelled as one body, the template is stretched over
// both, losing its volume for its area; refused by the pipeline's acceptance, nothing written.
// With 0.5 m between them they are two pieces, refused before the labelling.
TEST (RobustnessBodies, TwoPeopleSideBySideAreRefusedByTheBodyShape)
{
  const std::string dir = scratchDir ("robustness_bodies_two");
  const auto one = autopose::loadCloud (simulatedScan (dir, "one.pcd", 3, 8000));
  pcl::PointCloud<pcl::PointXYZ> two = *one;
  for (pcl::PointXYZ p : *one) {
    p.x += 0.5f;
    two.push_back (p);
  }
  pcl::io::savePCDFileBinary (dir + "/two.pcd", two);
  expectRefused ("pose", "default two.pcd out.ply", {"volume for its surface area", "more than one body"}, dir, {"out.ply"});
  // Farther apart (0.5 m between them), they are separate pieces: refused before any posing.
  pcl::PointCloud<pcl::PointXYZ> apart = *one;
  Eigen::Vector4f lo, hi;
  pcl::getMinMax3D (*one, lo, hi);
  for (pcl::PointXYZ p : *one) {
    p.x += hi.x () - lo.x () + 0.5f;
    apart.push_back (p);
  }
  pcl::io::savePCDFileBinary (dir + "/apart.pcd", apart);
  for (const char* tool : {"pose", "correspond"})
    expectRefused (tool, std::string ("default apart.pcd out.") + (tool[0] == 'p' ? "ply" : "txt"),
                   {"apart.pcd", "2 separate bodies of similar size"}, dir, {"out.ply", "out.txt"});
}

// A body scaled to 1e-40 m (subnormal floats) is refused by every tool with the documented range
// (doc/input.md: 1e-3 to 1e5 units), before any work.
TEST (RobustnessBodies, SubnormalScaleIsRefusedWithTheDocumentedRange)
{
  const std::string dir = scratchDir ("robustness_bodies_tiny");
  pcl::PointCloud<pcl::PointXYZ> tiny = bodyCloud (3000);
  for (auto& p : tiny)
    p.getVector3fMap () *= 1e-40f;
  pcl::io::savePCDFileBinary (dir + "/tiny.pcd", tiny);
  const std::vector<std::string> why = {"tiny.pcd", "units across", "autopose accepts 0.001 to 1e+05"};
  expectRefused ("correspond", "default tiny.pcd out.txt", why, dir, {"out.txt"});
  expectRefused ("pose", "default tiny.pcd out.ply", why, dir, {"out.ply"});
  expectRefused ("gps", "tiny.pcd out.pcd", why, dir, {"out.pcd"});
}

int
main (int argc, char** argv)
{
  ::testing::InitGoogleTest (&argc, argv);
  if (!autopose::test::readToolArgument (argc, argv, "folder of the autopose_* tools", tool_dir))
    return 2;
  tool_dir = fs::absolute (tool_dir).string ();
  return RUN_ALL_TESTS ();
}

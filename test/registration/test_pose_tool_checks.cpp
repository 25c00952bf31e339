// autopose_pose's checks: reports in the scan's unit, a bad template named as the template, a fit
// that does not lie on the scan not written.
// Units: autopose_pose reports in the scan's unit: a template in metres posed to the same scan in
// millimetres must give the same figures in mm (the figures are distances in the scan's frame;
// they were once converted with the template's unit and came out 1000x too large).
#include <autopose/common/cloud_io.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/triangle_mesh.h>

#include "../common/synthetic_meshes.h"

#include <gtest/gtest.h>

#include "shared_data.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

namespace {

const std::string kData = std::string (AUTOPOSE_DATA_DIR) + "/ama_bouncing/";

std::string
scratch ()
{
  const std::filesystem::path dir = std::filesystem::path (AUTOPOSE_BINARY_DIR) / "test_scratch" / "pose_tool_checks";
  std::filesystem::create_directories (dir);
  return dir.string ();
}

/** The tool's stdout and stderr, and its exit code. */
std::string
run (const std::string& args, int& exit_code)
{
  std::string out;
  FILE* p = popen ((std::string (AUTOPOSE_POSE_TOOL) + " " + args + " 2>&1").c_str (), "r");
  if (!p)
  {
    exit_code = -1;
    return out;
  }
  char buffer[4096];
  while (std::fgets (buffer, sizeof (buffer), p))
    out += buffer;
  const int status = pclose (p);
  exit_code = WIFEXITED (status) ? WEXITSTATUS (status) : -1;
  return out;
}

/** "<label> ... mean X mm, RMS Y mm" -> Y (NaN when the line is not there). */
double
figure (const std::string& output, const std::string& pattern)
{
  std::smatch m;
  if (!std::regex_search (output, m, std::regex (pattern)))
    return std::nan ("");
  return std::stod (m[1].str ());
}

} // namespace

TEST (PoseToolChecks, MillimetreScanReportsMillimetres)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj", "ama_bouncing/target_pc.obj");
  const std::string dir = scratch ();
  // The partial cloud and its truth, both in millimetres; the template stays in metres.
  auto cloud = autopose::loadCloud (kData + "target_pc.obj");
  for (auto& p : *cloud)
    p.getVector3fMap () *= 1000.0f;
  autopose::saveCloudPCD (dir + "/scan_mm.pcd", *cloud);
  autopose::TriangleMesh truth = autopose::loadMesh (kData + "whole_target.obj");
  truth.vertices *= 1000.0;
  autopose::saveMeshPLY (dir + "/truth_mm.ply", truth);

  int rc = 0;
  const std::string out = run (kData + "source.obj " + dir + "/scan_mm.pcd " + dir + "/posed_mm.ply -truth " + dir +
                                   "/truth_mm.ply",
                               rc);
  ASSERT_EQ (rc, 0) << out;
  const double rms = figure (out, "Vertex error against [^\\n]*RMS ([0-9.]+) mm");
  const double fit = figure (out, "Fit [^\\n]*\\n +mean ([0-9.]+) mm");
  // Issue 7's target for this very pair is a vertex RMS <= 12 mm (met in metres, doc/benchmark_pose.md);
  // in millimetres the same posing must report the same, not 1000x it.
  EXPECT_LE (rms, 12.0) << out;
  EXPECT_GT (rms, 0.1) << out;  // a figure in metres would read 0.00x
  // Full-body clean scans fit within 5 mm (issue 7); the partial cloud is noise-free too.
  EXPECT_LE (fit, 5.0) << out;
}

TEST (PoseToolChecks, NonHumanTemplateIsNamedAsTheProblem)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/target_pc.obj");
  // A watertight sphere passes the mesh checks but has no head, hands or feet: the refusal must
  // blame the template (not "the scan does not show a whole body") and write nothing.
  const std::string dir = scratch ();
  autopose::saveMeshPLY (dir + "/sphere.ply", autopose::test::icosphere (4, 0.8));
  std::filesystem::remove (dir + "/sphere_posed.ply");
  int rc = 0;
  const std::string out = run (dir + "/sphere.ply " + kData + "target_pc.obj " + dir + "/sphere_posed.ply", rc);
  EXPECT_EQ (rc, 1) << out;
  EXPECT_NE (out.find ("The template " + dir + "/sphere.ply is not usable"), std::string::npos) << out;
  EXPECT_FALSE (std::filesystem::exists (dir + "/sphere_posed.ply"));
}

TEST (PoseToolChecks, FitOffTheScanIsNotWritten)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/target_pc.obj");
  // Three copies of the person 2 m apart: whichever one the template is posed to, two thirds of
  // the scan lie metres from it, so the median scan point is far off (the gate: 2 % of the height)
  // and nothing may be written.
  const std::string dir = scratch ();
  const auto one = autopose::loadCloud (kData + "target_pc.obj");
  pcl::PointCloud<pcl::PointXYZ> three;
  for (int copy = 0; copy < 3; ++copy)
    for (const auto& p : *one)
      three.push_back (pcl::PointXYZ (p.x + 2.0f * copy, p.y, p.z));
  autopose::saveCloudPCD (dir + "/three_people.pcd", three);
  std::filesystem::remove (dir + "/three_posed.ply");
  int rc = 0;
  const std::string out = run (kData + "source.obj " + dir + "/three_people.pcd " + dir + "/three_posed.ply", rc);
  EXPECT_EQ (rc, 1) << out;
  EXPECT_NE (out.find ("The fit failed"), std::string::npos) << out;
  EXPECT_FALSE (std::filesystem::exists (dir + "/three_posed.ply"));
}

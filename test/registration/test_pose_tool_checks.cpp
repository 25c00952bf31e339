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
#include "simulated_preset_scan.h"

#include <autopose/common/default_template.h>

#include <algorithm>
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

/** A template, a scan of it in another pose (metres) and the truth mesh (vertex i: where template
  * vertex i lands). */
struct Case
{
  std::string template_arg;  ///< the tool's template argument (a path, or "default")
  pcl::PointCloud<pcl::PointXYZ>::Ptr scan;
  autopose::TriangleMesh truth;
};

/** ama_bouncing's template, partial cloud and truth (../shared). */
Case
amaBouncing ()
{
  Case c;
  c.template_arg = kData + "source.obj";
  c.scan = autopose::loadCloud (kData + "target_pc.obj");
  c.truth = autopose::loadMesh (kData + "whole_target.obj");
  return c;
}

/** The public stand-in: the default template and a clean three-camera scan of it in the walking
  * preset, randomly moved (seeded as the main job); 6,000 points keep the three-people scan
  * (18,000) quick to pose. */
Case
simulatedWalking ()
{
  Case c;
  c.template_arg = "default";
  const autopose::test::PresetScan s = autopose::test::simulatedPresetScan ("walking", "three", 7, 0.0, 6000);
  c.scan = s.scan;
  c.truth = autopose::loadDefaultTemplate ();
  c.truth.vertices = s.truth;
  return c;
}

// Reports in the scan's unit: the scan and its truth in millimetres, the template in metres.
void
expectMillimetreFigures (const Case& c, const std::string& name, double max_vertex_rms_mm)
{
  const std::string dir = scratch ();
  pcl::PointCloud<pcl::PointXYZ> cloud = *c.scan;
  for (auto& p : cloud)
    p.getVector3fMap () *= 1000.0f;
  autopose::saveCloudPCD (dir + "/" + name + "_scan_mm.pcd", cloud);
  autopose::TriangleMesh truth = c.truth;
  truth.vertices *= 1000.0;
  autopose::saveMeshPLY (dir + "/" + name + "_truth_mm.ply", truth);

  int rc = 0;
  const std::string out = run (c.template_arg + " " + dir + "/" + name + "_scan_mm.pcd " + dir + "/" + name +
                                   "_posed_mm.ply -truth " + dir + "/" + name + "_truth_mm.ply",
                               rc);
  ASSERT_EQ (rc, 0) << out;
  const double rms = figure (out, "Vertex error against [^\\n]*RMS ([0-9.]+) mm");
  const double fit = figure (out, "Fit [^\\n]*\\n +mean ([0-9.]+) mm");
  EXPECT_LE (rms, max_vertex_rms_mm) << out;
  EXPECT_GT (rms, 0.1) << out;  // a figure in metres would read 0.00x
  // Full-body clean scans fit within 5 mm (issue 7); both scans here are noise-free.
  EXPECT_LE (fit, 5.0) << out;
}

// A watertight sphere passes the mesh checks but has no head, hands or feet: the refusal must
// blame the template (not "the scan does not show a whole body") and write nothing.
void
expectNonHumanTemplateNamed (const Case& c, const std::string& name)
{
  const std::string dir = scratch ();
  autopose::saveMeshPLY (dir + "/sphere.ply", autopose::test::icosphere (4, 0.8));
  autopose::saveCloudPCD (dir + "/" + name + "_scan.pcd", *c.scan);
  std::filesystem::remove (dir + "/sphere_posed.ply");
  int rc = 0;
  const std::string out = run (dir + "/sphere.ply " + dir + "/" + name + "_scan.pcd " + dir + "/sphere_posed.ply", rc);
  EXPECT_EQ (rc, 1) << out;
  EXPECT_NE (out.find ("The template " + dir + "/sphere.ply is not usable"), std::string::npos) << out;
  EXPECT_FALSE (std::filesystem::exists (dir + "/sphere_posed.ply"));
}

// Three copies of the person 2 m apart: refused as separate bodies before any posing (poseTemplate's
// one-body check), or, should that check pass them, caught after the fit: whichever copy the
// template is posed to, two thirds of the scan lie metres from it, so the median scan point is far
// off (the gate: 2 % of the height). Either way exit 1 with the reason, and nothing written.
void
expectFitOffTheScanNotWritten (const Case& c, const std::string& name)
{
  const std::string dir = scratch ();
  pcl::PointCloud<pcl::PointXYZ> three;
  for (int copy = 0; copy < 3; ++copy)
    for (const auto& p : *c.scan)
      three.push_back (pcl::PointXYZ (p.x + 2.0f * copy, p.y, p.z));
  autopose::saveCloudPCD (dir + "/" + name + "_three_people.pcd", three);
  const std::string posed = dir + "/" + name + "_three_posed.ply";
  std::filesystem::remove (posed);
  int rc = 0;
  const std::string out = run (c.template_arg + " " + dir + "/" + name + "_three_people.pcd " + posed, rc);
  EXPECT_EQ (rc, 1) << out;
  EXPECT_TRUE (out.find ("3 separate bodies") != std::string::npos || out.find ("The fit failed") != std::string::npos)
      << out;
  EXPECT_FALSE (std::filesystem::exists (posed));
}

} // namespace

TEST (PoseToolChecks, MillimetreScanReportsMillimetres)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj", "ama_bouncing/target_pc.obj");
  // Issue 7's target for this very pair is a vertex RMS <= 12 mm (met in metres, doc/benchmark_pose.md);
  // in millimetres the same posing must report the same, not 1000x it.
  expectMillimetreFigures (amaBouncing (), "bouncing", 12.0);
}

TEST (PoseToolChecks, MillimetreSimulatedScanReportsMillimetres)
{
  // The issue's failure limit for a vertex error (30 mm), in millimetres, not 1000x it.
  expectMillimetreFigures (simulatedWalking (), "walking", 30.0);
}

TEST (PoseToolChecks, NonHumanTemplateIsNamedAsTheProblem)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/target_pc.obj");
  expectNonHumanTemplateNamed (amaBouncing (), "bouncing");
}

TEST (PoseToolChecks, NonHumanTemplateIsNamedAsTheProblemOnASimulatedScan)
{
  expectNonHumanTemplateNamed (simulatedWalking (), "walking");
}

TEST (PoseToolChecks, FitOffTheScanIsNotWritten)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/target_pc.obj");
  expectFitOffTheScanNotWritten (amaBouncing (), "bouncing");
}

TEST (PoseToolChecks, FitOffThreeSimulatedPeopleIsNotWritten)
{
  expectFitOffTheScanNotWritten (simulatedWalking (), "walking");
}

// The public stand-in of test_pose_tool_refuses_kinect (the Kinect frame shows the head to the
// chest): the simulated walking scan cut at 60 % of its height is refused, exit 1, nothing written,
// and the message names the troubleshooting section to read.
TEST (PoseToolChecks, ChestUpSimulatedScanIsRefused)
{
  const std::string dir = scratch ();
  const autopose::test::PresetScan s = autopose::test::simulatedPresetScan ("walking", "three", 7, 0.0, 6000);
  // Height along the truth's own up axis: the posed template's rest up (+Y) moved by the scan's motion.
  const autopose::TriangleMesh rest = autopose::loadDefaultTemplate ();
  const Eigen::Index top = [&] { Eigen::Index i; rest.vertices.col (1).maxCoeff (&i); return i; }();
  const Eigen::Index bottom = [&] { Eigen::Index i; rest.vertices.col (1).minCoeff (&i); return i; }();
  const Eigen::Vector3d up = (s.truth.row (top) - s.truth.row (bottom)).transpose ().normalized ();
  double lo = 1e30, hi = -1e30;
  for (const auto& p : *s.scan) {
    lo = std::min (lo, up.dot (p.getVector3fMap ().cast<double> ()));
    hi = std::max (hi, up.dot (p.getVector3fMap ().cast<double> ()));
  }
  pcl::PointCloud<pcl::PointXYZ> upper;
  for (const auto& p : *s.scan)
    if (up.dot (p.getVector3fMap ().cast<double> ()) > lo + 0.6 * (hi - lo))
      upper.push_back (p);
  ASSERT_GT (upper.size (), 500u);
  autopose::saveCloudPCD (dir + "/chest_up.pcd", upper);
  const std::string posed = dir + "/chest_up_posed.ply";
  std::filesystem::remove (posed);
  int rc = 0;
  const std::string out = run ("default " + dir + "/chest_up.pcd " + posed, rc);
  EXPECT_EQ (rc, 1) << out;
  EXPECT_NE (out.find ("doc/troubleshooting.md#"), std::string::npos) << out;
  EXPECT_FALSE (std::filesystem::exists (posed));
}

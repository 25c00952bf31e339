// Smoke and format tests of the autopose_correspond tool (run as a child process).
#include <gtest/gtest.h>

#include "shared_data.h"
#include "generated_humans.h"

#include "../common/tool_runner.h"

#include <autopose/common/cloud_io.h>
#include <autopose/common/mesh_io.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <sys/wait.h>
#include <vector>

namespace {

const std::string kData = AUTOPOSE_DATA_DIR;
const std::string kTool = std::string (AUTOPOSE_BINARY_DIR) + "/tools/autopose_correspond";

int
run (const std::string& args)
{
  return autopose::test::runTool (kTool, args);
}

bool
exists (const std::string& p)
{
  return std::ifstream (p).good ();
}

std::string
tmp (const std::string& name)
{
  return std::string (AUTOPOSE_BINARY_DIR) + "/test_correspondence_tool_" + name;
}

const std::string kSimulate = std::string (AUTOPOSE_BINARY_DIR) + "/tools/autopose_simulate";

/** The public stand-in for ama_bouncing's pair: the default template and a complete clean scan of
  * it in frame 900 of CMU 01_01 (assimp-testmodels), simulated once per run; the truth mesh
  * (vertex i: where template vertex i lands) beside it. Empty when autopose_simulate failed. */
const std::string&
simulatedBvhScan ()
{
  static const std::string scan = [] {
    const std::string path = tmp ("bvh_frame.pcd");
    const int rc = autopose::test::runTool (kSimulate, path + " -bvh " + autopose::test::kBvhClipPath +
                                                           " -frame 900 -cameras complete -points 10000 -seed 5");
    return rc == 0 ? path : std::string ();
  }();
  return scan;
}

/** The bodies' arguments of the tool: "<template> <scan> ". */
std::string
amaBouncingBodies ()
{
  return kData + "/ama_bouncing/source.obj " + kData + "/ama_bouncing/whole_target.obj ";
}

std::string
simulatedBodies ()
{
  return "default " + simulatedBvhScan () + " ";
}

} // namespace

TEST (CorrespondTool, HelpAndBadInput)
{
  EXPECT_EQ (run ("-h"), 0);
  EXPECT_EQ (run (""), 1);
  EXPECT_EQ (run ("/nonexistent.obj /nonexistent.pcd " + tmp ("x.txt")), 1);
}

namespace {

/** The output of one labelling: 60 lines "vertex point label", the five labels first, then "ext";
  * indices within the bodies' sizes. Returns the labelled lines. */
std::vector<std::string>
expectLabelledLines (const std::string& out, long template_vertices, long scan_points)
{
  std::ifstream f (out);
  EXPECT_TRUE (f.good ()) << out;
  std::string line;
  std::vector<std::string> labels, lines;
  bool confidence_comment = false;
  while (std::getline (f, line)) {
    if (line.empty ())
      continue;
    if (line[0] == '#') {
      confidence_comment = confidence_comment || line.find ("confidence") != std::string::npos;
      continue;
    }
    std::istringstream s (line);
    long vertex = -1, point = -1;
    std::string label, extra;
    EXPECT_TRUE (static_cast<bool> (s >> vertex >> point >> label)) << line;
    EXPECT_FALSE (static_cast<bool> (s >> extra)) << line;
    EXPECT_GE (vertex, 0);
    EXPECT_LT (vertex, template_vertices);
    EXPECT_GE (point, 0);
    EXPECT_LT (point, scan_points);
    labels.push_back (label);
    lines.push_back (line);
  }
  EXPECT_TRUE (confidence_comment);
  EXPECT_EQ (labels.size (), 60u);
  const std::vector<std::string> five = {"head", "left_hand", "right_hand", "left_foot", "right_foot"};
  for (std::size_t i = 0; i < 5 && i < labels.size (); ++i)
    EXPECT_EQ (labels[i], five[i]);
  for (std::size_t i = 5; i < labels.size (); ++i)
    EXPECT_EQ (labels[i], "ext");
  return lines;
}

} // namespace

TEST (CorrespondTool, WritesLabelledLines)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const std::string out = tmp ("bouncing.txt");
  std::remove (out.c_str ());
  ASSERT_EQ (run (amaBouncingBodies () + out + " -samples 5000"), 0);
  expectLabelledLines (out, 10002, 10002);  // both bodies have 10,002 vertices
}

// The same on the simulated BVH frame, and each of the five labelled pairs checked against the
// simulator's truth: the scan point lies within 5 % of the height of where the template vertex
// landed (the criterion for a right extremity; a swapped hand or foot is >= 15 % away).
TEST (CorrespondTool, WritesRightLabelledLinesOnASimulatedBvhFrame)
{
  ASSERT_FALSE (simulatedBvhScan ().empty ()) << "autopose_simulate failed: " << kSimulate;
  const std::string out = tmp ("bvh_frame.txt");
  std::remove (out.c_str ());
  ASSERT_EQ (run (simulatedBodies () + out), 0);
  const auto scan = autopose::loadCloud (simulatedBvhScan ());
  const autopose::TriangleMesh truth = autopose::loadMesh (tmp ("bvh_frame_truth.ply"));
  const std::vector<std::string> lines =
      expectLabelledLines (out, truth.numVertices (), static_cast<long> (scan->size ()));
  ASSERT_GE (lines.size (), 5u);
  const double height = truth.vertices.col (1).maxCoeff () - truth.vertices.col (1).minCoeff ();
  for (std::size_t i = 0; i < 5; ++i) {
    std::istringstream s (lines[i]);
    long vertex = -1, point = -1;
    std::string label;
    s >> vertex >> point >> label;
    const Eigen::Vector3d p = (*scan)[static_cast<std::size_t> (point)].getVector3fMap ().cast<double> ();
    const Eigen::Vector3d t = truth.vertices.row (vertex).transpose ();
    EXPECT_LT ((p - t).norm (), 0.05 * height) << label << ": scan point " << point << " is " << (p - t).norm ()
                                                << " from where template vertex " << vertex << " landed";
  }
}

namespace {

/** A refused labelling: exit 1, no data line, and a '# missing:' line naming both feet. */
void
expectRefusedWithoutFeet (const std::string& bodies, const std::string& out)
{
  std::remove (out.c_str ());
  EXPECT_EQ (run (bodies + out + " -samples 5000"), 1);
  std::ifstream f (out);
  std::string line, missing;
  int data_lines = 0;
  while (std::getline (f, line)) {
    if (line.rfind ("# missing:", 0) == 0)
      missing = line;
    else if (!line.empty () && line[0] != '#')
      ++data_lines;
  }
  EXPECT_EQ (data_lines, 0);
  EXPECT_NE (missing.find ("left_foot"), std::string::npos) << "'" << missing << "'";
  EXPECT_NE (missing.find ("right_foot"), std::string::npos) << "'" << missing << "'";
}

/** A labelling screenshot is written and shows something. */
void
expectScreenshot (const std::string& bodies, const std::string& name)
{
  if (!std::getenv ("DISPLAY"))
    GTEST_FAIL () << "no DISPLAY (the test runner wraps ctest in xvfb-run -a)";
  const std::string png = tmp (name + ".png");
  std::remove (png.c_str ());
  ASSERT_EQ (run (bodies + tmp (name + ".txt") + " -samples 3000 -screenshot " + png), 0);
  struct stat st;
  ASSERT_EQ (stat (png.c_str (), &st), 0);
  // A uniform 1600 x 900 PNG deflates to a few kB; two bodies, lines and labels measured ~90 kB.
  EXPECT_GT (st.st_size, 20000);
}

} // namespace

// The Kinect frame shows the person from the head to the chest.
TEST (CorrespondTool, KinectRefusedWithMissingList)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "kinect_person/person.pcd");
  expectRefusedWithoutFeet (kData + "/ama_bouncing/source.obj " + kData + "/kinect_person/person.pcd ", tmp ("kinect.txt"));
}

// Its public stand-in: the simulated BVH frame cut at 60 % of its height (the head, the shoulders
// and the chest kept, as the Kinect frame), the scan's frame being the template's (Y up, no -motion).
TEST (CorrespondTool, ChestUpScanRefusedWithMissingList)
{
  ASSERT_FALSE (simulatedBvhScan ().empty ()) << "autopose_simulate failed: " << kSimulate;
  const auto scan = autopose::loadCloud (simulatedBvhScan ());
  float lo = 1e9f, hi = -1e9f;
  for (const auto& p : *scan) {
    lo = std::min (lo, p.y);
    hi = std::max (hi, p.y);
  }
  pcl::PointCloud<pcl::PointXYZ> upper;
  for (const auto& p : *scan)
    if (p.y > lo + 0.6f * (hi - lo))
      upper.push_back (p);
  ASSERT_GT (upper.size (), 1000u);
  const std::string cut = tmp ("bvh_frame_chest_up.pcd");
  autopose::saveCloudPCD (cut, upper);
  expectRefusedWithoutFeet ("default " + cut + " ", tmp ("chest_up.txt"));
}

TEST (CorrespondTool, ScreenshotWrittenAndNotBlank)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  expectScreenshot (amaBouncingBodies (), "shot");
}

TEST (CorrespondTool, ScreenshotOfASimulatedBvhFrame)
{
  ASSERT_FALSE (simulatedBvhScan ().empty ()) << "autopose_simulate failed: " << kSimulate;
  expectScreenshot (simulatedBodies (), "bvh_shot");
}

// A partial labelling (arms crossed: a hand against the chest, four of five labelled): exit 0, the
// four labelled lines, and a '# missing:' line naming exactly the fifth. The scan comes from
// autopose_simulate (the arms_crossed preset, complete, seeded as the correspondence benchmark's).
TEST (CorrespondTool, PartialLabellingWritesFourAndNamesTheMissing)
{
  const std::string simulate = std::string (AUTOPOSE_BINARY_DIR) + "/tools/autopose_simulate";
  if (!exists (simulate))
    GTEST_FAIL () << "autopose_simulate not built: " << simulate;
  const std::string scan = tmp ("arms_crossed.pcd");
  // sigma 5 mm: the right hand tucked under the left arm is not found even on the matcher's finer
  // graph (clean, it is, and all five are labelled), so four are labelled and the hand named.
  ASSERT_EQ (autopose::test::runTool (simulate, scan + " -pose arms_crossed -cameras complete -sigma 5 -seed 105"), 0);
  const std::string out = tmp ("arms_crossed.txt");
  std::remove (out.c_str ());
  ASSERT_EQ (run ("default " + scan + " " + out), 0);
  std::ifstream f (out);
  ASSERT_TRUE (f.good ());
  std::string line, missing;
  std::set<std::string> labelled;
  int ext = 0;
  while (std::getline (f, line)) {
    if (line.rfind ("# missing:", 0) == 0)
      missing = line.substr (10);
    if (line.empty () || line[0] == '#')
      continue;
    std::istringstream s (line);
    int v, p;
    std::string label;
    ASSERT_TRUE (static_cast<bool> (s >> v >> p >> label)) << line;
    if (label == "ext")
      ++ext;
    else
      EXPECT_TRUE (labelled.insert (label).second) << "label written twice: " << label;
  }
  // Exactly one hand missing, the four others labelled once each.
  EXPECT_EQ (labelled.size (), 4u);
  EXPECT_TRUE (missing == " left_hand" || missing == " right_hand") << "'" << missing << "'";
  EXPECT_EQ (labelled.count (missing.empty () ? std::string () : missing.substr (1)), 0u);
  for (const char* e : {"head", "left_foot", "right_foot"})
    EXPECT_EQ (labelled.count (e), 1u) << e;
  EXPECT_GT (ext, 40);
}

namespace {

/** The template vertex written for each of the five labels (-1 where absent), from an output file. */
std::vector<long>
labelledTemplateVertices (const std::string& path)
{
  const std::vector<std::string> five = {"head", "left_hand", "right_hand", "left_foot", "right_foot"};
  std::vector<long> vertex (5, -1);
  std::ifstream f (path);
  std::string line;
  while (std::getline (f, line)) {
    if (line.empty () || line[0] == '#')
      continue;
    std::istringstream s (line);
    long v, p;
    std::string label;
    if (s >> v >> p >> label)
      for (std::size_t e = 0; e < 5; ++e)
        if (label == five[e])
          vertex[e] = v;
  }
  return vertex;
}

} // namespace

namespace {

// -extremities and -up are options of the tool (its help lists them); a wrong count or a vertex
// that is not one is refused, and the output is not written.
void
expectGivenExtremitiesAndUpAxis (const std::string& bodies, const std::string& name)
{
  const std::string derived = tmp (name + "_derived.txt"), given = tmp (name + "_given.txt");
  std::remove (derived.c_str ());
  std::remove (given.c_str ());
  ASSERT_EQ (run (bodies + derived + " -samples 5000"), 0);
  const std::vector<long> v = labelledTemplateVertices (derived);
  for (long x : v)
    ASSERT_GE (x, 0) << "the derived labelling lacks an extremity";
  // The derived extremities given back (and the default up axis): accepted, five labelled again.
  std::ostringstream list;
  list << v[0] << "," << v[1] << "," << v[2] << "," << v[3] << "," << v[4];
  ASSERT_EQ (run (bodies + given + " -samples 5000 -up 0,1,0 -extremities " + list.str ()), 0);
  for (long x : labelledTemplateVertices (given))
    EXPECT_GE (x, 0);
  // Bad values: refused (exit 1), nothing written.
  for (const std::string& bad : {std::string ("-extremities 1,2,3"), std::string ("-extremities 1,2,3,4,99999999"),
                                 std::string ("-up 0,1")}) {
    std::remove (given.c_str ());
    EXPECT_EQ (run (bodies + given + " -samples 5000 " + bad), 1) << bad;
    EXPECT_FALSE (exists (given)) << bad;
  }
}

// Checked before any work: an output in a missing folder, and -screenshot without a display
// (VTK would abort the process when the window opens, after the matching).
void
expectOutputAndDisplayCheckedFirst (const std::string& bodies, const std::string& name)
{
  EXPECT_EQ (run (bodies + tmp ("no_such_folder/x.txt")), 1);
  const std::string out = tmp (name + "_no_display.txt");
  std::remove (out.c_str ());
  EXPECT_EQ (autopose::test::runTool ("DISPLAY= " + kTool, bodies + out + " -screenshot " + tmp ("no_display.png")), 1);
  EXPECT_FALSE (exists (out));
}

} // namespace

TEST (CorrespondTool, GivenExtremitiesAndUpAxis)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  expectGivenExtremitiesAndUpAxis (amaBouncingBodies (), "bouncing");
}

TEST (CorrespondTool, GivenExtremitiesAndUpAxisOnASimulatedBvhFrame)
{
  ASSERT_FALSE (simulatedBvhScan ().empty ()) << "autopose_simulate failed: " << kSimulate;
  expectGivenExtremitiesAndUpAxis (simulatedBodies (), "bvh");
}

TEST (CorrespondTool, OutputAndDisplayCheckedFirst)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  expectOutputAndDisplayCheckedFirst (amaBouncingBodies (), "bouncing");
}

TEST (CorrespondTool, OutputAndDisplayCheckedFirstOnASimulatedBvhFrame)
{
  ASSERT_FALSE (simulatedBvhScan ().empty ()) << "autopose_simulate failed: " << kSimulate;
  expectOutputAndDisplayCheckedFirst (simulatedBodies (), "bvh");
}

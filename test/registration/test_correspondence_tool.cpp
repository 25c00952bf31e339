// Smoke and format tests of the autopose_correspond tool (run as a child process).
#include <gtest/gtest.h>

#include "shared_data.h"

#include "../common/tool_runner.h"

#include <cstdio>
#include <cstdlib>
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

} // namespace

TEST (CorrespondTool, HelpAndBadInput)
{
  EXPECT_EQ (run ("-h"), 0);
  EXPECT_EQ (run (""), 1);
  EXPECT_EQ (run ("/nonexistent.obj /nonexistent.pcd " + tmp ("x.txt")), 1);
}

TEST (CorrespondTool, WritesLabelledLines)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const std::string out = tmp ("bouncing.txt");
  std::remove (out.c_str ());
  ASSERT_EQ (run (kData + "/ama_bouncing/source.obj " + kData + "/ama_bouncing/whole_target.obj " + out + " -samples 5000"), 0);
  std::ifstream f (out);
  ASSERT_TRUE (f.good ());
  std::string line;
  std::vector<std::string> labels;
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
    ASSERT_TRUE (static_cast<bool> (s >> vertex >> point >> label)) << line;
    EXPECT_FALSE (static_cast<bool> (s >> extra)) << line;
    // Both bodies have 10,002 vertices.
    EXPECT_GE (vertex, 0);
    EXPECT_LT (vertex, 10002);
    EXPECT_GE (point, 0);
    EXPECT_LT (point, 10002);
    labels.push_back (label);
  }
  EXPECT_TRUE (confidence_comment);
  ASSERT_EQ (labels.size (), 60u);
  const std::vector<std::string> five = {"head", "left_hand", "right_hand", "left_foot", "right_foot"};
  for (std::size_t i = 0; i < 5; ++i)
    EXPECT_EQ (labels[i], five[i]);
  for (std::size_t i = 5; i < labels.size (); ++i)
    EXPECT_EQ (labels[i], "ext");
}

TEST (CorrespondTool, KinectRefusedWithMissingList)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "kinect_person/person.pcd");
  const std::string out = tmp ("kinect.txt");
  EXPECT_EQ (run (kData + "/ama_bouncing/source.obj " + kData + "/kinect_person/person.pcd " + out + " -samples 5000"), 1);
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
  EXPECT_NE (missing.find ("left_foot"), std::string::npos);
  EXPECT_NE (missing.find ("right_foot"), std::string::npos);
}

TEST (CorrespondTool, ScreenshotWrittenAndNotBlank)
{
  if (!std::getenv ("DISPLAY"))
    GTEST_FAIL () << "no DISPLAY (the test runner wraps ctest in xvfb-run -a)";
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const std::string png = tmp ("shot.png");
  std::remove (png.c_str ());
  ASSERT_EQ (run (kData + "/ama_bouncing/source.obj " + kData + "/ama_bouncing/whole_target.obj " + tmp ("shot.txt") +
                  " -samples 3000 -screenshot " + png),
             0);
  struct stat st;
  ASSERT_EQ (stat (png.c_str (), &st), 0);
  // A uniform 1600 x 900 PNG deflates to a few kB; two bodies, lines and labels measured ~90 kB.
  EXPECT_GT (st.st_size, 20000);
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

// -extremities and -up are options of the tool (its help lists them); a wrong count or a vertex
// that is not one is refused, and the output is not written.
TEST (CorrespondTool, GivenExtremitiesAndUpAxis)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const std::string bodies = kData + "/ama_bouncing/source.obj " + kData + "/ama_bouncing/whole_target.obj ";
  const std::string derived = tmp ("derived.txt"), given = tmp ("given.txt");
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
TEST (CorrespondTool, OutputAndDisplayCheckedFirst)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const std::string bodies = kData + "/ama_bouncing/source.obj " + kData + "/ama_bouncing/whole_target.obj ";
  EXPECT_EQ (run (bodies + tmp ("no_such_folder/x.txt")), 1);
  const std::string out = tmp ("no_display.txt");
  std::remove (out.c_str ());
  EXPECT_EQ (autopose::test::runTool ("DISPLAY= " + kTool, bodies + out + " -screenshot " + tmp ("no_display.png")), 1);
  EXPECT_FALSE (exists (out));
}

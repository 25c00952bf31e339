// Smoke test of autopose_gps: help, bad input, a real run with an off-screen screenshot.
// argv[1] = the tool binary. Runs under a display (ctest wraps it in xvfb-run -a when DISPLAY is
// unset, see test/features/CMakeLists.txt).
#include <gtest/gtest.h>

#include "shared_data.h"

#include <autopose/common/default_template.h>
#include <autopose/common/mesh_io.h>
#include <autopose/features/gps_signature.h>

#include <pcl/io/pcd_io.h>

#include "../common/tool_runner.h"

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <sys/wait.h>

namespace {

std::string tool;

int
run (const std::string& args)
{
  return autopose::test::runTool (tool, args);
}

std::string
source ()
{
  return std::string (AUTOPOSE_DATA_DIR) + "/ama_bouncing/source.obj";
}

/** The default template written once into the build tree: an input every clone has. */
std::string
defaultTemplateFile ()
{
  static const std::string path = [] {
    const std::string p = std::string (AUTOPOSE_BINARY_DIR) + "/test_gps_tool_template.ply";
    autopose::saveMeshPLY (p, autopose::loadDefaultTemplate ());
    return p;
  }();
  return path;
}

/** autopose_gps on input writes 3000 finite signatures and a screenshot that is not blank. */
void
expectSignaturesAndScreenshot (const std::string& input)
{
  const std::string dir = AUTOPOSE_BINARY_DIR;
  const std::string pcd = dir + "/test_gps_tool.pcd", png = dir + "/test_gps_tool.png";
  std::remove (pcd.c_str ());
  std::remove (png.c_str ());
  ASSERT_EQ (run (input + " " + pcd + " -samples 3000 -screenshot " + png), 0);

  pcl::PointCloud<autopose::GPSSignature3> sig;
  ASSERT_EQ (pcl::io::loadPCDFile (pcd, sig), 0);
  EXPECT_EQ (sig.size (), 3000u);
  EXPECT_TRUE (std::isfinite (sig[0].gps[2]));

  ASSERT_TRUE (std::ifstream (png).good ()) << "no screenshot written";
  vtkNew<vtkPNGReader> reader;
  reader->SetFileName (png.c_str ());
  reader->Update ();
  vtkImageData* image = reader->GetOutput ();
  int dims[3];
  image->GetDimensions (dims);
  ASSERT_GT (dims[0] * dims[1], 0);
  // Not blank: the body and the embedding are drawn in colour on a white / grey background,
  // so the pixels must take many distinct values (a blank frame has one or two).
  const int comps = image->GetNumberOfScalarComponents ();
  const auto* px = static_cast<const unsigned char*> (image->GetScalarPointer ());
  std::vector<bool> seen (1 << 15, false);
  int distinct = 0;
  for (int i = 0; i < dims[0] * dims[1]; ++i) {
    const int key = ((px[i * comps] >> 3) << 10) | ((px[i * comps + 1] >> 3) << 5) | (px[i * comps + 2] >> 3);
    if (!seen[key]) {
      seen[key] = true;
      ++distinct;
    }
  }
  EXPECT_GT (distinct, 20);
  std::remove (pcd.c_str ());
  std::remove (png.c_str ());
}

} // namespace

TEST (GPSTool, HelpAndBadInput)
{
  EXPECT_EQ (run ("-h"), 0);
  EXPECT_EQ (run (""), 1);
  EXPECT_EQ (run ("/no/such/file.obj out.pcd"), 1);
  EXPECT_EQ (run (defaultTemplateFile () + " out.txt"), 1);           // output must be .pcd
  EXPECT_EQ (run (defaultTemplateFile () + " out.pcd -n 17"), 1);     // 1..16
  EXPECT_EQ (run (defaultTemplateFile () + " out.pcd -samples 10"), 1);  // too few points: clear error, exit 1
}

TEST (GPSTool, WritesSignaturesAndANonBlankScreenshot)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj");
  expectSignaturesAndScreenshot (source ());
}

TEST (GPSTool, WritesSignaturesOfTheDefaultTemplate)
{
  expectSignaturesAndScreenshot (defaultTemplateFile ());
}

int
main (int argc, char** argv)
{
  testing::InitGoogleTest (&argc, argv);
  if (!autopose::test::readToolArgument (argc, argv, "path of autopose_gps", tool))
    return 1;
  return autopose::test::suiteExitCode (RUN_ALL_TESTS ());
}

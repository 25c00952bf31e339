// Smoke test of autopose_control_mesh: outputs written and usable, screenshot not blank (under
// xvfb; skipped without a display, as PCL's visualization tests), bad input gives exit 1.
#include <gtest/gtest.h>

#include <autopose/common/default_template.h>
#include <autopose/common/mesh_io.h>
#include <autopose/surface/template_bundle.h>

#include "../common/shared_data.h"  // suiteExitCode
#include "../common/synthetic_meshes.h"
#include "../common/tool_runner.h"

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridReader.h>

#include <cstdlib>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace {

std::string tool_path;

int
run (const std::string& args)
{
  return autopose::test::runTool (tool_path, args);
}

std::string
temp (const std::string& name)
{
  return std::string (AUTOPOSE_BINARY_DIR) + "/test_control_mesh_tool_" + std::to_string (::getpid ()) + "_" + name;
}

} // namespace

TEST (ControlMeshTool, HelpAndBadInput)
{
  EXPECT_EQ (run ("-h"), 0);
  EXPECT_EQ (run (""), 1);
  EXPECT_EQ (run ("/nonexistent/mesh.ply " + temp ("x")), 1);
  EXPECT_EQ (run (temp ("in.ply") + " " + temp ("x") + " -faces 2"), 1);
}

TEST (ControlMeshTool, WritesControlTetsAndBundle)
{
  // A person: the tool refuses shapes without five extremities (NotAPersonIsRefused).
  const std::string in = temp ("default.ply"), prefix = temp ("out");
  autopose::saveMeshPLY (in, autopose::loadDefaultTemplate ());
  ASSERT_EQ (run (in + " " + prefix + " -faces 300"), 0);
  const autopose::TriangleMesh control = autopose::loadMesh (prefix + "_control.ply");
  EXPECT_LE (control.numFaces (), 300);
  EXPECT_GE (control.numFaces (), 298);
  vtkNew<vtkUnstructuredGridReader> reader;
  reader->SetFileName ((prefix + "_tets.vtk").c_str ());
  reader->Update ();
  ASSERT_NE (reader->GetOutput (), nullptr);
  EXPECT_GT (reader->GetOutput ()->GetNumberOfCells (), 0);
  EXPECT_GE (reader->GetOutput ()->GetNumberOfPoints (), control.numVertices ());
  // The bundle is keyed on the template as the tool loaded it (PLY stores float coordinates).
  autopose::TemplateBundle bundle;
  std::string why;
  const autopose::TriangleMesh loaded = autopose::loadMesh (in);
  autopose::TemplateBundleOptions options;
  options.control_faces = 300;
  EXPECT_TRUE (autopose::loadTemplateBundle (prefix + "_bundle.bin", autopose::templateBundleKey (loaded, options),
                                             bundle, &why))
      << why;
  for (const char* suffix : {"_control.ply", "_tets.vtk", "_bundle.bin"})
    std::remove ((prefix + suffix).c_str ());
  std::remove (in.c_str ());
}

// Issue 21: a torus is closed and manifold but not a person: refused before any build, nothing written.
TEST (ControlMeshTool, NotAPersonIsRefused)
{
  const std::string in = temp ("torus.ply"), prefix = temp ("torus");
  autopose::saveMeshPLY (in, autopose::test::torus (64, 24));
  EXPECT_EQ (run (in + " " + prefix), 1);
  EXPECT_FALSE (std::ifstream (prefix + "_control.ply").good ());
  EXPECT_FALSE (std::ifstream (prefix + "_bundle.bin").good ());
  std::remove (in.c_str ());
}

TEST (ControlMeshTool, ScreenshotIsNotBlank)
{
  if (!std::getenv ("DISPLAY"))
    GTEST_FAIL () << "no DISPLAY: run under xvfb-run -a (scripts/run_tests.sh does)";
  const std::string in = temp ("default_shot.ply"), prefix = temp ("shot"), png = temp ("shot.png");
  autopose::saveMeshPLY (in, autopose::loadDefaultTemplate ());
  ASSERT_EQ (run (in + " " + prefix + " -faces 400 -screenshot " + png), 0);
  ASSERT_TRUE (std::ifstream (png).good ());
  vtkNew<vtkPNGReader> reader;
  reader->SetFileName (png.c_str ());
  reader->Update ();
  vtkImageData* image = reader->GetOutput ();
  int dims[3];
  image->GetDimensions (dims);
  ASSERT_GT (dims[0] * dims[1], 0);
  // Background is white: a rendered mesh covers a good part of the view (the body spans its
  // height after resetCamera); blank or black frames fail.
  long non_background = 0, total = 0;
  for (int y = 0; y < dims[1]; ++y)
    for (int x = 0; x < dims[0]; ++x, ++total) {
      const auto* p = static_cast<unsigned char*> (image->GetScalarPointer (x, y, 0));
      if (p[0] < 240 || p[1] < 240 || p[2] < 240)
        ++non_background;
    }
  EXPECT_GT (non_background, total / 20);
  EXPECT_LT (non_background, total);
  for (const char* suffix : {"_control.ply", "_tets.vtk", "_bundle.bin"})
    std::remove ((prefix + suffix).c_str ());
  std::remove (in.c_str ());
  std::remove (png.c_str ());
}

int
main (int argc, char** argv)
{
  testing::InitGoogleTest (&argc, argv);
  if (!autopose::test::readToolArgument (argc, argv, "path of autopose_control_mesh", tool_path))
    return 1;
  return autopose::test::suiteExitCode (RUN_ALL_TESTS ());
}

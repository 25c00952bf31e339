// Every file of the shared data folder loads with the counts its README gives; the template
// checks give the README's verdicts; the default template is what the issue promises.
// The folder comes from AUTOPOSE_DATA_DIR; a missing folder skips these tests (shared_data.h; a
// failure under AUTOPOSE_REQUIRE_DATA=1).

#include "test_helpers.h"

#include <autopose/common/cloud_io.h>
#include <autopose/common/default_template.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/mesh_validation.h>

#include <filesystem>

using autopose::loadCloud;
using autopose::loadMesh;
using autopose::validateMesh;
namespace at = autopose::test;

TEST (SharedData, MeshCountsFromTheReadme)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj", "ama_bouncing/target_pc.obj");
  struct Expected
  {
    const char* file;
    Eigen::Index vertices;
    Eigen::Index faces;  // -1: the README does not say
  };
  // Counts as the README of the data folder gives them.
  const Expected meshes[] = {
      {"ama_bouncing/source.obj", 10002, 20000},
      {"ama_bouncing/whole_target.obj", 10002, 20000},
      {"ama_bouncing/target_mesh.obj", 9546, -1},
      {"ama_jumping_noise/mesh_0000_source.obj", 10002, -1},
      {"ama_jumping_noise/mesh_0011_target_densenoise03.obj", 10002, -1},
      {"ama_jumping_noise/mesh_0018_target_sparsenoise005.obj", 10002, -1},
      {"bodies_apose/01.obj", 4706, -1},
      {"bodies_apose/09.obj", 15154, -1},
      {"bodies_apose/13.obj", 43102, -1},
      {"single_view_capture/source.obj", 7345, -1},
      {"single_view_capture/target.obj", 7776, -1},
  };
  for (const auto& e : meshes) {
    const auto mesh = loadMesh (at::dataFile (e.file));
    EXPECT_EQ (mesh.numVertices (), e.vertices) << e.file;
    if (e.faces >= 0) {
      EXPECT_EQ (mesh.numFaces (), e.faces) << e.file;
    }
    // ... and as a target cloud: every vertex of the file is a point.
    EXPECT_EQ (static_cast<Eigen::Index> (loadCloud (at::dataFile (e.file))->size ()), e.vertices) << e.file;
  }
  // "same connectivity" (README): the ground truth is vertex i <-> vertex i.
  const auto source = loadMesh (at::dataFile ("ama_bouncing/source.obj"));
  const auto whole = loadMesh (at::dataFile ("ama_bouncing/whole_target.obj"));
  EXPECT_EQ (source.faces, whole.faces);
  // The partial point cloud: 9,546 points, no faces.
  EXPECT_EQ (loadCloud (at::dataFile ("ama_bouncing/target_pc.obj"))->size (), 9546u);
  EXPECT_THROW (loadMesh (at::dataFile ("ama_bouncing/target_pc.obj")), autopose::FileError);
}

TEST (SharedData, PiecesAndGenusFromTheReadme)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "single_view_capture/source.obj", "ama_bouncing_partial");
  // README: watertight, genus 0.
  for (const char* f : {"ama_bouncing/source.obj", "ama_bouncing/whole_target.obj", "bodies_apose/01.obj"}) {
    const auto r = validateMesh (loadMesh (at::dataFile (f)));
    EXPECT_TRUE (r.isValidTemplate ()) << f << ": " << (r.problems.empty () ? "" : r.problems[0]);
    EXPECT_EQ (r.genus, 0) << f;
  }
  // README: 12 and 5 pieces, open surfaces.
  const auto sv_source = validateMesh (loadMesh (at::dataFile ("single_view_capture/source.obj")));
  EXPECT_EQ (sv_source.vertex_components, 12);
  EXPECT_GT (sv_source.boundary_edges, 0);
  const auto sv_target = validateMesh (loadMesh (at::dataFile ("single_view_capture/target.obj")));
  EXPECT_EQ (sv_target.vertex_components, 5);
  EXPECT_GT (sv_target.boundary_edges, 0);
  // README: 9.4-9.9 k vertices each, up to 24 pieces, with holes.
  int most_pieces = 0;
  for (const auto& entry : std::filesystem::directory_iterator (at::dataFile ("ama_bouncing_partial"))) {
    const std::string f = entry.path ().string ();
    const auto mesh = loadMesh (f);
    EXPECT_GE (mesh.numVertices (), 9400) << f;
    EXPECT_LE (mesh.numVertices (), 9999) << f;
    EXPECT_EQ (static_cast<Eigen::Index> (loadCloud (f)->size ()), mesh.numVertices ()) << f;
    const auto r = validateMesh (mesh);
    EXPECT_FALSE (r.isValidTemplate ()) << f;
    most_pieces = std::max (most_pieces, r.vertex_components);
  }
  EXPECT_EQ (most_pieces, 24);
}

TEST (SharedData, FourPieceBodyIsRejectedAsTemplateButIsACloud)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("bodies_apose/20.obj");
  const std::string path = at::dataFile ("bodies_apose/20.obj");
  auto mesh = loadMesh (path);
  try {
    autopose::requireTemplateMesh (mesh, path);
    FAIL () << "bodies_apose/20.obj (four pieces) was accepted as a template";
  }
  catch (const autopose::InputError& e) {
    const std::string what = e.what ();
    EXPECT_NE (what.find ("20.obj"), std::string::npos) << what;
    EXPECT_NE (what.find ("4 connected components"), std::string::npos) << what;
  }
  const auto cloud = loadCloud (path);
  EXPECT_EQ (static_cast<Eigen::Index> (cloud->size ()), mesh.numVertices ());
}

TEST (SharedData, GenusOneBodyIsAcceptedWithAWarning)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("bodies_apose/09.obj");
  const std::string path = at::dataFile ("bodies_apose/09.obj");
  auto mesh = loadMesh (path);
  testing::internal::CaptureStderr ();
  autopose::MeshValidationReport r;
  EXPECT_NO_THROW (r = autopose::requireTemplateMesh (mesh, path));
  const std::string warning = testing::internal::GetCapturedStderr ();
  EXPECT_EQ (r.genus, 1);  // README: watertight, genus 1
  EXPECT_NE (warning.find ("genus 1"), std::string::npos) << "warning was: " << warning;
}

TEST (SharedData, KinectFrameDropsItsNaNs)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("kinect_person/person.pcd");
  const auto cloud = loadCloud (at::dataFile ("kinect_person/person.pcd"));
  EXPECT_EQ (cloud->size (), 242749u);  // README: 242,749 valid points of 640 x 480
  EXPECT_TRUE (cloud->is_dense);
}

TEST (SharedData, OddScaleBodyLoadsAsIs)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("bodies_apose/13.obj");
  // README: 0.17 units tall; the library works in the input's units and does not rescale.
  const auto mesh = loadMesh (at::dataFile ("bodies_apose/13.obj"));
  const double height = autopose::boundingBoxExtent (mesh.vertices).maxCoeff ();
  EXPECT_GT (height, 0.16);
  EXPECT_LT (height, 0.18);
}

TEST (DefaultTemplate, WeldedWatertightGenusZero)
{
  const auto mesh = autopose::loadDefaultTemplate ();
  EXPECT_EQ (mesh.numVertices (), 13380);  // README / issue: 13,380 welded vertices
  EXPECT_EQ (mesh.numFaces (), 2 * 13378);  // 13,378 quads, triangulated
  const auto r = validateMesh (mesh);
  EXPECT_TRUE (r.isValidTemplate ());
  EXPECT_EQ (r.boundary_edges, 0);
  EXPECT_EQ (r.genus, 0);
  EXPECT_GT (autopose::signedVolume (mesh), 0.0);  // outward
  // Y up, 1.66 m tall (README): the tallest extent is Y, within a centimetre.
  const Eigen::Vector3d extent = autopose::boundingBoxExtent (mesh.vertices);
  EXPECT_NEAR (extent.y (), 1.66, 0.01);
  EXPECT_EQ (extent.maxCoeff (), extent.y ());
}

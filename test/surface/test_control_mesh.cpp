#include <gtest/gtest.h>

#include <autopose/common/default_template.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/mesh_validation.h>
#include <autopose/surface/control_mesh.h>
#include <autopose/surface/mesh_refinement.h>
#include <autopose/surface/vtk_simplification.h>

#include "surface_test_data.h"
#include "generated_humans.h"
#include "../common/synthetic_meshes.h"

#include <cmath>

using autopose::ControlMeshOptions;
using autopose::ControlMeshReport;
using autopose::TriangleMesh;

namespace {

// Mean edge length of a mesh.
double
meanEdge (const TriangleMesh& m)
{
  double sum = 0.0;
  for (Eigen::Index f = 0; f < m.numFaces (); ++f)
    for (int k = 0; k < 3; ++k)
      sum += (m.vertices.row (m.faces (f, k)) - m.vertices.row (m.faces (f, (k + 1) % 3))).norm ();
  return sum / (3.0 * m.numFaces ());
}

// Every guarantee of a control mesh (issue 6): closed, manifold, one piece, genus kept, no
// self-intersection, about the target size, and close to the template.
void
expectGoodControlMesh (const TriangleMesh& templ, int target, bool expect_near_target = true)
{
  ControlMeshOptions options;
  options.target_faces = target;
  ControlMeshReport report;
  const TriangleMesh control = autopose::buildControlMesh (templ, options, &report);
  const autopose::MeshValidationReport v = autopose::validateMesh (control);
  EXPECT_TRUE (v.isValidTemplate ()) << (v.problems.empty () ? "" : v.problems[0]);
  EXPECT_EQ (v.components, 1);
  EXPECT_EQ (v.genus, autopose::validateMesh (templ).genus);
  EXPECT_EQ (autopose::countSelfIntersections (control), 0);
  EXPECT_GT (autopose::signedVolume (control), 0.0);  // orientation kept (outward)
  EXPECT_LE (control.numFaces (), std::max<Eigen::Index> (target, templ.numFaces ()));
  if (expect_near_target) {  // the decimator stops at the target; each collapse removes 2
    EXPECT_GE (control.numFaces (), target - 2);
  }
  autopose::measureControlMesh (templ, control, report);
  // Closeness: a triangle of edge e spans its surface patch with a chord error of about
  // e^2 / (8 r); no template vertex may be farther than half a control edge from the control
  // surface, or whole features of one triangle's size would be lost (fingers, nose).
  const double e = meanEdge (control);
  EXPECT_LT (report.max_template_to_control, 0.5 * e) << "mean control edge " << e;
  EXPECT_LT (report.max_control_to_template, 0.5 * e) << "mean control edge " << e;
  EXPECT_GE (report.fraction_outside, 0.0);
  EXPECT_LE (report.fraction_outside, 1.0);
}

} // namespace

TEST (ControlMesh, IcosphereStaysASphere)
{
  const TriangleMesh s = autopose::test::icosphere (5);  // 20,480 triangles
  expectGoodControlMesh (s, 1000);
  // Sphere of radius 1: every control vertex stays on it within the chord error of its triangles
  // (edge about 0.11: e^2 / 8 = 0.0015; QEM moves vertices inwards by about that).
  ControlMeshReport r;
  const TriangleMesh c = autopose::buildControlMesh (s, ControlMeshOptions (), &r);
  const Eigen::VectorXd radius = c.vertices.rowwise ().norm ();
  EXPECT_LT ((radius.array () - 1.0).abs ().maxCoeff (), 0.01);
}

TEST (ControlMesh, TorusKeepsGenusOne)
{
  expectGoodControlMesh (autopose::test::torus (128, 48), 1000);
}

TEST (ControlMesh, SmallTemplateIsKeptAsIs)
{
  const TriangleMesh s = autopose::test::icosphere (2);  // 320 < 1000 triangles
  const TriangleMesh c = autopose::buildControlMesh (s, ControlMeshOptions ());
  EXPECT_TRUE (c.faces == s.faces);
}

TEST (ControlMesh, OpenTemplateIsRefusedClearly)
{
  TriangleMesh s = autopose::test::icosphere (3);
  s.faces.conservativeResize (s.numFaces () - 1, 3);
  try {
    autopose::buildControlMesh (s, ControlMeshOptions ());
    FAIL () << "an open template must be refused";
  }
  catch (const autopose::InputError& e) {
    EXPECT_NE (std::string (e.what ()).find ("boundary edges"), std::string::npos) << e.what ();
  }
}

TEST (ControlMesh, BadTargetIsRefused)
{
  ControlMeshOptions options;
  options.target_faces = 2;
  EXPECT_THROW (autopose::decimateQuadric (autopose::test::icosphere (3), options), autopose::InputError);
}

TEST (ControlMesh, DefaultTemplate)
{
  expectGoodControlMesh (autopose::loadDefaultTemplate (), 1000);
}

// A second person without ../shared: HUMAN.blend (Z up, ~10.7 units tall, 8,560 triangles).
TEST (ControlMesh, HumanBlend)
{
  expectGoodControlMesh (autopose::test::loadHumanBlend (), 1000);
}

TEST (ControlMesh, AmaBouncingSource)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj");
  expectGoodControlMesh (autopose::loadMesh (autopose::test::dataFile ("ama_bouncing/source.obj")), 1000);
}

TEST (ControlMesh, GenusOneBodyKeepsGenusOneOrIsRefused)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("bodies_apose/09.obj");
  const TriangleMesh body = autopose::loadMesh (autopose::test::dataFile ("bodies_apose/09.obj"));
  const autopose::MeshValidationReport v = autopose::validateMesh (body);
  ASSERT_EQ (v.genus, 1) << "the data README says 09.obj is of genus 1";
  try {
    ControlMeshReport report;
    const TriangleMesh control = autopose::buildControlMesh (body, ControlMeshOptions (), &report);
    EXPECT_EQ (autopose::validateMesh (control).genus, 1);
    EXPECT_EQ (report.control_genus, 1);
    EXPECT_EQ (autopose::countSelfIntersections (control), 0);
  }
  catch (const autopose::InputError& e) {
    // Refusal is allowed, with a reason.
    EXPECT_NE (std::string (e.what ()).find ("control mesh"), std::string::npos) << e.what ();
  }
}

TEST (ControlMesh, WindingNumberAndDistance)
{
  const TriangleMesh s = autopose::test::icosphere (3);
  EXPECT_NEAR (autopose::windingNumber (s, Eigen::Vector3d::Zero ()), 1.0, 1e-9);
  EXPECT_NEAR (autopose::windingNumber (s, Eigen::Vector3d (2, 0, 0)), 0.0, 1e-9);
  const Eigen::Vector3d a (0, 0, 0), b (1, 0, 0), c (0, 1, 0);
  EXPECT_NEAR (autopose::pointTriangleDistance (Eigen::Vector3d (0.2, 0.2, 0.5), a, b, c), 0.5, 1e-12);
  EXPECT_NEAR (autopose::pointTriangleDistance (Eigen::Vector3d (2, 0, 0), a, b, c), 1.0, 1e-12);
}

TEST (ControlMesh, SelfIntersectionCount)
{
  const TriangleMesh a = autopose::test::icosphere (2);
  TriangleMesh shifted = a;
  shifted.vertices.rowwise () += Eigen::RowVector3d (0.5, 0.1, 0.05);
  const TriangleMesh s = autopose::test::merge (a, shifted);
  EXPECT_GT (autopose::countSelfIntersections (s), 0);
  EXPECT_EQ (autopose::countSelfIntersections (a), 0);
}

// Issue 21: a template whose head is 4x denser than the rest (a scan-derived mesh). The VTK pass
// brings it to presimplify_factor x the target, the checked collapse makes the rest, and the
// control mesh meets every guarantee of the default template's.
TEST (ControlMesh, UnevenTemplateHeadFourTimesDenser)
{
  const TriangleMesh base = autopose::loadDefaultTemplate ();
  const double top = base.vertices.col (1).maxCoeff ();
  const double height = top - base.vertices.col (1).minCoeff ();
  const TriangleMesh uneven =
      autopose::refineRegion (base, [&] (const Eigen::Vector3d& c) { return c.y () > top - 0.15 * height; }).mesh;
  ASSERT_GT (uneven.numFaces (), base.numFaces () + 20000);  // the head's triangles split 1-to-4
  expectGoodControlMesh (uneven, 1000);
  ControlMeshOptions options;
  ControlMeshReport report;
  autopose::buildControlMesh (uneven, options, &report);
  EXPECT_GT (report.presimplified_faces, 0);  // the VTK pass was kept
  EXPECT_LE (report.presimplified_faces, static_cast<Eigen::Index> (options.presimplify_factor * 1000) + 2);
}

// Without the VTK pass (presimplify_factor 0) the same checked collapse runs on the whole mesh.
TEST (ControlMesh, NoVtkPassIsOurCollapseAlone)
{
  ControlMeshOptions options;
  options.target_faces = 200;
  options.presimplify_factor = 0.0;
  ControlMeshReport report;
  const TriangleMesh control = autopose::buildControlMesh (autopose::test::icosphere (4), options, &report);
  EXPECT_EQ (report.presimplified_faces, 0);
  EXPECT_EQ (report.attempts, 1);
  EXPECT_LE (control.numFaces (), 200);
  EXPECT_EQ (autopose::validateMesh (control).genus, 0);
}

// VTK's quadric decimation reaches its target on a sphere and stays on it.
TEST (ControlMesh, VtkDecimationReachesItsTarget)
{
  const TriangleMesh sphere = autopose::test::icosphere (5);  // 20480 triangles, radius 1
  const TriangleMesh coarse = autopose::decimateWithVtk (sphere, 2000);
  EXPECT_LE (coarse.numFaces (), 2000);
  EXPECT_GE (coarse.numFaces (), 1900);
  // A 2000-triangle sphere's chord error is about e^2 / 8 with e ~ 0.1: far below 0.02.
  EXPECT_LT ((coarse.vertices.rowwise ().norm ().array () - 1.0).abs ().maxCoeff (), 0.02);
  EXPECT_THROW (autopose::decimateWithVtk (sphere, 4), autopose::InputError);
}

// Tests of checkTemplateShape / resolveTemplateUp: a template must show the five extremities of a
// person to the posing's own detection, and -up auto must find the up axis of Y-up and Z-up bodies.
#include <gtest/gtest.h>

#include <autopose/common/default_template.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/mesh_validation.h>
#include <autopose/registration/template_check.h>

#include "../common/test_helpers.h"

#include <fstream>

using autopose::TriangleMesh;
namespace reg = autopose::registration;

namespace {

void
expectNotAPerson (const TriangleMesh& mesh, const char* what)
{
  const reg::TemplateShapeCheck c = reg::checkTemplateShape (mesh);
  EXPECT_FALSE (c.looks_human) << what << ": " << c.extremities << " extremities";
  EXPECT_NE (c.extremities, 5) << what;
  EXPECT_EQ (c.message.rfind ("this mesh does not look like a person: " + std::to_string (c.extremities) +
                                  " extremities found", 0),
             0u)
      << c.message;
  EXPECT_THROW (reg::resolveTemplateUp ("auto", c), autopose::InputError) << what;
  EXPECT_NO_THROW (reg::resolveTemplateUp ("y", c)) << what;  // given, no detection needed
}

TEST (TemplateCheck, CubeTetrahedronTorusAreNotPeople)
{
  expectNotAPerson (autopose::test::cube (), "cube");
  expectNotAPerson (autopose::test::tetrahedron (), "tetrahedron");
  expectNotAPerson (autopose::test::torus (64, 24), "torus");
}

TEST (TemplateCheck, DefaultTemplateYUpAndTurnedZUp)
{
  TriangleMesh mesh = autopose::loadDefaultTemplate ();
  const reg::TemplateShapeCheck y = reg::checkTemplateShape (mesh);
  ASSERT_TRUE (y.looks_human) << y.message;
  EXPECT_EQ (y.extremities, 5);
  EXPECT_TRUE (reg::resolveTemplateUp ("auto", y).isApprox (Eigen::Vector3d::UnitY ()));
  EXPECT_GT (y.up_alignment, 0.9);
  // Turned by +90 degrees about x: y goes to z (a Z-up template).
  const Eigen::MatrixX3d v = mesh.vertices;
  mesh.vertices.col (1) = -v.col (2);
  mesh.vertices.col (2) = v.col (1);
  const reg::TemplateShapeCheck z = reg::checkTemplateShape (mesh);
  ASSERT_TRUE (z.looks_human) << z.message;
  EXPECT_TRUE (reg::resolveTemplateUp ("auto", z).isApprox (Eigen::Vector3d::UnitZ ()));
  EXPECT_TRUE (reg::resolveTemplateUp ("x", z).isApprox (Eigen::Vector3d::UnitX ()));
  EXPECT_THROW (reg::resolveTemplateUp ("up", z), autopose::InputError);
}

TEST (TemplateCheck, HumanBlendIsZUp)
{
  const std::string path = "/usr/share/assimp/models/BLEND/HUMAN.blend";  // assimp-testmodels, as the default
  ASSERT_TRUE (std::ifstream (path).good ()) << path << " missing: install assimp-testmodels";
  TriangleMesh mesh = autopose::loadMesh (path);
  autopose::requireTemplateMesh (mesh, path);
  const reg::TemplateShapeCheck c = reg::checkTemplateShape (mesh);
  ASSERT_TRUE (c.looks_human) << c.message;
  EXPECT_TRUE (reg::resolveTemplateUp ("auto", c).isApprox (Eigen::Vector3d::UnitZ ()));
}

} // namespace

// Tests of checkTemplateShape / resolveTemplateUp: a template must show the five extremities of a
// person to the posing's own detection, and -up auto must find the up axis of Y-up and Z-up bodies.
#include <gtest/gtest.h>

#include <autopose/common/default_template.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/mesh_validation.h>
#include <autopose/registration/extrema_correspondence_estimation.h>
#include <autopose/registration/template_check.h>
#include <autopose/surface/mesh_sampling.h>

#include <Eigen/Geometry>
#include <pcl/point_types.h>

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
  // It stands upright along z (its bounding box: 4.7 x 1.6 x 10.7): the head-to-feet direction
  // lies within 18 degrees of z. (Its hands hang at mid-height: a hand, not the head, has the least
  // summed geodesic distance to the other extremities.)
  EXPECT_GT (c.up_alignment, 0.95) << reg::axisName (c.up);
}

// HUMAN.blend's legs end at the ankles: no toes give forward, so its left and right are a guess.
// The template is labelled all the same (head highest along z) with its side evidence dropped, and
// a scan of it is side-undecided: every left/right variant is offered to the posing's fit.
TEST (TemplateCheck, HumanBlendWithoutToesLeavesTheSidesToTheFit)
{
  const std::string path = "/usr/share/assimp/models/BLEND/HUMAN.blend";
  ASSERT_TRUE (std::ifstream (path).good ()) << path << " missing: install assimp-testmodels";
  TriangleMesh mesh = autopose::loadMesh (path);
  autopose::requireTemplateMesh (mesh, path);
  const autopose::MeshSamples samples = autopose::sampleMeshUniform (mesh, 20000, 42);
  // The scan: other samples of the same surface, turned about z and moved.
  const autopose::MeshSamples other = autopose::sampleMeshUniform (mesh, 20000, 7);
  const Eigen::Matrix3d turn = Eigen::AngleAxisd (2.0, Eigen::Vector3d::UnitZ ()).toRotationMatrix ();
  const Eigen::MatrixX3d scan = ((other.points * turn.transpose ()).rowwise () + Eigen::RowVector3d (3.0, -1.0, 0.5)).eval ();
  auto cloud = [] (const Eigen::MatrixX3d& points) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr c (new pcl::PointCloud<pcl::PointXYZ>);
    for (Eigen::Index i = 0; i < points.rows (); ++i)
      c->push_back (pcl::PointXYZ (static_cast<float> (points (i, 0)), static_cast<float> (points (i, 1)),
                                   static_cast<float> (points (i, 2))));
    return c;
  };
  reg::ExtremaCorrespondenceEstimation<pcl::PointXYZ, pcl::PointXYZ> est;
  reg::ExtremaParameters parameters;
  parameters.template_up = Eigen::Vector3d::UnitZ ();
  est.setParameters (parameters);
  est.setSourceLocations (samples.locations);
  est.setInputSource (cloud (samples.points));
  est.setInputTarget (cloud (scan));
  pcl::Correspondences pairs;
  est.determineCorrespondences (pairs);
  const reg::LabelledExtremities& t = est.getSourceExtremities ();
  ASSERT_TRUE (t.accepted) << est.getMessage ();
  const int head = t.index[static_cast<std::size_t> (reg::Extremity::kHead)];
  ASSERT_GE (head, 0);
  EXPECT_GT (samples.points (head, 2), mesh.vertices.col (2).maxCoeff () - 0.05 * 10.7);  // the crown
  const reg::LabelledExtremities& s = est.getTargetExtremities ();
  EXPECT_TRUE (s.side_undecided) << est.getMessage ();
  EXPECT_FALSE (s.accepted);
  EXPECT_EQ (est.getSideHypotheses ().size (), 4u);
}

} // namespace

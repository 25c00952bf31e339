// NonRigidGradientFlowRegistration with ground-truth correspondences on the default template posed
// by the simulator (vertex i of the posed mesh is where template vertex i lands): the public
// counterpart of test_gradient_flow's real-data tests (ama_bouncing), so that a clone without
// ../shared still checks the posing itself, apart from the correspondence stage.
#include <autopose/common/triangle_mesh.h>
#include <autopose/registration/mesh_distance.h>
#include <autopose/registration/non_rigid_gradient_flow_registration.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/surface/template_bundle.h>

#include <gtest/gtest.h>

#include "ground_truth_posing.h"

#include <pcl/point_types.h>

#include <cmath>
#include <random>

using namespace autopose;
using Registration = registration::NonRigidGradientFlowRegistration<pcl::PointXYZ, pcl::PointXYZ>;

namespace {

using test::groundTruthCorrespondences;

struct Fixture
{
  std::shared_ptr<const TemplateBundle> bundle;
  TriangleMesh target;  // the template in the walking preset: vertex i is where template vertex i lands
};

const Fixture&
fixture ()
{
  static Fixture f = [] {
    Fixture x;
    const PoseableTemplate poseable = PoseableTemplate::fromDefaultTemplate ();
    x.target = poseable.posed (poseable.presetPose ("walking"));
    x.bundle = std::make_shared<const TemplateBundle> (loadOrBuildTemplateBundle (
        poseable.restMesh (), std::string (AUTOPOSE_BINARY_DIR) + "/test_gradient_flow_simulated_bundle.bin"));
    return x;
  }();
  return f;
}

} // namespace

TEST (NonRigidGradientFlowSimulated, PosesTheWalkingTemplateWithGroundTruthCorrespondences)
{
  const Fixture& f = fixture ();
  ASSERT_EQ (f.target.numVertices (), f.bundle->template_mesh.numVertices ());
  Registration reg;
  pcl::PolygonMesh out;
  test::alignWithGroundTruthPairs (reg, f.bundle, f.target.vertices, out);
  ASSERT_TRUE (reg.hasConverged ()) << reg.getErrorMessage ();
  const TriangleMesh& posed = reg.getPosedTemplate ();
  ASSERT_EQ (posed.numVertices (), f.target.numVertices ());
  // On the target, and the pose change the similarity pre-alignment leaves mostly removed (as on
  // ama_bouncing in test_gradient_flow).
  test::expectPosedOntoTheTarget (f.bundle->template_mesh.vertices, posed, reg.getFinalTransformation ().cast<double> (),
                                  f.target.vertices);
  // No scale check: the least-squares similarity between two poses of one body is not its size
  // (bent limbs shrink it); the vertex errors above are the measure.
  EXPECT_EQ (reg.getNumberOfInvertedTetrahedra (), 0);
  // Energy decreases over each stage (the springs of stage 2 are re-queried, so compare its ends).
  test::expectEnergyDecreasesOverEachStage (reg.getResult ());
}

TEST (NonRigidGradientFlowSimulated, IdenticalInputGivesIdenticalOutput)
{
  const Fixture& f = fixture ();
  test::expectIdenticalOutputForIdenticalInput (f.bundle, f.target.vertices);
}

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
using test::vertexRms;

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
  reg.setTemplateBundle (f.bundle);
  reg.setInputTarget (autopose::pointsToCloud (f.target.vertices));
  reg.setCorrespondences (groundTruthCorrespondences (f.target.numVertices ()));
  pcl::PolygonMesh out;
  reg.align (out);
  ASSERT_TRUE (reg.hasConverged ()) << reg.getErrorMessage ();
  const TriangleMesh& posed = reg.getPosedTemplate ();
  ASSERT_EQ (posed.numVertices (), f.target.numVertices ());
  // Scan -> mesh: the paper reports < 10 mm mean "in most cases"; a whole, clean target with exact
  // correspondences is the easiest case.
  const auto scan_to_mesh = registration::summarizeDistances (
      registration::pointToMeshDistances (posed, f.target.vertices), 0.01);
  EXPECT_LT (scan_to_mesh.mean, 0.010);
  // The similarity pre-alignment alone leaves the pose change; posing must remove at least three
  // quarters of it (as on ama_bouncing in test_gradient_flow).
  const double rigid_rms =
      test::preAlignedRms (f.bundle->template_mesh.vertices, reg.getFinalTransformation ().cast<double> (), f.target.vertices);
  const double posed_rms = vertexRms (posed.vertices, f.target.vertices);
  EXPECT_LT (posed_rms, 0.25 * rigid_rms) << "rigid " << rigid_rms << " posed " << posed_rms;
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

// Regression test of the posing on the largest pose change of the simulator's presets
// (arms_raised: both hands move ~1.5 m from the rest pose), with the whole pipeline (extrema
// correspondences, rigid pre-alignment, gradient flow). doc/posing.md "Large pose changes":
// the residual rejection used to drop the two hand pairs (right, but the farthest from home
// after the rough initial alignment) and the creeping stop ended the initial alignment while
// the arms were still rising, which left the hands ~400 mm off.
#include <autopose/common/default_template.h>
#include <autopose/registration/extrema_correspondence_estimation.h>
#include <autopose/registration/non_rigid_gradient_flow_registration.h>
#include <autopose/simulation/depth_camera.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/scan_simulation.h>
#include <autopose/simulation/skeleton.h>
#include <autopose/surface/mesh_sampling.h>
#include <autopose/surface/template_bundle.h>

#include <gtest/gtest.h>

#include <pcl/point_types.h>

#include <cmath>
#include <cstdio>

using namespace autopose;

TEST (NonRigidGradientFlowRegistration, RaisesBothArmsOfTheDefaultTemplate)
{
  const PoseableTemplate poseable = PoseableTemplate::fromDefaultTemplate ();
  const TriangleMesh person = poseable.posed (poseable.presetPose ("arms_raised"));
  ScanOptions opt;  // the benchmark's case: complete, clean, 20,000 points, seeded rigid motion
  opt.seed = 103;
  opt.motion = randomRigidMotion (103);
  const SimulatedScan sim = simulateScan (person, cameraPreset ("complete", person), opt);
  const pcl::PointCloud<pcl::PointXYZ>::Ptr scan = scanToCloud (sim);
  const Eigen::MatrixX3d truth =
      ((sim.motion.linear () * person.vertices.transpose ()).colwise () + sim.motion.translation ()).transpose ();

  const TriangleMesh tpl = loadDefaultTemplate ();
  const auto bundle = std::make_shared<const TemplateBundle> (
      loadOrBuildTemplateBundle (tpl, std::string (AUTOPOSE_BINARY_DIR) + "/test_pose_large_motion_bundle.bin"));
  const MeshSamples samples = sampleMeshUniform (tpl, 20000, 42);
  pcl::PointCloud<pcl::PointXYZ>::Ptr source (new pcl::PointCloud<pcl::PointXYZ>);
  for (Eigen::Index i = 0; i < samples.points.rows (); ++i)
    source->push_back (pcl::PointXYZ (samples.points (i, 0), samples.points (i, 1), samples.points (i, 2)));
  registration::ExtremaCorrespondenceEstimation<pcl::PointXYZ, pcl::PointXYZ> est;
  est.setSourceLocations (samples.locations);
  est.setInputSource (source);
  est.setInputTarget (scan);
  pcl::CorrespondencesPtr corr (new pcl::Correspondences);
  est.determineCorrespondences (*corr);
  ASSERT_GE (corr->size (), 5u) << est.getMessage ();

  registration::NonRigidGradientFlowRegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
  registration::GradientFlowParameters p = reg.getParameters ();
  p.estimate_scale = false;  // the template's own body (doc/posing.md "Scale of the pre-alignment")
  reg.setParameters (p);
  reg.setTemplateBundle (bundle);
  reg.setInputSource (source);
  reg.setInputTarget (scan);
  reg.setCorrespondences (corr);
  pcl::PolygonMesh out;
  reg.align (out);
  ASSERT_TRUE (reg.hasConverged ()) << reg.getErrorMessage ();
  const Eigen::MatrixX3d& posed = reg.getPosedTemplate ().vertices;
  const double height = tpl.vertices.col (1).maxCoeff () - tpl.vertices.col (1).minCoeff ();

  // The labelled extremities carry distance 0 and must survive the residual rejection.
  int kept_extremities = 0;
  for (const auto& c : reg.getCorrespondences ())
    kept_extremities += c.distance == 0.0f;
  EXPECT_EQ (kept_extremities, 5);

  // Each hand tip (the simulator's named vertex) within 10 % of the height (17 cm) of its truth:
  // the correspondence stage puts the hand pairs within 5 % of the height (its own test), and a
  // hand left behind is a forearm (25+ cm) away; it was ~400 mm.
  const TemplateExtremities named = findExtremities (tpl, defaultTemplateSkeleton ());
  for (int v : {named.left_hand, named.right_hand})
    std::printf ("hand vertex %d: %.1f mm from its truth\n", v, 1000.0 * (posed.row (v) - truth.row (v)).norm ());
  for (int v : {named.left_hand, named.right_hand})
    EXPECT_LT ((posed.row (v) - truth.row (v)).norm (), 0.1 * height) << "hand vertex " << v;

  // Vertex error: the rigid pre-alignment alone leaves the whole pose change; posing must remove
  // at least three quarters of it (as on ama_bouncing in test_gradient_flow).
  const Eigen::Matrix4d T = reg.getFinalTransformation ().cast<double> ();
  const Eigen::MatrixX3d rigid = (tpl.vertices * T.block<3, 3> (0, 0).transpose ()).rowwise () + T.block<3, 1> (0, 3).transpose ();
  const double rigid_rms = std::sqrt ((rigid - truth).rowwise ().squaredNorm ().mean ());
  const double posed_rms = std::sqrt ((posed - truth).rowwise ().squaredNorm ().mean ());
  std::printf ("vertex RMS: rigid pre-alignment %.1f mm, posed %.1f mm\n", 1000.0 * rigid_rms, 1000.0 * posed_rms);
  EXPECT_LT (posed_rms, 0.25 * rigid_rms) << "rigid " << rigid_rms << " posed " << posed_rms;
}

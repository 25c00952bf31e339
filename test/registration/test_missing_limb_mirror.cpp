// One arm missing, the mirror hypothesis (doc/posing.md "Two missing limbs"): a four-labelled
// crossed-arms scan is also posed without the label of the missing hand's mirror (the other hand),
// as three labelled with both arms searched, and the better fit is kept.
#include <autopose/common/default_template.h>
#include <autopose/registration/extrema_correspondence_estimation.h>
#include <autopose/registration/missing_limb.h>
#include <autopose/registration/non_rigid_gradient_flow_registration.h>
#include <autopose/simulation/depth_camera.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/scan_simulation.h>
#include <autopose/simulation/skeleton.h>
#include <autopose/surface/mesh_sampling.h>
#include <autopose/surface/template_bundle.h>

#include <gtest/gtest.h>

#include <pcl/point_types.h>

#include <cstdio>
#include <memory>
#include <string>

using namespace autopose;

TEST (MissingLimb, MirrorOfTheMissingHandIsTheOtherHand)
{
  // The geodesic distances from the left hand to the head and the feet are the right hand's, from
  // the head or a foot they are not: the mirror of a missing right hand must be the left hand.
  const TriangleMesh tpl = loadDefaultTemplate ();
  const TemplateExtremities named = findExtremities (tpl, defaultTemplateSkeleton ());
  Eigen::MatrixX3d tips (4, 3);
  tips << tpl.vertices.row (named.head_top), tpl.vertices.row (named.left_hand), tpl.vertices.row (named.left_foot),
      tpl.vertices.row (named.right_foot);
  EXPECT_EQ (registration::mirrorTip (tpl, tips, tpl.vertices.row (named.right_hand)), 1);
  // A missing left foot: the right foot.
  tips.row (1) = tpl.vertices.row (named.right_hand);
  tips.row (2) = tpl.vertices.row (named.left_hand);
  EXPECT_EQ (registration::mirrorTip (tpl, tips, tpl.vertices.row (named.left_foot)), 3);
}

TEST (NonRigidGradientFlowRegistration, PosesCrossedArmsWithoutTheMirrorLabel)
{
  // Held-out crossed arms at sigma 7 mm (seed 144, not a benchmark case): the right hand is missing
  // from the labelling, and with the four labels the right arm ended on the wrong place (69.0 mm
  // vertex mean; the missing-limb search's placement was rejected by its fit gate). Without the
  // left hand's label both arms are searched, the fit is better, and the pose is 11.6 mm.
  const PoseableTemplate poseable = PoseableTemplate::fromDefaultTemplate ();
  const TriangleMesh person = poseable.posed (poseable.presetPose ("arms_crossed"));
  ScanOptions opt;
  opt.seed = 144;
  opt.motion = randomRigidMotion (144);
  opt.noise.sigma = 0.007;
  const SimulatedScan sim = simulateScan (person, cameraPreset ("complete", person), opt);
  const pcl::PointCloud<pcl::PointXYZ>::Ptr scan = scanToCloud (sim);
  const Eigen::MatrixX3d truth =
      ((sim.motion.linear () * person.vertices.transpose ()).colwise () + sim.motion.translation ()).transpose ();
  const TriangleMesh tpl = loadDefaultTemplate ();
  const auto bundle = std::make_shared<const TemplateBundle> (
      loadOrBuildTemplateBundle (tpl, std::string (AUTOPOSE_BINARY_DIR) + "/test_missing_limb_mirror_bundle.bin"));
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
  int labelled = 0;
  for (const auto& c : *corr)
    labelled += c.distance == 0.0f;
  ASSERT_EQ (labelled, 4) << est.getMessage ();  // the right hand missing (the case's premise)

  registration::NonRigidGradientFlowRegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
  registration::GradientFlowParameters p = reg.getParameters ();
  p.pre_alignment.estimate_scale = false;  // the template's own body, as the benchmark's simulated sets
  reg.setParameters (p);
  reg.setTemplateBundle (bundle);
  reg.setInputSource (source);
  reg.setInputTarget (scan);
  reg.setCorrespondences (corr);
  pcl::PolygonMesh out;
  reg.align (out);
  ASSERT_TRUE (reg.hasConverged ()) << reg.getErrorMessage ();
  ASSERT_EQ (reg.getHypothesisFits ().size (), 1u);
  EXPECT_TRUE (reg.getHypothesisFits ().front ().mirror_label_dropped);
  const Eigen::MatrixX3d& posed = reg.getPosedTemplate ().vertices;
  const double height = tpl.vertices.col (1).maxCoeff () - tpl.vertices.col (1).minCoeff ();
  const TemplateExtremities named = findExtremities (tpl, defaultTemplateSkeleton ());
  for (int v : {named.left_hand, named.right_hand})
  {
    const double e = (posed.row (v) - truth.row (v)).norm ();
    std::printf ("hand vertex %d: %.1f mm from its truth\n", v, 1000.0 * e);
    EXPECT_LT (e, 0.1 * height) << "hand vertex " << v;  // the bound of the missing-hand tests
  }
  const double vertex_mean = (posed - truth).rowwise ().norm ().mean ();
  std::printf ("vertex mean %.1f mm\n", 1000.0 * vertex_mean);
  EXPECT_LT (vertex_mean, 0.030);  // the failure line
}

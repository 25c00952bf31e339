// Tests of the left/right hypothesis test of the posing (doc/posing.md "Left and right undecided"):
// when the correspondence stage cannot tell left from right, NonRigidGradientFlowRegistration
// poses every left/right variant of the labelling and keeps the best fit (least elastic energy x
// mean scan -> mesh distance). A wrong variant makes the flow twist a limb half a turn (or pull the
// hands and feet across the body): more elastic energy, and scan parts left unexplained.
#include <autopose/common/default_template.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/cloud_io.h>
#include <autopose/common/triangle_mesh.h>
#include <autopose/registration/extrema_correspondence_estimation.h>
#include <autopose/registration/non_rigid_gradient_flow_registration.h>
#include <autopose/surface/mesh_sampling.h>
#include <autopose/surface/template_bundle.h>

#include <gtest/gtest.h>

#include "shared_data.h"
#include "generated_humans.h"
#include "simulated_preset_scan.h"

#include <pcl/point_types.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

using namespace autopose;
using Estimation = registration::ExtremaCorrespondenceEstimation<pcl::PointXYZ, pcl::PointXYZ>;
using Registration = registration::NonRigidGradientFlowRegistration<pcl::PointXYZ, pcl::PointXYZ>;

namespace {

const std::string kData = std::string (AUTOPOSE_DATA_DIR) + "/ama_bouncing/";

/** Labelled-extremity error of the estimator's current labelling against the truth: the largest
  * distance of a labelled scan point from the truth position of its template extremity. */
double
labellingError (const Estimation& est, const TriangleMesh& source, const Eigen::MatrixX3d& scan,
                const Eigen::MatrixX3d& truth)
{
  double worst = 0.0;
  for (int e = 0; e < registration::kNumExtremities; ++e)
  {
    const int s = est.getSourceExtremities ().index[static_cast<std::size_t> (e)];
    const int t = est.getTargetExtremities ().index[static_cast<std::size_t> (e)];
    const int v = est.getSourceVertex (source, s);
    if (v < 0 || t < 0)
      return std::numeric_limits<double>::infinity ();
    worst = std::max (worst, (scan.row (t) - truth.row (v)).norm ());
  }
  return worst;
}

/** A template, a scan of it in another pose and the truth (row i: where template vertex i lands). */
struct Case
{
  TriangleMesh source;
  pcl::PointCloud<pcl::PointXYZ>::Ptr scan;
  Eigen::MatrixX3d truth;
  std::string bundle_cache;  ///< the template bundle's cache file
};

/** ama_bouncing's template, partial cloud and truth (../shared). */
Case
amaBouncing ()
{
  Case c;
  c.source = loadMesh (kData + "source.obj");
  c.truth = loadMesh (kData + "whole_target.obj").vertices;
  c.scan = loadCloud (kData + "target_pc.obj");
  c.bundle_cache = std::string (AUTOPOSE_BINARY_DIR) + "/test_pose_side_hypotheses_bundle.bin";
  return c;
}

/** The public stand-in: the default template and a clean three-camera scan (seeded) of frame 900
  * of CMU 01_01 (assimp-testmodels) retargeted onto it, randomly moved. */
Case
simulatedBvhFrame ()
{
  Case c;
  c.source = loadDefaultTemplate ();
  const test::PresetScan s = test::simulatedScanOf (test::bvhFramePerson (test::kBvhClipPath, 900), "three", 11);
  c.scan = s.scan;
  c.truth = s.truth;
  c.bundle_cache = std::string (AUTOPOSE_BINARY_DIR) + "/test_pose_side_hypotheses_default_bundle.bin";
  return c;
}

/** Every left/right variant posed as a hypothesis: the one the truth calls right must be kept, and
  * its pose must not fail by the definition (vertex mean <= 30 mm). */
void
expectTheRightVariantKept (const Case& c)
{
  const TriangleMesh& source = c.source;
  const pcl::PointCloud<pcl::PointXYZ>::Ptr& scan = c.scan;
  const Eigen::MatrixX3d& truth = c.truth;
  const Eigen::MatrixX3d scan_points = cloudToPoints (*scan);
  const double height = source.vertices.col (1).maxCoeff () - source.vertices.col (1).minCoeff ();

  const MeshSamples samples = sampleMeshUniform (source, 20000, 42);
  const pcl::PointCloud<pcl::PointXYZ>::Ptr samples_cloud = pointsToCloud (samples.points);
  Estimation est;
  est.setSourceLocations (samples.locations);
  est.setInputSource (samples_cloud);
  est.setInputTarget (scan);
  pcl::Correspondences labelled;
  est.determineCorrespondences (labelled);
  ASSERT_TRUE (est.getTargetExtremities ().complete) << est.getMessage ();

  // All four variants as hypotheses; find the right one from the truth (the correspondence stage
  // labels this scan right, so it should be variant 0, but the test does not assume it).
  std::vector<pcl::CorrespondencesConstPtr> sets;
  const std::vector<int> masks{0, 1, 2, 3};
  int right = -1;
  for (int m : masks)
  {
    pcl::CorrespondencesPtr c (new pcl::Correspondences);
    est.determineSideVariantCorrespondences (m, *c);
    ASSERT_GE (c->size (), 5u) << "variant " << m;
    // Each variant relabels the same five scan points: the tips stay where they are.
    sets.push_back (c);
    // Within 5 % of the height: the criterion for a right extremity (a swapped hand or
    // foot is half a shoulder or hip width away at least, ~15 % of the height).
    if (labellingError (est, source, scan_points, truth) < 0.05 * height)
    {
      EXPECT_EQ (right, -1) << "two variants cannot both be right";
      right = m;
    }
  }
  ASSERT_GE (right, 0) << "no variant of the labelling is right: the correspondence stage failed on this scan";

  Registration reg;
  reg.setTemplateBundle (std::make_shared<const TemplateBundle> (loadOrBuildTemplateBundle (source, c.bundle_cache)));
  reg.setInputSource (samples_cloud);
  reg.setInputTarget (scan);
  reg.setCorrespondenceHypotheses (sets, masks);
  pcl::PolygonMesh out;
  reg.align (out);
  ASSERT_FALSE (out.polygons.empty ()) << reg.getErrorMessage ();
  ASSERT_EQ (reg.getHypothesisFits ().size (), masks.size ());
  for (const auto& f : reg.getHypothesisFits ())
    std::printf ("variant %d: energy %.4g, elastic %.4g, scan->mesh %.1f mm, score %.4g, %d inverted%s\n", f.swap_mask,
                 f.energy, f.elastic_energy, 1000.0 * f.scan_to_mesh, f.score, f.inverted_tetrahedra,
                 f.posed ? "" : (" not posed: " + f.error).c_str ());
  ASSERT_GE (reg.getChosenHypothesis (), 0);
  EXPECT_EQ (reg.getHypothesisFits ()[static_cast<std::size_t> (reg.getChosenHypothesis ())].swap_mask, right);

  // The kept fit is the right one's: no failure by the definition (vertex mean <= 30 mm).
  const Eigen::VectorXd err = (reg.getPosedTemplate ().vertices - truth).rowwise ().norm ();
  std::printf ("kept variant %d: vertex mean %.1f mm\n",
               reg.getHypothesisFits ()[static_cast<std::size_t> (reg.getChosenHypothesis ())].swap_mask, 1000.0 * err.mean ());
  EXPECT_LT (err.mean (), 0.030);
}

} // namespace

TEST (NonRigidGradientFlowRegistration, KeepsTheRightLeftRightVariant)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj", "ama_bouncing/target_pc.obj");
  expectTheRightVariantKept (amaBouncing ());
}

TEST (NonRigidGradientFlowRegistration, KeepsTheRightLeftRightVariantOfASimulatedBvhFrame)
{
  expectTheRightVariantKept (simulatedBvhFrame ());
}

TEST (NonRigidGradientFlowRegistration, SideVariantsNeedFiveLabelledExtremities)
{
  // Before any match there is no labelling: no variants, and no correspondences for one.
  Estimation est;
  EXPECT_TRUE (est.getSideHypotheses ().empty ());
  pcl::Correspondences c;
  est.determineSideVariantCorrespondences (1, c);
  EXPECT_TRUE (c.empty ());
  // Hypotheses that cannot be posed (empty sets) make align fail with a message, not a crash.
  const Case simulated = simulatedBvhFrame ();
  Registration reg;
  reg.setTemplateBundle (
      std::make_shared<const TemplateBundle> (loadOrBuildTemplateBundle (simulated.source, simulated.bundle_cache)));
  reg.setInputTarget (simulated.scan);
  reg.setCorrespondenceHypotheses ({pcl::CorrespondencesConstPtr (new pcl::Correspondences),
                                    pcl::CorrespondencesConstPtr (new pcl::Correspondences)});
  pcl::PolygonMesh out;
  reg.align (out);
  EXPECT_TRUE (out.polygons.empty ());
  EXPECT_FALSE (reg.getErrorMessage ().empty ());
  EXPECT_EQ (reg.getHypothesisFits ().size (), 2u);
  EXPECT_EQ (reg.getChosenHypothesis (), -1);
}

namespace {

/** A labelling refused only for its side: forced here by a side gate no evidence can reach (the
  * confidence is at most 1). Through the estimator path (setCorrespondenceEstimation) align must
  * test the variants and keep the right one: the labelling itself, which expectTheRightVariantKept
  * checks against the truth on the same scan. */
void
expectAnUndecidedLabellingsVariantsTested (const Case& c)
{
  const MeshSamples samples = sampleMeshUniform (c.source, 20000, 42);
  Estimation::Ptr est (new Estimation);
  registration::ExtremaParameters par = est->getParameters ();
  par.min_side_confidence = 1.01;
  est->setParameters (par);
  est->setSourceLocations (samples.locations);

  Registration reg;
  reg.setTemplateBundle (std::make_shared<const TemplateBundle> (loadOrBuildTemplateBundle (c.source, c.bundle_cache)));
  reg.setInputSource (pointsToCloud (samples.points));
  reg.setInputTarget (c.scan);
  reg.setCorrespondenceEstimation (est);
  // Every variant whose margin is below 100 (all of them: margins are sums of two votes <= 1 and a
  // geodesic term of a few units at most) is tested.
  reg.setSideHypothesisTesting (true, 100.0);
  pcl::PolygonMesh out;
  reg.align (out);
  ASSERT_FALSE (out.polygons.empty ()) << reg.getErrorMessage ();
  ASSERT_EQ (reg.getHypothesisFits ().size (), 4u) << "the refused labelling's variants were not all tested";
  EXPECT_EQ (reg.getHypothesisFits ().front ().swap_mask, 0);
  ASSERT_GE (reg.getChosenHypothesis (), 0);
  EXPECT_EQ (reg.getHypothesisFits ()[static_cast<std::size_t> (reg.getChosenHypothesis ())].swap_mask, 0);
  const Eigen::VectorXd err = (reg.getPosedTemplate ().vertices - c.truth).rowwise ().norm ();
  EXPECT_LT (err.mean (), 0.030);  // the failure limit

  // Switched off, the same refusal gives no pose and says why.
  Registration off;
  off.setTemplateBundle (reg.getTemplateBundle ());
  off.setInputSource (pointsToCloud (samples.points));
  off.setInputTarget (c.scan);
  off.setCorrespondenceEstimation (est);
  off.setSideHypothesisTesting (false);
  pcl::PolygonMesh none;
  off.align (none);
  EXPECT_TRUE (none.polygons.empty ());
  EXPECT_FALSE (off.getErrorMessage ().empty ());
}

} // namespace

TEST (NonRigidGradientFlowRegistration, TestsTheSideVariantsOfAnUndecidedLabelling)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj", "ama_bouncing/target_pc.obj");
  expectAnUndecidedLabellingsVariantsTested (amaBouncing ());
}

TEST (NonRigidGradientFlowRegistration, TestsTheSideVariantsOfAnUndecidedLabellingOfASimulatedBvhFrame)
{
  expectAnUndecidedLabellingsVariantsTested (simulatedBvhFrame ());
}

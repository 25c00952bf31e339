// poseTemplate, the library's posing pipeline: a posed result with its stage times and report,
// the scorer consulted only when there is a choice and deciding it, and the acceptance rules' refusals.
#include <autopose/common/cloud_io.h>
#include <autopose/common/default_template.h>
#include <autopose/common/mesh_io.h>
#include <autopose/registration/posing_pipeline.h>
#include <autopose/surface/template_bundle.h>

#include <gtest/gtest.h>

#include "shared_data.h"
#include "simulated_preset_scan.h"

#include <memory>
#include <string>

using namespace autopose;
namespace reg = autopose::registration;

namespace {

/** The default template walking, a complete clean scan moved by a seeded rigid motion, and its truth. */
struct Walking
{
  TriangleMesh tpl;
  std::shared_ptr<const TemplateBundle> bundle;
  pcl::PointCloud<pcl::PointXYZ>::Ptr scan;
  Eigen::MatrixX3d truth;
};

const Walking&
walking ()
{
  static const Walking w = [] {
    Walking a;
    const test::PresetScan s = test::simulatedPresetScan ("walking", "complete", 101);
    a.scan = s.scan;
    a.truth = s.truth;
    a.tpl = loadDefaultTemplate ();
    a.bundle = test::defaultTemplateBundle ("test_posing_pipeline_bundle.bin");
    return a;
  }();
  return w;
}

} // namespace

TEST (LabelledCorrespondences, DistanceConventionLabelsTheExactPairs)
{
  pcl::Correspondences pairs;
  pairs.emplace_back (0, 1, 0.0f);
  pairs.emplace_back (2, 3, 0.25f);
  pairs.emplace_back (4, 5, 0.0f);
  const reg::LabelledCorrespondences l = reg::LabelledCorrespondences::fromDistanceConvention (pairs);
  ASSERT_EQ (l.labels.size (), 3u);
  EXPECT_TRUE (l.isLabelled (0));
  EXPECT_FALSE (l.isLabelled (1));
  EXPECT_TRUE (l.isLabelled (2));
  EXPECT_EQ (l.numLabelled (), 2u);
}

TEST (PosingPipeline, PosesAWalkingScanAndConsultsTheScorerOnlyForAChoice)
{
  const Walking& w = walking ();
  reg::PoseOptions options;
  options.flow.pre_alignment.estimate_scale = false;  // the template's own body: rigid, as the benchmark's simulated sets
  options.turned_reading = false;       // no 180-degree competitor (test_pose_verification poses it)
  int scored = 0;
  options.scorer = [&scored] (const reg::PoseHypothesis& h, reg::HypothesisOutcome& o, const Eigen::MatrixX3d& scan) {
    ++scored;
    return reg::elasticFitScore (h, o, scan);
  };
  const reg::PoseResult r = reg::poseTemplate (*w.bundle, *w.scan, options);
  ASSERT_EQ (r.status, reg::PoseStatus::posed) << r.reason;
  EXPECT_EQ (r.refusal, reg::PoseRefusal::none);
  ASSERT_EQ (r.posed.numVertices (), w.tpl.numVertices ());
  // The failure line: a mean vertex error over 30 mm is a failed posing.
  EXPECT_LT ((r.posed.vertices - w.truth).rowwise ().norm ().mean (), 0.030);
  // Five extremities with a decided side: one hypothesis, nothing to choose.
  EXPECT_EQ (r.choice.fits.size (), 1u);
  EXPECT_FALSE (r.side_undecided);
  EXPECT_EQ (scored, 0);
  ASSERT_NE (r.chosenFit (), nullptr);
  EXPECT_EQ (r.correspondences.size (), r.choice.hypotheses.front ().correspondences.pairs.size ());
  EXPECT_EQ (r.choice.hypotheses.front ().correspondences.numLabelled (), 5u);
  // Every scan point measured, the median within the acceptance gate.
  EXPECT_EQ (r.scan_to_mesh.size (), r.scan.rows ());
  EXPECT_LE (r.median_scan_to_mesh, options.acceptance.max_median_fraction * r.posed_height);
  ASSERT_EQ (r.stage_times.size (), 3u);
  EXPECT_EQ (r.stage_times[0].name, "correspondences");
  const std::string report = reg::poseReport (r, [] (double x) { return std::to_string (x); });
  EXPECT_NE (report.find ("iterations"), std::string::npos) << report;

  // The same posing under a median gate no posed surface can pass (a micrometre on a 1.7 m body)
  // is refused by that rule, with a reason for a person.
  options.acceptance.max_median_fraction = 1e-9;
  options.scan_name = "walking.pcd";
  const reg::PoseResult refused = reg::poseTemplate (*w.bundle, *w.scan, options);
  EXPECT_EQ (refused.status, reg::PoseStatus::refused);
  EXPECT_EQ (refused.refusal, reg::PoseRefusal::off_the_scan);
  EXPECT_NE (refused.reason.find ("The fit failed"), std::string::npos) << refused.reason;
}

TEST (PosingPipeline, RefusesATooSmallScanNamingIt)
{
  const Walking& w = walking ();
  pcl::PointCloud<pcl::PointXYZ> few;
  for (std::size_t i = 0; i < 500; ++i)
    few.push_back ((*w.scan)[i * 10]);
  reg::PoseOptions options;
  options.scan_name = "few.pcd";
  const reg::PoseResult r = reg::poseTemplate (*w.bundle, few, options);
  EXPECT_EQ (r.status, reg::PoseStatus::refused);
  EXPECT_EQ (r.refusal, reg::PoseRefusal::not_a_body);
  EXPECT_NE (r.reason.find ("few.pcd"), std::string::npos) << r.reason;
  EXPECT_EQ (r.posed.numVertices (), 0);
}

TEST (PosingPipeline, TheScorerDecidesBetweenLeftRightVariants)
{
  // A single view whose toes are not seen: left and right undecided, two variants posed.
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "single_view_capture/target.obj");
  const TriangleMesh tpl = loadMesh (test::sharedDataPath ("ama_bouncing/source.obj"));
  const TemplateBundle bundle =
      loadOrBuildTemplateBundle (tpl, std::string (AUTOPOSE_BINARY_DIR) + "/test_posing_pipeline_ama_bundle.bin");
  const auto scan = loadCloud (test::sharedDataPath ("single_view_capture/target.obj"));
  reg::PoseOptions options;
  options.turned_reading = false;  // the gate's two variants alone (the turned reading: test_pose_verification)
  const reg::PoseResult least = reg::poseTemplate (bundle, *scan, options);
  ASSERT_TRUE (least.side_undecided) << least.reason;
  ASSERT_EQ (least.choice.fits.size (), 2u);
  ASSERT_TRUE (least.choice.fits[0].posed && least.choice.fits[1].posed);
  const int best = least.choice.fits[0].score <= least.choice.fits[1].score ? 0 : 1;
  EXPECT_EQ (least.choice.chosen_primary, best);
  // A scorer that prefers what the default rejects keeps the other variant, and its pose.
  options.scorer = [] (const reg::PoseHypothesis& h, reg::HypothesisOutcome& o, const Eigen::MatrixX3d& points) {
    return -reg::elasticFitScore (h, o, points);
  };
  const reg::PoseResult most = reg::poseTemplate (bundle, *scan, options);
  ASSERT_EQ (most.choice.fits.size (), 2u);
  EXPECT_EQ (most.choice.chosen_primary, 1 - best);
  EXPECT_NE (most.chosenSwapMask (), least.chosenSwapMask ());
  EXPECT_GT ((most.posed.vertices - least.posed.vertices).rowwise ().norm ().maxCoeff (), 0.0);
}

// autopose_pose_sequence's lost-tracking test and tracking state (no posing: figures made by hand).
#include <autopose/registration/posing_pipeline.h>

#include <gtest/gtest.h>

#include "autopose_pose_sequence_tracking.h"

using namespace autopose;
namespace reg = autopose::registration;

namespace {

/** A posed result whose scan has `far` of 1000 points beyond the 20 mm support distance. */
reg::PoseResult
posedWithUnexplained (int far, double elastic = 1.0)
{
  reg::PoseResult r;
  r.status = reg::PoseStatus::posed;
  r.support_distance = 0.020;
  r.scan_to_mesh = Eigen::VectorXd::Constant (1000, 0.005);
  r.scan_to_mesh.head (far).setConstant (0.050);
  r.flow.elastic_energy = elastic;
  return r;
}

} // namespace

TEST (LostTracking, UnexplainedScanAboveTheReferenceByTheMarginIsLost)
{
  tools::TrackingReference ref;
  ref.uncovered = 0.02;  // 2 % unexplained when the pipeline last posed a frame (clutter, holes)
  const tools::LostTrackingRules rules;
  EXPECT_DOUBLE_EQ (tools::uncoveredShare (posedWithUnexplained (40)), 0.04);
  EXPECT_EQ (tools::lostTrackingReason (posedWithUnexplained (40), ref, rules), "");  // +2 points: holds
  EXPECT_NE (tools::lostTrackingReason (posedWithUnexplained (60), ref, rules), "");  // +4 points: a limb left behind
}

TEST (LostTracking, RefusedTrackedPoseIsLost)
{
  reg::PoseResult r;
  r.status = reg::PoseStatus::refused;
  r.reason = "off the scan";
  const std::string why = tools::lostTrackingReason (r, tools::TrackingReference (), tools::LostTrackingRules ());
  EXPECT_NE (why.find ("off the scan"), std::string::npos) << why;
}

TEST (LostTracking, ElasticJumpIsJudgedAgainstTheRecentMedianOnceThereAreThree)
{
  const tools::LostTrackingRules rules;
  tools::TrackingReference ref;
  ref.uncovered = 0.0;
  ref.elastic = {1.0, 2.0};
  EXPECT_EQ (tools::lostTrackingReason (posedWithUnexplained (0, 50.0), ref, rules), "");  // two frames: not judged
  ref.elastic = {1.0, 2.0, 1.5};
  EXPECT_EQ (tools::lostTrackingReason (posedWithUnexplained (0, 14.0), ref, rules), "");   // 9.3 x the median
  EXPECT_NE (tools::lostTrackingReason (posedWithUnexplained (0, 16.0), ref, rules), "");   // 10.7 x
}

TEST (LostTracking, ReferenceIsResetByAPipelineFrameAndKeepsTheLastTrackedEnergies)
{
  const tools::LostTrackingRules rules;
  tools::TrackingReference ref;
  for (int k = 1; k <= 7; ++k)
    tools::updateReference (posedWithUnexplained (0, k), false, rules, ref);
  ASSERT_EQ (ref.elastic.size (), static_cast<std::size_t> (rules.elastic_frames));
  EXPECT_DOUBLE_EQ (ref.elastic.front (), 3.0);
  EXPECT_EQ (ref.frames_since_pipeline, 7);
  tools::updateReference (posedWithUnexplained (30), true, rules, ref);
  EXPECT_TRUE (ref.elastic.empty ());
  EXPECT_EQ (ref.frames_since_pipeline, 0);
  EXPECT_DOUBLE_EQ (ref.uncovered, 0.03);
}

TEST (TrackingState, TextRoundTripIsExact)
{
  tools::TrackingState s;
  s.warm.control_volume = Eigen::MatrixX3d::Random (7, 3) / 3.0;
  s.warm.pre_alignment.block<3, 3> (0, 0) = Eigen::Matrix3d::Random ();
  s.reference.elastic = {1.0 / 3.0, 2e-9};
  s.reference.frames_since_pipeline = 4;  // uncovered stays NaN: no reference yet
  tools::TrackingState back;
  std::string why;
  ASSERT_TRUE (tools::parseTrackingState (tools::trackingStateText (s), 7, back, why)) << why;
  EXPECT_EQ (back.warm.control_volume, s.warm.control_volume);
  EXPECT_EQ (back.warm.pre_alignment, s.warm.pre_alignment);
  EXPECT_EQ (back.reference.elastic, s.reference.elastic);
  EXPECT_EQ (back.reference.frames_since_pipeline, 4);
  EXPECT_TRUE (std::isnan (back.reference.uncovered));
  // Another template's control volume, or a cut file, is refused with a reason.
  EXPECT_FALSE (tools::parseTrackingState (tools::trackingStateText (s), 8, back, why));
  EXPECT_NE (why.find ("another template"), std::string::npos) << why;
  const std::string text = tools::trackingStateText (s);
  EXPECT_FALSE (tools::parseTrackingState (text.substr (0, text.size () - 30), 7, back, why));
  EXPECT_FALSE (tools::parseTrackingState ("hello\n", 7, back, why));
}

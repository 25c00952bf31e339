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
  s.reference.uncertain = true;
  s.reference.frames_since_check = 3;
  s.reference.unconfirmed_checks = 2;
  s.motion = Eigen::MatrixX3d::Random (7, 3) / 7.0;
  tools::TrackingState back;
  std::string why;
  ASSERT_TRUE (tools::parseTrackingState (tools::trackingStateText (s), 7, back, why)) << why;
  EXPECT_EQ (back.motion, s.motion);
  EXPECT_EQ (back.warm.control_volume, s.warm.control_volume);
  EXPECT_EQ (back.warm.pre_alignment, s.warm.pre_alignment);
  EXPECT_EQ (back.reference.elastic, s.reference.elastic);
  EXPECT_EQ (back.reference.frames_since_pipeline, 4);
  EXPECT_TRUE (back.reference.uncertain);
  EXPECT_EQ (back.reference.frames_since_check, 3);
  EXPECT_EQ (back.reference.unconfirmed_checks, 2);
  EXPECT_TRUE (std::isnan (back.reference.uncovered));
  // Another template's control volume, or a cut file, is refused with a reason.
  EXPECT_FALSE (tools::parseTrackingState (tools::trackingStateText (s), 8, back, why));
  EXPECT_NE (why.find ("another template"), std::string::npos) << why;
  const std::string text = tools::trackingStateText (s);
  EXPECT_FALSE (tools::parseTrackingState (text.substr (0, text.size () - 30), 7, back, why));
  EXPECT_FALSE (tools::parseTrackingState ("hello\n", 7, back, why));
}

TEST (UncertainTracking, AnUncertainPoseMakesItsTrackingUncertainUntilACertainPipelinePose)
{
  const tools::LostTrackingRules rules;
  tools::TrackingReference ref;
  reg::PoseResult uncertain = posedWithUnexplained (0);
  uncertain.uncertain = true;
  tools::updateReference (uncertain, true, rules, ref);  // the first frame: uncertain
  EXPECT_TRUE (ref.uncertain);
  tools::updateReference (posedWithUnexplained (0), false, rules, ref);  // a certain-looking tracked frame
  EXPECT_TRUE (ref.uncertain) << "a tracked frame does not confirm the pose it descends from";
  tools::updateReference (posedWithUnexplained (0), true, rules, ref);  // a certain pipeline pose
  EXPECT_FALSE (ref.uncertain);
  tools::updateReference (uncertain, false, rules, ref);  // a tracked frame its own acceptance calls uncertain
  EXPECT_TRUE (ref.uncertain);
}

TEST (UncertainTracking, AnUncertainTrackingIsCheckedAfter1_2_4FramesUpToReinitEvery)
{
  tools::TrackingReference ref;
  EXPECT_EQ (tools::checkInterval (ref, 30), 30);
  EXPECT_EQ (tools::checkInterval (ref, 0), 0);
  ref.uncertain = true;
  const int expected[] = {1, 2, 4, 8, 16, 30, 30};
  for (int k = 0; k < 7; ++k)
  {
    ref.unconfirmed_checks = k;
    EXPECT_EQ (tools::checkInterval (ref, 30), expected[k]) << k << " unconfirmed checks";
  }
  EXPECT_EQ (tools::checkInterval (ref, 0), 0) << "-reinit_every 0: no checks, uncertain or not";
}

TEST (UncertainTracking, ChecksThatDoNotConfirmCountAndACertainPipelinePoseResetsThem)
{
  tools::FrameOutcome first;
  first.result = posedWithUnexplained (0);
  first.result.uncertain = true;
  first.by_pipeline = first.pipeline_ran = true;
  tools::TrackingState s = tools::nextTrackingState (first, std::nullopt);
  EXPECT_TRUE (s.reference.uncertain);
  EXPECT_EQ (s.reference.unconfirmed_checks, 0);  // the next frame is checked at once
  EXPECT_EQ (tools::checkInterval (s.reference, 30), 1);
  tools::FrameOutcome refused_check;  // a check whose pipeline refused: tracked, still uncertain
  refused_check.result = posedWithUnexplained (0);
  refused_check.result.uncertain = true;
  refused_check.pipeline_ran = true;
  s = tools::nextTrackingState (refused_check, s);
  EXPECT_EQ (s.reference.unconfirmed_checks, 1);
  EXPECT_EQ (s.reference.frames_since_check, 0);
  EXPECT_EQ (tools::checkInterval (s.reference, 30), 2);
  tools::FrameOutcome tracked;
  tracked.result = posedWithUnexplained (0);
  s = tools::nextTrackingState (tracked, s);
  EXPECT_EQ (s.reference.frames_since_check, 1);
  EXPECT_TRUE (s.reference.uncertain);
  tools::FrameOutcome confirmed;  // a certain pipeline pose kept
  confirmed.result = posedWithUnexplained (0);
  confirmed.by_pipeline = confirmed.pipeline_ran = true;
  s = tools::nextTrackingState (confirmed, s);
  EXPECT_FALSE (s.reference.uncertain);
  EXPECT_EQ (s.reference.unconfirmed_checks, 0);
  EXPECT_EQ (tools::checkInterval (s.reference, 30), 30);
}

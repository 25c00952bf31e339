// Tests of the race between the primary readings (HypothesisRace, hypothesis_posing.h,
// doc/posing.md "Racing the readings"): on simulated scans whose right reading is known from the
// truth, the race keeps the right reading with the pose the full schedule gives, a reading dropped
// at the checkpoint still gives the confidence its competitor score, and a reading kept in the race
// is posed to the end and scored as in the full schedule.
#include <autopose/common/default_template.h>
#include <autopose/registration/pose_verification.h>
#include <autopose/registration/posing_pipeline.h>
#include <autopose/simulation/depth_camera.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/scan_simulation.h>
#include <autopose/surface/template_bundle.h>

#include <gtest/gtest.h>

#include "simulated_preset_scan.h"

#include <cmath>
#include <memory>
#include <string>

using namespace autopose;
namespace reg = autopose::registration;

namespace {

using Posing = test::SimulatedPosing;
using test::vertexErrorMean;

Posing
posing (const std::string& pose, const ShapeVariation& shape, std::uint64_t seed)
{
  static const PoseableTemplate poseable = PoseableTemplate::fromDefaultTemplate ();
  return test::simulatedPosing (poseable.posed (poseable.presetPose (pose), shape), seed, "test_hypothesis_race_bundle.bin");
}

reg::PoseResult
pose (const Posing& p, reg::HypothesisSchedule schedule, double margin = reg::HypothesisRace ().margin)
{
  reg::PoseOptions options;
  options.flow.solver = reg::PoseSolver::Newton;  // tens of steps: the test's time; the race is the same for both solvers
  options.race.schedule = schedule;
  options.race.margin = margin;
  return reg::poseTemplate (*p.bundle, *p.scan, options);
}

/** Index of the primary with this swap mask (-1: none). */
int
primaryWithMask (const reg::PoseResult& r, int mask)
{
  for (std::size_t h = 0; h < r.choice.fits.size (); ++h)
    if (r.choice.fits[h].swap_mask == mask)
      return static_cast<int> (h);
  return -1;
}

} // namespace

// A decided labelling of a walking body: the turned reading is the competitor, clearly worse from
// the truth. The race drops it at the checkpoint, keeps the labelled reading with exactly the full
// schedule's pose, and the confidence still has the dropped reading as its competitor.
TEST (HypothesisRace, ADroppedTurnedReadingStillGivesTheConfidenceItsCompetitor)
{
  const Posing p = posing ("walking", ShapeVariation (), 101);
  const reg::PoseResult full = pose (p, reg::HypothesisSchedule::full);
  const reg::PoseResult race = pose (p, reg::HypothesisSchedule::race);
  ASSERT_EQ (full.status, reg::PoseStatus::posed) << full.reason;
  ASSERT_EQ (race.status, reg::PoseStatus::posed) << race.reason;
  ASSERT_EQ (race.choice.fits.size (), 2u);
  const int turned = primaryWithMask (race, 3);
  ASSERT_GE (turned, 0);
  // The truth: the labelled reading is right, the turned one is the body backwards.
  EXPECT_LT (vertexErrorMean (race.posed, p.truth), 0.030);
  EXPECT_EQ (race.chosenSwapMask (), 0);
  EXPECT_EQ (full.chosenSwapMask (), 0);
  EXPECT_GT (vertexErrorMean (full.choice.outcomes[static_cast<std::size_t> (turned)].posed_template, p.truth), 0.100);
  // Dropped at the checkpoint, with the same early score the full schedule measured on its way.
  const reg::CorrespondenceHypothesisFit& dropped = race.choice.fits[static_cast<std::size_t> (turned)];
  EXPECT_TRUE (dropped.raced_out);
  EXPECT_TRUE (dropped.posed);
  EXPECT_DOUBLE_EQ (dropped.early_score, full.choice.fits[static_cast<std::size_t> (turned)].early_score);
  // Its outcome is the solve ended at the checkpoint; scored with the solver's own elastic energy
  // there, it gives the early score (which the full schedule takes from the flow on its way).
  reg::HypothesisOutcome at_checkpoint = race.choice.outcomes[static_cast<std::size_t> (turned)];
  ASSERT_TRUE (at_checkpoint.posed);
  EXPECT_NEAR (reg::verificationScore (race.choice.hypotheses[static_cast<std::size_t> (turned)], at_checkpoint, race.scan),
               dropped.early_score, 1e-9 * dropped.early_score);
  EXPECT_GT (dropped.early_score, reg::HypothesisRace ().margin * race.chosenFit ()->early_score);
  // The kept pose is the full schedule's, to the last bit: the race only decides what is not posed.
  EXPECT_EQ (race.posed.vertices, full.posed.vertices);
  // The competitor still counts: its estimated score is worse than the kept one, and the confidence
  // is the (lower bound of the) margin of the early scores.
  const reg::HypothesisRace defaults;
  EXPECT_EQ (race.competitor_swap_mask, 3);
  EXPECT_GT (dropped.score, race.chosenFit ()->score);
  EXPECT_NEAR (race.pose_confidence,
               1.0 - std::pow (race.chosenFit ()->early_score / dropped.early_score, defaults.final_exponent), 1e-9);
  EXPECT_GE (race.pose_confidence, reg::kMinPoseConfidence);
  EXPECT_FALSE (race.uncertain);

  // With a margin above every early ratio the competitor is posed to the end: the full schedule's
  // scores and confidence.
  const reg::PoseResult open = pose (p, reg::HypothesisSchedule::race, 1e12);
  ASSERT_EQ (open.status, reg::PoseStatus::posed) << open.reason;
  EXPECT_FALSE (open.choice.fits[static_cast<std::size_t> (turned)].raced_out);
  EXPECT_DOUBLE_EQ (open.choice.fits[static_cast<std::size_t> (turned)].score, full.choice.fits[static_cast<std::size_t> (turned)].score);
  EXPECT_DOUBLE_EQ (open.pose_confidence, full.pose_confidence);
  EXPECT_EQ (open.posed.vertices, full.posed.vertices);
}

// Kneeling with the arms raised: the labelling reads the body backwards, so the first reading posed
// (the labels as found) is the wrong one. The turned reading leads at the checkpoint, stays in the
// race, is posed to the end and kept: the pose is the full schedule's.
TEST (HypothesisRace, AReadingThatLeadsAtTheCheckpointIsPosedToTheEndAndKept)
{
  const Posing p = posing ("kneeling_arms_raised", ShapeVariation::anotherPerson (), 5);
  const reg::PoseResult full = pose (p, reg::HypothesisSchedule::full);
  const reg::PoseResult race = pose (p, reg::HypothesisSchedule::race);
  ASSERT_EQ (full.status, reg::PoseStatus::posed) << full.reason;
  ASSERT_EQ (race.status, reg::PoseStatus::posed) << race.reason;
  // The right reading, from the truth: the body the right way round (a turned one is > 100 mm off;
  // Newton poses this body ~32 mm off, the explicit flow ~21 mm: the solver's accuracy, not the race's).
  EXPECT_LT (vertexErrorMean (race.posed, p.truth), 0.050);
  const int labelled = primaryWithMask (race, 0);
  ASSERT_GE (labelled, 0);
  EXPECT_NE (race.choice.chosen_primary, labelled);
  // The labels as found are the first reading, posed to the end, and the body backwards.
  ASSERT_EQ (race.choice.hypotheses.size (), race.choice.fits.size ());  // five labelled: no alternatives
  EXPECT_FALSE (race.choice.fits[static_cast<std::size_t> (labelled)].raced_out);
  EXPECT_GT (vertexErrorMean (race.choice.outcomes[static_cast<std::size_t> (labelled)].posed_template, p.truth), 0.100);
  for (const reg::CorrespondenceHypothesisFit& f : race.choice.fits)
    if (f.swap_mask == race.chosenSwapMask ())
      EXPECT_FALSE (f.raced_out);
  EXPECT_EQ (race.chosenSwapMask (), full.chosenSwapMask ());
  EXPECT_EQ (race.posed.vertices, full.posed.vertices);
  // Readings posed to the end score as in the full schedule; a side swap dropped at the checkpoint
  // gets an estimated score that stays below its real final one (a lower bound: the confidence is
  // not overstated), and the pose stays trusted.
  ASSERT_EQ (race.choice.fits.size (), full.choice.fits.size ());
  for (std::size_t h = 0; h < race.choice.fits.size (); ++h)
  {
    const reg::CorrespondenceHypothesisFit& r = race.choice.fits[h];
    if (r.raced_out)
      EXPECT_LE (r.score, full.choice.fits[h].score) << "reading " << r.swap_mask;
    else
      EXPECT_DOUBLE_EQ (r.score, full.choice.fits[h].score) << "reading " << r.swap_mask;
  }
  EXPECT_LE (race.pose_confidence, full.pose_confidence + 1e-12);
  EXPECT_GE (race.pose_confidence, reg::kMinPoseConfidence);
  EXPECT_FALSE (race.uncertain);
}

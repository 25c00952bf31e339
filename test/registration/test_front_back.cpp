// Tests of the front/back check (limb_hinges.h, doc/verification.md): ground-truth bodies keep the
// template's front/back structure, a knee bent forwards and a chest turned against the legs break it,
// and a reading turned 180 degrees that wins the choice on a noisy scan is returned uncertain.
#include <autopose/common/default_template.h>
#include <autopose/registration/limb_hinges.h>
#include <autopose/registration/posing_pipeline.h>
#include <autopose/simulation/depth_camera.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/scan_simulation.h>
#include <autopose/surface/template_bundle.h>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <memory>
#include <string>

using namespace autopose;
namespace reg = autopose::registration;

namespace {

const PoseableTemplate&
poseable ()
{
  static const PoseableTemplate p = PoseableTemplate::fromDefaultTemplate ();
  return p;
}

/** The template's five tips at rest, LabelledExtremities order. */
std::array<Eigen::Vector3d, 5>
restTips ()
{
  std::array<Eigen::Vector3d, 5> tips;
  for (std::size_t e = 0; e < 5; ++e)
    tips[e] = poseable ().restMesh ().vertices.row (poseable ().extremities ().asArray ()[e]).transpose ();
  return tips;
}

reg::FrontBackCheck
check (const TriangleMesh& posed)
{
  return reg::checkFrontBack (poseable ().restMesh (), restTips (), posed.vertices);
}

} // namespace

// Every preset (issue 19's hard ones too) in three body shapes: a person's knees and elbows bend
// their own way and the head and thighs stay within a person's twist of the chest. A rigid motion
// changes none of the angles.
TEST (FrontBack, GroundTruthBodiesKeepTheStructureWhateverTheirRigidMotion)
{
  const ShapeVariation shapes[] = {ShapeVariation (), ShapeVariation::anotherPerson (), ShapeVariation::random (3)};
  int checked = 0;
  for (const std::string& name : PoseableTemplate::allPresetNames ())
    for (const ShapeVariation& shape : shapes)
    {
      const TriangleMesh person = poseable ().posed (poseable ().presetPose (name), shape);
      const reg::FrontBackCheck c = check (person);
      EXPECT_TRUE (c.reversed_part.empty ()) << name << ": " << c.reason;
      for (const double f : c.flexion_degrees)
        EXPECT_TRUE (std::isfinite (f)) << name;
      TriangleMesh moved = person;
      const Eigen::Isometry3d motion = randomRigidMotion (17);
      moved.vertices = ((motion.linear () * person.vertices.transpose ()).colwise () + motion.translation ()).transpose ();
      const reg::FrontBackCheck m = check (moved);
      for (std::size_t k = 0; k < 4; ++k)
        EXPECT_NEAR (m.flexion_degrees[k], c.flexion_degrees[k], 1e-6) << name;
      EXPECT_NEAR (m.head_twist_degrees, c.head_twist_degrees, 1e-6) << name;
      ++checked;
    }
  EXPECT_GE (checked, 3 * 9);
}

// What a reading turned 180 degrees does to a bent knee, built from the truth: the heel-to-buttock
// pose with its knees bent the other way is flagged at a knee; the same pose with the body turned
// half round at the spine (the chest facing backwards over the legs) is flagged at a thigh.
TEST (FrontBack, AKneeBentForwardsAndAChestTurnedOverTheLegsAreFlagged)
{
  const Pose pose = poseable ().presetPose ("heel_to_buttock");
  const reg::FrontBackCheck right = check (poseable ().posed (pose));
  ASSERT_TRUE (right.reversed_part.empty ()) << right.reason;
  const double bent = std::max (right.flexion_degrees[0], right.flexion_degrees[1]);
  EXPECT_GT (bent, 90.0);  // the preset folds one lower leg back to the buttock

  Pose reversed = pose;
  reversed.rotations[left_knee] = pose.rotations[left_knee].conjugate ();
  reversed.rotations[right_knee] = pose.rotations[right_knee].conjugate ();
  const reg::FrontBackCheck knee = check (poseable ().posed (reversed));
  EXPECT_NE (knee.reversed_part.find ("knee"), std::string::npos) << knee.reason;
  EXPECT_LT (std::min (knee.flexion_degrees[0], knee.flexion_degrees[1]), -90.0);
  EXPECT_NE (knee.reason.find ("against its joint"), std::string::npos) << knee.reason;

  Pose turned = pose;
  turned.rotations[spine] = Eigen::Quaterniond (Eigen::AngleAxisd (M_PI, Eigen::Vector3d::UnitY ())) * pose.rotations[spine];
  const reg::FrontBackCheck twist = check (poseable ().posed (turned));
  EXPECT_NE (twist.reversed_part.find ("thigh"), std::string::npos) << twist.reason;
  EXPECT_GT (std::max (twist.thigh_twist_degrees[0], twist.thigh_twist_degrees[1]), 150.0);
}

// The structure found once per template (frontBackStructureOf) judges a pose as the structure
// found anew does, and the cache gives the same structure for the same template and tips (a copy
// at another address included) and another one for other tips.
TEST (FrontBack, TheCachedStructureIsTheTemplatesAndJudgesAsTheFreshOne)
{
  const TriangleMesh& rest = poseable ().restMesh ();
  const TriangleMesh copy = rest;
  const auto cached = reg::frontBackStructureOf (rest, restTips ());
  ASSERT_TRUE (cached);
  EXPECT_EQ (reg::frontBackStructureOf (copy, restTips ()), cached);
  std::array<Eigen::Vector3d, 5> other_tips = restTips ();
  other_tips[0].y () += 0.01;
  EXPECT_NE (reg::frontBackStructureOf (rest, other_tips), cached);
  for (const auto& hinge : cached->hinges)
    EXPECT_TRUE (hinge.valid) << hinge.name;

  Pose pose = poseable ().presetPose ("heel_to_buttock");
  pose.rotations[left_knee] = pose.rotations[left_knee].conjugate ();  // a knee bent forwards: flagged
  const TriangleMesh posed = poseable ().posed (pose);
  const reg::FrontBackCheck fresh = check (posed);
  const reg::FrontBackCheck reused = reg::checkFrontBack (*cached, rest.vertices, posed.vertices);
  ASSERT_FALSE (fresh.reversed_part.empty ());
  EXPECT_EQ (reused.reversed_part, fresh.reversed_part);
  EXPECT_EQ (reused.reason, fresh.reason);
  for (std::size_t k = 0; k < 4; ++k)
    EXPECT_EQ (reused.flexion_degrees[k], fresh.flexion_degrees[k]) << k;
  EXPECT_EQ (reused.head_twist_degrees, fresh.head_twist_degrees);
  EXPECT_EQ (reused.thigh_twist_degrees, fresh.thigh_twist_degrees);
}

// A template without toes pointing forward has no front: nothing is measured, nothing is flagged.
TEST (FrontBack, ATemplateWithoutAFrontIsNotJudged)
{
  std::array<Eigen::Vector3d, 5> tips = restTips ();
  const TriangleMesh& rest = poseable ().restMesh ();
  // The feet's tips moved straight under the mid-foot: no toe direction.
  TriangleMesh flat = rest;
  for (Eigen::Index i = 0; i < flat.numVertices (); ++i)
    flat.vertices (i, 2) = 0.0;  // the body squashed flat front to back
  tips[3].z () = tips[4].z () = 0.0;
  const reg::FrontBackCheck c = reg::checkFrontBack (flat, tips, flat.vertices);
  EXPECT_TRUE (c.reversed_part.empty ());
  EXPECT_TRUE (std::isnan (c.flexion_degrees[0]));
}

// Issue 19: noise flipped the score, and a body with a lower leg folded back was kept turned 180
// degrees with confidence 0.87. Here a scorer that prefers the turned reading stands in for that
// noise, on a simulated sigma-8 mm scan whose truth is known: the kept reading is wrong by the
// truth, and the pose is returned uncertain, the reversed knee named, never confident.
TEST (FrontBack, ATurnedReadingKeptOnANoisyScanIsUncertain)
{
  const TriangleMesh person = poseable ().posed (poseable ().presetPose ("heel_to_buttock"));
  ScanOptions options;
  options.seed = 50;
  options.point_count = 10000;  // half the default: the same evidence, half the flow's time
  options.noise.sigma = 0.008;
  options.motion = randomRigidMotion (50);
  const SimulatedScan sim = simulateScan (person, cameraPreset ("complete", person), options);
  const Eigen::MatrixX3d truth = ((sim.motion.linear () * person.vertices.transpose ()).colwise () + sim.motion.translation ()).transpose ();
  const TriangleMesh tpl = loadDefaultTemplate ();
  const auto bundle = std::make_shared<const TemplateBundle> (
      loadOrBuildTemplateBundle (tpl, std::string (AUTOPOSE_BINARY_DIR) + "/test_front_back_bundle.bin"));
  reg::PoseOptions pose_options;
  pose_options.scorer = [] (const reg::PoseHypothesis& h, reg::HypothesisOutcome&, const Eigen::MatrixX3d&) {
    return h.swap_mask == 3 ? 1.0 : 10.0;  // the turned reading wins, with confidence 0.9
  };
  const reg::PoseResult r = reg::poseTemplate (*bundle, *scanToCloud (sim), pose_options);
  ASSERT_EQ (r.status, reg::PoseStatus::posed) << r.reason;
  ASSERT_EQ (r.chosenSwapMask (), 3);
  const TriangleMesh& kept = r.choice.outcomes[static_cast<std::size_t> (r.choice.chosen)].posed_template;
  EXPECT_GT ((kept.vertices - truth).rowwise ().norm ().mean (), 0.100);  // turned round: wrong by the truth
  EXPECT_GE (r.pose_confidence, reg::kMinPoseConfidence);               // the margin alone would trust it
  EXPECT_TRUE (r.uncertain);
  EXPECT_FALSE (r.front_back.reversed_part.empty ());
  ASSERT_FALSE (r.warnings.empty ());
  EXPECT_NE (r.warnings.back ().find ("UNCERTAIN"), std::string::npos) << r.warnings.back ();
  EXPECT_NE (r.warnings.back ().find ("against its joint"), std::string::npos) << r.warnings.back ();
  // Without the check the same turned pose is returned confident: issue 19's failure.
  pose_options.acceptance.check_front_back = false;
  const reg::PoseResult unchecked = reg::poseTemplate (*bundle, *scanToCloud (sim), pose_options);
  ASSERT_EQ (unchecked.status, reg::PoseStatus::posed) << unchecked.reason;
  EXPECT_EQ (unchecked.chosenSwapMask (), 3);
  EXPECT_FALSE (unchecked.uncertain);
}

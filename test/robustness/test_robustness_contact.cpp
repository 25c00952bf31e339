// Two people in contact (issue 23): a scan of two simulated people touching must be refused or
// posed with a warning of uncertainty, never posed confidently; judged from both people's ground
// truth (contact_pairs.h). One person alone, scanned the same way, must still be posed confidently
// and in place, so that whatever refuses the pairs does not refuse people.

#include "contact_pairs.h"

#include <gtest/gtest.h>

#include <cstdio>

using namespace autopose;
using namespace autopose::test;

namespace {

const PoseableTemplate&
person ()
{
  static const PoseableTemplate p = PoseableTemplate::fromDefaultTemplate ();
  return p;
}

const TemplateBundle&
bundle ()
{
  static const TemplateBundle b = defaultBundle ();
  return b;
}

ContactOutcome
poseScene (const ContactCase& c)
{
  const ContactScene scene = makeContactScene (person (), c);
  return judgeContact (scene, registration::poseTemplate (bundle (), scene.scan));
}

/** Refused, or posed with a warning that names the doubt: never a confident pose. */
void
expectNotConfident (const ContactCase& c)
{
  SCOPED_TRACE (c.name);
  const ContactOutcome o = poseScene (c);
  std::printf ("%s: %s, compactness %.2f, unexplained %.1f %%: %s\n", c.name.c_str (),
               o.posed ? (o.uncertain ? "uncertain" : "confident") : "refused", o.compactness_ratio,
               100.0 * o.unexplained_region, o.message.substr (0, 160).c_str ());
  EXPECT_FALSE (o.confident ()) << "posed confidently to person " << o.person << ": vertex error mean "
                                << 1000.0 * o.mean_error << " mm, max " << 1000.0 * o.max_error << " mm, "
                                << 100.0 * o.on_other << " % of it on the other person";
  EXPECT_FALSE (o.message.empty ()) << "refused or uncertain without a reason";
}

} // namespace

// Side by side, touching, hands on the hips (the elbows meet): the template is stretched over both.
TEST (RobustnessContact, TwoPeopleSideBySideTouchingAreNotPosedConfidently)
{
  ContactCase c = sideBySideCase ("side by side, hands on hips, touching", 0.0, "hands_on_hips");
  c.points = 10000;
  expectNotConfident (c);
}

// A's left arm level, its hand on the right shoulder of a second, slightly different person: the
// labelling takes the pair for one body, the posed template keeps its compactness, and the share of
// the scan it leaves unexplained must flag it (the benchmark's design case of seed 19).
TEST (RobustnessContact, HandOnTheOtherPersonsShoulderIsNotPosedConfidently)
{
  ContactCase c = handOnShoulderCase ("hand on shoulder", Eigen::Vector3d (1, 0, 0), ShapeVariation::random (3, 0.5));
  c.seed = 19;
  expectNotConfident (c);
}

// The control: one person, scanned alike, is posed confidently with every vertex within 10 cm of
// its true place (10 cm: the judge's "limb off its place", contact_pairs.h).
TEST (RobustnessContact, OnePersonAloneIsPosedConfidentlyInPlace)
{
  ContactCase c = aloneCase ("one person, walking", "walking");
  c.points = 10000;
  const ContactOutcome o = poseScene (c);
  EXPECT_TRUE (o.confident ()) << o.message;
  EXPECT_EQ (o.person, 'A');
  EXPECT_LT (o.max_error, 0.10) << "mean " << o.mean_error;
}

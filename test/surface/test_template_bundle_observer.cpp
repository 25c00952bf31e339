// The bundle build's progress hook (template_bundle_observer.h): the steps in order while a guard
// lives, nothing after it, and nested guards restore the outer observer.
#include <autopose/surface/template_bundle.h>
#include <autopose/surface/template_bundle_observer.h>

#include <gtest/gtest.h>

#include "../common/synthetic_meshes.h"

#include <string>
#include <vector>

namespace {

struct Step
{
  std::string name;
  int index;
  int count;
};

} // namespace

TEST (TemplateBundleObserver, ToldEachStepOfABuildInOrder)
{
  std::vector<Step> steps;
  autopose::TemplateBundleOptions options;
  options.control_faces = 400;
  {
    const autopose::ScopedTemplateBundleObserver observe (
        [&steps] (const std::string& name, int i, int n) { steps.push_back ({name, i, n}); });
    autopose::buildTemplateBundle (autopose::test::icosphere (4), options);
  }
  ASSERT_EQ (steps.size (), 3u);
  EXPECT_EQ (steps[0].name, "control mesh");
  EXPECT_EQ (steps[1].name, "volume");
  EXPECT_EQ (steps[2].name, "mean value weights");
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ (steps[static_cast<std::size_t> (i)].index, i + 1);
    EXPECT_EQ (steps[static_cast<std::size_t> (i)].count, 3);
  }
  // The guard is gone: a second build tells nobody.
  autopose::buildTemplateBundle (autopose::test::icosphere (4), options);
  EXPECT_EQ (steps.size (), 3u);
}

TEST (TemplateBundleObserver, NestedGuardsRestoreTheOuterObserver)
{
  int outer = 0, inner = 0;
  const autopose::ScopedTemplateBundleObserver a ([&outer] (const std::string&, int, int) { ++outer; });
  {
    const autopose::ScopedTemplateBundleObserver b ([&inner] (const std::string&, int, int) { ++inner; });
    autopose::notifyTemplateBundleStep ("x", 1, 1);
  }
  autopose::notifyTemplateBundleStep ("y", 1, 1);
  EXPECT_EQ (inner, 1);
  EXPECT_EQ (outer, 1);
}

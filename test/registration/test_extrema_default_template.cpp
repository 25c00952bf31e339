// The rest-pose labelling rule on the default template: each labelled extremity must be the
// simulator's named extremity vertex of the same name (person's own left = +X on this template),
// which checks "upright, toes forward => left = up x forward" against an independent source.
#include <gtest/gtest.h>

#include <autopose/common/default_template.h>
#include <autopose/registration/extrema_matcher.h>
#include <autopose/simulation/skeleton.h>
#include <autopose/surface/mesh_sampling.h>

TEST (ExtremaDefaultTemplate, RestPoseRuleMatchesNamedExtremities)
{
  autopose::TriangleMesh mesh;
  try {
    mesh = autopose::loadDefaultTemplate ();
  }
  catch (const std::exception& e) {
    GTEST_FAIL () << e.what ();
  }
  const autopose::TemplateExtremities named = autopose::findExtremities (mesh, autopose::defaultTemplateSkeleton ());
  const auto truth = named.asArray ();
  const autopose::MeshSamples samples = autopose::sampleMeshUniform (mesh, 20000, 42);
  autopose::registration::ExtremaMatcher m;
  ASSERT_TRUE (m.setTemplate (samples.points, nullptr)) << m.getMessage ();
  const double height = mesh.vertices.col (1).maxCoeff () - mesh.vertices.col (1).minCoeff ();
  const auto& found = m.getTemplateExtremities ();
  for (int e = 0; e < 5; ++e) {
    const Eigen::RowVector3d p = samples.points.row (found.index[static_cast<std::size_t> (e)]);
    // 5 % of height (8 cm): the named vertex is the farthest along the bone, the geodesic peak
    // sits a little off it on round ends; a wrong side is 20+ cm away.
    EXPECT_LT ((p - mesh.vertices.row (truth[static_cast<std::size_t> (e)])).norm (), 0.05 * height)
        << autopose::registration::extremityName (e);
  }
  // The person's left is +X on the default template.
  EXPECT_GT (samples.points (found.index[1], 0), samples.points (found.index[2], 0));
  EXPECT_GT (samples.points (found.index[3], 0), samples.points (found.index[4], 0));
}

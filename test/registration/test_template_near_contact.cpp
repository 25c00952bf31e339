// Issue 21: a template with its hands 15 mm from its thighs (the default reposed by the simulator,
// generated here) must show its five extremities and its up axis, and pose a simulated scan of
// itself. The template's extremity graph runs over the mesh's own edges (buildMeshBodyGraph): a
// graph of its samples alone links hand and thigh across the gap.
#include <autopose/registration/extrema_detection.h>
#include <autopose/registration/extrema_mesh_graph.h>
#include <autopose/registration/posing_pipeline.h>
#include <autopose/registration/template_check.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/surface/mesh_sampling.h>
#include <autopose/surface/template_bundle.h>

#include <gtest/gtest.h>

#include "../../tools/benchmark_surface_templates.h"
#include "simulated_preset_scan.h"

#include <cstdio>
#include <string>

using namespace autopose;
namespace reg = autopose::registration;

namespace {

const TriangleMesh&
nearContactTemplate ()
{
  static const TriangleMesh mesh = [] {
    const PoseableTemplate poseable = PoseableTemplate::fromDefaultTemplate ();
    double gap = 0.0;
    const TriangleMesh m = poseable.posed (tools::detail::handsNearThighs (poseable, 0.015, gap));
    // The case: hands 1-2 cm from the thighs.
    EXPECT_GE (gap, 0.010);
    EXPECT_LE (gap, 0.020);
    return m;
  }();
  return mesh;
}

int
strongGeodesicCandidates (const reg::BodyAnalysis& body, double min_strength)
{
  int strong = 0;
  for (std::size_t c = 0; c < body.candidates.size (); ++c)
    strong += !body.from_embedding[c] && body.strength[c] >= min_strength;
  return strong;
}

} // namespace

TEST (TemplateNearContact, TheMeshGraphKeepsTheHandsApart)
{
  const TriangleMesh& mesh = nearContactTemplate ();
  const MeshSamples samples = sampleMeshUniform (mesh, 20000, 42);
  const reg::ExtremaParameters parameters;
  reg::BodyGraph graph;
  reg::buildMeshBodyGraph (mesh, samples, parameters.graph, graph);
  ASSERT_GT (graph.size (), 1000);
  reg::AnalysisStop over_mesh;
  over_mesh.graph = &graph;
  reg::BodyAnalysis body;
  reg::analyseBody (samples.points, nullptr, parameters, over_mesh, body);
  EXPECT_EQ (strongGeodesicCandidates (body, parameters.min_labelled_strength), 5);
  // The premise: the samples' point graph (a scan's) bridges the 15 mm gap and loses the hands.
  reg::BodyAnalysis points_only;
  reg::analyseBody (samples.points, nullptr, parameters, points_only);
  EXPECT_LT (strongGeodesicCandidates (points_only, parameters.min_labelled_strength), 5);

  const reg::TemplateShapeCheck check = reg::checkTemplateShape (mesh);
  EXPECT_TRUE (check.looks_human) << check.message;
  EXPECT_EQ (check.extremities, 5);
  EXPECT_EQ (check.up_axis, 1);  // the default template is Y up
  EXPECT_EQ (check.up_sign, 1);
}

TEST (TemplateNearContact, PosesAScanOfItself)
{
  const TriangleMesh& mesh = nearContactTemplate ();
  const TemplateBundle bundle = loadOrBuildTemplateBundle (
      mesh, std::string (AUTOPOSE_BINARY_DIR) + "/test_template_near_contact_bundle.bin");
  // The template itself scanned by three cameras (sigma 5 mm, a random rigid motion): the near
  // contact is on both sides. The scan's point graph bridges it, so its hands are not labelled;
  // the labelling's head-and-feet reading (both hands missing) poses it.
  const test::PresetScan s = test::simulatedScanOf (mesh, "three", 7, 0.005);
  const reg::PoseResult r = reg::poseTemplate (bundle, *s.scan);
  ASSERT_EQ (r.status, reg::PoseStatus::posed) << r.reason;
  ASSERT_EQ (r.posed.numVertices (), s.truth.rows ());
  const double vertex_mean = (r.posed.vertices - s.truth).rowwise ().norm ().mean ();
  const double scan_mean = r.scan_to_mesh.mean ();
  // The surface benchmark's bounds for a posed template (its other templates are within them).
  EXPECT_LT (vertex_mean, 0.030);
  EXPECT_LT (scan_mean, 0.010);
  std::printf ("near-contact template posed: vertex error mean %.1f mm, scan-to-mesh mean %.1f mm\n",
               1000.0 * vertex_mean, 1000.0 * scan_mean);
}

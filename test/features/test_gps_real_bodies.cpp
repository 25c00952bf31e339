// GPS embeddings of one person in two poses (vertex i <-> vertex i) agree: AMA "bouncing" (../shared),
// and the default template against itself posed by the simulator from a BVH frame (public).
#include <gtest/gtest.h>

#include "shared_data.h"
#include "generated_humans.h"

#include "embedding_test_utils.h"

#include <autopose/common/mesh_io.h>
#include <autopose/simulation/motion_clip.h>
#include <autopose/simulation/motion_retargeting.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/features/spectral_embedding.h>
#include <autopose/surface/mesh_sampling.h>

#include <fstream>
#include <iostream>
#include <string>
#include <utility>

namespace t = autopose::test;

namespace {

std::string
dataFile (const std::string& name)
{
  return std::string (AUTOPOSE_DATA_DIR) + "/ama_bouncing/" + name;
}

// RMS of the relative change of edge lengths between two meshes of the same connectivity: how
// far the pose change is from an isometry.
double
metricDistortion (const autopose::TriangleMesh& a, const autopose::TriangleMesh& b)
{
  double sum = 0.0;
  for (Eigen::Index f = 0; f < a.numFaces (); ++f)
    for (int k = 0; k < 3; ++k) {
      const int i = a.faces (f, k), j = a.faces (f, (k + 1) % 3);
      const double la = (a.vertices.row (i) - a.vertices.row (j)).norm ();
      const double lb = (b.vertices.row (i) - b.vertices.row (j)).norm ();
      sum += (lb / la - 1.0) * (lb / la - 1.0);
    }
  return std::sqrt (sum / (3.0 * a.numFaces ()));
}

/** The default template and the same mesh in frame 900 of CMU 01_01 (assimp-testmodels),
  * retargeted by the simulator: vertex i <-> vertex i. */
std::pair<autopose::TriangleMesh, autopose::TriangleMesh>
defaultTemplateAndBvhFrame ()
{
  const autopose::PoseableTemplate poseable = autopose::PoseableTemplate::fromDefaultTemplate ();
  const autopose::MotionClip clip = autopose::loadMotionClip (t::kBvhClipPath);
  const autopose::MotionRetargeter motion (poseable, clip);
  return {poseable.restMesh (), poseable.posed (motion.pose (900))};
}

// Same person: the spectra agree to the metric distortion (Dey et al. 2010, the paper's [29]).
void
expectTwoPosesAgree (const autopose::TriangleMesh& source, const autopose::TriangleMesh& target)
{
  ASSERT_EQ (source.numVertices (), target.numVertices ());
  const autopose::SpectralEmbedding a = autopose::computeSpectralEmbedding (source.vertices);
  const autopose::SpectralEmbedding b = autopose::computeSpectralEmbedding (target.vertices);
  ASSERT_EQ (a.num_components, 1);
  ASSERT_EQ (b.num_components, 1);
  // The bound below assumes well separated eigenvalues (otherwise the eigenvectors of the two
  // poses may rotate into each other and only a block alignment makes sense).
  ASSERT_TRUE ((a.eigengaps ().array () > 0.3).all ()) << a.eigengaps ().transpose ();
  ASSERT_TRUE ((b.eigengaps ().array () > 0.3).all ()) << b.eigengaps ().transpose ();
  const double distortion = metricDistortion (source, target);
  testing::Test::RecordProperty ("metric_distortion", std::to_string (distortion));
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR (b.eigenvalues[i] / a.eigenvalues[i], 1.0, 0.2) << "eigenvalue " << i;

  const double rel = t::alignedRelativeRms (a.gps, b.gps, t::degenerateBlocks (3, a.near_degenerate, b.near_degenerate));
  testing::Test::RecordProperty ("relative_rms", std::to_string (rel));
  std::cout << "relative RMS disagreement " << rel << " of the embedding's diameter (metric distortion "
            << distortion << ")\n";
  // Bound: eigenvectors of a near-isometric deformation move by O(distortion / relative gap)
  // (Davis-Kahan). The edge-length distortion (recorded, ~9 % RMS on ama_bouncing) is mostly local
  // (cloth, mesh noise, the skinning at the joints) and averages out of the three smoothest
  // eigenfunctions, the gaps are > 0.3 (asserted): a disagreement of a few per cent of the diameter. 5 % is also what extrema
  // correspondence (paper §2.2) can absorb: the extremities sit at the far tips of the squeezed
  // embedding, tens of per cent of the diameter apart, so each stays nearest its counterpart.
  EXPECT_LT (rel, 0.05);
}

// The template path: 25,000 area-uniform samples of the source; the same barycentric locations
// on the target pose are the ground-truth counterparts. The samples are i.i.d. (noisier than
// mesh vertices, doc/gps.md) but denser; same bound and reasoning as above.
void
expectResampledAgree (const autopose::TriangleMesh& source, const autopose::TriangleMesh& target)
{
  const autopose::MeshSamples samples = autopose::sampleMeshUniform (source, 25000, 42);
  const Eigen::MatrixX3d on_target = autopose::locationsToPoints (target, samples.locations);
  const autopose::SpectralEmbedding a = autopose::computeSpectralEmbedding (samples.points);
  const autopose::SpectralEmbedding b = autopose::computeSpectralEmbedding (on_target);
  ASSERT_EQ (a.used_indices.size (), 25000u);
  ASSERT_EQ (b.used_indices.size (), 25000u);
  const double rel = t::alignedRelativeRms (a.gps, b.gps, t::degenerateBlocks (3, a.near_degenerate, b.near_degenerate));
  testing::Test::RecordProperty ("relative_rms", std::to_string (rel));
  std::cout << "25K samples: relative RMS disagreement " << rel << " of the embedding's diameter\n";
  EXPECT_LT (rel, 0.05);
}

} // namespace

TEST (GPSRealBodies, TwoPosesOfOnePersonAgreeAfterAlignment)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const autopose::TriangleMesh source = autopose::loadMesh (dataFile ("source.obj"));
  ASSERT_EQ (source.numVertices (), 10002);
  expectTwoPosesAgree (source, autopose::loadMesh (dataFile ("whole_target.obj")));
}

TEST (GPSRealBodies, ResampledLikeTheTemplateAgreeToo)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  expectResampledAgree (autopose::loadMesh (dataFile ("source.obj")), autopose::loadMesh (dataFile ("whole_target.obj")));
}

// Resampled only: the default template's own vertices are far from uniform in density (their graph
// falls into over a thousand pieces at the graph radius); the pipeline samples it, as here.
TEST (GPSRealBodies, DefaultTemplateAndABvhFrameResampledAgree)
{
  const auto [rest, posed] = defaultTemplateAndBvhFrame ();
  expectResampledAgree (rest, posed);
}

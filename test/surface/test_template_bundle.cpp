#include <gtest/gtest.h>

#include <autopose/common/default_template.h>
#include <autopose/common/mesh_io.h>
#include <autopose/surface/template_bundle.h>

#include "surface_test_data.h"
#include "generated_humans.h"
#include "../common/synthetic_meshes.h"

#include <cstdio>
#include <fstream>
#include <random>
#include <unistd.h>

using autopose::TemplateBundle;
using autopose::TemplateBundleOptions;
using autopose::TemplateBundleTimings;
using autopose::TriangleMesh;

namespace {

std::string
tempPath (const std::string& name)
{
  return std::string (AUTOPOSE_BINARY_DIR) + "/test_template_bundle_" + std::to_string (::getpid ()) + "_" + name;
}

// The guarantees of issue 6 on a bundle of a template.
void
expectValidBundle (const TemplateBundle& b)
{
  const TriangleMesh& t = b.template_mesh;
  const TriangleMesh& c = b.control_mesh;
  const Eigen::Index n = c.numVertices ();
  // Control surface vertices == tet surface vertices, in order; tet boundary = control faces.
  ASSERT_EQ (b.volume.num_surface_vertices, n);
  EXPECT_TRUE (b.volume.vertices.topRows (n) == c.vertices);
  EXPECT_TRUE (b.volume.surface_faces == c.faces);
  // No inverted or flat tet; volumes add up to the enclosed volume (divergence theorem), exact
  // up to round-off, so the 1e-6 relative has a wide margin.
  const autopose::TetrahedralQuality q = autopose::computeTetrahedralQuality (b.volume);
  EXPECT_EQ (q.non_positive, 0);
  EXPECT_GT (q.min_volume, 0.0);
  const double enclosed = autopose::signedVolume (c);
  EXPECT_NEAR (q.total_volume, enclosed, 1e-6 * enclosed);
  // Weights: rows sum to 1 (float storage: 1e-5), linear precision to 1e-5 of the height
  // (MVC are exact; float storage and the 1e-6-of-the-diagonal snapping near the surface are
  // the only errors).
  ASSERT_EQ (b.weights.weights.rows (), t.numVertices ());
  ASSERT_EQ (b.weights.weights.cols (), n);
  const Eigen::VectorXf sums = b.weights.weights.rowwise ().sum ();
  EXPECT_LT ((sums.array () - 1.0f).abs ().maxCoeff (), 1e-5f);
  const double height = autopose::boundingBoxExtent (t.vertices).maxCoeff ();
  Eigen::MatrixX3d rebuilt;
  b.weights.apply (b.volume.vertices, rebuilt);
  EXPECT_LT ((rebuilt - t.vertices).rowwise ().norm ().maxCoeff (), 1e-5 * height);
  // Any affine map of the control mesh moves the template by the same map (seeded).
  std::mt19937_64 rng (99);
  std::normal_distribution<double> g (0.0, 1.0);
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Identity ();
    for (int i = 0; i < 9; ++i)
      A (i / 3, i % 3) += 0.3 * g (rng);
    const Eigen::RowVector3d shift (g (rng), g (rng), g (rng));
    const Eigen::MatrixX3d control = (b.volume.vertices * A.transpose ()).rowwise () + shift;
    Eigen::MatrixX3d posed;
    b.weights.apply (control, posed);
    const Eigen::MatrixX3d expected = (t.vertices * A.transpose ()).rowwise () + shift;
    EXPECT_LT ((posed - expected).rowwise ().norm ().maxCoeff (), 1e-5 * height * A.norm ());
  }
}

TemplateBundleOptions
smallOptions ()
{
  TemplateBundleOptions o;
  o.control_faces = 400;
  return o;
}

} // namespace

TEST (TemplateBundle, SyntheticBundleKeepsEveryGuarantee)
{
  expectValidBundle (autopose::buildTemplateBundle (autopose::test::icosphere (4), smallOptions ()));
  expectValidBundle (autopose::buildTemplateBundle (autopose::test::torus (96, 32), smallOptions ()));
}

TEST (TemplateBundle, CacheIsLoadedTheSecondTime)
{
  const TriangleMesh t = autopose::test::icosphere (4);
  const std::string path = tempPath ("cache.bin");
  std::remove (path.c_str ());
  TemplateBundleTimings first, second;
  std::string status;
  const TemplateBundle a = autopose::loadOrBuildTemplateBundle (t, path, smallOptions (), &first, &status);
  EXPECT_FALSE (first.from_cache) << status;
  EXPECT_TRUE (std::ifstream (path).good ());
  const TemplateBundle b = autopose::loadOrBuildTemplateBundle (t, path, smallOptions (), &second, &status);
  EXPECT_TRUE (second.from_cache) << status;
  // Loaded bit for bit.
  EXPECT_TRUE (a.control_mesh.vertices == b.control_mesh.vertices);
  EXPECT_TRUE (a.control_mesh.faces == b.control_mesh.faces);
  EXPECT_TRUE (a.volume.vertices == b.volume.vertices);
  EXPECT_TRUE (a.volume.tetrahedra == b.volume.tetrahedra);
  EXPECT_TRUE (a.weights.weights == b.weights.weights);
  EXPECT_TRUE (a.template_mesh.vertices == b.template_mesh.vertices);
  std::remove (path.c_str ());
}

TEST (TemplateBundle, ChangedTemplateOrOptionsAreDetected)
{
  const TriangleMesh t = autopose::test::icosphere (4);
  const std::string path = tempPath ("stale.bin");
  autopose::loadOrBuildTemplateBundle (t, path, smallOptions ());
  TriangleMesh moved = t;
  moved.vertices (7, 1) += 1e-9;  // any change of content, however small
  TemplateBundleTimings timings;
  std::string status;
  const TemplateBundle b = autopose::loadOrBuildTemplateBundle (moved, path, smallOptions (), &timings, &status);
  EXPECT_FALSE (timings.from_cache);
  EXPECT_NE (status.find ("stale"), std::string::npos) << status;
  EXPECT_TRUE (b.template_mesh.vertices == moved.vertices);
  // The rebuilt cache now belongs to the moved template; other options do not match it.
  TemplateBundleOptions other = smallOptions ();
  other.control_faces = 500;
  TemplateBundle unused;
  std::string why;
  EXPECT_FALSE (autopose::loadTemplateBundle (path, autopose::templateBundleKey (moved, other), unused, &why));
  EXPECT_TRUE (autopose::loadTemplateBundle (path, autopose::templateBundleKey (moved, smallOptions ()), unused, &why))
      << why;
  std::remove (path.c_str ());
}

TEST (TemplateBundle, CorruptCacheIsDetectedAndRebuilt)
{
  const TriangleMesh t = autopose::test::icosphere (4);
  const std::uint64_t key = autopose::templateBundleKey (t, smallOptions ());
  const std::string path = tempPath ("corrupt.bin");
  autopose::loadOrBuildTemplateBundle (t, path, smallOptions ());
  std::vector<char> bytes;
  {
    std::ifstream in (path, std::ios::binary);
    bytes.assign (std::istreambuf_iterator<char> (in), std::istreambuf_iterator<char> ());
  }
  ASSERT_GT (bytes.size (), 1000u);
  auto write = [&] (const std::vector<char>& content) {
    std::ofstream out (path, std::ios::binary | std::ios::trunc);
    out.write (content.data (), static_cast<std::streamsize> (content.size ()));
  };
  TemplateBundle b;
  std::string why;
  // One flipped bit in the weights.
  std::vector<char> flipped = bytes;
  flipped[flipped.size () - 1000] ^= 0x10;
  write (flipped);
  EXPECT_FALSE (autopose::loadTemplateBundle (path, key, b, &why));
  EXPECT_NE (why.find ("corrupt"), std::string::npos) << why;
  // Truncated.
  write (std::vector<char> (bytes.begin (), bytes.begin () + static_cast<long> (bytes.size () / 2)));
  EXPECT_FALSE (autopose::loadTemplateBundle (path, key, b, &why));
  // Not a bundle at all.
  write (std::vector<char> (200, 'x'));
  EXPECT_FALSE (autopose::loadTemplateBundle (path, key, b, &why));
  EXPECT_NE (why.find ("not an autopose"), std::string::npos) << why;
  // Missing.
  std::remove (path.c_str ());
  EXPECT_FALSE (autopose::loadTemplateBundle (path, key, b, &why));
  // loadOrBuild rebuilds from a corrupt file and rewrites it whole.
  write (flipped);
  TemplateBundleTimings timings;
  autopose::loadOrBuildTemplateBundle (t, path, smallOptions (), &timings);
  EXPECT_FALSE (timings.from_cache);
  EXPECT_TRUE (autopose::loadTemplateBundle (path, key, b, &why)) << why;
  std::remove (path.c_str ());
}

TEST (TemplateBundle, UnwritableCacheIsAClearError)
{
  EXPECT_THROW (autopose::saveTemplateBundle ("/nonexistent-folder/x.bin", TemplateBundle (), 1), autopose::FileError);
  // loadOrBuild still returns the built bundle and says it was not cached.
  std::string status;
  const TemplateBundle b = autopose::loadOrBuildTemplateBundle (autopose::test::icosphere (3),
                                                                "/nonexistent-folder/x.bin", smallOptions (),
                                                                nullptr, &status);
  EXPECT_GT (b.volume.numTetrahedra (), 0);
  EXPECT_NE (status.find ("not cached"), std::string::npos) << status;
}

TEST (TemplateBundle, EmptyFieldsRoundTrip)
{
  // A bundle with GPS samples (normally empty) keeps them through the cache.
  TemplateBundle b = autopose::buildTemplateBundle (autopose::test::icosphere (3), smallOptions ());
  b.samples.points = Eigen::MatrixX3d::Random (5, 3);
  b.samples.locations.resize (5);
  b.samples.locations[2].face = 7;
  b.samples.locations[2].barycentric << 0.2, 0.3, 0.5;
  b.sample_embedding = Eigen::MatrixXd::Random (5, 4);
  const std::string path = tempPath ("samples.bin");
  autopose::saveTemplateBundle (path, b, 42);
  TemplateBundle c;
  std::string why;
  ASSERT_TRUE (autopose::loadTemplateBundle (path, 42, c, &why)) << why;
  EXPECT_TRUE (c.samples.points == b.samples.points);
  EXPECT_EQ (c.samples.locations[2].face, 7);
  EXPECT_TRUE (c.samples.locations[2].barycentric == b.samples.locations[2].barycentric);
  EXPECT_TRUE (c.sample_embedding == b.sample_embedding);
  EXPECT_EQ (c.sample_eigenvalues.size (), 0);
  std::remove (path.c_str ());
}

TEST (TemplateBundle, DefaultTemplate)
{
  expectValidBundle (autopose::buildTemplateBundle (autopose::loadDefaultTemplate ()));
}

// A second person without ../shared: HUMAN.blend (Z up; every guarantee is relative to its size).
TEST (TemplateBundle, HumanBlend)
{
  expectValidBundle (autopose::buildTemplateBundle (autopose::test::loadHumanBlend ()));
}

TEST (TemplateBundle, AmaBouncingSource)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj");
  expectValidBundle (
      autopose::buildTemplateBundle (autopose::loadMesh (autopose::test::dataFile ("ama_bouncing/source.obj"))));
}

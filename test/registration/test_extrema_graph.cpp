// The stage's speed work must not change its results (doc/correspondence.md step 14): the geodesic
// distances of the indexed-heap Dijkstra against a plain lazy-deletion priority-queue Dijkstra, and
// whole matches run on one thread against the same matches on every thread. Simulated scans of the
// poseable default template seeded as autopose_benchmark_correspondence seeds preset k, among them
// the ones that take the finer-graph paths (crossed arms and a raised knee at sigma 20 mm).
#include "extrema_test_template.h"

#include <gtest/gtest.h>

#include <autopose/registration/extrema_body_graph.h>
#include <autopose/registration/extrema_matcher.h>
#include <autopose/simulation/depth_camera.h>
#include <autopose/simulation/scan_simulation.h>

#include <omp.h>

#include <functional>
#include <limits>
#include <queue>
#include <string>
#include <vector>

using autopose::registration::BodyGraph;
using autopose::registration::ExtremaMatcher;
using autopose::registration::ExtremaPair;

namespace {

using autopose::test::TemplateSetup;
using autopose::test::setup;

/** Complete scan of preset k (the benchmark's seeds), noise sigma in metres. */
Eigen::MatrixX3d
simulate (const std::string& preset, int k, double sigma)
{
  const TemplateSetup& s = setup ();
  const autopose::TriangleMesh posed = s.pt.posed (s.pt.presetPose (preset));
  autopose::ScanOptions options;
  options.point_count = 20000;
  options.noise.sigma = sigma;
  options.seed = static_cast<std::uint64_t> (100 + k);
  options.motion = autopose::randomRigidMotion (static_cast<std::uint64_t> (200 + k));
  return autopose::simulateScan (posed, autopose::cameraPreset ("complete", posed), options).points;
}

/** The textbook Dijkstra (lazy deletion: every improvement pushed), as the stage had it. */
std::vector<double>
referenceDistances (const BodyGraph& g, int source)
{
  std::vector<double> d (static_cast<std::size_t> (g.size ()), std::numeric_limits<double>::infinity ());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  d[static_cast<std::size_t> (source)] = 0.0;
  queue.emplace (0.0, source);
  while (!queue.empty ()) {
    const Item top = queue.top ();
    queue.pop ();
    if (top.first > d[static_cast<std::size_t> (top.second)])
      continue;
    for (int e = g.offsets[static_cast<std::size_t> (top.second)]; e < g.offsets[static_cast<std::size_t> (top.second) + 1]; ++e) {
      const int u = g.targets[static_cast<std::size_t> (e)];
      const double du = top.first + g.lengths[static_cast<std::size_t> (e)];
      if (du < d[static_cast<std::size_t> (u)]) {
        d[static_cast<std::size_t> (u)] = du;
        queue.emplace (du, u);
      }
    }
  }
  return d;
}

struct MatchResult
{
  bool ok = false;
  bool complete = false;
  int nodes = 0;
  std::array<int, 5> index{{-1, -1, -1, -1, -1}};
  std::vector<ExtremaPair> pairs;
};

MatchResult
matchWithThreads (const Eigen::MatrixX3d& scan, int threads)
{
  ExtremaMatcher m;
  autopose::registration::ExtremaParameters p;
  p.threads = threads;
  m.setParameters (p);
  MatchResult r;
  if (m.setTemplate (setup ().samples.points, nullptr)) {
    r.ok = m.match (scan, nullptr, r.pairs);
    r.complete = m.getScanExtremities ().complete;
    r.index = m.getScanExtremities ().index;
    r.nodes = m.getScanAnalysis ().graph.size ();
  }
  return r;
}

} // namespace

// Exact equality, not a tolerance: every label-setting order gives a node the minimum over its
// settled neighbours of (their distance + the edge), each sum rounded once, so the heap may change
// the order of equal keys but not one bit of a distance; the labelling compares distances with
// thresholds, so a last-bit difference could flip a decision.
TEST (ExtremaGraph, GeodesicDistancesEqualTheTextbookDijkstraBitForBit)
{
  autopose::registration::ExtremaParameters p;
  for (double sigma : {0.0, 0.020}) {
    BodyGraph g;
    autopose::registration::buildBodyGraph (simulate ("arms_crossed", 5, sigma), p.graph, g);
    ASSERT_GT (g.size (), 1000) << "sigma " << sigma;
    for (int source : {0, g.size () / 3, g.size () - 1}) {
      std::vector<double> d;
      autopose::registration::geodesicDistances (g, source, d);
      const std::vector<double> ref = referenceDistances (g, source);
      ASSERT_EQ (d.size (), ref.size ());
      int differ = 0;
      for (std::size_t v = 0; v < d.size (); ++v)
        differ += !(d[v] == ref[v]);
      EXPECT_EQ (differ, 0) << "sigma " << sigma << ", source " << source;
    }
  }
}

// The parallel parts (ExtremaParameters::threads: candidate fields, descriptor matching) must give
// exactly the pairs of a single thread: same labelled points, same graph, same pairs in the same order.
// arms_crossed at sigma 20 mm goes through the analysis' finer graph, knee_raised at sigma 20 mm through
// the matcher's contact retry (doc/correspondence.md step 15); walking clean through the normal path.
TEST (ExtremaGraph, OneThreadAndAllThreadsGiveIdenticalPairs)
{
  const struct
  {
    const char* preset;
    int k;
    double sigma;
  } cases[] = {{"walking", 3, 0.0}, {"knee_raised", 4, 0.020}, {"arms_crossed", 5, 0.020}};
  for (const auto& c : cases) {
    const Eigen::MatrixX3d scan = simulate (c.preset, c.k, c.sigma);
    const MatchResult one = matchWithThreads (scan, 1);
    const MatchResult all = matchWithThreads (scan, std::max (2, omp_get_num_procs ()));  // oversubscribed is fine here
    // The crossed arms at sigma 20 mm keep the finer graph (about 8,300 nodes against 4,000): the
    // path this test is about.
    if (std::string (c.preset) == "arms_crossed") {
      EXPECT_GT (one.nodes, 6000);
    }
    EXPECT_EQ (one.ok, all.ok) << c.preset;
    EXPECT_EQ (one.complete, all.complete) << c.preset;
    EXPECT_EQ (one.nodes, all.nodes) << c.preset;
    EXPECT_EQ (one.index, all.index) << c.preset;
    ASSERT_EQ (one.pairs.size (), all.pairs.size ()) << c.preset;
    int differ = 0;
    for (std::size_t i = 0; i < one.pairs.size (); ++i)
      differ += one.pairs[i].source != all.pairs[i].source || one.pairs[i].target != all.pairs[i].target ||
                one.pairs[i].label != all.pairs[i].label || !(one.pairs[i].residual == all.pairs[i].residual);
    EXPECT_EQ (differ, 0) << c.preset;
  }
}

namespace {

/** A hairpin: two parallel 1 m x 0.2 m strips, gap apart along z, joined at x = 0 by a half
  * cylinder; points on a square lattice of the given spacing (exact surface points). */
Eigen::MatrixX3d
hairpin (double gap, double spacing)
{
  std::vector<Eigen::Vector3d> p;
  const double r = 0.5 * gap;
  for (double y = 0.0; y <= 0.2 + 1e-9; y += spacing) {
    for (double x = 0.0; x <= 1.0 + 1e-9; x += spacing) {
      p.emplace_back (x, y, 0.0);
      p.emplace_back (x, y, gap);
    }
    for (double a = spacing / r; a < M_PI - 0.5 * spacing / r; a += spacing / r)
      p.emplace_back (-r * std::sin (a), y, r - r * std::cos (a));
  }
  Eigen::MatrixX3d m (static_cast<Eigen::Index> (p.size ()), 3);
  for (std::size_t i = 0; i < p.size (); ++i)
    m.row (static_cast<Eigen::Index> (i)) = p[i].transpose ();
  return m;
}

/** Graph distance between the nodes of the points nearest a and b. */
double
distanceBetween (const BodyGraph& g, const Eigen::MatrixX3d& points, const Eigen::Vector3d& a, const Eigen::Vector3d& b)
{
  Eigen::Index ia, ib;
  (points.rowwise () - a.transpose ()).rowwise ().squaredNorm ().minCoeff (&ia);
  (points.rowwise () - b.transpose ()).rowwise ().squaredNorm ().minCoeff (&ib);
  std::vector<double> d;
  autopose::registration::geodesicDistances (g, g.node_of_point[static_cast<std::size_t> (ia)], d);
  return d[static_cast<std::size_t> (g.node_of_point[static_cast<std::size_t> (ib)])];
}

} // namespace

// Contact edges (doc/correspondence.md step 15): two sheets closer than the voxel adjacency reaches
// (a forearm against the torso) are linked by graph edges across the air, and the geodesic distance
// from one free end to the other drops from the surface length, 2 x 1 m + pi x gap / 2, to about the
// gap. cutContactEdges must remove that shortcut and keep the surface connected (the fold).
TEST (ExtremaGraph, ContactEdgesAcrossAGapAreCut)
{
  autopose::registration::BodyGraphParameters parameters;
  parameters.target_nodes = 2000;
  // The gap: 1.6 voxels, within the 26-neighbourhood (a cell apart) but wider than the sheets.
  BodyGraph probe;
  autopose::registration::buildBodyGraph (hairpin (0.04, 0.005), parameters, probe);
  const double gap = 1.6 * probe.voxel_size;
  const Eigen::MatrixX3d points = hairpin (gap, 0.005);
  BodyGraph g;
  autopose::registration::buildBodyGraph (points, parameters, g);
  const Eigen::Vector3d end_a (1.0, 0.1, 0.0), end_b (1.0, 0.1, gap);
  const double surface = 2.0 + M_PI * 0.5 * gap;
  const double before = distanceBetween (g, points, end_a, end_b);
  // The shortcut is there: far below the surface length (the test would be empty otherwise).
  ASSERT_LT (before, 0.25 * surface);
  const int cut = autopose::registration::cutContactEdges (points, g, 0.4);
  EXPECT_GT (cut, 0);
  const double after = distanceBetween (g, points, end_a, end_b);
  // Graph geodesics on the 26-neighbourhood lie within about 10 % of the surface length (the
  // zigzag of voxel centroids: longer, never much shorter); no contact edge may be left.
  EXPECT_GT (after, 0.9 * surface);
  EXPECT_LT (after, 1.2 * surface);
  // One sheet alone (the same lattice, no gap): on a plane the midpoint of two surface points lies
  // within spacing / sqrt (2) = 3.5 mm of a point, far below 0.4 voxel (about 9 mm): nothing is cut.
  Eigen::MatrixX3d sheet (static_cast<Eigen::Index> (201 * 41), 3);
  for (int i = 0; i <= 200; ++i)
    for (int j = 0; j <= 40; ++j)
      sheet.row (i * 41 + j) << 0.005 * i, 0.005 * j, 0.0;
  BodyGraph flat;
  autopose::registration::buildBodyGraph (sheet, parameters, flat);
  EXPECT_EQ (autopose::registration::cutContactEdges (sheet, flat, 0.4), 0);
}

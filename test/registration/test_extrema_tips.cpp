// Where the labelled tips land: each labelled scan extremity against the truth of the template's
// extremity sample on the posed body (simulated scans of the poseable default template, exact
// ground truth, made in memory as autopose_benchmark_correspondence makes them). The head is the
// hard one: its dome is flat on top and the simulated poses tilt the neck and the head by up to
// 30 degrees each, so a crown picked along the body's axis (mid-hips to head) landed 2-4 % of
// height from the template's crown in tilted poses, and up to the 5 % criterion with noise.
#include "extrema_test_template.h"

#include <gtest/gtest.h>

#include <autopose/common/triangle_mesh.h>
#include <autopose/registration/extrema_matcher.h>
#include <autopose/simulation/depth_camera.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/scan_simulation.h>
#include <autopose/surface/mesh_sampling.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

using autopose::registration::ExtremaMatcher;
using autopose::registration::ExtremaPair;
using autopose::registration::extremityName;

namespace {

using autopose::test::TemplateSetup;
using autopose::test::setup;

/** Head error (fraction of height) of random pose s at noise sigma (metres) on a complete scan,
  * seeded as the benchmark seeds random pose s; negative when the scan is not labelled with all
  * five. */
double
headError (ExtremaMatcher& m, int s, double sigma, double* voxel_fraction = nullptr)
{
  const TemplateSetup& t = setup ();
  const autopose::TriangleMesh posed = t.pt.posed (t.pt.randomPose (static_cast<std::uint64_t> (1000 + s)));
  autopose::ScanOptions options;
  options.noise.sigma = sigma;
  options.point_count = 20000;
  const std::size_t k = 7 + static_cast<std::size_t> (s);  // the benchmark's index: 7 presets first
  options.seed = 100 + k;
  options.motion = autopose::randomRigidMotion (200 + k);
  const autopose::SimulatedScan scan = autopose::simulateScan (posed, autopose::cameraPreset ("complete", posed), options);
  Eigen::MatrixX3d truth = autopose::locationsToPoints (posed, t.samples.locations);
  truth = (truth * scan.motion.linear ().transpose ()).rowwise () + scan.motion.translation ().transpose ();
  std::vector<ExtremaPair> pairs;
  if (!m.match (scan.points, nullptr, pairs) || !m.getScanExtremities ().complete)
    return -1.0;
  if (voxel_fraction)
    *voxel_fraction = m.getScanAnalysis ().graph.voxel_size / t.height;
  const int si = m.getScanExtremities ().index[0];
  const int ti = m.getTemplateExtremities ().index[0];
  return (scan.clean_points.row (si) - truth.row (ti)).norm () / t.height;
}

} // namespace

// Ten tilted random poses, clean and at sigma = 5 mm (20 scans). Thresholds from the 5 % criterion
// and the method's resolution, not from its output: the labelled point is the representative of a
// graph node (one voxel, about 1.5 % of height here), on the template and on the scan, so one
// voxel is the quantum of a tip's position. Every head must lie one voxel inside the criterion
// (<= 3.5 % of height: a one-node slip must not make it wrong); a crown taken along the body's
// axis instead of the head's puts a tilted head over it. Median: two node quantisations (template
// and scan, each within half a cell diagonal, sqrt(3)/2 voxel, of the point it stands for) bound
// the typical error, <= sqrt(3) voxels (2.7 % of height).
TEST (ExtremaTips, HeadCrownFollowsTheHeadsTilt)
{
  const TemplateSetup& t = setup ();
  ExtremaMatcher m;
  ASSERT_TRUE (m.setTemplate (t.samples.points, nullptr)) << m.getMessage ();
  std::vector<double> errors;
  double voxel = 0.0;
  for (double sigma : {0.0, 0.005})
    for (int s = 0; s < 10; ++s) {
      double v = 0.0;
      const double e = headError (m, s, sigma, &v);
      if (e < 0.0)
        continue;  // labelling failures are the benchmark's figures; this test is about the tip
      voxel = std::max (voxel, v);
      EXPECT_LT (e, 0.035) << "random" << s << " sigma " << sigma << ": head " << e << " of height from its truth";
      errors.push_back (e);
    }
  // Most of them must be labelled for the median to mean something (the benchmark labels all 20).
  ASSERT_GE (errors.size (), 16u);
  std::nth_element (errors.begin (), errors.begin () + static_cast<long> (errors.size () / 2), errors.end ());
  const double median = errors[errors.size () / 2];
  EXPECT_LE (median, std::sqrt (3.0) * voxel) << "median head error " << median << " of height, one voxel is " << voxel;
}

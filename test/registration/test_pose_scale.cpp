// Tests of the similarity pre-alignment's scale (doc/posing.md "Scale of the pre-alignment"):
// the least-squares fit for a given scale, and the pose-invariant scale of the extremity
// geodesics (extremityScale: median ratio) that NonRigidGradientFlowRegistration takes from an
// ExtremaCorrespondenceEstimation, against Umeyama's scale, which wrong pairs bias low.
#include <autopose/common/default_template.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/triangle_mesh.h>
#include <autopose/registration/extrema_correspondence_estimation.h>
#include <autopose/registration/extremity_scale.h>
#include <autopose/registration/gradient_flow_solver.h>
#include <autopose/registration/non_rigid_gradient_flow_registration.h>
#include <autopose/simulation/depth_camera.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/scan_simulation.h>
#include <autopose/surface/mesh_sampling.h>
#include <autopose/surface/template_bundle.h>

#include <gtest/gtest.h>

#include "shared_data.h"

#include <Eigen/Geometry>

#include <pcl/point_types.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>

using namespace autopose;
using Estimation = registration::ExtremaCorrespondenceEstimation<pcl::PointXYZ, pcl::PointXYZ>;

namespace {

double
residual (const Eigen::Matrix4d& T, const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b)
{
  const Eigen::MatrixX3d m = (a * T.block<3, 3> (0, 0).transpose ()).rowwise () + T.block<3, 1> (0, 3).transpose ();
  return (m - b).squaredNorm ();
}

/** The template samples and their estimation, set up as autopose_pose does. */
struct Matching
{
  MeshSamples samples;
  pcl::PointCloud<pcl::PointXYZ>::Ptr source;
  Estimation::Ptr estimation;
};

Matching
makeMatching (const TriangleMesh& tpl)
{
  Matching m;
  m.samples = sampleMeshUniform (tpl, 20000, 42);
  m.source = autopose::pointsToCloud (m.samples.points);
  m.estimation.reset (new Estimation);
  m.estimation->setSourceLocations (m.samples.locations);
  m.estimation->setInputSource (m.source);
  return m;
}

} // namespace

TEST (GradientFlowSolver, FixedScaleSimilarityIsTheLeastSquaresFit)
{
  // 60 pairs of an exact similarity (scale 1.2): for the true scale the fit is exact.
  std::mt19937 rng (11);
  std::uniform_real_distribution<double> u (-1.0, 1.0);
  Eigen::MatrixX3d a (60, 3);
  for (Eigen::Index i = 0; i < a.rows (); ++i)
    a.row (i) << 0.3 * u (rng), u (rng), 0.2 * u (rng);  // body-like spread
  const Eigen::Matrix3d R = Eigen::AngleAxisd (2.0, Eigen::Vector3d (0.2, 1.0, -0.1).normalized ()).toRotationMatrix ();
  const Eigen::RowVector3d t (0.5, -1.0, 2.0);
  const double s = 1.2;
  Eigen::MatrixX3d b = (s * a * R.transpose ()).rowwise () + t;
  const Eigen::Matrix4d T = registration::estimateSimilarityWithScale (a, b, s);
  // Double precision on coordinates ~2: 1e-9 is far above the rounding.
  EXPECT_NEAR ((T.block<3, 3> (0, 0) - s * R).norm (), 0.0, 1e-9);
  EXPECT_NEAR ((T.block<3, 1> (0, 3) - t.transpose ()).norm (), 0.0, 1e-9);

  // Ten pairs re-pointed at random other points (wrong correspondences): they are uncorrelated
  // with their template points, so they shrink the cross-covariance and Umeyama's scale drops
  // (regression dilution) by about the wrong fraction (1/6) -- more than 5 % for sure.
  for (int j = 0; j < 10; ++j)
    b.row (j) = b.row ((j * 7 + 13) % 60);
  const Eigen::Matrix4d U = registration::estimateSimilarity (a, b, true);
  EXPECT_LT ((U.block<3, 3> (0, 0).col (0).norm ()), 0.95 * s);
  // With the scale given, the fit is still the least-squares optimum for it: any small rotation
  // or translation of it increases the residual.
  const Eigen::Matrix4d F = registration::estimateSimilarityWithScale (a, b, s);
  EXPECT_NEAR ((F.block<3, 3> (0, 0).col (0).norm ()), s, 1e-12);
  const double best = residual (F, a, b);
  for (int k = 0; k < 6; ++k)
  {
    Eigen::Matrix4d P = F;
    if (k < 3)
      P.block<3, 3> (0, 0) = Eigen::AngleAxisd (0.01, Eigen::Vector3d::Unit (k)).toRotationMatrix () * F.block<3, 3> (0, 0);
    else
      P (k - 3, 3) += 0.01;
    EXPECT_GT (residual (P, a, b), best) << "perturbation " << k;
  }
  EXPECT_THROW (registration::estimateSimilarityWithScale (a, b, 0.0), InputError);
}

TEST (ExtremityScale, MedianIgnoresAShortcutLimbAndMissingExtremities)
{
  // Template geodesics of a body (head, hands, feet; metres), the scan 1.1 times larger, except
  // that its left hand touches its thigh: the graph shortcuts the four paths through the left hand
  // by 30 % (a contact only ever shortens a graph geodesic). The median of the ten ratios is the
  // true scale (six exact ratios, four low); the ratio of the sums is pulled low.
  Eigen::Matrix<double, 5, 5> t;
  t << 0.0, 1.1, 1.1, 1.85, 1.85,  //
      1.1, 0.0, 1.6, 1.95, 1.95,   //
      1.1, 1.6, 0.0, 1.95, 1.95,   //
      1.85, 1.95, 1.95, 0.0, 1.75, //
      1.85, 1.95, 1.95, 1.75, 0.0;
  Eigen::Matrix<double, 5, 5> s = 1.1 * t;
  for (int j = 0; j < 5; ++j)
    if (j != 1)
      s (1, j) = s (j, 1) = 0.7 * s (1, j);
  const std::array<bool, 5> all{{true, true, true, true, true}};
  EXPECT_NEAR (registration::medianGeodesicScale (t, s, all), 1.1, 1e-12);
  EXPECT_LT (s.sum () / t.sum (), 1.0);  // what the ratio of the sums would give
  // A partial labelling (right foot missing: six pairs, three through the left hand): the median
  // of 3 exact and 3 low ratios lies between them, and without the shortcut it is exact.
  std::array<bool, 5> four = all;
  four[4] = false;
  const double partial = registration::medianGeodesicScale (t, s, four);
  EXPECT_GT (partial, 0.7 * 1.1);
  EXPECT_LT (partial, 1.1 + 1e-12);
  EXPECT_NEAR (registration::medianGeodesicScale (t, 1.1 * t, four), 1.1, 1e-12);
  // Fewer than three usable pairs (two labelled extremities; or unreachable = infinite): no scale.
  EXPECT_EQ (registration::medianGeodesicScale (t, s, {{true, false, false, true, false}}), 0.0);
  s.row (0).setConstant (std::numeric_limits<double>::infinity ());
  s.col (0) = s.row (0).transpose ();
  EXPECT_EQ (registration::medianGeodesicScale (t, s, {{true, false, true, true, false}}), 0.0);
}

TEST (NonRigidGradientFlowRegistration, ExtremityScaleOfTheTemplatesOwnWalkingBody)
{
  // The main job's case (doc/posing.md): the default template's own body walking, three
  // cameras, sigma 5 mm, seeded rigid motion (seed 7). The true scale is 1. Umeyama gave 0.915
  // here; the extremity geodesics are lengths along the body, unchanged by the pose. They are
  // measured on graphs of ~4000 voxel nodes (~2.5 cm apart on a 1.66 m body) between tips found
  // within about a node: over the ten extremity paths (0.8-1.7 m) that is about 2 % at most, so
  // 3 % bounds the error, and it must beat Umeyama's 8.5 % by far.
  const PoseableTemplate poseable = PoseableTemplate::fromDefaultTemplate ();
  const TriangleMesh person = poseable.posed (poseable.presetPose ("walking"));
  ScanOptions opt;
  opt.seed = 7;
  opt.noise.sigma = 0.005;
  opt.motion = randomRigidMotion (7, 1.0);
  const SimulatedScan sim = simulateScan (person, cameraPreset ("three", person, 2.5), opt);
  Matching m = makeMatching (loadDefaultTemplate ());
  m.estimation->setInputTarget (autopose::pointsToCloud (sim.points));
  pcl::Correspondences corr;
  m.estimation->determineCorrespondences (corr);
  ASSERT_TRUE (m.estimation->getTargetExtremities ().complete) << m.estimation->getMessage ();
  EXPECT_NEAR (registration::extremityScale (m.estimation->getMatcher ()), 1.0, 0.03);
}

TEST (NonRigidGradientFlowRegistration, UsesTheExtremityScaleOfItsEstimation)
{
  const std::string data = std::string (AUTOPOSE_DATA_DIR) + "/ama_bouncing/";
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj");
  // The same person in another pose (ama_bouncing, vertex i <-> i), 15 % larger and moved:
  // the true scale is 1.15 exactly.
  const TriangleMesh source = loadMesh (data + "source.obj");
  const TriangleMesh target = loadMesh (data + "whole_target.obj");
  const double s = 1.15;
  const Eigen::Matrix3d R = Eigen::AngleAxisd (0.7, Eigen::Vector3d::UnitY ()).toRotationMatrix ();
  const Eigen::MatrixX3d truth = (s * target.vertices * R.transpose ()).rowwise () + Eigen::RowVector3d (0.4, 0.1, -0.6);
  const auto bundle = std::make_shared<const TemplateBundle> (
      loadOrBuildTemplateBundle (source, std::string (AUTOPOSE_BINARY_DIR) + "/test_pose_scale_bundle.bin"));
  Matching m = makeMatching (source);
  registration::NonRigidGradientFlowRegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
  reg.setTemplateBundle (bundle);
  reg.setInputSource (m.source);
  reg.setInputTarget (autopose::pointsToCloud (truth));
  reg.setCorrespondenceEstimation (m.estimation);
  pcl::PolygonMesh out;
  reg.align (out);
  ASSERT_FALSE (out.polygons.empty ()) << reg.getErrorMessage ();
  // The registration's similarity has exactly the estimation's scale (no Umeyama refit) ...
  EXPECT_NEAR (reg.getResult ().scale, registration::extremityScale (m.estimation->getMatcher ()), 1e-12);
  // ... and that is the true one within the geodesics' 3 % (previous test).
  EXPECT_NEAR (reg.getResult ().scale, s, 0.03 * s);
  // The pose is then recovered as with the template's own size: vertex RMS within the issue's
  // 12 mm target for ama_bouncing, in the scaled units.
  const double rms = std::sqrt ((reg.getPosedTemplate ().vertices - truth).rowwise ().squaredNorm ().mean ());
  EXPECT_LT (rms, 0.012 * s);

  // A scale set in the parameters wins over the estimation's.
  registration::GradientFlowParameters p = reg.getParameters ();
  p.pre_alignment.scale = 1.3;
  p.explicit_flow.max_iterations_per_stage = 20;  // only the pre-alignment is checked
  p.plastic.rounds = 0;
  reg.setParameters (p);
  reg.align (out);
  EXPECT_NEAR (reg.getResult ().scale, 1.3, 1e-12);
}

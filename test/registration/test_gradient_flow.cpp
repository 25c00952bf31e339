// Tests of NonRigidGradientFlowRegistration on real data (ama_bouncing, paper §3.2-3.4) with
// ground-truth correspondences, so that posing is measured apart from the correspondence stage.
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/triangle_mesh.h>
#include <autopose/registration/mesh_distance.h>
#include <autopose/registration/non_rigid_gradient_flow_registration.h>
#include <autopose/surface/template_bundle.h>

#include <gtest/gtest.h>

#include "ground_truth_posing.h"
#include "tet_bar.h"

#include "shared_data.h"

#include <Eigen/Geometry>

#include <pcl/point_types.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <random>

using namespace autopose;
using Registration = registration::NonRigidGradientFlowRegistration<pcl::PointXYZ, pcl::PointXYZ>;

namespace {

using test::groundTruthCorrespondences;
using test::vertexRms;

const std::string kData = std::string (AUTOPOSE_DATA_DIR) + "/ama_bouncing/";

struct Fixture
{
  std::shared_ptr<const TemplateBundle> bundle;
  TriangleMesh target;  // whole_target.obj: vertex i is where source vertex i lands
};

const Fixture&
fixture ()
{
  static Fixture f = [] {
    Fixture x;
    const TriangleMesh source = loadMesh (kData + "source.obj");
    x.target = loadMesh (kData + "whole_target.obj");
    x.bundle = std::make_shared<const TemplateBundle> (loadOrBuildTemplateBundle (
        source, std::string (AUTOPOSE_BINARY_DIR) + "/test_gradient_flow_bundle.bin"));
    return x;
  }();
  return f;
}

} // namespace

TEST (NonRigidGradientFlowRegistration, PosesAmaBouncingWithGroundTruthCorrespondences)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const Fixture& f = fixture ();
  Registration reg;
  pcl::PolygonMesh out;
  test::alignWithGroundTruthPairs (reg, f.bundle, f.target.vertices, out);
  ASSERT_TRUE (reg.hasConverged ()) << reg.getErrorMessage ();
  const TriangleMesh& posed = reg.getPosedTemplate ();
  ASSERT_EQ (posed.numVertices (), f.target.numVertices ());
  EXPECT_EQ (out.polygons.size (), static_cast<std::size_t> (f.bundle->template_mesh.numFaces ()));

  // On the target, and the pose change the similarity pre-alignment leaves mostly removed (the
  // issue's 12 mm vertex target is a benchmark figure, not asserted here).
  test::expectPosedOntoTheTarget (f.bundle->template_mesh.vertices, posed, reg.getFinalTransformation ().cast<double> (),
                                  f.target.vertices);
  // The similarity of two frames of the same person has scale 1 (within 2 %: clothing moves).
  EXPECT_NEAR (reg.getResult ().scale, 1.0, 0.02);
  // Invertible FEM keeps every element the right way out at equilibrium.
  EXPECT_EQ (reg.getNumberOfInvertedTetrahedra (), 0);
  // Energy decreases over each stage (the springs of stage 2 are re-queried, so compare its ends).
  test::expectEnergyDecreasesOverEachStage (reg.getResult ());
  EXPECT_EQ (reg.getControlPointDisplacements ().rows (), f.bundle->volume.numVertices ());
  // 60 exact pairs with distance 0 are not extremity labels (at most five): no roll search.
  EXPECT_TRUE (reg.getResult ().roll_searches.empty ());
  EXPECT_EQ (reg.getResult ().turned_regions, 0);
}

TEST (NonRigidGradientFlowRegistration, IdenticalInputGivesIdenticalOutput)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const Fixture& f = fixture ();
  test::expectIdenticalOutputForIdenticalInput (f.bundle, f.target.vertices);
}

TEST (NonRigidGradientFlowRegistration, RecoversPureRigidMotion)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const Fixture& f = fixture ();
  const TriangleMesh& tpl = f.bundle->template_mesh;
  const Eigen::Matrix3d R = Eigen::AngleAxisd (0.7, Eigen::Vector3d (0.3, 1.0, -0.2).normalized ()).toRotationMatrix ();
  const Eigen::RowVector3d t (0.4, -0.1, 1.5);
  const Eigen::MatrixX3d moved = (tpl.vertices * R.transpose ()).rowwise () + t;
  Registration reg;
  reg.setTemplateBundle (f.bundle);
  reg.setInputTarget (autopose::pointsToCloud (moved));
  reg.setCorrespondences (groundTruthCorrespondences (tpl.numVertices ()));
  pcl::PointCloud<pcl::PointXYZ> out;
  reg.align (out);
  ASSERT_TRUE (reg.hasConverged ());
  // The pre-alignment from exact correspondences is the motion itself.
  const Eigen::Matrix4d T = reg.getFinalTransformation ().cast<double> ();
  EXPECT_LT ((T.block<3, 3> (0, 0) - R).norm (), 1e-4);
  EXPECT_LT ((T.block<3, 1> (0, 3) - t.transpose ()).norm (), 1e-4);
  // The cloud springs then pull control vertices only by how far the control surface lies from
  // the template's vertices: the posed template must stay within half the mean edge length.
  double edge = 0.0;
  for (Eigen::Index i = 0; i < tpl.numFaces (); ++i)
    edge += (tpl.vertices.row (tpl.faces (i, 0)) - tpl.vertices.row (tpl.faces (i, 1))).norm ();
  edge /= tpl.numFaces ();
  EXPECT_LT (vertexRms (reg.getPosedTemplate ().vertices, moved), 0.5 * edge);
  EXPECT_EQ (reg.getNumberOfInvertedTetrahedra (), 0);
}

TEST (NonRigidGradientFlowRegistration, RefusesMissingInputs)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const Fixture& f = fixture ();
  Registration reg;
  pcl::PointCloud<pcl::PointXYZ> out;
  out.push_back (pcl::PointXYZ (1, 2, 3));
  reg.align (out);  // no bundle
  EXPECT_FALSE (reg.hasConverged ());
  EXPECT_TRUE (out.empty ());
  reg.setTemplateBundle (f.bundle);
  reg.setInputTarget (autopose::pointsToCloud (f.target.vertices));
  reg.align (out);  // no correspondences
  EXPECT_FALSE (reg.hasConverged ());
  EXPECT_NE (reg.getErrorMessage ().find ("correspondences"), std::string::npos);
  pcl::CorrespondencesPtr two (new pcl::Correspondences);
  two->emplace_back (0, 0, 0.0f);
  two->emplace_back (1, 1, 0.0f);
  reg.setCorrespondences (two);
  reg.align (out);  // too few
  EXPECT_FALSE (reg.hasConverged ());
  EXPECT_TRUE (out.empty ());
}

namespace {

double
meanEdgeLength (const TriangleMesh& m)
{
  double edge = 0.0;
  for (Eigen::Index i = 0; i < m.numFaces (); ++i)
    edge += (m.vertices.row (m.faces (i, 0)) - m.vertices.row (m.faces (i, 1))).norm ();
  return edge / static_cast<double> (m.numFaces ());
}

} // namespace

TEST (NonRigidGradientFlowRegistration, RecoversTheScaleOfAScaledCopy)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const Fixture& f = fixture ();
  const TriangleMesh& tpl = f.bundle->template_mesh;
  const double s = 1.25;
  const Eigen::Matrix3d R = Eigen::AngleAxisd (-0.4, Eigen::Vector3d (0.1, 1.0, 0.3).normalized ()).toRotationMatrix ();
  const Eigen::RowVector3d t (-0.3, 0.2, 0.8);
  const Eigen::MatrixX3d scaled = (s * tpl.vertices * R.transpose ()).rowwise () + t;
  Registration reg;
  reg.setTemplateBundle (f.bundle);
  reg.setInputTarget (autopose::pointsToCloud (scaled));
  reg.setCorrespondences (groundTruthCorrespondences (tpl.numVertices ()));
  pcl::PointCloud<pcl::PointXYZ> out;
  reg.align (out);
  ASSERT_TRUE (reg.hasConverged ()) << reg.getErrorMessage ();
  // Exact pairs of an exact similarity: Umeyama returns it, up to the float32 rounding of the
  // clouds (relative 1e-7 of coordinates ~2 m): 1e-5 leaves a wide margin.
  EXPECT_NEAR (reg.getResult ().scale, s, 1e-5);
  // The FEM rest shape is the scaled template, so nothing fights the size: the posed template
  // stays within half a (scaled) mean edge of the copy, as for a pure rigid motion.
  EXPECT_LT (vertexRms (reg.getPosedTemplate ().vertices, scaled), 0.5 * s * meanEdgeLength (tpl));
  EXPECT_EQ (reg.getNumberOfInvertedTetrahedra (), 0);
}

TEST (NonRigidGradientFlowRegistration, PlasticRoundsAbsorbASizeChange)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const Fixture& f = fixture ();
  const TriangleMesh& tpl = f.bundle->template_mesh;
  // A person 8 % larger, posed with a RIGID pre-alignment: only the deformation can take up the
  // size. With the template's own rest shape the (nearly incompressible) elastic energy resists
  // the growth; the plastic rounds accept it round by round (stretch bound 1.6 > 1.08).
  const Eigen::RowVector3d c = tpl.vertices.colwise ().mean ();
  const Eigen::MatrixX3d larger = ((tpl.vertices.rowwise () - c) * 1.08).rowwise () + c;
  double fit[2];
  int rounds[2] = {0, 3};
  for (int k = 0; k < 2; ++k)
  {
    Registration reg;
    registration::GradientFlowParameters p = reg.getParameters ();
    p.pre_alignment.estimate_scale = false;
    p.plastic.rounds = rounds[k];
    reg.setParameters (p);
    registration::SurfaceDetailParameters no_detail;
    no_detail.rounds = 0;  // the flow's own fit: the detail step would close the gap either way
    reg.setSurfaceDetail (no_detail);
    reg.setTemplateBundle (f.bundle);
    reg.setInputTarget (autopose::pointsToCloud (larger));
    reg.setCorrespondences (groundTruthCorrespondences (tpl.numVertices ()));
    pcl::PointCloud<pcl::PointXYZ> out;
    reg.align (out);
    ASSERT_TRUE (reg.hasConverged ()) << "plastic rounds " << rounds[k];
    EXPECT_EQ (reg.getResult ().plastic_rounds, rounds[k]);
    // Local shape stays regular: no inverted element with or without the rounds.
    EXPECT_EQ (reg.getNumberOfInvertedTetrahedra (), 0) << "plastic rounds " << rounds[k];
    fit[k] = registration::summarizeDistances (registration::pointToMeshDistances (reg.getPosedTemplate (), larger), 0.01)
                 .mean;
  }
  // Each round restarts the elastic energy from the converged shape, so the remaining gap must
  // shrink: after three rounds at most half of the single-stage residual (a round that gained
  // nothing would leave it unchanged).
  EXPECT_LT (fit[1], 0.5 * fit[0]) << "without rounds " << fit[0] << ", with " << fit[1];
}

TEST (NonRigidGradientFlowRegistration, RejectsCorrespondencesWithLargeResiduals)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const Fixture& f = fixture ();
  const TriangleMesh& tpl = f.bundle->template_mesh;
  // 60 exact pairs of a rigidly moved template, 6 of them re-pointed at the vertex farthest from
  // their own (a body length away): after the initial alignment their springs are far from home
  // while the exact ones sit within the control mesh's offset from the template (a few mm), so
  // median + 3 MAD separates them. By construction at most half can be dropped.
  pcl::CorrespondencesPtr c = groundTruthCorrespondences (tpl.numVertices ());
  // As extension pairs: a positive descriptor mismatch (distance 0 marks the labelled
  // extremities, which the rejection never drops: RaisesBothArmsOfTheDefaultTemplate).
  for (auto& pair : *c)
    pair.distance = 0.01f;
  for (int j = 0; j < 6; ++j)
  {
    Eigen::Index far;
    (tpl.vertices.rowwise () - tpl.vertices.row ((*c)[j].index_query)).rowwise ().squaredNorm ().maxCoeff (&far);
    (*c)[j].index_match = static_cast<int> (far);
  }
  Registration reg;
  registration::GradientFlowParameters p = reg.getParameters ();
  p.pre_alignment.estimate_scale = false;  // the similarity of 54 exact pairs + 6 wild ones is still near rigid,
  p.plastic.rounds = 0;      // but this test is about the rejection alone
  reg.setParameters (p);
  reg.setTemplateBundle (f.bundle);
  reg.setInputTarget (autopose::pointsToCloud (tpl.vertices));
  reg.setCorrespondences (c);
  pcl::PointCloud<pcl::PointXYZ> out;
  reg.align (out);
  ASSERT_FALSE (out.empty ()) << reg.getErrorMessage ();
  EXPECT_GE (reg.getResult ().rejected_correspondences, 6);
  EXPECT_LE (reg.getResult ().rejected_correspondences, 30);
  // With the wild pairs gone, the template (the scan itself) is recovered: within one mean edge.
  EXPECT_LT (vertexRms (reg.getPosedTemplate ().vertices, tpl.vertices), meanEdgeLength (tpl));

  // The same pairs marked as labelled extremities (distance 0) are all kept. The rejection is
  // decided after the first pass, so a short flow is enough to see it.
  for (auto& pair : *c)
    pair.distance = 0.0f;
  p.explicit_flow.max_iterations_per_stage = 200;
  reg.setParameters (p);
  reg.setCorrespondences (c);
  reg.align (out);
  ASSERT_FALSE (out.empty ()) << reg.getErrorMessage ();
  EXPECT_EQ (reg.getResult ().rejected_correspondences, 0);
}

TEST (GradientFlowSolver, PlasticRoundsBendABarWithoutInverting)
{
  // Synthetic bend: an 8-unit bar bent by 90 degrees (no data folder needed). The scan is its
  // bent surface sampled every 0.25; 9 correspondences along one edge.
  const int n = 8;
  const TetrahedralMesh bar = test::makeTetBarMesh (n);
  const double R = n / (0.5 * M_PI);
  const Eigen::MatrixX3d scan = test::bentBarScan (n, R);
  Eigen::MatrixX3d src (n + 1, 3), dst (n + 1, 3);
  const Eigen::MatrixX3d bent = test::bentBarVertices (bar.vertices, R);
  for (int k = 0; k <= n; ++k)
  {
    src.row (k) = bar.vertices.row (4 * k);
    dst.row (k) = bent.row (4 * k);
  }
  double error[2];
  const int rounds[2] = {0, 3};
  for (int r = 0; r < 2; ++r)
  {
    registration::GradientFlowSolver solver;
    registration::GradientFlowParameters p;
    p.pre_alignment.estimate_scale = false;  // the bend changes the pairs' spread, not the size
    p.plastic.rounds = rounds[r];
    p.rejection.recheck_distance = 0.0;  // the rounds alone (a re-check's second flow takes a round's place)
    solver.setParameters (p);
    solver.setControlVolume (bar);
    solver.setTarget (scan);
    solver.setCorrespondences (src, dst);
    registration::GradientFlowResult result;
    solver.solve (result);
    // Invertible FEM at every equilibrium, and rest states that are never inverted: no element
    // ends inside out, with or without the rounds.
    EXPECT_EQ (result.inverted_tetrahedra, 0) << "plastic rounds " << rounds[r];
    EXPECT_EQ (result.plastic_rounds, rounds[r]);
    // Fit: mean distance of the bar's vertices to the nearest scan point (sliding along the bar
    // is invisible to the springs, so the vertex-to-vertex error would not judge the fit).
    double sum = 0.0;
    for (Eigen::Index v = 0; v < result.positions.rows (); ++v)
      sum += std::sqrt ((scan.rowwise () - result.positions.row (v)).rowwise ().squaredNorm ().minCoeff ());
    error[r] = sum / static_cast<double> (result.positions.rows ());
  }
  // The rounds restart the elastic energy from each converged bend, so the bar must get closer
  // to the bent shape than with a single cloud stage (which the elastic energy holds back).
  EXPECT_LT (error[1], error[0]) << "single stage " << error[0] << ", three rounds " << error[1];
  // ... and within half the scan's sampling step (0.25) of it: a vertex on the bent surface is
  // at most 0.18 (half a diagonal) from a sample and at 0 on the sample grid where it started.
  EXPECT_LT (error[1], 0.125);
}

TEST (GradientFlowSolver, APausedSolveResumesToTheWholeSolveBitForBit)
{
  // The race pauses a reading after its first cloud stage and resumes it when it stays in: the
  // solve is deterministic, so the resumed result must be the whole solve's exactly, and the pause
  // must be the whole solve's state at the end of its first cloud stage.
  const int n = 8;
  const TetrahedralMesh bar = test::makeTetBarMesh (n);
  const double R = n / (0.5 * M_PI);
  const Eigen::MatrixX3d scan = test::bentBarScan (n, R);
  const Eigen::MatrixX3d bent = test::bentBarVertices (bar.vertices, R);
  Eigen::MatrixX3d src (n + 1, 3), dst (n + 1, 3);
  for (int k = 0; k <= n; ++k)
  {
    src.row (k) = bar.vertices.row (4 * k);
    dst.row (k) = bent.row (4 * k);
  }
  registration::GradientFlowParameters p;
  p.pre_alignment.estimate_scale = false;
  p.plastic.rounds = 2;
  registration::GradientFlowSolver solver;
  solver.setParameters (p);
  solver.setControlVolume (bar);
  solver.setTarget (scan);
  solver.setCorrespondences (src, dst);
  registration::GradientFlowResult paused;
  EXPECT_THROW (solver.resume (paused), InputError);  // nothing paused yet
  // The whole solve, its cage recorded at the last iteration of its first cloud stage.
  Eigen::MatrixX3d first_cloud_stage_end;
  bool cloud_stage_ended = false;
  solver.setObserver ([&] (const registration::GradientFlowIterationInfo& info, const Eigen::MatrixX3d& x) {
    if (info.stage == 2 && !cloud_stage_ended)
      first_cloud_stage_end = x;
    else if (info.stage != 2 && first_cloud_stage_end.rows () > 0)
      cloud_stage_ended = true;
  });
  registration::GradientFlowResult whole;
  solver.solve (whole);
  // The re-check drops pairs here and flows again in the place of one round: the resumed part
  // covers the re-check, its flows and a plastic round.
  ASSERT_GE (whole.plastic_rounds, 1);
  ASSERT_GT (first_cloud_stage_end.rows (), 0);
  solver.setObserver (registration::GradientFlowSolver::Observer ());
  solver.solveToFirstCloudStage (paused);
  EXPECT_EQ (paused.positions, first_cloud_stage_end);
  EXPECT_EQ (paused.plastic_rounds, 0);
  EXPECT_TRUE (std::isnan (paused.final_energy));
  registration::GradientFlowResult resumed;
  solver.resume (resumed);
  EXPECT_EQ (resumed.positions, whole.positions);
  EXPECT_EQ (resumed.energy_history, whole.energy_history);
  EXPECT_EQ (resumed.final_energy, whole.final_energy);
  EXPECT_EQ (resumed.plastic_rounds, whole.plastic_rounds);
  EXPECT_THROW (solver.resume (resumed), InputError);  // a pause resumes once
}

TEST (NonRigidGradientFlowRegistration, AveragesTheCloudAnchorsOnANoisyScan)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const Fixture& f = fixture ();
  // The full ama_bouncing target with Gaussian noise of 20 mm per coordinate (seeded), exact
  // pairs. With cloud_neighbours = 8 each mesh->cloud anchor is the mean of 8 nearest scan
  // points, whose noise is ~sqrt (8) smaller than a single point's, so the posed template must
  // be closer to the truth than with the nearest point alone (the paper's, the default).
  std::mt19937 rng (21);
  std::normal_distribution<double> g (0.0, 0.020);
  Eigen::MatrixX3d noisy = f.target.vertices;
  for (Eigen::Index i = 0; i < noisy.rows (); ++i)
    for (int c = 0; c < 3; ++c)
      noisy (i, c) += g (rng);
  double rms[2];
  const int k[2] = {8, 1};
  for (int r = 0; r < 2; ++r)
  {
    Registration reg;
    registration::GradientFlowParameters p = reg.getParameters ();
    p.springs.cloud_neighbours = k[r];
    reg.setParameters (p);
    registration::SurfaceDetailParameters detail;
    detail.rounds = 0;  // the cloud stage alone
    reg.setSurfaceDetail (detail);
    reg.setTemplateBundle (f.bundle);
    reg.setInputTarget (autopose::pointsToCloud (noisy));
    reg.setCorrespondences (groundTruthCorrespondences (f.target.numVertices ()));
    pcl::PointCloud<pcl::PointXYZ> out;
    reg.align (out);
    ASSERT_FALSE (out.empty ()) << reg.getErrorMessage ();
    rms[r] = vertexRms (reg.getPosedTemplate ().vertices, f.target.vertices);
  }
  EXPECT_LT (rms[0], rms[1]) << "8 points " << rms[0] << ", nearest " << rms[1];
}

TEST (NonRigidGradientFlowRegistration, RecheckDropsPairsTheScanDisagreesWith)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const Fixture& f = fixture ();
  const TriangleMesh& tpl = f.bundle->template_mesh;
  // ama_bouncing source -> whole_target with 60 exact pairs, 12 of them made loose like the
  // extrema stage's extension pairs: re-pointed at a target vertex 12-20 cm from the right one
  // (2-3x the re-check distance 0.03 L ~ 6 cm). After the first cloud stage the scan has placed
  // the body (exact pairs: vertex error ~5 mm mean, 17 mm p95 in the benchmark's GT rows, far
  // under 6 cm), so the loose pairs are the ones far from home: all 12 go, by the robust
  // rejection after the rough pass or by the re-check.
  pcl::CorrespondencesPtr c = groundTruthCorrespondences (tpl.numVertices ());
  for (auto& pair : *c)
    pair.distance = 0.01f;  // extension pairs (distance 0 = labelled extremities, never dropped)
  int loose = 0;
  for (int j = 0; j < 60 && loose < 12; j += 5)
  {
    const Eigen::RowVector3d p = f.target.vertices.row ((*c)[j].index_match);
    const Eigen::VectorXd d = (f.target.vertices.rowwise () - p).rowwise ().norm ();
    Eigen::Index best = -1;
    for (Eigen::Index i = 0; i < d.size (); ++i)
      if (d[i] > 0.12 && d[i] < 0.20 && (best < 0 || std::abs (d[i] - 0.16) < std::abs (d[best] - 0.16)))
        best = i;
    ASSERT_GE (best, 0);
    (*c)[j].index_match = static_cast<int> (best);
    ++loose;
  }
  const pcl::PointCloud<pcl::PointXYZ>::Ptr scan = autopose::pointsToCloud (f.target.vertices);
  double rms[2];
  int dropped[2];
  for (int on = 0; on < 2; ++on)
  {
    Registration reg;
    registration::GradientFlowParameters p = reg.getParameters ();
    if (!on)
      p.rejection.recheck_distance = 0.0;
    reg.setParameters (p);
    reg.setTemplateBundle (f.bundle);
    reg.setInputTarget (scan);
    reg.setCorrespondences (c);
    pcl::PointCloud<pcl::PointXYZ> out;
    reg.align (out);
    ASSERT_FALSE (out.empty ()) << reg.getErrorMessage ();
    rms[on] = vertexRms (reg.getPosedTemplate ().vertices, f.target.vertices);
    dropped[on] = reg.getResult ().rejected_correspondences + reg.getResult ().rechecked_correspondences;
    if (on)
    {
      EXPECT_FALSE (reg.getResult ().recheck_reverted);
    }
  }
  // All loose ones, and at most 3 of the 48 exact ones (the fingers' few percent of vertices err
  // more than the 17 mm p95, so an exact pair there may lie past 6 cm after the first cloud stage).
  EXPECT_GE (dropped[1], loose);
  EXPECT_LE (dropped[1], loose + 3);
  EXPECT_LT (dropped[0], loose) << "the robust rejection alone finds them all: this test would show nothing";
  // Without them the flow is pulled by fewer wrong springs: closer to the truth than without the re-check.
  EXPECT_LT (rms[1], rms[0]) << "re-check " << rms[1] << ", without " << rms[0];
}

TEST (NonRigidGradientFlowRegistration, RecheckAcrossSurfaceKeepsPairsSlidAlongTheSurface)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const Fixture& f = fixture ();
  const TriangleMesh& tpl = f.bundle->template_mesh;
  // The target's area-weighted vertex normals.
  Eigen::MatrixX3d normal = Eigen::MatrixX3d::Zero (f.target.numVertices (), 3);
  for (Eigen::Index t = 0; t < f.target.faces.rows (); ++t)
  {
    const Eigen::RowVector3d a = f.target.vertices.row (f.target.faces (t, 0)), b = f.target.vertices.row (f.target.faces (t, 1)),
                             c = f.target.vertices.row (f.target.faces (t, 2));
    const Eigen::RowVector3d n = (b - a).cross (c - a);
    for (int k = 0; k < 3; ++k)
      normal.row (f.target.faces (t, k)) += n;
  }
  normal.rowwise ().normalize ();
  // 60 exact pairs, 12 of them slid along the surface like a limb's pairs displaced along the limb:
  // re-pointed at a target vertex 8-12 cm away (past the re-check distance 0.03 L ~ 6 cm, inside
  // the outlier distance 0.08 L ~ 16 cm) whose offset lies within 1 cm of the tangent plane.
  pcl::CorrespondencesPtr c = groundTruthCorrespondences (tpl.numVertices ());
  for (auto& pair : *c)
    pair.distance = 0.01f;  // extension pairs (distance 0 = labelled extremities, never dropped)
  int slid = 0;
  for (int j = 0; j < 60 && slid < 12; j += 5)
  {
    const Eigen::RowVector3d p = f.target.vertices.row ((*c)[j].index_match), n = normal.row ((*c)[j].index_match);
    Eigen::Index best = -1;
    for (Eigen::Index i = 0; i < f.target.numVertices (); ++i)
    {
      const Eigen::RowVector3d d = f.target.vertices.row (i) - p;
      if (d.norm () > 0.08 && d.norm () < 0.12 && std::abs (d.dot (n)) < 0.01 && (best < 0 || std::abs (d.norm () - 0.1) < std::abs ((f.target.vertices.row (best) - p).norm () - 0.1)))
        best = i;
    }
    if (best < 0)
      continue;
    (*c)[j].index_match = static_cast<int> (best);
    ++slid;
  }
  ASSERT_GE (slid, 8);
  const pcl::PointCloud<pcl::PointXYZ>::Ptr scan = autopose::pointsToCloud (f.target.vertices);
  int rechecked[2];
  for (int across = 0; across < 2; ++across)
  {
    Registration reg;
    registration::GradientFlowParameters p = reg.getParameters ();
    p.rejection.recheck_across_surface = across != 0;
    reg.setParameters (p);
    reg.setTemplateBundle (f.bundle);
    reg.setInputTarget (scan);
    reg.setCorrespondences (c);
    pcl::PointCloud<pcl::PointXYZ> out;
    reg.align (out);
    ASSERT_FALSE (out.empty ()) << reg.getErrorMessage ();
    rechecked[across] = reg.getResult ().rechecked_correspondences;
  }
  // The whole residual of a slid pair is ~10 cm once the scan has placed the body (exact pairs:
  // ~17 mm p95), so the whole-distance test drops them; across the surface it is under the 1 cm of
  // the construction + the pose error, far under 6 cm, so the across-surface test keeps them (at
  // most 3 exact pairs may go, the fingers' allowance of RecheckDropsPairsTheScanDisagreesWith).
  EXPECT_GE (rechecked[0], slid / 2) << "the whole-distance re-check keeps the slid pairs: this test would show nothing";
  EXPECT_LE (rechecked[1], 3) << "dropped " << rechecked[1] << " with the across-surface test, " << rechecked[0] << " without";
}

TEST (NonRigidGradientFlowRegistration, NormalLineRuleKeepsTheUnseenSideOfASingleView)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const Fixture& f = fixture ();
  const TriangleMesh& tpl = f.bundle->template_mesh;
  const TriangleMesh& target = f.target;
  // A single view of whole_target: the vertices whose normal faces the camera direction (no
  // occlusion test; the rim and the unseen back are what matters). The truth is whole_target.
  Eigen::MatrixX3d vn;
  areaWeightedVertexNormals (target, vn);
  const Eigen::RowVector3d view (0.0, 0.0, 1.0);
  std::vector<int> seen_index (target.numVertices (), -1);
  std::vector<Eigen::RowVector3d> seen;
  for (Eigen::Index i = 0; i < target.numVertices (); ++i)
    if (vn.row (i).dot (view) > 0.2 * vn.row (i).norm ())
    {
      seen_index[i] = static_cast<int> (seen.size ());
      seen.push_back (target.vertices.row (i));
    }
  Eigen::MatrixX3d points (seen.size (), 3);
  for (std::size_t i = 0; i < seen.size (); ++i)
    points.row (i) = seen[i];
  // Exact pairs on the seen side only (posing measured apart from the correspondence stage).
  pcl::CorrespondencesPtr c (new pcl::Correspondences);
  const pcl::CorrespondencesPtr candidates = groundTruthCorrespondences (tpl.numVertices (), 200);
  for (const auto& pair : *candidates)
    if (seen_index[pair.index_query] >= 0 && c->size () < 60)
      c->emplace_back (pair.index_query, seen_index[pair.index_query], 0.0f);
  ASSERT_GE (c->size (), 30u);
  double rms[2];
  for (int on = 0; on < 2; ++on)
  {
    Registration reg;
    registration::GradientFlowParameters p = reg.getParameters ();
    if (!on)
      p.springs.cloud_normal_angle = 90.0;  // off: the paper's nearest point, wherever it lies
    reg.setParameters (p);
    registration::SurfaceDetailParameters no_detail;
    no_detail.rounds = 0;  // the flow's own result (the cage's MVC image)
    reg.setSurfaceDetail (no_detail);
    reg.setTemplateBundle (f.bundle);
    reg.setInputTarget (autopose::pointsToCloud (points));
    reg.setCorrespondences (c);
    pcl::PointCloud<pcl::PointXYZ> out;
    reg.align (out);
    ASSERT_FALSE (out.empty ()) << reg.getErrorMessage ();
    rms[on] = vertexRms (reg.getPosedTemplate ().vertices, target.vertices);
  }
  std::printf ("single view: vertex RMS with the rule %.4f, without %.4f\n", rms[1], rms[0]);
  // The rule only removes springs to points off the normal line, so on the unseen side the body
  // keeps its elastic shape instead of being drawn to the rim: closer to the truth (measured
  // 44 against 56 mm RMS; this view is mostly the body's side, hence the large errors of both).
  EXPECT_LT (rms[1], rms[0]);
}

// Tests of the Newton solver of the posing energy (pose_energy.h): projected FEM Hessians, the
// energy's gradient, the step's line search, and the solver against the explicit flow. Synthetic
// bars only (no data folder).
#include <autopose/registration/gradient_flow_solver.h>
#include <autopose/registration/invertible_fem.h>
#include <autopose/registration/pose_energy.h>

#include <gtest/gtest.h>

#include "tet_bar.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <random>

using namespace autopose;
using namespace autopose::registration;

namespace {

Eigen::MatrixX3d
jitter (const Eigen::MatrixX3d& x, double amplitude, unsigned seed)
{
  std::mt19937 rng (seed);
  std::uniform_real_distribution<double> u (-amplitude, amplitude);
  Eigen::MatrixX3d y = x;
  for (Eigen::Index i = 0; i < y.rows (); ++i)
    for (int k = 0; k < 3; ++k)
      y (i, k) += u (rng);
  return y;
}

/** Samples of the bar: each a random convex combination of 3 vertices of one tet (seeded). */
SampleWeights
randomSamples (const TetrahedralMesh& bar, int count, unsigned seed)
{
  std::mt19937 rng (seed);
  std::uniform_int_distribution<int> tet (0, static_cast<int> (bar.numTetrahedra ()) - 1);
  std::uniform_real_distribution<double> u (0.05, 1.0);
  SampleWeights W;
  W.start.push_back (0);
  for (int r = 0; r < count; ++r)
  {
    const int t = tet (rng);
    double w[3] = {u (rng), u (rng), u (rng)};
    const double sum = w[0] + w[1] + w[2];
    for (int k = 0; k < 3; ++k)
    {
      W.col.push_back (bar.tetrahedra (t, k));
      W.w.push_back (w[k] / sum);
    }
    W.start.push_back (static_cast<int> (W.w.size ()));
  }
  return W;
}

/** Springs of every kind, anchored near a bent copy of the bar. */
FrozenSprings
someSprings (const TetrahedralMesh& bar, const SampleWeights& W, double R)
{
  FrozenSprings s;
  s.reset (bar.numVertices (), W.rows ());
  const Eigen::MatrixX3d bent = test::bentBarVertices (bar.vertices, R);
  for (Eigen::Index v = 0; v < bar.numVertices (); v += 4)
  {
    s.vertex_k[v] = 0.5;
    s.vertex_b.row (v) = 0.5 * bent.row (v);
    s.vertex_c[v] = 0.5 * bent.row (v).squaredNorm ();
  }
  Eigen::MatrixX3d anchors;
  W.apply (bent, anchors);
  s.falloff_sigma2 = 0.25;
  for (Eigen::Index r = 0; r < W.rows (); ++r)
  {
    s.falloff_w[r] = 0.2;
    s.falloff_anchor.row (r) = anchors.row (r);
    if (r % 2 == 0)
    {
      s.sample_k[r] = 0.1;
      s.sample_b.row (r) = 0.1 * anchors.row (r);
      s.sample_c[r] = 0.1 * anchors.row (r).squaredNorm ();
    }
  }
  return s;
}

} // namespace

TEST (InvertibleFEMHessian, MatchesFiniteDifferencesOfTheForcesWhereNothingIsProjected)
{
  // Uniformly stretched by 1.2 and turned: every twist, flip and stretch curvature is positive
  // (stress 2 mu 0.2 + lambda 0.6 > 0 in every direction), so the projection leaves the exact
  // Hessian, which must be the derivative of the forces.
  const TetrahedralMesh bar = test::makeTetBarMesh (3);
  InvertibleFEM fem;
  fem.setRestShape (bar);
  const Eigen::Matrix3d R = Eigen::AngleAxisd (0.7, Eigen::Vector3d (1.0, 2.0, -0.5).normalized ()).toRotationMatrix ();
  const Eigen::MatrixX3d x = jitter (1.2 * bar.vertices * R.transpose (), 0.01, 5);
  std::vector<Eigen::Matrix<double, 12, 12>, Eigen::aligned_allocator<Eigen::Matrix<double, 12, 12>>> H;
  fem.computeProjectedHessians (x, H);
  ASSERT_EQ (H.size (), static_cast<std::size_t> (bar.numTetrahedra ()));
  // Assemble K dx for a random dx and compare with -(f (x + h dx) - f (x - h dx)) / 2h.
  const Eigen::MatrixX3d dx = jitter (Eigen::MatrixX3d::Zero (x.rows (), 3), 1.0, 9);
  Eigen::MatrixX3d kdx = Eigen::MatrixX3d::Zero (x.rows (), 3);
  const Eigen::MatrixX4i& tets = fem.getTetrahedra ();
  for (Eigen::Index t = 0; t < tets.rows (); ++t)
  {
    Eigen::Matrix<double, 12, 1> local;
    for (int a = 0; a < 4; ++a)
      local.segment<3> (3 * a) = dx.row (tets (t, a)).transpose ();
    const Eigen::Matrix<double, 12, 1> out = H[static_cast<std::size_t> (t)] * local;
    for (int a = 0; a < 4; ++a)
      kdx.row (tets (t, a)) += out.segment<3> (3 * a).transpose ();
  }
  const double h = 1e-6;
  Eigen::MatrixX3d fp, fm;
  fem.computeForces (x + h * dx, fp);
  fem.computeForces (x - h * dx, fm);
  const Eigen::MatrixX3d fd = -(fp - fm) / (2.0 * h);
  // Central differences are O(h^2) ~ 1e-12 relative; a wrong mode or factor is O(1).
  EXPECT_LT ((fd - kdx).cwiseAbs ().maxCoeff (), 1e-6 * (1.0 + fd.cwiseAbs ().maxCoeff ()));
}

TEST (InvertibleFEMHessian, IsPositiveSemiDefiniteWhenCompressedOrInverted)
{
  const TetrahedralMesh bar = test::makeTetBarMesh (3);
  InvertibleFEM fem;
  fem.setRestShape (bar);
  Eigen::MatrixX3d x = jitter (0.6 * bar.vertices, 0.4, 11);  // compressed, several tets inverted
  x.row (0) = x.row (7);                                       // and one flattened
  ASSERT_GT (fem.countInverted (x), 0);
  std::vector<Eigen::Matrix<double, 12, 12>, Eigen::aligned_allocator<Eigen::Matrix<double, 12, 12>>> H;
  fem.computeProjectedHessians (x, H);
  for (const auto& h : H)
  {
    EXPECT_LT ((h - h.transpose ()).cwiseAbs ().maxCoeff (), 1e-12 * (1.0 + h.cwiseAbs ().maxCoeff ()));
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 12, 12>> eig (h);
    EXPECT_GE (eig.eigenvalues ().minCoeff (), -1e-10 * (1.0 + eig.eigenvalues ().cwiseAbs ().maxCoeff ()));
  }
}

TEST (InvertibleFEMHessian, OneSvdPerTetGivesTheSeparateCallsForcesAndHessians)
{
  // The Newton step's fused call must be computeForces and computeProjectedHessians at the same x,
  // inverted and clamped tets included: the same arithmetic on the same SVD, so equal to the bit.
  const TetrahedralMesh bar = test::makeTetBarMesh (3);
  InvertibleFEM fem;
  fem.setRestShape (bar);
  Eigen::MatrixX3d x = jitter (0.6 * bar.vertices, 0.4, 11);
  x.row (0) = x.row (7);
  ASSERT_GT (fem.countInverted (x), 0);
  std::vector<Eigen::Matrix<double, 12, 12>, Eigen::aligned_allocator<Eigen::Matrix<double, 12, 12>>> H, H_fused;
  Eigen::MatrixX3d f, f_fused;
  const double e = fem.computeForces (x, f);
  fem.computeProjectedHessians (x, H);
  const double e_fused = fem.computeForcesAndProjectedHessians (x, f_fused, H_fused);
  EXPECT_EQ (e, e_fused);
  EXPECT_EQ ((f - f_fused).cwiseAbs ().maxCoeff (), 0.0);
  ASSERT_EQ (H.size (), H_fused.size ());
  for (std::size_t t = 0; t < H.size (); ++t)
    EXPECT_EQ ((H[t] - H_fused[t]).cwiseAbs ().maxCoeff (), 0.0) << "tet " << t;
}

TEST (PoseEnergy, GradientMatchesFiniteDifferencesOfTheEnergy)
{
  const TetrahedralMesh bar = test::makeTetBarMesh (4);
  InvertibleFEM fem;
  fem.setRestShape (bar);
  const SampleWeights W = randomSamples (bar, 40, 3);
  const FrozenSprings springs = someSprings (bar, W, 4.0);
  const PoseEnergy energy (fem, W, 0.7);
  const Eigen::MatrixX3d x = jitter (bar.vertices, 0.1, 21);
  Eigen::MatrixX3d g;
  const double e = energy.gradient (x, springs, g);
  EXPECT_NEAR (e, energy.energy (x, springs), 1e-12 * std::abs (e));
  const double worst =
      test::worstCentralDifference ([&] (const Eigen::MatrixX3d& y) { return energy.energy (y, springs); }, x, g);
  EXPECT_LT (worst, 1e-6 * (1.0 + g.cwiseAbs ().maxCoeff ()));
}

TEST (NewtonSolver, StepsDescendWithoutInvertingAndReachTheMinimum)
{
  const TetrahedralMesh bar = test::makeTetBarMesh (6);
  InvertibleFEM fem;
  fem.setRestShape (bar);
  const SampleWeights W = randomSamples (bar, 120, 4);
  const FrozenSprings springs = someSprings (bar, W, 6.0 / (0.5 * M_PI));
  const PoseEnergy energy (fem, W, 1.0);
  NewtonSolver newton;
  newton.setStructure (fem, W);
  Eigen::MatrixX3d x = bar.vertices;
  Eigen::MatrixX3d g;
  const double g0 = [&] { energy.gradient (x, springs, g); return g.norm (); } ();
  double previous = energy.energy (x, springs);
  int steps = 0;
  for (; steps < 50; ++steps)
  {
    const NewtonStepResult r = newton.step (energy, springs, x);
    EXPECT_LE (r.energy_after, previous);  // Armijo: never up
    EXPECT_LE (r.inverted_after, r.inverted_before);
    previous = r.energy_after;
    energy.gradient (x, springs, g);
    if (r.step_length == 0.0 || g.norm () < 1e-8 * g0)
      break;
  }
  // Newton on a fixed smooth energy: the gradient falls by 1e-8 in tens of steps, not thousands.
  EXPECT_LT (g.norm (), 1e-6 * g0) << steps << " steps";
  EXPECT_LT (steps, 50);
  EXPECT_EQ (fem.countInverted (x), 0);
}

namespace {

/** The bar of makeTetBarMesh (8) bent by 45 degrees by its axis pairs and a scan of the bent surface,
  * posed by one solver (no re-check; rounds plastic rounds; Newton from first_stage). */
GradientFlowResult
solveBentBar (PoseSolver which, int rounds, int first_stage)
{
  const int n = 8;
  const TetrahedralMesh bar = test::makeTetBarMesh (n);
  const double R = n / (0.25 * M_PI);  // bent by 45 degrees
  const Eigen::MatrixX3d scan = test::bentBarScan (n, R);
  Eigen::MatrixX3d src (n + 1, 3), dst (n + 1, 3);
  for (int k = 0; k <= n; ++k)
  {
    src.row (k) = bar.vertices.row (4 * k);
    dst.row (k) = test::bendBar (bar.vertices.row (4 * k), R);
  }
  GradientFlowSolver solver;
  GradientFlowParameters p;
  p.pre_alignment.estimate_scale = false;
  p.plastic.rounds = rounds;
  p.rejection.recheck_distance = 0.0;
  p.solver = which;
  p.newton.first_stage = first_stage;
  p.newton.step_tolerance = 1e-5;  // near its minimum: the flow's own stop is not tight either
  solver.setParameters (p);
  solver.setControlVolume (bar);
  solver.setTarget (scan);
  solver.setCorrespondences (src, dst);
  GradientFlowResult result;
  solver.solve (result);
  return result;
}

} // namespace

TEST (GradientFlowSolver, NewtonReachesTheExplicitFlowsEnergyOnABentBar)
{
  // The bar bent by 45 degrees (PlasticRoundsBendABarWithoutInverting bends it by 90, where the
  // cloud stage has several minima and the two paths may end in different ones): both solvers on the same inputs, one cloud stage (no plastic rounds, no re-check), so that the final energy is
  // one function of the final positions. Newton must reach at most the explicit flow's energy
  // (the flow stops at its tolerances short of the minimum), with no inverted tet.
  // Newton in every stage (first_stage 0): this checks Newton's own minimisation.
  GradientFlowResult results[2];
  const PoseSolver solvers[2] = {PoseSolver::Explicit, PoseSolver::Newton};
  for (int s = 0; s < 2; ++s)
  {
    results[s] = solveBentBar (solvers[s], 0, 0);
    EXPECT_EQ (results[s].inverted_tetrahedra, 0) << "solver " << s;
    EXPECT_TRUE (results[s].converged) << "solver " << s;
  }
  const GradientFlowResult& expl = results[0];
  const GradientFlowResult& newton = results[1];
  EXPECT_GT (expl.final_energy, 0.0);
  EXPECT_LE (newton.final_energy, expl.final_energy * (1.0 + 1e-6))
      << "explicit " << expl.final_energy << ", newton " << newton.final_energy;
  // Tens of steps per stage against the flow's hundreds or thousands.
  EXPECT_LT (newton.iterations[0] + newton.iterations[1], 200);
  EXPECT_LT (newton.iterations[0] + newton.iterations[1], expl.iterations[0] + expl.iterations[1]);
}

TEST (GradientFlowSolver, NewtonPlasticRoundsReachTheFlowsEnergyFromTheSameInput)
{
  // The default split (newton.first_stage 3): stages 1 and 2 by the explicit flow in both runs, so
  // the plastic rounds start from the same pose; Newton converges to the minimum of each round,
  // the flow stops at its tolerances short of it, so Newton's final energy is at most the flow's
  // plus Newton's own relative tolerance (ToleranceParameters::energy, 1e-4).
  const GradientFlowResult expl = solveBentBar (PoseSolver::Explicit, 2, 3);
  const GradientFlowResult newton = solveBentBar (PoseSolver::Newton, 2, 3);
  ASSERT_TRUE (expl.converged);
  ASSERT_TRUE (newton.converged);
  EXPECT_EQ (newton.plastic_rounds, 2);
  EXPECT_EQ (newton.inverted_tetrahedra, 0);
  EXPECT_EQ (newton.iterations[0], expl.iterations[0]);  // stage 1: the same flow
  EXPECT_GT (expl.final_energy, 0.0);
  EXPECT_LE (newton.final_energy, expl.final_energy * (1.0 + 1e-4))
      << "explicit " << expl.final_energy << ", newton " << newton.final_energy;
  EXPECT_LT (newton.iterations[1], expl.iterations[1]);  // the rounds: tens of steps against hundreds
}

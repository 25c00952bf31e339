// Known-answer tests of computeSpectralEmbedding (paper §2.1, issue 4).
#include <gtest/gtest.h>

#include "embedding_test_utils.h"

#include <autopose/common/exceptions.h>
#include <autopose/features/spectral_embedding.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

using autopose::ComponentPolicy;
using autopose::computeSpectralEmbedding;
using autopose::InputError;
using autopose::SpectralEmbedding;
using autopose::SpectralEmbeddingParameters;
namespace t = autopose::test;

namespace {

SpectralEmbeddingParameters
withEigenpairs (int k)
{
  SpectralEmbeddingParameters p;
  p.num_eigenpairs = k;
  return p;
}

double
relativeSpread (const Eigen::VectorXd& v)
{
  return (v.maxCoeff () - v.minCoeff ()) / v.mean ();
}

// Unit sphere: Laplace-Beltrami eigenvalues l (l + 1) with multiplicity 2 l + 1, i.e. 2 (x3),
// 6 (x5), 12 (x7). Sampling error of a graph Laplacian on N i.i.d. points shrinks at least like
// N^-1/2 (Monte-Carlo rate; the kernel bias is O(h) = O(1/N), faster), so every tolerance is
// C / sqrt(N). C is set so that the 2,000-point case has about twice the error seen over four
// other seeds (doc/gps.md); the same C then demands 2x better agreement at 8,000 points.
void
checkSphere (int n)
{
  const SpectralEmbedding e = computeSpectralEmbedding (t::sampleSphere (n, 1.0, 5), withEigenpairs (9));
  const Eigen::VectorXd& l = e.eigenvalues;
  ASSERT_EQ (l.size (), 9);
  EXPECT_EQ (e.num_components, 1);
  const double tol = 1.0 / std::sqrt (static_cast<double> (n));
  // Multiplicity 3 then 5: spread inside a multiplet is small, the step between them large.
  EXPECT_LT (relativeSpread (l.head (3)), 15.0 * tol) << "n = " << n;
  EXPECT_LT (relativeSpread (l.segment (3, 5)), 15.0 * tol) << "n = " << n;
  EXPECT_GT (l[3] / l[2], 2.0) << "true step 3";
  EXPECT_GT (l[8] / l[7], 1.3) << "true step 2";
  // lambda_4 / lambda_1 -> 3 (multiplet means, so that the splitting does not enter).
  const double ratio = l.segment (3, 5).mean () / l.head (3).mean ();
  EXPECT_NEAR (ratio, 3.0, 6.0 * tol) << "n = " << n;
  // Unit-area normalisation: lambda~_1 = lambda_1 * area = 2 * 4 pi. The area estimate carries a
  // density-estimation (Jensen) bias of up to ~20 % on i.i.d. samples (doc/gps.md), which the
  // eigenvalue inherits only partly; 15 % bounds it.
  EXPECT_NEAR (l.head (3).mean () / (8.0 * M_PI), 1.0, 0.15);
  EXPECT_NEAR (e.surface_area / (4.0 * M_PI), 1.0, 0.25);
  // Sign convention: non-negative skewness of every eigenvector.
  EXPECT_TRUE ((e.skewness.array () >= 0.0).all ());
  // Unit area-weighted RMS ~ unit plain RMS on area-uniform samples.
  for (int i = 0; i < 9; ++i)
    EXPECT_NEAR (std::sqrt (e.eigenvectors.col (i).squaredNorm () / n), 1.0, 0.15);
}

} // namespace

TEST (SpectralEmbedding, SphereMultiplicitiesSmall) { checkSphere (2000); }

TEST (SpectralEmbedding, SphereMultiplicitiesLarge) { checkSphere (8000); }

TEST (SpectralEmbedding, SphereFlagsNearDegeneratePairs)
{
  // At 8,000 points the splitting inside a multiplet is < 10 % (checkSphere): every
  // consecutive pair inside the triplet (0-1, 1-2) and inside the quintet (3-4 ... 6-7) must be
  // reported, and the steps between multiplets (2-3) must not.
  const SpectralEmbedding e = computeSpectralEmbedding (t::sampleSphere (8000, 1.0, 5), withEigenpairs (8));
  const std::vector<int> expected = {0, 1, 3, 4, 5, 6};
  EXPECT_EQ (e.near_degenerate, expected);
  const Eigen::VectorXd gaps = e.eigengaps ();
  ASSERT_EQ (gaps.size (), 7);
  EXPECT_NEAR (gaps[2], (e.eigenvalues[3] - e.eigenvalues[2]) / e.eigenvalues[2], 1e-15);
}

TEST (SpectralEmbedding, ThinCylinderFirstEigenvectorMonotoneAlongAxis)
{
  // Open cylinder of length 10, radius 0.5: Neumann modes cos (k pi x / L) with eigenvalues
  // (k pi / L)^2 = 0.099 k^2, far below the first circumferential mode 1 / 0.5^2 = 4. So phi_1
  // is a half cosine along x: bin means along the axis must be strictly monotone.
  const int n = 8000;  // 8,000: about 250 samples per unit length around a circumference of pi
  const Eigen::MatrixX3d p = t::sampleCylinder (n, 10.0, 0.5, 3);
  const SpectralEmbedding e = computeSpectralEmbedding (p, withEigenpairs (3));
  const int bins = 20;
  std::vector<double> sum (bins, 0.0);
  std::vector<int> count (bins, 0);
  for (int i = 0; i < n; ++i) {
    const int b = std::min (bins - 1, static_cast<int> ((p (i, 0) + 5.0) / 10.0 * bins));
    sum[b] += e.eigenvectors (i, 0);
    ++count[b];
  }
  const double direction = sum[bins - 1] > sum[0] ? 1.0 : -1.0;
  for (int b = 0; b + 1 < bins; ++b)
    EXPECT_GT (direction * (sum[b + 1] / count[b + 1] - sum[b] / count[b]), 0.0) << "bin " << b;
  // lambda_2 / lambda_1 = 4 and lambda_3 / lambda_1 = 9 for the axial modes (same 6/sqrt(N)
  // tolerance as the sphere, relative).
  const double tol = 6.0 / std::sqrt (static_cast<double> (n));
  EXPECT_NEAR (e.eigenvalues[1] / e.eigenvalues[0] / 4.0, 1.0, tol);
  EXPECT_NEAR (e.eigenvalues[2] / e.eigenvalues[0] / 9.0, 1.0, tol);
}

namespace {

// Cylinder of length 6, radius 0.5: the first three eigenvalues (k pi / 6)^2 = 0.27, 1.10, 2.47
// are simple and well separated (next: 4.0), so the embedding is unique up to sign.
Eigen::MatrixX3d
invarianceShape (int n, std::uint64_t seed = 4)
{
  return t::sampleCylinder (n, 6.0, 0.5, seed);
}

} // namespace

TEST (SpectralEmbedding, InvariantUnderRigidMotionScaleAndPermutation)
{
  const int n = 3000;
  const Eigen::MatrixX3d p = invarianceShape (n);
  const SpectralEmbedding ref = computeSpectralEmbedding (p);
  ASSERT_TRUE (ref.near_degenerate.empty ());
  const auto blocks = t::degenerateBlocks (3, {}, {});

  // The construction is exactly covariant (canonical order by distance to the centroid, r from
  // the data, dimensionless output): only round-off differs, so the tolerance is round-off-sized.
  const Eigen::Affine3d motion = Eigen::Translation3d (3.0, -20.0, 7.5) *
                                 Eigen::AngleAxisd (1.1, Eigen::Vector3d (1, 2, 3).normalized ());
  const Eigen::MatrixX3d moved = (p * motion.linear ().transpose ()).rowwise () + motion.translation ().transpose ();
  const SpectralEmbedding em = computeSpectralEmbedding (moved);
  EXPECT_LT (t::alignedRelativeRms (em.gps, ref.gps, blocks), 1e-6);
  EXPECT_NEAR (em.radius, ref.radius, 1e-9 * ref.radius);

  const SpectralEmbedding es = computeSpectralEmbedding (p * 1000.0);  // metres -> millimetres
  EXPECT_LT (t::alignedRelativeRms (es.gps, ref.gps, blocks), 1e-6);
  EXPECT_NEAR ((es.eigenvalues - ref.eigenvalues).norm () / ref.eigenvalues.norm (), 0.0, 1e-6);
  EXPECT_NEAR (es.surface_area / ref.surface_area, 1e6, 1e-3);

  std::vector<int> perm (n);
  std::iota (perm.begin (), perm.end (), 0);
  std::shuffle (perm.begin (), perm.end (), std::mt19937_64 (9));
  Eigen::MatrixX3d permuted (n, 3);
  for (int i = 0; i < n; ++i)
    permuted.row (i) = p.row (perm[i]);
  const SpectralEmbedding ep = computeSpectralEmbedding (permuted);
  Eigen::MatrixXd back (n, 3);
  for (int i = 0; i < n; ++i)
    back.row (perm[i]) = ep.gps.row (i);
  EXPECT_LT (t::alignedRelativeRms (back, ref.gps, blocks), 1e-9);
}

TEST (SpectralEmbedding, InvariantUnderResamplingAtAnotherDensity)
{
  // 3,000 vs 9,000 samples of the same surface: compare each dense sample with its nearest
  // sparse sample (< 0.1 apart on a body 6 long, where phi_3 changes by < 5 %). Embeddings
  // differ by the sampling error of the sparser cloud; the eigenvalue tolerance 6 / sqrt (N)
  // above corresponds to eigenvector errors of the same order relative to the gaps (>= 2x
  // here), so 5 % of the diameter is a bound with margin. Unit 2-norm eigenvectors (the paper's
  // raw output) would differ by the density ratio 3 and fail this by far.
  const Eigen::MatrixX3d a = invarianceShape (3000, 4);
  const Eigen::MatrixX3d b = invarianceShape (9000, 5);
  const SpectralEmbedding ea = computeSpectralEmbedding (a);
  const SpectralEmbedding eb = computeSpectralEmbedding (b);
  Eigen::MatrixXd matched (b.rows (), 3);
  for (Eigen::Index i = 0; i < b.rows (); ++i) {
    Eigen::Index j;
    (a.rowwise () - b.row (i)).rowwise ().squaredNorm ().minCoeff (&j);
    matched.row (i) = ea.gps.row (j);
  }
  const double rel = t::alignedRelativeRms (matched, eb.gps, t::degenerateBlocks (3, ea.near_degenerate, eb.near_degenerate));
  RecordProperty ("relative_rms", std::to_string (rel));
  EXPECT_LT (rel, 0.05);
  EXPECT_NEAR (ea.eigenvalues[0] / eb.eigenvalues[0], 1.0, 6.0 / std::sqrt (3000.0));
}

TEST (SpectralEmbedding, SplitGraphFollowsThePolicy)
{
  // Two spheres 10 apart (far beyond any neighbour radius): two components of 1,500 and 800.
  Eigen::MatrixX3d p (2300, 3);
  p.topRows (1500) = t::sampleSphere (1500, 1.0, 7);
  p.bottomRows (800) = t::sampleSphere (800, 1.0, 8).rowwise () + Eigen::RowVector3d (10.0, 0.0, 0.0);

  SpectralEmbeddingParameters refuse;
  refuse.component_policy = ComponentPolicy::kRefuse;
  try {
    computeSpectralEmbedding (p, refuse);
    FAIL () << "a split graph must be refused under kRefuse";
  }
  catch (const InputError& e) {
    const std::string what = e.what ();
    EXPECT_NE (what.find ("2 pieces of 1500, 800 points"), std::string::npos) << what;
  }

  const SpectralEmbedding e = computeSpectralEmbedding (p, withEigenpairs (3));
  EXPECT_EQ (e.num_components, 2);
  ASSERT_EQ (e.used_indices.size (), 1500u);
  EXPECT_EQ (e.used_indices.front (), 0);
  EXPECT_EQ (e.used_indices.back (), 1499);
  EXPECT_TRUE (e.gps.topRows (1500).allFinite ());
  EXPECT_TRUE (e.gps.bottomRows (800).array ().isNaN ().all ());
  // The used piece is a sphere: its first three eigenvalues form one multiplet.
  EXPECT_LT (relativeSpread (e.eigenvalues), 15.0 / std::sqrt (1500.0));
}

TEST (SpectralEmbedding, DuplicatesAreCollapsed)
{
  const Eigen::MatrixX3d p = t::sampleSphere (2000, 1.0, 6);
  Eigen::MatrixX3d d (2100, 3);
  d.topRows (2000) = p;
  for (int i = 0; i < 100; ++i)
    d.row (2000 + i) = p.row (17 * i);
  const SpectralEmbedding a = computeSpectralEmbedding (p);
  const SpectralEmbedding b = computeSpectralEmbedding (d);
  EXPECT_EQ (b.num_unique_points, 2000);
  // Same distinct positions -> the same computation, bit for bit.
  EXPECT_EQ ((b.gps.topRows (2000) - a.gps).cwiseAbs ().maxCoeff (), 0.0);
  for (int i = 0; i < 100; ++i)
    EXPECT_EQ (b.gps.row (2000 + i), a.gps.row (17 * i));
  EXPECT_EQ (b.used_indices.size (), 2100u);
}

namespace {

void
expectInputError (const Eigen::MatrixX3d& p, const SpectralEmbeddingParameters& par, const std::string& needle)
{
  try {
    computeSpectralEmbedding (p, par);
    FAIL () << "expected InputError mentioning '" << needle << "'";
  }
  catch (const InputError& e) {
    EXPECT_NE (std::string (e.what ()).find (needle), std::string::npos) << e.what ();
  }
}

} // namespace

TEST (SpectralEmbedding, BadInputGivesClearErrors)
{
  const SpectralEmbeddingParameters def;
  expectInputError (Eigen::MatrixX3d (0, 3), def, "has 0 points");
  expectInputError (Eigen::MatrixX3d::Zero (1, 3), def, "has 1 point;");
  expectInputError (t::sampleSphere (2), def, "has 2 points");
  expectInputError (t::sampleSphere (15), def, "neighbour_rank + 1 = 21");
  expectInputError (Eigen::MatrixX3d::Ones (500, 3), def, "only 1 distinct positions");
  Eigen::MatrixX3d nan = t::sampleSphere (100);
  nan (42, 1) = std::nan ("");
  expectInputError (nan, def, "point 42");
  const Eigen::MatrixX3d ok = t::sampleSphere (100);
  SpectralEmbeddingParameters bad;
  bad.num_eigenpairs = 0;
  expectInputError (ok, bad, "num_eigenpairs");
  bad = def;
  bad.radius_scale = -1.0;
  expectInputError (ok, bad, "radius_scale");
  bad = def;
  bad.kernel_scale = std::nan ("");
  expectInputError (ok, bad, "kernel_scale");
  bad = def;
  bad.neighbour_rank = 0;
  expectInputError (ok, bad, "neighbour_rank");
}

TEST (SpectralEmbedding, TruncatedKernelAgreesWithThePapersGraph)
{
  // edge_weight_cutoff = 0.01 drops edges lighter than 1 % of the peak (1 % of the kernel mass,
  // 5 % of its second moment, corrected analytically). The embedding must stay within the
  // sampling error bound used for resampling (5 % of the diameter), the eigenvalues within the
  // 6 / sqrt (N) sampling tolerance.
  const Eigen::MatrixX3d p = invarianceShape (3000, 4);
  SpectralEmbeddingParameters paper;
  paper.edge_weight_cutoff = 0.0;
  const SpectralEmbedding a = computeSpectralEmbedding (p, paper);
  const SpectralEmbedding b = computeSpectralEmbedding (p);
  const double rel = t::alignedRelativeRms (a.gps, b.gps, t::degenerateBlocks (3, a.near_degenerate, b.near_degenerate));
  RecordProperty ("relative_rms", std::to_string (rel));
  EXPECT_LT (rel, 0.05);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR (b.eigenvalues[i] / a.eigenvalues[i], 1.0, 6.0 / std::sqrt (3000.0));
}

TEST (SpectralEmbedding, TruncationKeepsThePapersComponents)
{
  // A 30 x 30 grid of spacing 0.1 and r fixed at 0.5: the truncated support is
  // sqrt (-4 h ln 0.01) = 0.358 with h = r^2 / 36. A point 0.42 beyond the grid's corner is
  // inside r (one component in the paper's graph) but outside the support: it must be bridged,
  // not cut off. At 0.6 (> r) it is a separate piece in both graphs.
  const auto grid = [] (double extra) {
    Eigen::MatrixX3d p (901, 3);
    for (int i = 0; i < 30; ++i)
      for (int j = 0; j < 30; ++j)
        p.row (30 * i + j) << 0.1 * i, 0.1 * j, 0.0;
    p.row (900) << 2.9 + extra, 2.9, 0.0;
    return p;
  };
  SpectralEmbeddingParameters par;
  par.fixed_radius = 0.5;
  par.component_policy = ComponentPolicy::kRefuse;
  const SpectralEmbedding e = computeSpectralEmbedding (grid (0.42), par);
  EXPECT_EQ (e.num_components, 1);
  EXPECT_TRUE (e.gps.allFinite ());
  par.component_policy = ComponentPolicy::kLargest;
  const SpectralEmbedding f = computeSpectralEmbedding (grid (0.6), par);
  EXPECT_EQ (f.num_components, 2);
  EXPECT_EQ (f.used_indices.size (), 900u);
  EXPECT_TRUE (f.gps.row (900).array ().isNaN ().all ());
}

// Tests of autopose::registration::InvertibleFEM on a hand-made bar of cubes (6 tets per cube).
#include <autopose/registration/invertible_fem.h>

#include <autopose/common/exceptions.h>

#include <gtest/gtest.h>

#include "tet_bar.h"

#include <Eigen/Geometry>

#include <random>

using autopose::registration::InvertibleFEM;
using autopose::registration::InvertibleFEMParameters;

namespace {

double
maxAbs (const Eigen::MatrixX3d& m)
{
  return m.cwiseAbs ().maxCoeff ();
}

class InvertibleFEMTest : public ::testing::Test
{
protected:
  void
  SetUp () override
  {
    autopose::test::makeTetBar (4, rest_, tets_);
    fem_.setRestShape (rest_, tets_);
  }
  Eigen::MatrixX3d rest_;
  Eigen::MatrixX4i tets_;
  InvertibleFEM fem_;
};

} // namespace

TEST_F (InvertibleFEMTest, MassesSumToVolume)
{
  // Lumped masses (density 1) add up to the bar's volume exactly: 4 unit cubes.
  EXPECT_NEAR (fem_.getMasses ().sum (), 4.0, 1e-12);
  EXPECT_NEAR (fem_.getRestVolumes ().sum (), 4.0, 1e-12);
  EXPECT_GT (fem_.getMasses ().minCoeff (), 0.0);
}

TEST_F (InvertibleFEMTest, RigidMotionHasNoForce)
{
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd (2.0, Eigen::Vector3d (1.0, -2.0, 0.5).normalized ()).toRotationMatrix ();
  const Eigen::MatrixX3d x = (rest_ * R.transpose ()).rowwise () + Eigen::RowVector3d (3.0, -1.0, 7.0);
  Eigen::MatrixX3d f;
  const double energy = fem_.computeForces (x, f);
  // A rotation is strain-free for the corotated model: only round-off (~1e-15 per unit force) remains.
  EXPECT_LT (maxAbs (f), 1e-10);
  EXPECT_LT (energy, 1e-20);
  EXPECT_EQ (fem_.countInverted (x), 0);
}

TEST_F (InvertibleFEMTest, ForcesSumToZeroAndMatchEnergyGradient)
{
  std::mt19937 rng (7);
  std::uniform_real_distribution<double> u (-0.1, 0.1);
  Eigen::MatrixX3d x = rest_;
  for (Eigen::Index i = 0; i < x.rows (); ++i)
    for (int k = 0; k < 3; ++k)
      x (i, k) += u (rng);
  // bend it as well, so that rotations are part of the state
  for (Eigen::Index i = 0; i < x.rows (); ++i)
  {
    const double a = 0.15 * x (i, 2);
    const double y = x (i, 1), z = x (i, 2);
    x (i, 1) = std::cos (a) * y - std::sin (a) * z;
    x (i, 2) = std::sin (a) * y + std::cos (a) * z;
  }
  Eigen::MatrixX3d f;
  const double energy = fem_.computeForces (x, f);
  EXPECT_GT (energy, 0.0);
  EXPECT_NEAR (energy, fem_.computeEnergy (x), 1e-12 * energy);
  // Internal forces: zero net force (translation invariance) and zero net torque (rotation invariance).
  const Eigen::RowVector3d sum = f.colwise ().sum ();
  Eigen::Vector3d torque = Eigen::Vector3d::Zero ();
  for (Eigen::Index i = 0; i < x.rows (); ++i)
    torque += x.row (i).transpose ().cross (f.row (i).transpose ());
  EXPECT_LT (sum.norm (), 1e-12 * (1.0 + maxAbs (f)) * x.rows ());
  EXPECT_LT (torque.norm (), 1e-10 * (1.0 + maxAbs (f)) * x.rows ());
  // Central differences: error O(h^2 * third derivative); with h = 1e-6 and unit-size
  // elements the difference is ~1e-8 relative, far below any real mismatch (a wrong sign
  // or factor gives O(1)).
  const double worst = autopose::test::worstCentralDifference ([this] (const Eigen::MatrixX3d& y) { return fem_.computeEnergy (y); }, x, -f);
  EXPECT_LT (worst, 1e-6 * (1.0 + maxAbs (f)));
}

TEST_F (InvertibleFEMTest, ForcesDoNotDependOnThreadsOrCalls)
{
  Eigen::MatrixX3d x = rest_ * 1.1;
  Eigen::MatrixX3d f1, f2;
  fem_.computeForces (x, f1);
  fem_.computeForces (x, f2);
  EXPECT_EQ ((f1 - f2).cwiseAbs ().maxCoeff (), 0.0);
}

TEST (InvertibleFEM, InvertedTetIsPushedBack)
{
  Eigen::MatrixX3d rest (4, 3);
  rest << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  Eigen::MatrixX4i tet (1, 4);
  tet << 0, 1, 2, 3;
  InvertibleFEM fem;
  fem.setRestShape (rest, tet);
  // Push the apex through its opposite face: z = 1 -> z = -0.5 (inverted).
  Eigen::MatrixX3d x = rest;
  x (3, 2) = -0.5;
  EXPECT_EQ (fem.countInverted (x), 1);
  Eigen::MatrixX3d f;
  fem.computeForces (x, f);
  // The apex must be pushed back up (+z) and the base down.
  EXPECT_GT (f (3, 2), 0.0);
  EXPECT_LT (f (0, 2) + f (1, 2) + f (2, 2), 0.0);
  // Explicit gradient flow with a step below the stability bound 2 / max(K/m) restores the tet.
  const double dt = 1.0 / fem.getStiffnessOverMass ().maxCoeff ();
  const Eigen::VectorXd inv_m = fem.getMasses ().cwiseInverse ();
  for (int it = 0; it < 2000 && fem.countInverted (x) > 0; ++it)
  {
    fem.computeForces (x, f);
    x += dt * (inv_m.asDiagonal () * f);
  }
  EXPECT_EQ (fem.countInverted (x), 0);
  // and keeps flowing towards the rest volume (1/6): within 20 % after more steps.
  for (int it = 0; it < 5000; ++it)
  {
    fem.computeForces (x, f);
    x += dt * (inv_m.asDiagonal () * f);
  }
  Eigen::Matrix3d d;
  d << (x.row (1) - x.row (0)).transpose (), (x.row (2) - x.row (0)).transpose (),
      (x.row (3) - x.row (0)).transpose ();
  EXPECT_NEAR (d.determinant () / 6.0, 1.0 / 6.0, 0.2 / 6.0);
}

TEST (InvertibleFEM, RejectsBadInput)
{
  Eigen::MatrixX3d rest (4, 3);
  rest << 0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0;  // flat: zero volume
  Eigen::MatrixX4i tet (1, 4);
  tet << 0, 1, 2, 3;
  InvertibleFEM fem;
  EXPECT_THROW (fem.setRestShape (rest, tet), autopose::InputError);
  tet << 0, 1, 2, 4;  // out of range
  EXPECT_THROW (fem.setRestShape (rest, tet), autopose::InputError);
  InvertibleFEMParameters bad;
  bad.poisson_ratio = 0.5;
  rest (3, 1) = 1.0;
  tet << 0, 1, 2, 3;
  EXPECT_THROW (fem.setRestShape (rest, tet, bad), autopose::InputError);
}

TEST_F (InvertibleFEMTest, PlasticUpdateMakesTheCurrentShapeTheRest)
{
  // A smooth bend plus a rotation and a stretch well inside the bounds [0.5, 2]: after the
  // update this shape is the rest state, so it has no force and no energy (up to round-off).
  Eigen::MatrixX3d x = rest_;
  for (Eigen::Index i = 0; i < x.rows (); ++i)
  {
    const double a = 0.15 * rest_ (i, 2);  // bend about y, 0.6 rad over the bar
    x.row (i) << 1.2 * (rest_ (i, 0) * std::cos (a) + rest_ (i, 2) * std::sin (a)), rest_ (i, 1),
        1.1 * (-rest_ (i, 0) * std::sin (a) + rest_ (i, 2) * std::cos (a));
  }
  Eigen::MatrixX3d f;
  const double before = fem_.computeForces (x, f);
  ASSERT_GT (before, 1e-3);
  fem_.updateRestShape (x, 0.5, 2.0);
  const double after = fem_.computeForces (x, f);
  EXPECT_LT (after, 1e-12 * before);
  EXPECT_LT (maxAbs (f), 1e-10);
  // Rigid motion of the new rest shape: still no force (the rest rotation does not matter).
  const Eigen::Matrix3d R = Eigen::AngleAxisd (1.1, Eigen::Vector3d (1, 2, 3).normalized ()).toRotationMatrix ();
  fem_.computeForces (x * R.transpose (), f);
  EXPECT_LT (maxAbs (f), 1e-10);
  // Masses are the flow's metric and stay those of the original rest shape (4 unit cubes).
  EXPECT_NEAR (fem_.getMasses ().sum (), 4.0, 1e-12);
  // The rest volumes are those of the shape at x (no stretch was clamped).
  InvertibleFEM at_x;
  at_x.setRestShape (x, tets_);
  EXPECT_NEAR (fem_.getRestVolumes ().sum (), at_x.getRestVolumes ().sum (), 1e-9);
}

TEST_F (InvertibleFEMTest, PlasticStretchIsClampedToItsBounds)
{
  // A uniform stretch by 3 with the accumulated plastic stretch limited to 2: the rest state
  // takes 2 and the remaining elastic stretch 3 / 2 = 1.5 has the energy of a bar stretched by
  // 1.5 with 2^3 times the volume (energy density depends on the singular values only).
  const Eigen::MatrixX3d x = 3.0 * rest_;
  fem_.updateRestShape (x, 0.5, 2.0);
  const double plastic = fem_.computeEnergy (x);
  InvertibleFEM reference;
  reference.setRestShape (rest_, tets_);
  const double expected = 8.0 * reference.computeEnergy (1.5 * rest_);
  EXPECT_NEAR (plastic, expected, 1e-9 * expected);
  // An inverted tet's rest state stays positively oriented (its negative singular value is
  // clamped to the lower bound), so the update never makes an inverted rest.
  Eigen::MatrixX3d y = rest_;
  y.col (2) *= -1.0;  // mirror: every tet inverted
  fem_.updateRestShape (y, 0.5, 2.0);
  EXPECT_GT (fem_.getRestVolumes ().minCoeff (), 0.0);
  EXPECT_EQ (fem_.countInverted (y), static_cast<int> (tets_.rows ()));
  EXPECT_THROW (fem_.updateRestShape (y, 0.0, 2.0), autopose::InputError);
  EXPECT_THROW (fem_.updateRestShape (y, 0.5, 0.9), autopose::InputError);
}

TEST_F (InvertibleFEMTest, SetMaterialKeepsTheRestState)
{
  // Changing the material scales the energy of a given deformation; the rest state (no force
  // at the rest positions) is unchanged.
  const Eigen::MatrixX3d x = 1.1 * rest_;
  const double e1 = fem_.computeEnergy (x);
  InvertibleFEMParameters stiffer = fem_.getParameters ();
  stiffer.youngs_modulus *= 3.0;
  fem_.setMaterial (stiffer);
  EXPECT_NEAR (fem_.computeEnergy (x), 3.0 * e1, 1e-12 * e1);
  Eigen::MatrixX3d f;
  fem_.computeForces (rest_, f);
  EXPECT_LT (maxAbs (f), 1e-12);
}

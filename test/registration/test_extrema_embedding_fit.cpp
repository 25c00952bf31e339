// The paper's labelling rule (§2.2): every 4! assignment of the scan's limb extremities to the
// template's, each with its best orthogonal map (reflections allowed), the least residual wins.
// Synthetic five-point configurations where the right answer is known exactly.
#include <gtest/gtest.h>

#include <autopose/registration/extrema_embedding_fit.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>

using autopose::registration::EmbeddingFit;
using autopose::registration::fitExtremityEmbeddings;
using Five = Eigen::Matrix<double, 5, 3>;

namespace {

// A left/right symmetric body in embedding coordinates (head, left hand, right hand, left foot,
// right foot), not symmetric in any other way: hands higher and wider than the feet.
Five
symmetricBody ()
{
  Five t;
  t << 0.0, 1.0, 0.1,    // head
      0.8, 0.3, 0.0,     // left hand
      -0.8, 0.3, 0.0,    // right hand
      0.25, -1.0, 0.2,   // left foot
      -0.25, -1.0, 0.2;  // right foot
  return t;
}

// An orthogonal map with a reflection and a scale: what eigenvector sign flips and axis swaps do.
Five
mapped (const Five& t)
{
  Eigen::Matrix3d q = Eigen::AngleAxisd (0.7, Eigen::Vector3d (1.0, -2.0, 0.5).normalized ()).toRotationMatrix ();
  q.col (1) *= -1.0;  // reflection
  return 0.37 * t * q;
}

Five
rows (const Five& m, int a, int b, int c, int d, int e)
{
  Five out;
  out.row (0) = m.row (a);
  out.row (1) = m.row (b);
  out.row (2) = m.row (c);
  out.row (3) = m.row (d);
  out.row (4) = m.row (e);
  return out;
}

} // namespace

TEST (ExtremaEmbeddingFit, RightLabellingFitsExactlyThroughAReflection)
{
  const Five t = symmetricBody ();
  const EmbeddingFit fit = fitExtremityEmbeddings (t, mapped (t));
  ASSERT_TRUE (fit.valid);
  // An exact orthogonal map with scale exists: the residual is zero up to rounding.
  EXPECT_LT (fit.grouping_error, 1e-12);
  EXPECT_LT (fit.error, 1e-12);
  // Any hand-for-foot assignment moves a point by at least the hand-foot gap (> 1 unit here).
  EXPECT_GT (fit.other_error, 0.01);
}

TEST (ExtremaEmbeddingFit, LeftAndRightTieForASymmetricBody)
{
  // The finding: with reflections allowed, swapping the hands is the mirror x -> -x, so the
  // embedding rule cannot decide left from right; the grouping (hands vs feet) still fits exactly.
  const Five t = symmetricBody ();
  const EmbeddingFit fit = fitExtremityEmbeddings (t, rows (mapped (t), 0, 2, 1, 4, 3));
  EXPECT_LT (fit.grouping_error, 1e-12);
  EXPECT_GT (fit.other_error, 0.01);
}

TEST (ExtremaEmbeddingFit, HandTakenForAFootIsFoundByThe24Assignments)
{
  // Labelling under check: its "left hand" is really the left foot and vice versa.
  const Five t = symmetricBody ();
  const EmbeddingFit fit = fitExtremityEmbeddings (t, rows (mapped (t), 0, 3, 2, 1, 4));
  ASSERT_TRUE (fit.valid);
  // The winner undoes the swap: template slot 1 (left hand) takes scan row 3, slot 3 takes row 1.
  EXPECT_EQ (fit.scan_row_of_slot[1], 3);
  EXPECT_EQ (fit.scan_row_of_slot[3], 1);
  EXPECT_LT (fit.error, 1e-12);
  EXPECT_LT (fit.other_error, 1e-12);
  // The labelling's own grouping cannot fit: this is what ExtremaParameters::embedding_check_ratio
  // refuses (other < 0.5 x grouping).
  EXPECT_GT (fit.grouping_error, 0.01);
  EXPECT_LT (fit.other_error, 0.5 * fit.grouping_error);
}

TEST (ExtremaEmbeddingFit, MissingEmbeddingIsInvalid)
{
  Five s = mapped (symmetricBody ());
  s (2, 1) = std::numeric_limits<double>::quiet_NaN ();
  EXPECT_FALSE (fitExtremityEmbeddings (symmetricBody (), s).valid);
  EXPECT_FALSE (fitExtremityEmbeddings (symmetricBody (), Five::Zero ()).error < 1.0);
}

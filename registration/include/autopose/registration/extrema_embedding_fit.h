#pragma once

#include <autopose/registration/extrema_types.h>

#include <Eigen/Core>

#include <array>

namespace autopose {
namespace registration {

/** \brief Result of the paper's labelling rule (§2.2) applied to five extremities. */
struct EmbeddingFit
{
  /** Best assignment: for each template limb slot 1..4 (left/right hand, left/right foot), the
    * scan row that takes it (1..4); slot 0 is the head on both. */
  std::array<int, kNumExtremities> scan_row_of_slot{{0, 1, 2, 3, 4}};
  double error = 0.0;           ///< relative residual of the best of the 4! assignments
  /** Best residual among the 4 assignments that keep the given grouping (hands stay hands, feet
    * stay feet; left/right free: reflections make those four tie, see doc/correspondence.md). */
  double grouping_error = 0.0;
  /** Best residual among the other 20 assignments (a hand taken for a foot). */
  double other_error = 0.0;
  bool valid = false;           ///< false when an embedding row was missing (NaN)
};

/** \brief The paper's rule: with the head fixed, every one of the 4! assignments of the scan's
  * four limb extremities to the template's is fitted by the best orthogonal map (rotation or
  * reflection, about the embedding origin, with a uniform scale), and the least residual wins.
  * Residual = |c P Q - T|^2 / |T|^2 over the five rows.
  * \param[in] template_points 5 x 3 squeezed embedding of the template's extremities (Extremity order)
  * \param[in] scan_points 5 x 3 squeezed embedding of the scan's, in the order of the labelling to check */
EmbeddingFit
fitExtremityEmbeddings (const Eigen::Matrix<double, kNumExtremities, 3>& template_points,
                        const Eigen::Matrix<double, kNumExtremities, 3>& scan_points);

} // namespace registration
} // namespace autopose

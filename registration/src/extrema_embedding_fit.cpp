#include <autopose/registration/extrema_embedding_fit.h>

#include <Eigen/SVD>

#include <algorithm>
#include <limits>

namespace autopose {
namespace registration {

namespace {

/** Orthogonal Procrustes with reflections and a uniform scale, no translation (the squeezed
  * embedding is centred: its origin is the body's spectral centre, paper §2.2). */
double
procrustesResidual (const Eigen::Matrix<double, kNumExtremities, 3>& p, const Eigen::Matrix<double, kNumExtremities, 3>& t)
{
  const double pp = p.squaredNorm (), tt = t.squaredNorm ();
  if (!(pp > 0.0) || !(tt > 0.0))
    return std::numeric_limits<double>::infinity ();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd (p.transpose () * t, Eigen::ComputeFullU | Eigen::ComputeFullV);
  // Q = U V^T without the determinant correction: reflections are allowed (eigenvector signs are
  // arbitrary). With the best scale c = trace (S) / |P|^2, |c P Q - T|^2 = |T|^2 - trace (S)^2 / |P|^2.
  const double trace = svd.singularValues ().sum ();
  return std::max (0.0, 1.0 - trace * trace / (pp * tt));
}

} // namespace

EmbeddingFit
fitExtremityEmbeddings (const Eigen::Matrix<double, kNumExtremities, 3>& template_points,
                        const Eigen::Matrix<double, kNumExtremities, 3>& scan_points)
{
  EmbeddingFit fit;
  fit.error = fit.grouping_error = fit.other_error = std::numeric_limits<double>::infinity ();
  if (!template_points.allFinite () || !scan_points.allFinite ())
    return fit;
  fit.valid = true;
  std::array<int, 4> limb{{1, 2, 3, 4}};
  Eigen::Matrix<double, kNumExtremities, 3> p;
  do {
    p.row (0) = scan_points.row (0);
    for (int k = 0; k < 4; ++k)
      p.row (k + 1) = scan_points.row (limb[static_cast<std::size_t> (k)]);
    const double e = procrustesResidual (p, template_points);
    // Hands (rows 1, 2) stay in slots 1, 2: the grouping of the labelling being checked.
    const bool same_grouping = limb[0] <= 2 && limb[1] <= 2;
    if (same_grouping)
      fit.grouping_error = std::min (fit.grouping_error, e);
    else
      fit.other_error = std::min (fit.other_error, e);
    if (e < fit.error) {
      fit.error = e;
      fit.scan_row_of_slot = {{0, limb[0], limb[1], limb[2], limb[3]}};
    }
  } while (std::next_permutation (limb.begin (), limb.end ()));
  return fit;
}

} // namespace registration
} // namespace autopose

#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace autopose {

/** \brief What to do when the neighbour graph of the input falls into several pieces. */
enum class ComponentPolicy
{
  kLargest,  ///< embed the largest component; other points get NaN rows (PCL_WARN says how many)
  kRefuse    ///< throw InputError that says how many pieces and how big
};

/** \brief Parameters of the Gaussian-weighted graph Laplacian of paper §2.1. Every length derives
  * from the data (scale-free). \ingroup features */
struct SpectralEmbeddingParameters
{
  int num_eigenpairs = 3;        ///< non-zero eigenpairs kept (3 = the squeezed embedding), 1 to 256
  int neighbour_rank = 20;       ///< r = mean distance to this neighbour ...
  int radius_probe_points = 10;  ///< ... over this many seeded random points
  double radius_scale = 1.0;     ///< multiplies r (larger for noisy input)
  double fixed_radius = 0.0;     ///< > 0: use this r (input units) instead of estimating it; radius_scale is then ignored
  double kernel_scale = 1.0;     ///< multiplies h = r^2 / 36
  /** Edges whose Gaussian weight is below this fraction of its peak are dropped (0: keep every
    * edge shorter than r, the paper's graph). The default 0.01 keeps d < 0.72 r: the dropped
    * edges carry 1 % of the kernel mass, and the sparser Laplacian factorises several times
    * faster (doc/gps.md has the figures). */
  double edge_weight_cutoff = 0.01;
  std::uint64_t seed = 42;       ///< for the probe points
  /** What to do when the neighbour graph falls into pieces (default: embed the largest). */
  ComponentPolicy component_policy = ComponentPolicy::kLargest;
  /** Relative eigengap (lambda_{i+1} - lambda_i) / lambda_i below which a pair is reported in
    * SpectralEmbedding::near_degenerate (doc/gps.md: why 0.1). */
  double degeneracy_threshold = 0.1;
};

/** \brief Result of computeSpectralEmbedding: the squeezed GPS embedding and everything a later
  * stage needs to judge it. Embeddings of two shapes computed by this function are directly
  * comparable (normalisation documented in doc/gps.md), up to eigenvector sign and rotation within
  * near-degenerate eigenspaces. \ingroup features */
struct SpectralEmbedding
{
  Eigen::MatrixXd gps;           ///< N x k: phi_i / sqrt(lambda_i), normalised; NaN rows off the used component
  /// k non-zero eigenvalues, ascending, of the body scaled to unit area (dimensionless, so that
  /// bodies of any size, unit and sampling density compare; unit sphere: 2 * 4 pi, 6 * 4 pi, ...)
  Eigen::VectorXd eigenvalues;
  /// N x k eigenvectors with unit area-weighted RMS over the used component (approximating the
  /// continuous eigenfunctions of the body scaled to unit area); NaN rows off the used component
  Eigen::MatrixXd eigenvectors;
  double radius = 0.0;           ///< r actually used
  double kernel_width = 0.0;     ///< h actually used
  int num_components = 0;        ///< pieces of the neighbour graph
  std::vector<int> used_indices; ///< input indices of the embedded component
  /** Pairs (i, i+1) of eigenvalues closer than a relative gap threshold: their eigenvectors may
    * come in either order or mixed; later stages should try both. */
  std::vector<int> near_degenerate;
  /** Estimated surface area of the used component (input units squared). The eigenvalues are
    * those of the body scaled to unit area; eigenvalues / surface_area are in 1 / (input unit)^2. */
  double surface_area = 0.0;
  /** Area-weighted third moment of each (unit-RMS) eigenvector; the sign convention makes it
    * >= 0. Near zero (|s| < 0.1, e.g. an eigenvector odd under a symmetry) the sign is arbitrary. */
  Eigen::VectorXd skewness;
  int num_unique_points = 0;     ///< input points after collapsing exact duplicates
  double build_seconds = 0.0;    ///< radius, graph, components and Laplacian
  double solve_seconds = 0.0;    ///< factorisation and eigen-solve

  /** Relative eigengap (lambda_{i+1} - lambda_i) / lambda_i for i < k-1. */
  Eigen::VectorXd eigengaps () const;
};

/** \brief Builds the graph Laplacian of points and computes its first non-zero eigenpairs.
  * \param[in] points N x 3 positions (any units)
  * \param[in] parameters see SpectralEmbeddingParameters
  * \return the embedding
  * \throws InputError for fewer points than neighbour_rank + 1, all-duplicate input, a refused
  *         split graph, or an invalid parameter (message names the parameter)
  */
SpectralEmbedding
computeSpectralEmbedding (const Eigen::MatrixX3d& points,
                          const SpectralEmbeddingParameters& parameters = SpectralEmbeddingParameters ());

} // namespace autopose

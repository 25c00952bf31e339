#pragma once

#include <autopose/features/gps_signature.h>
#include <autopose/features/spectral_embedding.h>

#include <pcl/features/feature.h>

namespace autopose {

/** \brief @b GPSEstimation computes the Global Point Signature (Rustamov 2007) of every point:
  * GPS(p) = (phi_1(p) / sqrt(lambda_1), ..., phi_N(p) / sqrt(lambda_N)) from the first N non-zero
  * eigenpairs of the Gaussian-weighted graph Laplacian of paper §2.1 (N = 3: the squeezed GPS).
  *
  * The Laplacian is built on all of the search surface (setSearchSurface, default: the input);
  * rows are reported for the input's indices (an input point off the surface takes the row of its
  * nearest surface point). setKSearch (k) sets the neighbour rank that fixes the graph radius r
  * (default 20, the paper's); setRadiusSearch (r) instead fixes r itself. Normalisation, sign
  * convention and degeneracy reporting: see computeSpectralEmbedding and doc/gps.md.
  *
  * Points off the embedded graph component (see setComponentPolicy) get NaN; on an error (too few
  * points, refused split graph, ...) PCL_ERROR says why and the output is empty.
  * \author autopose
  * \ingroup features
  */
template <typename PointInT, typename PointOutT = GPSSignature3>
class GPSEstimation : public pcl::Feature<PointInT, PointOutT>
{
public:
  /** Shared pointer to this class (PCL convention). */
  using Ptr = pcl::shared_ptr<GPSEstimation<PointInT, PointOutT>>;
  /** Shared pointer to a const instance of this class (PCL convention). */
  using ConstPtr = pcl::shared_ptr<const GPSEstimation<PointInT, PointOutT>>;
  /** The output cloud type, pcl::PointCloud<PointOutT> (from pcl::Feature). */
  using PointCloudOut = typename pcl::Feature<PointInT, PointOutT>::PointCloudOut;

  GPSEstimation ()
  {
    this->feature_name_ = "GPSEstimation";
    this->k_ = 20;
    parameters_.num_eigenpairs = PointOutT::descriptorSize ();
  }

  /** \brief Number of non-zero eigenpairs (at most PointOutT::descriptorSize ()). */
  void
  setNumberOfEigenpairs (int n)
  {
    parameters_.num_eigenpairs = n;
  }
  /** \brief Number of non-zero eigenpairs computed (default PointOutT::descriptorSize ()). */
  int
  getNumberOfEigenpairs () const
  {
    return (parameters_.num_eigenpairs);
  }

  /** \brief Number of seeded probe points whose k-th neighbour distances average to r. */
  void
  setRadiusProbePoints (int n)
  {
    parameters_.radius_probe_points = n;
  }
  /** \brief Number of probe points for the radius estimate (default 10). */
  int
  getRadiusProbePoints () const
  {
    return (parameters_.radius_probe_points);
  }

  /** \brief Multiplies the estimated r (larger for noisy input). */
  void
  setRadiusScale (double s)
  {
    parameters_.radius_scale = s;
  }
  /** \brief Factor on the estimated graph radius r (default 1). */
  double
  getRadiusScale () const
  {
    return (parameters_.radius_scale);
  }

  /** \brief Multiplies the kernel width h = r^2 / 36. */
  void
  setKernelScale (double s)
  {
    parameters_.kernel_scale = s;
  }
  /** \brief Factor on the kernel width h = r^2 / 36 (default 1). */
  double
  getKernelScale () const
  {
    return (parameters_.kernel_scale);
  }

  /** \brief Drop edges lighter than this fraction of the kernel's peak (0: the paper's graph). */
  void
  setEdgeWeightCutoff (double c)
  {
    parameters_.edge_weight_cutoff = c;
  }
  /** \brief Fraction of the kernel's peak below which edges are dropped (default 0.01). */
  double
  getEdgeWeightCutoff () const
  {
    return (parameters_.edge_weight_cutoff);
  }

  /** \brief Relative eigengap under which a pair is reported as near-degenerate. */
  void
  setDegeneracyThreshold (double t)
  {
    parameters_.degeneracy_threshold = t;
  }
  /** \brief Relative eigengap below which a pair is reported as near-degenerate (default 0.1). */
  double
  getDegeneracyThreshold () const
  {
    return (parameters_.degeneracy_threshold);
  }

  /** \brief What to do when the neighbour graph falls into pieces (default: embed the largest). */
  void
  setComponentPolicy (ComponentPolicy p)
  {
    parameters_.component_policy = p;
  }
  /** \brief What is done when the neighbour graph falls into pieces (default ComponentPolicy::kLargest). */
  ComponentPolicy
  getComponentPolicy () const
  {
    return (parameters_.component_policy);
  }

  /** \brief Seed of the probe points. */
  void
  setSeed (std::uint64_t seed)
  {
    parameters_.seed = seed;
  }
  /** \brief Seed of the probe points (default 42). */
  std::uint64_t
  getSeed () const
  {
    return (parameters_.seed);
  }

  /** \brief All parameters at once (k_ / search_radius_ still override the neighbour rank / r). */
  void
  setParameters (const SpectralEmbeddingParameters& p)
  {
    parameters_ = p;
  }
  /** \brief The parameters as stored; at compute, neighbour_rank is replaced by setKSearch's k, or
    * fixed_radius by setRadiusSearch's radius when one is set. */
  const SpectralEmbeddingParameters&
  getParameters () const
  {
    return (parameters_);
  }

  /** \brief The last computation's non-zero eigenvalues (ascending, unit-area body); empty after
    * a failure. */
  const Eigen::VectorXd&
  getEigenvalues () const
  {
    return (embedding_.eigenvalues);
  }

  /** \brief Relative eigengaps (lambda_{i+1} - lambda_i) / lambda_i of the last computation. */
  Eigen::VectorXd
  getEigengaps () const
  {
    return (embedding_.eigengaps ());
  }

  /** \brief Pairs (i, i+1) whose eigengap is below the degeneracy threshold: their order and
    * mixing are not determined; later stages should try both. */
  const std::vector<int>&
  getNearDegeneratePairs () const
  {
    return (embedding_.near_degenerate);
  }

  /** \brief Everything the last computation produced; rows indexed like the search surface
    * (NaN rows for its non-finite points and for points off the embedded component). */
  const SpectralEmbedding&
  getEmbedding () const
  {
    return (embedding_);
  }

protected:
  using pcl::Feature<PointInT, PointOutT>::feature_name_;
  using pcl::Feature<PointInT, PointOutT>::getClassName;
  using pcl::Feature<PointInT, PointOutT>::indices_;
  using pcl::Feature<PointInT, PointOutT>::input_;
  using pcl::Feature<PointInT, PointOutT>::surface_;
  using pcl::Feature<PointInT, PointOutT>::tree_;
  using pcl::Feature<PointInT, PointOutT>::k_;
  using pcl::Feature<PointInT, PointOutT>::search_radius_;

  /** \brief Builds the Laplacian of surface_, solves it, fills output for indices_. */
  void
  computeFeature (PointCloudOut& output) override;

private:
  SpectralEmbeddingParameters parameters_;
  SpectralEmbedding embedding_;
};

} // namespace autopose

#ifdef AUTOPOSE_NO_PRECOMPILE
#include <autopose/features/impl/gps_estimation.hpp>
#endif

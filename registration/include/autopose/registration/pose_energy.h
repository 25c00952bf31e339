#pragma once

#include <autopose/registration/invertible_fem.h>

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <Eigen/SparseCholesky>

#include <vector>

namespace autopose {
namespace registration {

/** \brief Rows of mean value weights over the control surface vertices, compressed (CSR): the
  * template surface samples where the cloud springs act. A sample's position is sum_k w_k x_col_k.
  * \ingroup registration
  */
struct SampleWeights
{
  std::vector<int> start;  ///< row r's entries are [start[r], start[r + 1])
  std::vector<int> col;    ///< control vertex of each entry
  std::vector<double> w;   ///< weight of each entry

  Eigen::Index
  rows () const { return start.empty () ? 0 : static_cast<Eigen::Index> (start.size ()) - 1; }

  /** \brief Sample positions at control positions x (rows () x 3; resized when needed). */
  void
  apply (const Eigen::MatrixX3d& x, Eigen::MatrixX3d& samples) const;

  /** \brief Adds W^T g to the control vertices' rows of out (g: one row per sample). */
  void
  addTransposed (const Eigen::MatrixX3d& g, Eigen::MatrixX3d& out) const;
};

/** \brief The alignment springs of one outer iteration of the posing (nearest neighbours,
  * falloffs and anchors frozen), in the normalised frame. Energy:
  * E_s(x) = 1/2 sum_v (k_v |x_v|^2 - 2 x_v . b_v + c_v)            (correspondence springs)
  *        + 1/2 sum_r (k_r |s_r|^2 - 2 s_r . b_r + c_r)             (cloud->mesh, roll springs)
  *        + sum_r w_r sigma2 / 2 (1 - exp (-|s_r - a_r|^2 / sigma2)) (mesh->cloud, Gaussian falloff)
  * with s = W x the samples. The last term's gradient is w_r exp (-d^2 / sigma2) (s_r - a_r): the
  * explicit flow's mesh->cloud force K_c (s - a), so both solvers descend the same energy.
  * \ingroup registration
  */
struct FrozenSprings
{
  Eigen::VectorXd vertex_k;   ///< per control vertex (size V, or empty: none)
  Eigen::MatrixX3d vertex_b;  ///< V x 3
  Eigen::VectorXd vertex_c;   ///< V
  Eigen::VectorXd sample_k;   ///< per sample (size S, or empty: none)
  Eigen::MatrixX3d sample_b;  ///< S x 3
  Eigen::VectorXd sample_c;   ///< S
  Eigen::VectorXd falloff_w;  ///< per sample K_c peak rate (size S, or empty: none)
  Eigen::MatrixX3d falloff_anchor;  ///< S x 3
  double falloff_sigma2 = 1.0;      ///< squared falloff width (normalised frame)

  /** \brief Sizes every term for V vertices and S samples and sets it to zero. */
  void
  reset (Eigen::Index vertices, Eigen::Index samples);
};

/** \brief Total posing energy elastic_scale * E_FEM (x) + E_s (x) of one outer iteration, its
  * gradient, and a positive semi-definite approximation of its Hessian.
  * \ingroup registration
  */
class PoseEnergy
{
public:
  PoseEnergy (const InvertibleFEM& fem, const SampleWeights& samples, double elastic_scale)
    : fem_ (fem), samples_ (samples), elastic_scale_ (elastic_scale) {}

  /** \brief Energy at x. */
  double
  energy (const Eigen::MatrixX3d& x, const FrozenSprings& springs) const;

  /** \brief Energy and gradient dE/dx (V x 3) at x. The elastic gradient is -computeForces. */
  double
  gradient (const Eigen::MatrixX3d& x, const FrozenSprings& springs, Eigen::MatrixX3d& grad) const;

  /** \brief gradient, and the elastic energy's projected per-tet Hessians at x from the same SVDs
    * (InvertibleFEM::computeForcesAndProjectedHessians; unscaled by elasticScale). */
  double
  gradient (const Eigen::MatrixX3d& x, const FrozenSprings& springs, Eigen::MatrixX3d& grad,
            std::vector<Eigen::Matrix<double, 12, 12>, Eigen::aligned_allocator<Eigen::Matrix<double, 12, 12>>>& tet_hessians) const;

  /** \brief Spring energy only (the elastic part excluded). */
  double
  springEnergy (const Eigen::MatrixX3d& x, const FrozenSprings& springs) const;

  const InvertibleFEM&
  fem () const { return fem_; }
  const SampleWeights&
  samples () const { return samples_; }
  double
  elasticScale () const { return elastic_scale_; }

private:
  const InvertibleFEM& fem_;
  const SampleWeights& samples_;
  double elastic_scale_;
  /** The springs' part of gradient, added to grad (which holds the elastic part); returns their energy. */
  double
  addSpringGradient (const Eigen::MatrixX3d& x, const FrozenSprings& springs, Eigen::MatrixX3d& grad) const;

  mutable Eigen::MatrixX3d sample_pos_, sample_grad_, fem_forces_;
};

/** \brief Outcome of one NewtonSolver::step. */
struct NewtonStepResult
{
  double energy_before = 0.0;  ///< at the input positions
  double energy_after = 0.0;   ///< at the accepted positions
  double step_rms = 0.0;       ///< RMS displacement of the control vertices taken (normalised frame)
  double step_length = 0.0;    ///< line search factor accepted (0: no descent found, x unchanged)
  int inverted_before = 0;     ///< inverted tets at the input
  int inverted_after = 0;      ///< ... at the accepted positions
};

/** \brief Newton's method on PoseEnergy: per-tet Hessians projected to be positive semi-definite
  * (InvertibleFEM::computeProjectedHessians), the springs' Gauss-Newton Hessian (the Gaussian
  * falloff by its weight at x, a majoriser of it), a sparse LDL^T factorisation (Eigen's
  * SimplicialLDLT, pattern analysed once per control mesh) and a backtracking line search that
  * decreases the energy and shortens steps that invert more tets (inversion_halvings). The sample springs' Hessian W^T K W keeps only
  * each row's larger weights (hessian_weight_cutoff) so that it stays sparse; a few conjugate
  * gradient iterations on the full Hessian, preconditioned by that factorisation, correct it.
  * \ingroup registration
  */
class NewtonSolver
{
public:
  /** \brief A row's weights below this fraction of its largest are left out of the factorised
    * Hessian (they enter through the CG correction). 0.05 keeps a few entries per sample, so the
    * factorised matrix stays near the tet mesh's own sparsity (the MVC rows themselves reach far). */
  double hessian_weight_cutoff = 0.05;
  /** \brief Conjugate gradient iterations on the full Hessian after the factorised solve (0: the
    * factorised approximation's step alone). */
  int cg_iterations = 4;
  /** \brief Largest displacement of any vertex in one step (energy's length unit; <= 0: unlimited):
    * the direction is shortened to it before the line search. */
  double max_step = 0.0;
  /** \brief A step that inverts more tets than there are is halved up to this many more times
    * (while it still decreases the energy); beyond that the energy decides, whose inverted
    * elements are pushed back (a stricter rule stalls where the minimum folds a sliver). */
  int inversion_halvings = 3;
  /** \brief Largest line search halvings before the step is given up. */
  int max_halvings = 30;

  /** \brief Analyses the Hessian's sparsity pattern for this FEM mesh and sample set (once per
    * control mesh; the values change every step). */
  void
  setStructure (const InvertibleFEM& fem, const SampleWeights& samples);

  /** \brief One Newton step with line search at x (updated in place). */
  NewtonStepResult
  step (const PoseEnergy& energy, const FrozenSprings& springs, Eigen::MatrixX3d& x);

  /** \brief The approximate Hessian assembled at the last step (3V x 3V, vertex-major), for tests. */
  const Eigen::SparseMatrix<double>&
  lastHessian () const { return hessian_; }

private:
  void
  assemble (const PoseEnergy& energy, const FrozenSprings& springs, const Eigen::MatrixX3d& x);

  Eigen::SparseMatrix<double> hessian_;  // full symmetric, fixed pattern
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt_;
  std::vector<int> tet_slot_;     // per tet, 12 x 12 entries: index into hessian_'s values
  std::vector<int> diag_slot_;    // per dof: index of its diagonal entry
  SampleWeights truncated_;       // the weights the factorised Hessian keeps
  std::vector<int> sample_slot_;  // per truncated entry pair of a row and coordinate c: index of (3 col_i + c, 3 col_j + c)
  std::vector<int> sample_slot_start_;
  Eigen::Index vertices_ = 0, num_tets_ = 0;
  bool analysed_ = false;
  std::vector<Eigen::Matrix<double, 12, 12>, Eigen::aligned_allocator<Eigen::Matrix<double, 12, 12>>> tet_hessians_;
  Eigen::VectorXd sample_curvature_;  // per sample: the springs' Gauss-Newton weight at x
  Eigen::MatrixX3d grad_, trial_, shorter_, direction_;
  Eigen::VectorXd g_, p_, r_, z_, d_, hd_;  // the step's vectors, kept to avoid allocating per step
};

} // namespace registration
} // namespace autopose

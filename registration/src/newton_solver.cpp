#include <autopose/registration/pose_energy.h>

#include <autopose/common/exceptions.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace autopose {
namespace registration {

namespace {

using Triplet = Eigen::Triplet<double>;

/** Index of entry (row, col) in the values of a compressed column-major matrix (-1: absent). */
int
slotOf (const Eigen::SparseMatrix<double>& m, int row, int col)
{
  const int* begin = m.innerIndexPtr () + m.outerIndexPtr ()[col];
  const int* end = m.innerIndexPtr () + m.outerIndexPtr ()[col + 1];
  const int* it = std::lower_bound (begin, end, row);
  return it != end && *it == row ? static_cast<int> (it - m.innerIndexPtr ()) : -1;
}

/** V x 3 rows <-> a 3V vector, vertex-major (dof 3 v + c). */
void
flatten (const Eigen::MatrixX3d& m, Eigen::VectorXd& v)
{
  v.resize (3 * m.rows ());
  for (Eigen::Index i = 0; i < m.rows (); ++i)
    for (int c = 0; c < 3; ++c)
      v[3 * i + c] = m (i, c);
}

void
unflatten (const Eigen::VectorXd& v, Eigen::MatrixX3d& m)
{
  m.resize (v.size () / 3, 3);
  for (Eigen::Index i = 0; i < m.rows (); ++i)
    for (int c = 0; c < 3; ++c)
      m (i, c) = v[3 * i + c];
}

/** out += sum_r c_r W_r^T (W_r v), per coordinate (v, out as 3V vectors). */
void
addWeightedGram (const SampleWeights& W, const Eigen::VectorXd& c, double sign, const Eigen::VectorXd& v, Eigen::VectorXd& out)
{
  for (Eigen::Index r = 0; r < W.rows (); ++r)
  {
    if (c[r] == 0.0)
      continue;
    double s[3] = {0.0, 0.0, 0.0};
    for (int k = W.start[r]; k < W.start[r + 1]; ++k)
      for (int d = 0; d < 3; ++d)
        s[d] += W.w[k] * v[3 * W.col[k] + d];
    const double f = sign * c[r];
    for (int k = W.start[r]; k < W.start[r + 1]; ++k)
      for (int d = 0; d < 3; ++d)
        out[3 * W.col[k] + d] += f * W.w[k] * s[d];
  }
}

} // namespace

void
NewtonSolver::setStructure (const InvertibleFEM& fem, const SampleWeights& samples)
{
  vertices_ = fem.numVertices ();
  const Eigen::MatrixX4i& tets = fem.getTetrahedra ();
  num_tets_ = tets.rows ();
  const int n = static_cast<int> (3 * vertices_);
  // The factorised Hessian keeps each sample row's larger weights only.
  truncated_ = SampleWeights ();
  truncated_.start.push_back (0);
  for (Eigen::Index r = 0; r < samples.rows (); ++r)
  {
    double big = 0.0;
    for (int k = samples.start[r]; k < samples.start[r + 1]; ++k)
      big = std::max (big, std::abs (samples.w[k]));
    for (int k = samples.start[r]; k < samples.start[r + 1]; ++k)
      if (std::abs (samples.w[k]) >= hessian_weight_cutoff * big)
      {
        truncated_.col.push_back (samples.col[k]);
        truncated_.w.push_back (samples.w[k]);
      }
    truncated_.start.push_back (static_cast<int> (truncated_.w.size ()));
  }
  std::vector<Triplet> pattern;
  pattern.reserve (static_cast<std::size_t> (144 * num_tets_ + n));
  for (int i = 0; i < n; ++i)
    pattern.emplace_back (i, i, 0.0);
  for (Eigen::Index t = 0; t < num_tets_; ++t)
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b)
        for (int c = 0; c < 3; ++c)
          for (int d = 0; d < 3; ++d)
            pattern.emplace_back (3 * tets (t, a) + c, 3 * tets (t, b) + d, 0.0);
  for (Eigen::Index r = 0; r < truncated_.rows (); ++r)
    for (int i = truncated_.start[r]; i < truncated_.start[r + 1]; ++i)
      for (int j = truncated_.start[r]; j < truncated_.start[r + 1]; ++j)
        for (int c = 0; c < 3; ++c)
          pattern.emplace_back (3 * truncated_.col[i] + c, 3 * truncated_.col[j] + c, 0.0);
  hessian_.resize (n, n);
  hessian_.setFromTriplets (pattern.begin (), pattern.end ());
  hessian_.makeCompressed ();
  pattern.clear ();
  pattern.shrink_to_fit ();

  diag_slot_.resize (static_cast<std::size_t> (n));
  for (int i = 0; i < n; ++i)
    diag_slot_[static_cast<std::size_t> (i)] = slotOf (hessian_, i, i);
  tet_slot_.resize (static_cast<std::size_t> (144 * num_tets_));
  for (Eigen::Index t = 0; t < num_tets_; ++t)
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b)
        for (int c = 0; c < 3; ++c)
          for (int d = 0; d < 3; ++d)
            tet_slot_[static_cast<std::size_t> (144 * t + 12 * (3 * a + c) + 3 * b + d)] =
                slotOf (hessian_, 3 * tets (t, a) + c, 3 * tets (t, b) + d);
  sample_slot_start_.assign (1, 0);
  sample_slot_.clear ();
  for (Eigen::Index r = 0; r < truncated_.rows (); ++r)
  {
    for (int i = truncated_.start[r]; i < truncated_.start[r + 1]; ++i)
      for (int j = truncated_.start[r]; j < truncated_.start[r + 1]; ++j)
        for (int c = 0; c < 3; ++c)
          sample_slot_.push_back (slotOf (hessian_, 3 * truncated_.col[i] + c, 3 * truncated_.col[j] + c));
    sample_slot_start_.push_back (static_cast<int> (sample_slot_.size ()));
  }
  ldlt_.analyzePattern (hessian_);
  analysed_ = true;
}

void
NewtonSolver::assemble (const PoseEnergy& energy, const FrozenSprings& springs, const Eigen::MatrixX3d& x)
{
  // tet_hessians_ are those at x (step computes them with the gradient).
  double* values = hessian_.valuePtr ();
  std::fill (values, values + hessian_.nonZeros (), 0.0);
  const double es = energy.elasticScale ();
  for (Eigen::Index t = 0; t < num_tets_; ++t)
  {
    const Eigen::Matrix<double, 12, 12>& H = tet_hessians_[static_cast<std::size_t> (t)];
    const int* slot = &tet_slot_[static_cast<std::size_t> (144 * t)];
    for (int i = 0; i < 12; ++i)
      for (int j = 0; j < 12; ++j)
        values[slot[12 * i + j]] += es * H (i, j);
  }
  for (Eigen::Index v = 0; v < springs.vertex_k.size (); ++v)
    for (int c = 0; c < 3; ++c)
      values[diag_slot_[static_cast<std::size_t> (3 * v + c)]] += springs.vertex_k[v];
  // Sample springs: Gauss-Newton weight per sample (the falloff term by its weight at x, which
  // majorises the Gaussian's own curvature).
  const SampleWeights& W = energy.samples ();
  const Eigen::Index S = W.rows ();
  sample_curvature_.setZero (S);
  if (springs.sample_k.size () == S)
    sample_curvature_ += springs.sample_k;
  if (springs.falloff_w.size () == S)
  {
    W.apply (x, trial_);
    for (Eigen::Index r = 0; r < S; ++r)
      if (springs.falloff_w[r] != 0.0)
        sample_curvature_[r] +=
            springs.falloff_w[r] * std::exp (-(trial_.row (r) - springs.falloff_anchor.row (r)).squaredNorm () / springs.falloff_sigma2);
  }
  for (Eigen::Index r = 0; r < S; ++r)
  {
    if (sample_curvature_[r] == 0.0)
      continue;
    const int m = truncated_.start[r + 1] - truncated_.start[r];
    const int* slot = &sample_slot_[static_cast<std::size_t> (sample_slot_start_[r])];
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j)
      {
        const double h = sample_curvature_[r] * truncated_.w[truncated_.start[r] + i] * truncated_.w[truncated_.start[r] + j];
        for (int c = 0; c < 3; ++c)
          values[slot[3 * (m * i + j) + c]] += h;
      }
  }
  // A tiny Levenberg term keeps the factorisation defined where only the (projected) elastic
  // energy holds a vertex and it has no curvature along some direction.
  double trace = 0.0;
  for (int s : diag_slot_)
    trace += values[s];
  const double damping = 1e-9 * trace / static_cast<double> (diag_slot_.size ()) + 1e-300;
  for (int s : diag_slot_)
    values[s] += damping;
}

NewtonStepResult
NewtonSolver::step (const PoseEnergy& energy, const FrozenSprings& springs, Eigen::MatrixX3d& x)
{
  if (!analysed_ || x.rows () != vertices_ || energy.samples ().rows () != truncated_.rows ())
    throw InputError ("NewtonSolver::step: setStructure was not called for this control volume and sample set");
  NewtonStepResult out;
  out.energy_before = energy.gradient (x, springs, grad_, tet_hessians_);
  out.energy_after = out.energy_before;
  out.inverted_before = out.inverted_after = energy.fem ().countInverted (x);
  assemble (energy, springs, x);
  ldlt_.factorize (hessian_);
  Eigen::VectorXd& g = g_;
  Eigen::VectorXd& p = p_;
  flatten (grad_, g);
  if (ldlt_.info () == Eigen::Success)
    p = -ldlt_.solve (g);
  else
    p = -g;
  const double g_a_g = std::abs (g.dot (p));  // g^T A^-1 g, the CG's scale
  // Conjugate gradients on the full Hessian H = A + W^T K W - W_t^T K W_t, preconditioned by A^-1.
  if (cg_iterations > 0 && ldlt_.info () == Eigen::Success)
  {
    const SampleWeights& W = energy.samples ();
    auto applyH = [&] (const Eigen::VectorXd& v, Eigen::VectorXd& hv) {
      hv.noalias () = hessian_ * v;  // stored in full
      addWeightedGram (W, sample_curvature_, 1.0, v, hv);
      addWeightedGram (truncated_, sample_curvature_, -1.0, v, hv);
    };
    Eigen::VectorXd &r = r_, &z = z_, &d = d_, &hd = hd_;
    applyH (p, hd);
    r = -g - hd;
    z = ldlt_.solve (r);
    d = z;
    double rz = r.dot (z);
    const double stop = 1e-6 * g_a_g;
    for (int k = 0; k < cg_iterations && rz > stop; ++k)
    {
      applyH (d, hd);
      const double dhd = d.dot (hd);
      if (!(dhd > 0.0))
        break;
      const double alpha = rz / dhd;
      p += alpha * d;
      r -= alpha * hd;
      z = ldlt_.solve (r);
      const double rz_next = r.dot (z);
      d = z + (rz_next / rz) * d;
      rz = rz_next;
    }
  }
  double slope = g.dot (p);
  if (!(slope < 0.0))
  {
    p = -g;
    slope = -g.squaredNorm ();
  }
  unflatten (p, direction_);
  if (max_step > 0.0)
  {
    const double longest = direction_.rowwise ().norm ().maxCoeff ();
    if (longest > max_step)
    {
      direction_ *= max_step / longest;
      slope *= max_step / longest;
    }
  }
  // Backtracking (Armijo) line search; a step that inverts more tets is shortened further, at
  // most inversion_halvings times (the invertible elements' energy pushes inverted ones back).
  double alpha = 1.0;
  double e = 0.0;
  int h = 0;
  for (; h <= max_halvings; ++h, alpha *= 0.5)
  {
    trial_ = x + alpha * direction_;
    e = energy.energy (trial_, springs);
    if (e <= out.energy_before + 1e-4 * alpha * slope)
      break;
  }
  if (h > max_halvings)
    return out;
  int inverted = energy.fem ().countInverted (trial_);
  for (int k = 0; k < inversion_halvings && inverted > out.inverted_before; ++k)
  {
    shorter_ = x + 0.5 * alpha * direction_;
    const int inv = energy.fem ().countInverted (shorter_);
    const double es = energy.energy (shorter_, springs);
    if (!(es <= out.energy_before + 0.5e-4 * alpha * slope))
      break;
    alpha *= 0.5;
    trial_.swap (shorter_);
    e = es;
    inverted = inv;
  }
  out.energy_after = e;
  out.inverted_after = inverted;
  out.step_length = alpha;
  out.step_rms = alpha * std::sqrt (direction_.squaredNorm () / static_cast<double> (x.rows ()));
  x = trial_;
  return out;
}

} // namespace registration
} // namespace autopose

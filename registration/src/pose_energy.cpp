#include <autopose/registration/pose_energy.h>

#include <autopose/common/exceptions.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace autopose {
namespace registration {

void
SampleWeights::apply (const Eigen::MatrixX3d& x, Eigen::MatrixX3d& samples) const
{
  const Eigen::Index n = rows ();
  if (samples.rows () != n)
    samples.resize (n, 3);
  for (Eigen::Index r = 0; r < n; ++r)
  {
    Eigen::RowVector3d q = Eigen::RowVector3d::Zero ();
    for (int k = start[r]; k < start[r + 1]; ++k)
      q += w[k] * x.row (col[k]);
    samples.row (r) = q;
  }
}

void
SampleWeights::addTransposed (const Eigen::MatrixX3d& g, Eigen::MatrixX3d& out) const
{
  const Eigen::Index n = rows ();
  for (Eigen::Index r = 0; r < n; ++r)
    for (int k = start[r]; k < start[r + 1]; ++k)
      out.row (col[k]) += w[k] * g.row (r);
}

void
FrozenSprings::reset (Eigen::Index vertices, Eigen::Index samples)
{
  vertex_k.setZero (vertices);
  vertex_b.setZero (vertices, 3);
  vertex_c.setZero (vertices);
  sample_k.setZero (samples);
  sample_b.setZero (samples, 3);
  sample_c.setZero (samples);
  falloff_w.setZero (samples);
  falloff_anchor.setZero (samples, 3);
}

namespace {

/** Checks that the springs fit V vertices and S samples (every term sized or empty). */
void
checkSizes (const FrozenSprings& s, Eigen::Index V, Eigen::Index S)
{
  const bool ok = (s.vertex_k.size () == 0 || (s.vertex_k.size () == V && s.vertex_b.rows () == V && s.vertex_c.size () == V)) &&
                  (s.sample_k.size () == 0 || (s.sample_k.size () == S && s.sample_b.rows () == S && s.sample_c.size () == S)) &&
                  (s.falloff_w.size () == 0 || (s.falloff_w.size () == S && s.falloff_anchor.rows () == S));
  if (!ok)
    throw InputError ("PoseEnergy: the springs are sized for another mesh (" + std::to_string (V) + " vertices, " +
                      std::to_string (S) + " samples expected)");
}

} // namespace

double
PoseEnergy::springEnergy (const Eigen::MatrixX3d& x, const FrozenSprings& s) const
{
  checkSizes (s, x.rows (), samples_.rows ());
  double e = 0.0;
  for (Eigen::Index v = 0; v < s.vertex_k.size (); ++v)
    if (s.vertex_k[v] != 0.0)
      e += 0.5 * (s.vertex_k[v] * x.row (v).squaredNorm () - 2.0 * x.row (v).dot (s.vertex_b.row (v)) + s.vertex_c[v]);
  if (s.sample_k.size () == 0 && s.falloff_w.size () == 0)
    return e;
  samples_.apply (x, sample_pos_);
  for (Eigen::Index r = 0; r < s.sample_k.size (); ++r)
    e += 0.5 * (s.sample_k[r] * sample_pos_.row (r).squaredNorm () - 2.0 * sample_pos_.row (r).dot (s.sample_b.row (r)) +
                s.sample_c[r]);
  for (Eigen::Index r = 0; r < s.falloff_w.size (); ++r)
    if (s.falloff_w[r] != 0.0)
    {
      const double d2 = (sample_pos_.row (r) - s.falloff_anchor.row (r)).squaredNorm ();
      e += 0.5 * s.falloff_w[r] * s.falloff_sigma2 * (1.0 - std::exp (-d2 / s.falloff_sigma2));
    }
  return e;
}

double
PoseEnergy::energy (const Eigen::MatrixX3d& x, const FrozenSprings& s) const
{
  return elastic_scale_ * fem_.computeEnergy (x) + springEnergy (x, s);
}

double
PoseEnergy::gradient (const Eigen::MatrixX3d& x, const FrozenSprings& s, Eigen::MatrixX3d& grad) const
{
  const double elastic = elastic_scale_ * fem_.computeForces (x, fem_forces_);
  grad = -elastic_scale_ * fem_forces_;
  return elastic + addSpringGradient (x, s, grad);
}

double
PoseEnergy::gradient (const Eigen::MatrixX3d& x, const FrozenSprings& s, Eigen::MatrixX3d& grad,
                      std::vector<Eigen::Matrix<double, 12, 12>, Eigen::aligned_allocator<Eigen::Matrix<double, 12, 12>>>& tet_hessians) const
{
  const double elastic = elastic_scale_ * fem_.computeForcesAndProjectedHessians (x, fem_forces_, tet_hessians);
  grad = -elastic_scale_ * fem_forces_;
  return elastic + addSpringGradient (x, s, grad);
}

double
PoseEnergy::addSpringGradient (const Eigen::MatrixX3d& x, const FrozenSprings& s, Eigen::MatrixX3d& grad) const
{
  const double springs = springEnergy (x, s);  // also leaves the sample positions in sample_pos_
  for (Eigen::Index v = 0; v < s.vertex_k.size (); ++v)
    if (s.vertex_k[v] != 0.0)
      grad.row (v) += s.vertex_k[v] * x.row (v) - s.vertex_b.row (v);
  const Eigen::Index S = samples_.rows ();
  if (s.sample_k.size () == 0 && s.falloff_w.size () == 0)
    return springs;
  sample_grad_.setZero (S, 3);
  for (Eigen::Index r = 0; r < s.sample_k.size (); ++r)
    sample_grad_.row (r) += s.sample_k[r] * sample_pos_.row (r) - s.sample_b.row (r);
  for (Eigen::Index r = 0; r < s.falloff_w.size (); ++r)
    if (s.falloff_w[r] != 0.0)
    {
      const Eigen::RowVector3d diff = sample_pos_.row (r) - s.falloff_anchor.row (r);
      sample_grad_.row (r) += s.falloff_w[r] * std::exp (-diff.squaredNorm () / s.falloff_sigma2) * diff;
    }
  samples_.addTransposed (sample_grad_, grad);
  return springs;
}

} // namespace registration
} // namespace autopose

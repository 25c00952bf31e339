// The alignment springs of the posing energy (paper §3.3-3.4): correspondence springs, cloud
// springs in both directions, the roll springs, and Newton's frozen copy of them.
#include "solver_stages.h"

#include <cmath>

namespace autopose {
namespace registration {
namespace detail {

void
assignCloudToMesh (SolverState& s)
{
  // Nearest sample of every scan point (frozen between re-queries, paper §3.4); the mean count
  // per used sample makes K_p independent of the scan's density.
  CloudSprings& c = s.cloud;
  const Eigen::Index np = s.num_points, n = s.samples.count;
  s.samples.rows.apply (s.flow.x, c.sample_pos);
  c.surface_tree.query (s.scan, np, c.sample_pos, n, c.nn_index, c.nn_d2);
  c.point_sum.setZero ();
  c.point_count.setZero ();
  c.point_sq.setZero ();
  for (Eigen::Index p = 0; p < np; ++p)
    if (c.nn_d2[p] <= c.outlier2)
    {
      const int r = c.nn_index[p];
      c.point_sum.row (r) += s.scan.row (p);
      c.point_count[r] += 1.0;
      c.point_sq[r] += s.scan.row (p).squaredNorm ();
    }
  const Eigen::Index used = (c.point_count.array () > 0.0).count ();
  c.mean_count = used > 0 ? c.point_count.sum () / static_cast<double> (used) : 1.0;
}

namespace {

/** Mesh->cloud anchors: each sample's mean of its k nearest scan points (on a noisy scan the
  * nearest one alone carries the full noise into the anchor; k points average it by ~sqrt (k)). */
void
requeryAnchors (SolverState& s)
{
  CloudSprings& c = s.cloud;
  const int k = c.neighbours;
  const Eigen::Index n = s.samples.count;
  c.scan_tree.queryK (s.scan, c.sample_pos, n, k, c.mc_index);
  for (Eigen::Index r = 0; r < n; ++r)
  {
    Eigen::RowVector3d q = Eigen::RowVector3d::Zero ();
    for (int j = 0; j < k; ++j)
      q += s.scan.row (c.mc_index[r * k + j]);
    c.anchor.row (r) = q / static_cast<double> (k);
  }
}

/** The normal-line rule at positions p: a sample's anchor counts only when it lies within
  * cloud_normal_angle of the sample's normal line (either side). Off to the side it is a rim or
  * another part, not the sample's own surface (a single view's silhouette seen from the unseen
  * side, a limb resting on another). The normal is the template's own at rest, carried by the
  * affine map F of the sample's control tet (normals map by cof (F) = det (F) F^-T; the sign does
  * not matter for a line). Frozen with the anchors until the next re-query. */
void
applyNormalRule (SolverState& s, const Eigen::MatrixX3d& p)
{
  CloudSprings& c = s.cloud;
  const SolverSamples& smp = s.samples;
  for (Eigen::Index r = 0; r < smp.count; ++r)
  {
    const Eigen::Vector4i tet = s.in.volume.tetrahedra.row (smp.tet[r]);
    Eigen::Matrix3d Ds;
    for (int col = 0; col < 3; ++col)
      Ds.col (col) = (p.row (tet[col + 1]) - p.row (tet[0])).transpose ();
    const Eigen::Matrix3d F = Ds * smp.dm_inverse[r];
    const Eigen::Vector3d n0 = s.in.sample_normals.row (r).transpose ();
    const Eigen::Vector3d n =
        F.col (1).cross (F.col (2)) * n0[0] + F.col (2).cross (F.col (0)) * n0[1] + F.col (0).cross (F.col (1)) * n0[2];
    const Eigen::Vector3d dir = (c.anchor.row (r) - c.sample_pos.row (r)).transpose ();
    const double nn = n.norm (), dn = dir.norm ();
    // a sample on its scan point (dn = 0) or with a degenerate normal keeps its spring
    c.valid[r] = nn > 0.0 && dn > 0.0 && std::abs (n.dot (dir)) < smp.normal_cos * nn * dn ? 0.0 : 1.0;
  }
}

/** Per control vertex, a diagonal (Jacobi) spring with the sample springs' gradient W^T r and
  * the Gershgorin bound of their Hessian W^T K W as its rate, so that the implicit step stays
  * stable. */
void
buildJacobiSprings (SolverState& s, const Eigen::MatrixX3d& p)
{
  CloudSprings& c = s.cloud;
  const SampleWeights& w = s.samples.rows;
  const Eigen::VectorXd& inv_mass = s.material.inv_mass;
  c.jac_target.setZero ();
  c.jac_rate.setZero ();
  for (Eigen::Index r = 0; r < s.samples.count; ++r)
    for (int k = w.start[r]; k < w.start[r + 1]; ++k)
    {
      const int v = w.col[k];
      c.jac_target.row (v) += w.w[k] * c.sample_res.row (r);                           // gradient W^T r
      c.jac_rate[v] += std::abs (w.w[k]) * c.sample_c[r] * s.samples.abs_sum[r];       // Gershgorin row
    }
  for (Eigen::Index v = 0; v < s.num_surface; ++v)
    if (c.jac_rate[v] > 0.0)
    {
      // rate 2D/m towards y + g / (2D), i.e. target += (2D y + g) / m: the factor 2 keeps the
      // preconditioned spring Hessian below 1/2, so that with the elastic part (<= cfl / 1.5)
      // the accelerated step stays below 1 / L (FISTA's condition).
      c.jac_target.row (v) = (2.0 * c.jac_rate[v] * p.row (v) + c.jac_target.row (v)) * inv_mass[v];
      c.jac_rate[v] *= 2.0 * inv_mass[v];
    }
}

} // namespace

double
buildCloudSprings (SolverState& s, const Eigen::MatrixX3d& p, bool requery)
{
  const GradientFlowParameters& par = s.par;
  CloudSprings& c = s.cloud;
  const double kc = par.springs.alignment_stiffness * s.samples.mass;
  const double kp = par.springs.alignment_stiffness * par.springs.cloud_to_mesh_ratio * s.samples.mass / c.mean_count;
  s.samples.rows.apply (p, c.sample_pos);
  // The mesh->cloud anchors are re-queried with the cloud->mesh pairs and frozen in between
  // (paper §3.4): a nearest-neighbour search every iteration would cost a large share of the flow.
  if (requery)
  {
    requeryAnchors (s);
    if (s.samples.normal_rule)
      applyNormalRule (s, p);
  }
  double energy = 0.0;
  for (Eigen::Index r = 0; r < s.samples.count; ++r)
  {
    // mesh -> cloud: to the anchor, Gaussian falloff
    const Eigen::RowVector3d q = c.anchor.row (r);
    const double dist2 = (q - c.sample_pos.row (r)).squaredNorm ();
    const double kr = c.valid[r] * kc * std::exp (-dist2 / c.sigma2);
    // cloud -> mesh: the points assigned to this sample
    c.sample_res.row (r) = kr * (q - c.sample_pos.row (r)) + kp * (c.point_sum.row (r) - c.point_count[r] * c.sample_pos.row (r));
    c.sample_c[r] = kr + kp * c.point_count[r];
    energy += 0.5 * kr * dist2 +
              0.5 * kp * (c.point_sq[r] - 2.0 * c.sample_pos.row (r).dot (c.point_sum.row (r)) + c.point_count[r] * c.sample_pos.row (r).squaredNorm ());
  }
  // Roll springs (roll search): the turned region's samples towards their turned positions.
  const double kroll = par.roll.stiffness * kc;
  for (std::size_t i = 0; s.roll.active && i < s.roll.sample.size (); ++i)
  {
    const int r = s.roll.sample[i];
    const Eigen::RowVector3d diff = s.roll.anchor.row (static_cast<Eigen::Index> (i)) - c.sample_pos.row (r);
    c.sample_res.row (r) += kroll * diff;
    c.sample_c[r] += kroll;
    energy += 0.5 * kroll * diff.squaredNorm ();
  }
  buildJacobiSprings (s, p);
  return energy;
}

void
addCorrespondenceSprings (SolverState& s, double rate)
{
  const CorrespondenceSprings& corr = s.corr;
  FlowState& f = s.flow;
  for (Eigen::Index j = 0; j < corr.count; ++j)
  {
    if (!corr.active[j])
      continue;
    const int v = corr.vertex[j];
    f.spring_rate[v] += rate;
    f.spring_target.row (v) += rate * corr.target.row (j);
    f.spring_energy_c[v] += rate * corr.target.row (j).squaredNorm ();
  }
}

double
springEnergy (const SolverState& s, const Eigen::MatrixX3d& p)
{
  // sum_i m_i / 2 sum_j k_j |p_i - anchor_j|^2, expanded.
  const FlowState& f = s.flow;
  const Eigen::VectorXd& mass = s.material.mass;
  double e = 0.0;
  for (Eigen::Index v = 0; v < s.num_vertices; ++v)
    if (f.spring_rate[v] > 0.0)
      e += 0.5 * mass[v] *
           (f.spring_rate[v] * p.row (v).squaredNorm () - 2.0 * p.row (v).dot (f.spring_target.row (v)) +
            f.spring_energy_c[v]);
  return e;
}

void
freezeSprings (SolverState& s, int stage)
{
  const GradientFlowParameters& par = s.par;
  const CorrespondenceSprings& corr = s.corr;
  const CloudSprings& c = s.cloud;
  FrozenSprings& frozen = s.frozen;
  const Eigen::VectorXd& mass = s.material.mass;
  frozen.reset (s.num_vertices, s.samples.count);
  const double corr_rate = par.springs.correspondence_stiffness * (stage == 1 ? 1.0 : par.springs.correspondence_weight_in_cloud_stage);
  for (Eigen::Index j = 0; j < corr.count && corr_rate > 0.0; ++j)
    if (corr.active[j])
    {
      const int v = corr.vertex[j];
      const double k = mass[v] * corr_rate;
      frozen.vertex_k[v] += k;
      frozen.vertex_b.row (v) += k * corr.target.row (j);
      frozen.vertex_c[v] += k * corr.target.row (j).squaredNorm ();
    }
  if (stage == 1)
    return;
  const double kc = par.springs.alignment_stiffness * s.samples.mass;
  const double kp = par.springs.alignment_stiffness * par.springs.cloud_to_mesh_ratio * s.samples.mass / c.mean_count;
  frozen.falloff_sigma2 = c.sigma2;
  for (Eigen::Index r = 0; r < s.samples.count; ++r)
  {
    frozen.falloff_w[r] = c.valid[r] * kc;
    frozen.falloff_anchor.row (r) = c.anchor.row (r);
    frozen.sample_k[r] = kp * c.point_count[r];
    frozen.sample_b.row (r) = kp * c.point_sum.row (r);
    frozen.sample_c[r] = kp * c.point_sq[r];
  }
  const double kroll = par.roll.stiffness * kc;
  for (std::size_t i = 0; s.roll.active && i < s.roll.sample.size (); ++i)
  {
    const int r = s.roll.sample[i];
    const Eigen::RowVector3d a = s.roll.anchor.row (static_cast<Eigen::Index> (i));
    frozen.sample_k[r] += kroll;
    frozen.sample_b.row (r) += kroll * a;
    frozen.sample_c[r] += kroll * a.squaredNorm ();
  }
}

} // namespace detail
} // namespace registration
} // namespace autopose

// The set-up of one solve: input checks, pre-alignment and normalised frame, material and step
// bound, surface samples (doc/posing.md "The stages of one solve").
#include "solver_stages.h"

#include <autopose/common/exceptions.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace autopose {
namespace registration {
namespace detail {

void
validateSolverInputs (const GradientFlowParameters& par, const SolverInputs& d)
{
  if (!d.has_volume || d.volume.numTetrahedra () == 0)
    throw InputError ("GradientFlowSolver: no control volume (set the template bundle)");
  const Eigen::Index ns = d.volume.num_surface_vertices;
  const Eigen::Index nv = d.volume.numVertices ();
  if (ns <= 3 || ns > nv)
    throw InputError ("GradientFlowSolver: the control volume has " + std::to_string (ns) +
                      " surface vertices of " + std::to_string (nv) + " (need 4 or more)");
  if (par.newton.first_stage < 0)
    throw InputError ("GradientFlowSolver: newton.first_stage is " + std::to_string (par.newton.first_stage) +
                      " (need 0 or more: the first stage Newton minimises)");
  if (d.target.rows () < 10)
    throw InputError ("GradientFlowSolver: the target has " + std::to_string (d.target.rows ()) +
                      " points (need at least 10)");
  // Warm start: the previous frame's cage and similarity replace the correspondences' start.
  const bool warm = d.initial_positions.rows () > 0;
  if (warm && (d.initial_positions.rows () != nv || !d.initial_positions.allFinite () || !d.initial_pre_alignment.allFinite ()))
    throw InputError ("GradientFlowSolver: the warm start has " + std::to_string (d.initial_positions.rows ()) +
                      " positions for a control volume of " + std::to_string (nv) + " vertices, or non-finite values "
                      "(give the previous result's positions and pre_alignment for the same control volume)");
  if (!warm && (d.corr_template.rows () < 3 || d.corr_template.rows () != d.corr_target.rows ()))
    throw InputError ("GradientFlowSolver: need at least 3 correspondences, got " +
                      std::to_string (d.corr_template.rows ()));
  if (!warm && !d.corr_kept.empty () && static_cast<Eigen::Index> (d.corr_kept.size ()) != d.corr_template.rows ())
    throw InputError ("GradientFlowSolver: " + std::to_string (d.corr_kept.size ()) + " never-rejected flags for " +
                      std::to_string (d.corr_template.rows ()) + " correspondences (need one per pair, or none)");
  if (!(par.springs.alignment_stiffness >= 0.0) || !(par.springs.correspondence_stiffness >= 0.0) ||
      !(par.springs.falloff_width > 0.0) || !(par.material.youngs_modulus > 0.0) || !(par.explicit_flow.cfl_number > 0.0 && par.explicit_flow.cfl_number < 1.0))
    throw InputError ("GradientFlowSolver: springs.alignment_stiffness, springs.correspondence_stiffness >= 0, "
                      "springs.falloff_width, material.youngs_modulus > 0 and explicit_flow.cfl_number in (0, 1) are required");
  if (par.plastic.rounds < 0 || !(par.plastic.min_stretch > 0.0 && par.plastic.min_stretch <= 1.0) ||
      !(par.plastic.max_stretch >= 1.0) || !(par.plastic.stiffness_factor > 0.0) || !(par.explicit_flow.max_step_growth >= 1.0) ||
      !(par.plastic.poisson_ratio < 0.5) || !(par.tolerances.initial_alignment_factor >= 1.0) ||
      !(par.pre_alignment.scale >= 0.0) || !std::isfinite (par.pre_alignment.scale))
    throw InputError ("GradientFlowSolver: plastic.rounds >= 0, plastic.min_stretch in (0, 1], plastic.max_stretch >= 1, "
                      "plastic.stiffness_factor > 0, explicit_flow.max_step_growth >= 1, plastic.poisson_ratio < 0.5, "
                      "tolerances.initial_alignment_factor >= 1 and a finite pre_alignment.scale >= 0 are required");
  if (d.sample_weights.rows () > 0 && d.sample_weights.cols () != ns)
    throw InputError ("GradientFlowSolver: surface sample weights have " + std::to_string (d.sample_weights.cols ()) +
                      " columns, the control surface has " + std::to_string (ns) + " vertices");
}

void
preAlign (SolverState& s)
{
  const GradientFlowParameters& par = s.par;
  const SolverInputs& d = s.in;
  const Eigen::Index ns = s.num_surface;
  // Each correspondence acts on the control surface vertex nearest its template point.
  CorrespondenceSprings& corr = s.corr;
  corr.count = s.warm ? 0 : d.corr_template.rows ();
  if (!s.warm)
    corr.kept = d.corr_kept;
  corr.vertex.resize (corr.count);
  for (Eigen::Index j = 0; j < corr.count; ++j)
  {
    Eigen::Index best;
    (d.volume.vertices.topRows (ns).rowwise () - d.corr_template.row (j)).rowwise ().squaredNorm ().minCoeff (&best);
    corr.vertex[j] = static_cast<int> (best);
  }
  corr.active.assign (corr.count, 1);
  const Eigen::Matrix4d T = s.warm ? d.initial_pre_alignment
                            : par.pre_alignment.estimate_scale && par.pre_alignment.scale > 0.0
                                ? estimateSimilarityWithScale (d.corr_template, d.corr_target, par.pre_alignment.scale)
                                : estimateSimilarity (d.corr_template, d.corr_target, par.pre_alignment.estimate_scale);
  const double scale = T.block<3, 3> (0, 0).col (0).norm ();
  if (!(scale > 0.0) || !std::isfinite (scale))
    throw InputError ("GradientFlowSolver: the correspondences give no usable alignment (collinear or repeated points)");
  Eigen::MatrixX3d rest = (d.volume.vertices * T.block<3, 3> (0, 0).transpose ()).rowwise () +
                          T.block<3, 1> (0, 3).transpose ();

  // Normalised frame: lengths in units of the body size L, origin at the centroid. L is the
  // bounding-box diagonal of the pre-aligned volume in the scan's axes, so it still varies by a
  // few % with the scan's orientation; the length defaults were chosen with this box (the one in
  // the template's own axes is up to 10 % smaller for a bent pose).
  const double L = (rest.colwise ().maxCoeff () - rest.colwise ().minCoeff ()).norm ();
  // The frame is also turned back to the template's own orientation (row vectors times the
  // pre-alignment's rotation R undo it): the explicit step's Gershgorin bounds depend on the axes,
  // so that apart from L the flow is the same for any rigid motion of the scan.
  const Eigen::Matrix3d R = T.block<3, 3> (0, 0) / scale;
  const Eigen::RowVector3d centre = rest.colwise ().mean ();
  const double inv_L = 1.0 / L;
  s.rest = ((rest.rowwise () - centre) * inv_L) * R;
  s.scan = ((d.target.rowwise () - centre) * inv_L) * R;
  corr.target = s.warm ? Eigen::MatrixX3d (0, 3) : Eigen::MatrixX3d (((d.corr_target.rowwise () - centre) * inv_L) * R);
  // The flow starts from the pre-aligned template, or from the warm start's positions.
  s.flow.x = s.warm ? Eigen::MatrixX3d (((d.initial_positions.rowwise () - centre) * inv_L) * R) : s.rest;
  s.frame.pre_alignment = T;
  s.frame.scale = scale;
  s.frame.body_size = L;
  s.frame.rotation = R;
  s.frame.centre = centre;
  s.frame.to_world = L * R.transpose ();
}

void
setUpMaterial (SolverState& s)
{
  const GradientFlowParameters& par = s.par;
  const Eigen::Index nv = s.num_vertices;
  SolverMaterial& m = s.material;
  m.parameters.youngs_modulus = par.material.youngs_modulus;
  m.parameters.poisson_ratio = par.material.poisson_ratio;
  m.fem.setRestShape (s.rest, s.in.volume.tetrahedra, m.parameters);
  m.fem.setStiffnessScale (s.in.tet_stiffness);
  if (m.fem.getMasses ().minCoeff () <= 0.0)
    throw InputError ("GradientFlowSolver: a control volume vertex belongs to no tetrahedron");
  // Mass scaling: the masses of the gradient flow are a metric, not physics (its minimisers do
  // not depend on them). A few sliver-bound vertices with tiny lumped mass would otherwise set
  // the explicit step for the whole mesh; raising their mass to the 90th percentile of the
  // stiffness/mass bound lets the step follow the typical element instead.
  m.mass = m.fem.getMasses ();
  const Eigen::VectorXd& k_over_m = m.fem.getStiffnessOverMass ();
  std::vector<double> sorted (k_over_m.data (), k_over_m.data () + nv);
  std::nth_element (sorted.begin (), sorted.begin () + (9 * nv) / 10, sorted.end ());
  const double cap = sorted[(9 * nv) / 10];
  for (Eigen::Index v = 0; v < nv; ++v)
    if (k_over_m[v] > cap)
      m.mass[v] *= k_over_m[v] / cap;
  m.inv_mass = m.mass.cwiseInverse ();
  m.elastic_scale = 1.0;
  m.power_v.resize (nv, 3);
  m.power_f.resize (nv, 3);
  m.power_f0.resize (nv, 3);
  m.power_kv.resize (nv, 3);
  s.newton_mode = par.solver == PoseSolver::Newton;
  const bool explicit_initial = !s.newton_mode || par.newton.first_stage != 0;  // some of stage 1 by the explicit flow
  s.flow.dt = explicit_initial ? stableStep (s, s.rest) : 0.0;
  s.flow.dt0 = s.flow.dt;
}

double
stableStep (SolverState& s, const Eigen::MatrixX3d& base)
{
  // CFL-like bound of the explicit elastic part: the step is 1 / lambda_max (M^-1 K), with
  // lambda_max by power iteration on the stiffness linearised at base (the rest state, or the
  // current shape after a plastic update); the springs are integrated implicitly (they are
  // diagonal) and do not limit it.
  SolverMaterial& m = s.material;
  const Eigen::Index nv = s.num_vertices;
  for (Eigen::Index i = 0; i < nv; ++i)
    m.power_v.row (i) << std::sin (1.0 + i), std::cos (2.0 * i), std::sin (0.5 * i + 3.0);  // fixed, not random
  const double eps = 1e-6;
  m.fem.computeForces (base, m.power_f0);
  double lambda_max = 0.0;
  for (int k = 0; k < 40; ++k)
  {
    m.power_v /= std::sqrt ((m.power_v.array ().square ().colwise () * m.mass.array ()).sum ());
    m.fem.computeForces (base + eps * m.power_v, m.power_f);
    m.power_kv = -(m.inv_mass.asDiagonal () * (m.power_f - m.power_f0)) / eps;  // M^-1 K v
    lambda_max = ((m.power_kv.array () * m.power_v.array ()).colwise () * m.mass.array ()).sum ();  // Rayleigh, M metric
    m.power_v = m.power_kv;
  }
  // Safety margin: 40 power steps under-estimate, and rotations and compression stiffen.
  // Power iteration finds the eigenvalue of largest magnitude; linearised at a deformed state
  // (after a plastic update, inverted or compressed tets) the stiffness may be indefinite and
  // that eigenvalue negative: the stability bound is the spectral radius, so |lambda|.
  return s.par.explicit_flow.cfl_number / (1.5 * std::abs (lambda_max) * m.elastic_scale);
}

namespace {

/** The rows of the sample weights, compressed: weights under 1e-3 of the row's largest dropped
  * (mean value weights decay with distance) and the rest renormalised, so that rows still sum to 1
  * (translations stay exact). Without sample weights: the control vertices themselves. */
void
compressSampleWeights (const Eigen::MatrixXf& weights, Eigen::Index ns, SampleWeights& rows)
{
  std::vector<int>& s_start = rows.start;
  std::vector<int>& s_col = rows.col;
  std::vector<double>& s_w = rows.w;
  if (weights.rows () == 0)
  {
    for (Eigen::Index r = 0; r <= ns; ++r)
      s_start.push_back (static_cast<int> (r));
    for (Eigen::Index r = 0; r < ns; ++r)
    {
      s_col.push_back (static_cast<int> (r));
      s_w.push_back (1.0);
    }
    return;
  }
  s_start.push_back (0);
  for (Eigen::Index r = 0; r < weights.rows (); ++r)
  {
    const double big = weights.row (r).cwiseAbs ().maxCoeff ();
    double sum = 0.0;
    const std::size_t first = s_w.size ();
    for (Eigen::Index c = 0; c < ns; ++c)
      if (std::abs (weights (r, c)) >= 1e-3 * big)
      {
        s_col.push_back (static_cast<int> (c));
        s_w.push_back (weights (r, c));
        sum += weights (r, c);
      }
    for (std::size_t k = first; k < s_w.size (); ++k)
      s_w[k] /= sum;
    s_start.push_back (static_cast<int> (s_w.size ()));
  }
}

/** The normal-line rule's frames: each sample follows the control tet whose centroid is nearest
  * its rest position (the rest frame is the template's own orientation, so its normals need no turn). */
void
setUpNormalRule (SolverState& s)
{
  SolverSamples& smp = s.samples;
  const TetrahedralMesh& volume = s.in.volume;
  const Eigen::MatrixX3d& rest = s.rest;
  const Eigen::Index nt = volume.numTetrahedra ();
  Eigen::MatrixX3d centroid (nt, 3);
  for (Eigen::Index t = 0; t < nt; ++t)
    centroid.row (t) = 0.25 * (rest.row (volume.tetrahedra (t, 0)) + rest.row (volume.tetrahedra (t, 1)) +
                               rest.row (volume.tetrahedra (t, 2)) + rest.row (volume.tetrahedra (t, 3)));
  smp.tet.resize (smp.count);
  smp.dm_inverse.resize (smp.count);
  const SampleWeights& w = smp.rows;
  for (Eigen::Index r = 0; r < smp.count; ++r)
  {
    Eigen::RowVector3d q = Eigen::RowVector3d::Zero ();
    for (int k = w.start[r]; k < w.start[r + 1]; ++k)
      q += w.w[k] * rest.row (w.col[k]);
    Eigen::Index best;
    (centroid.rowwise () - q).rowwise ().squaredNorm ().minCoeff (&best);
    smp.tet[r] = static_cast<int> (best);
    Eigen::Matrix3d Dm;
    for (int c = 0; c < 3; ++c)
      Dm.col (c) = (rest.row (volume.tetrahedra (best, c + 1)) - rest.row (volume.tetrahedra (best, 0))).transpose ();
    smp.dm_inverse[r] = Dm.inverse ();
  }
}

} // namespace

void
setUpSamples (SolverState& s)
{
  // Surface samples: points of the template surface as rows of MVC weights over the control
  // surface vertices, so that the cloud springs act on the template's own surface and a template
  // that already fits feels no pull. Without samples: the control vertices (the paper).
  SolverSamples& smp = s.samples;
  compressSampleWeights (s.in.sample_weights, s.num_surface, smp.rows);
  smp.count = smp.rows.rows ();
  smp.abs_sum.resize (smp.count);
  for (Eigen::Index r = 0; r < smp.count; ++r)
  {
    double a = 0.0;
    for (int k = smp.rows.start[r]; k < smp.rows.start[r + 1]; ++k)
      a += std::abs (smp.rows.w[k]);
    smp.abs_sum[r] = a;
  }
  // Each sample stands for an equal share of the control surface's mass (rate-based springs).
  smp.mass = s.material.mass.head (s.num_surface).sum () / static_cast<double> (smp.count);
  // Normal-line rule of the mesh->cloud springs (>= 90 degrees or no sample normals: off).
  smp.normal_rule = s.par.springs.cloud_normal_angle < 90.0 && s.in.sample_normals.rows () == smp.count && smp.count > 0;
  smp.normal_cos = std::cos (std::max (0.0, s.par.springs.cloud_normal_angle) * M_PI / 180.0);
  if (smp.normal_rule)
    setUpNormalRule (s);
}

void
setUpBuffers (SolverState& s)
{
  const Eigen::Index nv = s.num_vertices, n = s.samples.count;
  CloudSprings& c = s.cloud;
  c.neighbours = static_cast<int> (std::max<Eigen::Index> (1, std::min<Eigen::Index> (s.par.springs.cloud_neighbours, s.in.target.rows ())));
  c.scan_tree.build (s.scan, s.scan.rows ());  // built once
  c.sigma2 = s.par.springs.falloff_width * s.par.springs.falloff_width;
  c.outlier2 = s.par.springs.outlier_distance * s.par.springs.outlier_distance;
  c.sample_pos.resize (n, 3);
  c.sample_res.resize (n, 3);
  c.point_sum.resize (n, 3);
  c.anchor.resize (n, 3);
  c.sample_c.resize (n);
  c.point_count.resize (n);
  c.point_sq.resize (n);
  c.valid = Eigen::VectorXd::Ones (n);
  c.jac_target.resize (nv, 3);
  c.jac_rate.resize (nv);
  FlowState& f = s.flow;
  f.forces.resize (nv, 3);
  f.spring_rate.resize (nv);
  f.spring_target.resize (nv, 3);
  f.spring_energy_c.resize (nv);
  f.x_prev = f.x;
  f.y = f.x;
  s.num_points = s.scan.rows ();
  s.limb.done.assign (s.in.limbs.size (), 0);
  s.limb.searched.assign (s.in.limbs.size (), 0);
  s.limb.misfit.assign (s.in.limbs.size (), 0);
}

} // namespace detail
} // namespace registration
} // namespace autopose

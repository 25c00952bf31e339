#include <autopose/registration/gradient_flow_solver.h>

#include <autopose/common/exceptions.h>

#include "nearest_neighbour.h"

#include <autopose/registration/extrema_noise.h>
#include <autopose/registration/pose_energy.h>
#include <autopose/registration/scan_denoise.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace autopose {
namespace registration {

Eigen::Matrix4d
estimateSimilarity (const Eigen::MatrixX3d& src, const Eigen::MatrixX3d& dst, bool estimate_scale)
{
  if (src.rows () != dst.rows () || src.rows () < 3)
    throw InputError ("estimateSimilarity: need at least 3 corresponding pairs, got " +
                      std::to_string (std::min (src.rows (), dst.rows ())));
  const Eigen::Matrix3Xd a = src.transpose ();
  const Eigen::Matrix3Xd b = dst.transpose ();
  return Eigen::umeyama (a, b, estimate_scale);
}

Eigen::Matrix4d
estimateSimilarityWithScale (const Eigen::MatrixX3d& src, const Eigen::MatrixX3d& dst, double scale)
{
  if (!(scale > 0.0) || !std::isfinite (scale))
    throw InputError ("estimateSimilarityWithScale: the scale must be positive and finite, got " + std::to_string (scale));
  // Minimising sum |s R a_j + t - b_j|^2 over R for a fixed s is the rigid Procrustes problem of
  // the centred pairs (s only scales the cross-covariance), so Umeyama's rotation is optimal.
  Eigen::Matrix4d T = estimateSimilarity (src, dst, false);
  const Eigen::Vector3d mean_src = src.colwise ().mean ().transpose ();
  const Eigen::Vector3d mean_dst = dst.colwise ().mean ().transpose ();
  T.block<3, 3> (0, 0) *= scale;
  T.block<3, 1> (0, 3) = mean_dst - T.block<3, 3> (0, 0) * mean_src;
  return T;
}

/** Everything sized once per solve; the iteration loop only writes into it. */
struct GradientFlowSolver::Impl
{
  TetrahedralMesh volume;
  Eigen::MatrixX3d target;
  Eigen::MatrixX3d corr_template;
  Eigen::MatrixX3d corr_target;
  std::vector<bool> corr_kept;  // never dropped by the residual rejection (empty: none)
  Eigen::MatrixXf sample_weights;
  Eigen::MatrixX3d sample_normals;  // template normals at the samples, rest pose (empty: none)
  std::vector<RollRegion> roll_regions;  // labelled extremities for the roll search (empty: none)
  std::vector<LimbRegion> limbs;  // the missing extremities' limbs (empty: no missing-limb search)
  bool has_volume = false;
  Eigen::MatrixX3d initial_positions;  // warm start (empty: none), input units
  Eigen::Matrix4d initial_pre_alignment = Eigen::Matrix4d::Identity ();
  NewtonSolver newton;        // its Hessian pattern depends on the volume and samples only
  bool newton_ready = false;  // cleared when either changes
};

GradientFlowSolver::GradientFlowSolver () : impl_ (new Impl) {}
GradientFlowSolver::~GradientFlowSolver () = default;

void
GradientFlowSolver::setControlVolume (const TetrahedralMesh& volume)
{
  impl_->volume = volume;
  impl_->has_volume = true;
  impl_->newton_ready = false;
}

void
GradientFlowSolver::setSurfaceSamples (const Eigen::MatrixXf& weights)
{
  impl_->sample_weights = weights;
  impl_->newton_ready = false;
}

void
GradientFlowSolver::setSurfaceSampleNormals (const Eigen::MatrixX3d& normals)
{
  impl_->sample_normals = normals;
}

void
GradientFlowSolver::setRollRegions (const std::vector<RollRegion>& regions)
{
  impl_->roll_regions = regions;
}

void
GradientFlowSolver::setMissingLimb (const LimbRegion& region)
{
  impl_->limbs.assign (1, region);
}

void
GradientFlowSolver::setMissingLimbs (const std::vector<LimbRegion>& regions)
{
  impl_->limbs = regions;
}

void
GradientFlowSolver::setInitialState (const Eigen::MatrixX3d& positions, const Eigen::Matrix4d& pre_alignment)
{
  impl_->initial_positions = positions;
  impl_->initial_pre_alignment = pre_alignment;
}

void
GradientFlowSolver::setTarget (const Eigen::MatrixX3d& points)
{
  impl_->target = points;
}

void
GradientFlowSolver::setCorrespondences (const Eigen::MatrixX3d& template_points,
                                        const Eigen::MatrixX3d& target_points,
                                        const std::vector<bool>& never_rejected)
{
  impl_->corr_template = template_points;
  impl_->corr_target = target_points;
  impl_->corr_kept = never_rejected;
}

void
GradientFlowSolver::solve (GradientFlowResult& result)
{
  const GradientFlowParameters par = parameters_;
  Impl& d = *impl_;
  if (!d.has_volume || d.volume.numTetrahedra () == 0)
    throw InputError ("GradientFlowSolver: no control volume (set the template bundle)");
  const Eigen::Index ns = d.volume.num_surface_vertices;
  const Eigen::Index nv = d.volume.numVertices ();
  if (ns <= 3 || ns > nv)
    throw InputError ("GradientFlowSolver: the control volume has " + std::to_string (ns) +
                      " surface vertices of " + std::to_string (nv) + " (need 4 or more)");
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
  if (!(par.alignment_stiffness >= 0.0) || !(par.correspondence_stiffness >= 0.0) ||
      !(par.falloff_width > 0.0) || !(par.youngs_modulus > 0.0) || !(par.cfl_number > 0.0 && par.cfl_number < 1.0))
    throw InputError ("GradientFlowSolver: alignment_stiffness, correspondence_stiffness >= 0, "
                      "falloff_width, youngs_modulus > 0 and cfl_number in (0, 1) are required");
  if (par.plastic_rounds < 0 || !(par.plastic_min_stretch > 0.0 && par.plastic_min_stretch <= 1.0) ||
      !(par.plastic_max_stretch >= 1.0) || !(par.plastic_stiffness_factor > 0.0) || !(par.max_step_growth >= 1.0) ||
      !(par.plastic_poisson_ratio < 0.5) || !(par.initial_alignment_tolerance_factor >= 1.0) ||
      !(par.pre_alignment_scale >= 0.0) || !std::isfinite (par.pre_alignment_scale))
    throw InputError ("GradientFlowSolver: plastic_rounds >= 0, plastic_min_stretch in (0, 1], plastic_max_stretch >= 1, "
                      "plastic_stiffness_factor > 0, max_step_growth >= 1, plastic_poisson_ratio < 0.5, "
                      "initial_alignment_tolerance_factor >= 1 and a finite pre_alignment_scale >= 0 are required");

  // --- Pre-alignment (similarity, paper §3.3 decided in doc/posing.md) ----------------------
  // Each correspondence acts on the control surface vertex nearest its template point.
  Eigen::Index nc = warm ? 0 : d.corr_template.rows ();  // grows by the placed limb's pairs
  std::vector<bool> corr_kept = warm ? std::vector<bool> () : d.corr_kept;  // never rejected (the placed limb's pairs join them)
  std::vector<int> corr_vertex (nc);
  Eigen::MatrixX3d corr_src (nc, 3);
  for (Eigen::Index j = 0; j < nc; ++j)
  {
    Eigen::Index best;
    (d.volume.vertices.topRows (ns).rowwise () - d.corr_template.row (j)).rowwise ().squaredNorm ().minCoeff (&best);
    corr_vertex[j] = static_cast<int> (best);
    corr_src.row (j) = d.corr_template.row (j);
  }
  const Eigen::Matrix4d T = warm ? d.initial_pre_alignment
                            : par.estimate_scale && par.pre_alignment_scale > 0.0
                                ? estimateSimilarityWithScale (corr_src, d.corr_target, par.pre_alignment_scale)
                                : estimateSimilarity (corr_src, d.corr_target, par.estimate_scale);
  const double scale = T.block<3, 3> (0, 0).col (0).norm ();
  if (!(scale > 0.0) || !std::isfinite (scale))
    throw InputError ("GradientFlowSolver: the correspondences give no usable alignment (collinear or repeated points)");
  Eigen::MatrixX3d rest = (d.volume.vertices * T.block<3, 3> (0, 0).transpose ()).rowwise () +
                          T.block<3, 1> (0, 3).transpose ();

  // Normalised frame: lengths in units of the body size L, origin at the centroid. L is the
  // bounding-box diagonal of the pre-aligned volume in the scan's axes, so it still varies by a
  // few % with the scan's orientation (a yawed body has another axis-aligned box). The box in the
  // template's own axes would be invariant, but it is up to 10 % smaller for a bent pose and the
  // length defaults were chosen with this one (PlasticRoundsBendABarWithoutInverting depends on
  // it): not changed without choosing them again (doc/posing.md).
  const double L = (rest.colwise ().maxCoeff () - rest.colwise ().minCoeff ()).norm ();
  // The frame is also turned back to the template's own orientation (row vectors times the
  // pre-alignment's rotation R undo it): the explicit step's Gershgorin bounds depend on the axes,
  // and with the world's axes a rigid motion of the scan changed the step, the iteration count
  // and the pose. Apart from L, the flow is then the same for any rigid motion of the scan.
  const Eigen::Matrix3d R = T.block<3, 3> (0, 0) / scale;
  const Eigen::RowVector3d centre = rest.colwise ().mean ();
  const double inv_L = 1.0 / L;
  rest = ((rest.rowwise () - centre) * inv_L) * R;
  const Eigen::MatrixX3d scan = ((d.target.rowwise () - centre) * inv_L) * R;
  Eigen::MatrixX3d corr_dst = warm ? Eigen::MatrixX3d (0, 3) : Eigen::MatrixX3d (((d.corr_target.rowwise () - centre) * inv_L) * R);
  const Eigen::Matrix3d LRt = L * R.transpose ();  // normalised frame -> world: x * L R^T + centre

  InvertibleFEMParameters material;
  material.youngs_modulus = par.youngs_modulus;
  material.poisson_ratio = par.poisson_ratio;
  InvertibleFEM fem;
  fem.setRestShape (rest, d.volume.tetrahedra, material);
  if (fem.getMasses ().minCoeff () <= 0.0)
    throw InputError ("GradientFlowSolver: a control volume vertex belongs to no tetrahedron");
  // Mass scaling: the masses of the gradient flow are a metric, not physics (its minimisers do
  // not depend on them). A few sliver-bound vertices with tiny lumped mass would otherwise set
  // the explicit step for the whole mesh; raising their mass to the 90th percentile of the
  // stiffness/mass bound lets the step follow the typical element instead.
  Eigen::VectorXd mass = fem.getMasses ();
  {
    const Eigen::VectorXd& k_over_m = fem.getStiffnessOverMass ();
    std::vector<double> sorted (k_over_m.data (), k_over_m.data () + nv);
    std::nth_element (sorted.begin (), sorted.begin () + (9 * nv) / 10, sorted.end ());
    const double cap = sorted[(9 * nv) / 10];
    for (Eigen::Index v = 0; v < nv; ++v)
      if (k_over_m[v] > cap)
        mass[v] *= k_over_m[v] / cap;
  }
  const Eigen::VectorXd inv_mass = mass.cwiseInverse ();
  // CFL-like bound of the explicit elastic part: the step is 1 / lambda_max (M^-1 K), with
  // lambda_max measured by power iteration on the stiffness linearised at `base` (the rest state,
  // or the current shape after a plastic update); the springs are integrated implicitly (they
  // are diagonal) and do not limit it.
  double elastic_scale = 1.0;  // lowered by plastic_stiffness_factor each plastic round
  Eigen::MatrixX3d power_v (nv, 3), power_f (nv, 3), power_f0 (nv, 3), power_kv (nv, 3);
  auto stableStep = [&] (const Eigen::MatrixX3d& base) {
    for (Eigen::Index i = 0; i < nv; ++i)
      power_v.row (i) << std::sin (1.0 + i), std::cos (2.0 * i), std::sin (0.5 * i + 3.0);  // fixed, not random
    const double eps = 1e-6;
    fem.computeForces (base, power_f0);
    double lambda_max = 0.0;
    for (int k = 0; k < 40; ++k)
    {
      power_v /= std::sqrt ((power_v.array ().square ().colwise () * mass.array ()).sum ());
      fem.computeForces (base + eps * power_v, power_f);
      power_kv = -(inv_mass.asDiagonal () * (power_f - power_f0)) / eps;  // M^-1 K v
      lambda_max = ((power_kv.array () * power_v.array ()).colwise () * mass.array ()).sum ();  // Rayleigh, M metric
      power_v = power_kv;
    }
    // Safety margin: 40 power steps under-estimate, and rotations and compression stiffen.
    // Power iteration finds the eigenvalue of largest magnitude; linearised at a deformed state
    // (after a plastic update, inverted or compressed tets) the stiffness may be indefinite and
    // that eigenvalue negative: the stability bound is the spectral radius, so |lambda|.
    return par.cfl_number / (1.5 * std::abs (lambda_max) * elastic_scale);
  };
  const bool newton_mode = par.solver == PoseSolver::Newton;
  const bool explicit_initial = !newton_mode || !par.newton_initial_alignment;  // stage 1 by the explicit flow
  double dt = explicit_initial ? stableStep (rest) : 0.0;
  const double dt0 = dt;

  // Scan points averaged per mesh->cloud anchor (at most all of them).
  const int cloud_k =
      static_cast<int> (std::max<Eigen::Index> (1, std::min<Eigen::Index> (par.cloud_neighbours, d.target.rows ())));
  // kd-tree over the scan, built once.
  detail::NearestNeighbour scan_tree, surface_tree;
  scan_tree.build (scan, scan.rows ());
  std::vector<int> nn_index, mc_index;
  std::vector<float> nn_d2;

  // State and spring buffers (allocated once).
  Eigen::MatrixX3d x = warm ? Eigen::MatrixX3d (((d.initial_positions.rowwise () - centre) * inv_L) * R) : rest;
  Eigen::MatrixX3d forces (nv, 3);
  Eigen::VectorXd spring_rate (nv);      // sum of spring rates per vertex
  Eigen::MatrixX3d spring_target (nv, 3);// sum of rate * anchor per vertex
  Eigen::VectorXd spring_energy_c (nv);  // sum of rate * |anchor|^2 (for the energy)
  const Eigen::Index np = scan.rows ();
  const double sigma2 = par.falloff_width * par.falloff_width;
  const double outlier2 = par.outlier_distance * par.outlier_distance;

  result.energy_history.clear ();
  result.iterations[0] = result.iterations[1] = 0;
  result.converged = true;
  result.time_step = dt;
  result.body_size = L;
  result.pre_alignment = T;
  result.scale = scale;

  std::vector<char> corr_active (nc, 1);  // cleared by the residual rejection after stage 1
  auto addCorrespondenceSprings = [&] (double rate) {
    for (Eigen::Index j = 0; j < nc; ++j)
    {
      if (!corr_active[j])
        continue;
      const int v = corr_vertex[j];
      spring_rate[v] += rate;
      spring_target.row (v) += rate * corr_dst.row (j);
      spring_energy_c[v] += rate * corr_dst.row (j).squaredNorm ();
    }
  };

  // Surface samples: points of the template surface as rows of MVC weights over the control
  // surface vertices (CSR), so that the cloud springs act on the template's own surface and a
  // template that already fits feels no pull. Without samples: the control vertices themselves
  // (the paper's formulation).
  SampleWeights sample_rows;
  std::vector<int>& s_start = sample_rows.start;
  std::vector<int>& s_col = sample_rows.col;
  std::vector<double>& s_w = sample_rows.w;
  Eigen::Index n_samples = 0;
  if (d.sample_weights.rows () > 0)
  {
    if (d.sample_weights.cols () != ns)
      throw InputError ("GradientFlowSolver: surface sample weights have " + std::to_string (d.sample_weights.cols ()) +
                        " columns, the control surface has " + std::to_string (ns) + " vertices");
    n_samples = d.sample_weights.rows ();
    s_start.push_back (0);
    for (Eigen::Index r = 0; r < n_samples; ++r)
    {
      // Mean value weights decay with distance: drop those under 1e-3 of the row's largest and
      // renormalise, so that rows still sum to 1 (translations stay exact).
      const double big = d.sample_weights.row (r).cwiseAbs ().maxCoeff ();
      double sum = 0.0;
      const std::size_t first = s_w.size ();
      for (Eigen::Index c = 0; c < ns; ++c)
        if (std::abs (d.sample_weights (r, c)) >= 1e-3 * big)
        {
          s_col.push_back (static_cast<int> (c));
          s_w.push_back (d.sample_weights (r, c));
          sum += d.sample_weights (r, c);
        }
      for (std::size_t k = first; k < s_w.size (); ++k)
        s_w[k] /= sum;
      s_start.push_back (static_cast<int> (s_w.size ()));
    }
  }
  else
  {
    n_samples = ns;
    for (Eigen::Index r = 0; r <= ns; ++r)
      s_start.push_back (static_cast<int> (r));
    for (Eigen::Index r = 0; r < ns; ++r)
    {
      s_col.push_back (static_cast<int> (r));
      s_w.push_back (1.0);
    }
  }
  Eigen::VectorXd s_abs_sum (n_samples);
  for (Eigen::Index r = 0; r < n_samples; ++r)
  {
    double a = 0.0;
    for (int k = s_start[r]; k < s_start[r + 1]; ++k)
      a += std::abs (s_w[k]);
    s_abs_sum[r] = a;
  }
  // Each sample stands for an equal share of the control surface's mass (rate-based springs).
  const double sample_mass = mass.head (ns).sum () / static_cast<double> (n_samples);
  Eigen::MatrixX3d sample_pos (n_samples, 3), sample_res (n_samples, 3), point_sum (n_samples, 3), mc_anchor (n_samples, 3);
  Eigen::VectorXd sample_c (n_samples), point_count (n_samples), point_sq (n_samples);
  Eigen::MatrixX3d jac_target (nv, 3);
  Eigen::VectorXd jac_rate (nv);
  auto samplePositions = [&] (const Eigen::MatrixX3d& p) {
    for (Eigen::Index r = 0; r < n_samples; ++r)
    {
      Eigen::RowVector3d q = Eigen::RowVector3d::Zero ();
      for (int k = s_start[r]; k < s_start[r + 1]; ++k)
        q += s_w[k] * p.row (s_col[k]);
      sample_pos.row (r) = q;
    }
  };

  // Cloud->mesh assignment: nearest sample of every scan point (frozen between re-queries,
  // paper §3.4); the mean count per used sample makes K_p independent of the scan's density.
  double mean_count = 1.0;
  // Normal-line rule of the mesh->cloud springs (cloud_normal_angle; >= 90 degrees or no sample
  // normals: off). Each sample follows the control tet whose centroid is nearest its rest
  // position (the rest frame is the template's own orientation, so its normals need no turn).
  const bool normal_rule = par.cloud_normal_angle < 90.0 && d.sample_normals.rows () == n_samples && n_samples > 0;
  const double normal_cos = std::cos (std::max (0.0, par.cloud_normal_angle) * M_PI / 180.0);
  Eigen::VectorXd mc_valid = Eigen::VectorXd::Ones (n_samples);
  std::vector<int> sample_tet;
  std::vector<Eigen::Matrix3d, Eigen::aligned_allocator<Eigen::Matrix3d>> sample_dm_inverse;
  if (normal_rule)
  {
    const Eigen::Index nt = d.volume.numTetrahedra ();
    Eigen::MatrixX3d centroid (nt, 3);
    for (Eigen::Index t = 0; t < nt; ++t)
      centroid.row (t) = 0.25 * (rest.row (d.volume.tetrahedra (t, 0)) + rest.row (d.volume.tetrahedra (t, 1)) +
                                 rest.row (d.volume.tetrahedra (t, 2)) + rest.row (d.volume.tetrahedra (t, 3)));
    sample_tet.resize (n_samples);
    sample_dm_inverse.resize (n_samples);
    for (Eigen::Index r = 0; r < n_samples; ++r)
    {
      Eigen::RowVector3d q = Eigen::RowVector3d::Zero ();
      for (int k = s_start[r]; k < s_start[r + 1]; ++k)
        q += s_w[k] * rest.row (s_col[k]);
      Eigen::Index best;
      (centroid.rowwise () - q).rowwise ().squaredNorm ().minCoeff (&best);
      sample_tet[r] = static_cast<int> (best);
      Eigen::Matrix3d Dm;
      for (int c = 0; c < 3; ++c)
        Dm.col (c) = (rest.row (d.volume.tetrahedra (best, c + 1)) - rest.row (d.volume.tetrahedra (best, 0))).transpose ();
      sample_dm_inverse[r] = Dm.inverse ();
    }
  }
  // Roll search state: the samples of turned regions and their turned positions, springs active
  // during the first plastic round only.
  std::vector<int> roll_sample;
  Eigen::MatrixX3d roll_anchor (0, 3);
  bool roll_active = false, roll_searched = false;
  auto assignCloudToMesh = [&] () {
    samplePositions (x);
    surface_tree.build (sample_pos, n_samples);
    surface_tree.query (scan, np, nn_index, nn_d2);
    point_sum.setZero ();
    point_count.setZero ();
    point_sq.setZero ();
    for (Eigen::Index p = 0; p < np; ++p)
      if (nn_d2[p] <= outlier2)
      {
        const int r = nn_index[p];
        point_sum.row (r) += scan.row (p);
        point_count[r] += 1.0;
        point_sq[r] += scan.row (p).squaredNorm ();
      }
    const Eigen::Index used = (point_count.array () > 0.0).count ();
    mean_count = used > 0 ? point_count.sum () / static_cast<double> (used) : 1.0;
  };

  // Cloud springs at positions p (= the extrapolated point): their energy, and per control
  // vertex a diagonal (Jacobi) spring with the same gradient, whose rate is the Gershgorin bound
  // of the springs' Hessian W^T K W, so that the implicit step stays stable.
  auto buildCloudSprings = [&] (const Eigen::MatrixX3d& p, bool requery) {
    const double kc = par.alignment_stiffness * sample_mass;
    const double kp = par.alignment_stiffness * par.cloud_to_mesh_ratio * sample_mass / mean_count;
    samplePositions (p);
    // mesh -> cloud: every sample to its nearest scan point, Gaussian falloff.
    // (nearest scan points re-queried with the cloud->mesh pairs, frozen in between as in the
    // paper §3.4: the FLANN search was a third of the flow's time when done every iteration)
    if (requery)
    {
      // The mean of the k nearest scan points: on a noisy scan the nearest one alone carries the
      // full noise into the spring's anchor; k points average it down by ~sqrt (k).
      const int k = cloud_k;
      scan_tree.queryK (sample_pos, n_samples, k, mc_index, nn_d2);
      for (Eigen::Index r = 0; r < n_samples; ++r)
      {
        Eigen::RowVector3d q = Eigen::RowVector3d::Zero ();
        for (int j = 0; j < k; ++j)
          q += scan.row (mc_index[r * k + j]);
        mc_anchor.row (r) = q / static_cast<double> (k);
      }
      if (normal_rule)
      {
        // The normal-line rule: a sample's nearest scan point counts only when it lies within
        // cloud_normal_angle of the sample's normal line (either side). Off to the side, it is
        // not the sample's own surface but a rim or another part: the silhouette of a single
        // view seen from an unseen side (which thinned the body round after round), or a limb
        // resting on another. The normal is the template's own at rest, carried by the affine
        // map F of the sample's control tet (normals map by cof (F) = det (F) F^-T; the sign does
        // not matter for a line). Frozen with the anchors until the next re-query.
        for (Eigen::Index r = 0; r < n_samples; ++r)
        {
          const Eigen::Vector4i tet = d.volume.tetrahedra.row (sample_tet[r]);
          Eigen::Matrix3d Ds;
          for (int c = 0; c < 3; ++c)
            Ds.col (c) = (p.row (tet[c + 1]) - p.row (tet[0])).transpose ();
          const Eigen::Matrix3d F = Ds * sample_dm_inverse[r];
          const Eigen::Vector3d n0 = d.sample_normals.row (r).transpose ();
          const Eigen::Vector3d n =
              F.col (1).cross (F.col (2)) * n0[0] + F.col (2).cross (F.col (0)) * n0[1] + F.col (0).cross (F.col (1)) * n0[2];
          const Eigen::Vector3d dir = (mc_anchor.row (r) - sample_pos.row (r)).transpose ();
          const double nn = n.norm (), dn = dir.norm ();
          // a sample on its scan point (dn = 0) or with a degenerate normal keeps its spring
          mc_valid[r] = nn > 0.0 && dn > 0.0 && std::abs (n.dot (dir)) < normal_cos * nn * dn ? 0.0 : 1.0;
        }
      }
    }
    double energy = 0.0;
    for (Eigen::Index r = 0; r < n_samples; ++r)
    {
      const Eigen::RowVector3d q = mc_anchor.row (r);
      const double dist2 = (q - sample_pos.row (r)).squaredNorm ();
      const double kr = mc_valid[r] * kc * std::exp (-dist2 / sigma2);
      // cloud -> mesh: the points assigned to this sample
      sample_res.row (r) = kr * (q - sample_pos.row (r)) + kp * (point_sum.row (r) - point_count[r] * sample_pos.row (r));
      sample_c[r] = kr + kp * point_count[r];
      energy += 0.5 * kr * dist2 +
                0.5 * kp * (point_sq[r] - 2.0 * sample_pos.row (r).dot (point_sum.row (r)) + point_count[r] * sample_pos.row (r).squaredNorm ());
    }
    // Roll springs (roll search): the turned region's samples towards their turned positions.
    const double kroll = par.roll_stiffness * kc;
    for (std::size_t i = 0; roll_active && i < roll_sample.size (); ++i)
    {
      const int r = roll_sample[i];
      const Eigen::RowVector3d diff = roll_anchor.row (static_cast<Eigen::Index> (i)) - sample_pos.row (r);
      sample_res.row (r) += kroll * diff;
      sample_c[r] += kroll;
      energy += 0.5 * kroll * diff.squaredNorm ();
    }
    jac_target.setZero ();
    jac_rate.setZero ();
    for (Eigen::Index r = 0; r < n_samples; ++r)
      for (int k = s_start[r]; k < s_start[r + 1]; ++k)
      {
        const int v = s_col[k];
        jac_target.row (v) += s_w[k] * sample_res.row (r);       // gradient W^T r
        jac_rate[v] += std::abs (s_w[k]) * sample_c[r] * s_abs_sum[r];  // Gershgorin row
      }
    for (Eigen::Index v = 0; v < ns; ++v)
      if (jac_rate[v] > 0.0)
      {
        // rate 2D/m towards y + g / (2D), i.e. target += (2D y + g) / m: the factor 2 keeps the
        // preconditioned spring Hessian below 1/2, so that with the elastic part (<= cfl / 1.5)
        // the accelerated step stays below 1 / L (FISTA's condition).
        jac_target.row (v) = (2.0 * jac_rate[v] * p.row (v) + jac_target.row (v)) * inv_mass[v];
        jac_rate[v] *= 2.0 * inv_mass[v];
      }
    return energy;
  };

  // Energy of the springs at positions p: sum_i m_i / 2 sum_j k_j |p_i - anchor_j|^2, expanded.
  auto springEnergy = [&] (const Eigen::MatrixX3d& p) {
    double e = 0.0;
    for (Eigen::Index v = 0; v < nv; ++v)
      if (spring_rate[v] > 0.0)
        e += 0.5 * mass[v] *
             (spring_rate[v] * p.row (v).squaredNorm () - 2.0 * p.row (v).dot (spring_target.row (v)) +
              spring_energy_c[v]);
    return e;
  };

  // Missing-limb search (doc/posing.md "Missing limb search"), after the first cloud stage: the
  // scan points within the missing limb's reach that no posed sample outside the limb explains
  // are its data (a hand tucked against the body that the labelling could not name: the wrong
  // extension pairs there pull the arm onto another part of the scan, where the cloud holds it).
  // The limb's rest shape is swung onto them (searchMissingLimb); a clear winner replaces the
  // limb's correspondences by pairs to its placed samples, for the re-checked flow that follows.
  result.limb_search = LimbSearchResult ();
  result.limb_searches.clear ();
  std::vector<char> limb_done (d.limbs.size (), 0);  // placed (not searched again)
  Eigen::MatrixX3d limb_scan;  // the denoised scan of the two-limb search (empty: not computed)
  // Per limb: 1 when its first search found data for it (unexplained points, at least a quarter
  // of the limb's share of the scan) and the flow's placement not fitting them (score above
  // limb_max_score); 0 otherwise. Such a limb that no search ever placed is "unplaced".
  std::vector<char> limb_misfit (d.limbs.size (), 0), limb_searched (d.limbs.size (), 0);
  result.unplaced_limbs.clear ();
  result.unplaced_limb_tips.resize (0, 3);
  result.limb_noise_sigma = 0.0;
  // With two limbs missing (three labelled) they are searched in turn, the one with the most
  // unexplained points first; a placed limb's samples move to its placement, so that the points it
  // now explains are no longer the next one's data (doc/posing.md "Two missing limbs").
  auto searchLimb = [&] () {
    if (warm || par.limb_directions <= 0 || par.limb_twists <= 0 || d.limbs.empty () || d.sample_weights.rows () == 0)
      return false;
    for (const LimbRegion& limb : d.limbs)
    {
      if (limb.distal.empty () || limb.root.empty ())
        return false;
      for (const std::vector<int>* part : {&limb.distal, &limb.proximal, &limb.root, &limb.joint})
        for (int sidx : *part)
          if (sidx < 0 || sidx >= n_samples)
            return false;
    }
    samplePositions (rest);
    const Eigen::MatrixX3d rest_sample_pos = sample_pos;
    samplePositions (x);
    Eigen::MatrixX3d current = sample_pos;  // the samples, with the limbs placed so far
    std::vector<char> in_limb (static_cast<std::size_t> (n_samples));
    // Two limbs missing: the search's data from a denoised copy of the scan (computed once), so
    // that heavy noise neither counts as unexplained nor lifts the right placement's score.
    if (d.limbs.size () >= 2 && par.limb_denoise_sigmas > 0.0 && limb_scan.rows () == 0)
    {
      const NoiseEstimate noise = estimateNoise (scan);
      denoiseByNeighbourMean (scan, par.limb_denoise_sigmas * noise.sigma, 64, limb_scan);
      result.limb_noise_sigma = noise.sigma * L;
    }
    const Eigen::MatrixX3d& search_scan = limb_scan.rows () == np ? limb_scan : scan;
    // The scan points within the limb's reach that no current sample outside it explains.
    auto unexplainedOf = [&] (const LimbRegion& limb, Eigen::MatrixX3d& unexplained) {
      std::fill (in_limb.begin (), in_limb.end (), 0);
      for (const std::vector<int>* part : {&limb.distal, &limb.proximal})
        for (int sidx : *part)
          in_limb[static_cast<std::size_t> (sidx)] = 1;
      // The limb's reach from its root pivot, on the rest shape (with 10 % to spare).
      Eigen::RowVector3d pivot = Eigen::RowVector3d::Zero (), rest_pivot = Eigen::RowVector3d::Zero ();
      for (int sidx : limb.root)
      {
        pivot += current.row (sidx);
        rest_pivot += rest_sample_pos.row (sidx);
      }
      pivot /= static_cast<double> (limb.root.size ());
      rest_pivot /= static_cast<double> (limb.root.size ());
      double reach = 0.0;
      for (Eigen::Index r = 0; r < n_samples; ++r)
        if (in_limb[static_cast<std::size_t> (r)])
          reach = std::max (reach, (rest_sample_pos.row (r) - rest_pivot).norm ());
      reach *= 1.1;
      Eigen::MatrixX3d others (n_samples, 3);
      Eigen::Index no = 0;
      for (Eigen::Index r = 0; r < n_samples; ++r)
        if (!in_limb[static_cast<std::size_t> (r)])
          others.row (no++) = current.row (r);
      unexplained.resize (0, 3);
      if (no < 10)
        return false;
      detail::NearestNeighbour others_tree;
      others_tree.build (others, no);
      others_tree.query (search_scan, np, nn_index, nn_d2);
      const double tau2 = par.limb_unexplained_distance * par.limb_unexplained_distance;
      Eigen::Index nu = 0;
      for (Eigen::Index p = 0; p < np; ++p)
        nu += nn_d2[p] > tau2 && (search_scan.row (p) - pivot).norm () <= reach;
      unexplained.resize (nu, 3);
      for (Eigen::Index p = 0, u = 0; p < np; ++p)
        if (nn_d2[p] > tau2 && (search_scan.row (p) - pivot).norm () <= reach)
          unexplained.row (u++) = search_scan.row (p);
      return true;
    };
    Eigen::MatrixX3d unexplained, placed;
    // The limbs not placed yet, most unexplained points first.
    std::vector<std::size_t> order;
    for (std::size_t l = 0; l < d.limbs.size (); ++l)
      if (!limb_done[l])
        order.push_back (l);
    if (order.size () > 1)
    {
      std::vector<Eigen::Index> count (d.limbs.size (), 0);
      for (std::size_t l : order)
        if (unexplainedOf (d.limbs[l], unexplained))
          count[l] = unexplained.rows ();
      std::stable_sort (order.begin (), order.end (), [&count] (std::size_t i, std::size_t j) { return count[i] > count[j]; });
    }
    bool any = false;
    for (std::size_t l : order)
    {
      const LimbRegion& limb = d.limbs[l];
      if (!unexplainedOf (limb, unexplained))
        return any;
      LimbSearchResult ls = searchMissingLimb (current, rest_sample_pos, limb, unexplained, par.limb_directions, par.limb_twists,
                                               par.limb_truncation, placed);
      ls.placed = placed.rows () > 0 && ls.score_best < (1.0 - par.limb_margin) * ls.score_current &&
                  ls.score_best <= par.limb_max_score;
      result.limb_searches.push_back (ls);
      if (!limb_searched[l])
      {
        limb_searched[l] = 1;
        const double share = static_cast<double> (limb.distal.size () + limb.proximal.size ()) / static_cast<double> (n_samples);
        limb_misfit[l] = ls.starts > 0 && ls.score_current > par.limb_max_score &&
                         static_cast<double> (ls.unexplained_points) >= 0.25 * share * static_cast<double> (np);
      }
      if (result.limb_searches.size () == 1 || (ls.placed && !result.limb_search.placed))
        result.limb_search = ls;
      if (!ls.placed)
        continue;
      any = true;
      limb_done[l] = 1;
      // The limb's own correspondences (wrong: they put it where it is) give way to pairs from
      // evenly spread limb samples (their control vertex of largest weight) to their placements.
      for (int j : limb.pairs)
        if (j >= 0 && j < nc)
          corr_active[static_cast<std::size_t> (j)] = 0;
      const Eigen::Index n_limb = placed.rows ();
      const Eigen::Index n_distal = static_cast<Eigen::Index> (limb.distal.size ());
      auto sampleOf = [&] (Eigen::Index i) {
        return i < n_distal ? limb.distal[static_cast<std::size_t> (i)] : limb.proximal[static_cast<std::size_t> (i - n_distal)];
      };
      for (Eigen::Index i = 0; i < n_limb; ++i)
        current.row (sampleOf (i)) = placed.row (i);
      const int pairs = std::max (1, par.limb_pairs);
      const Eigen::Index old = nc;
      nc += pairs;
      corr_dst.conservativeResize (nc, 3);
      if (corr_kept.empty ())
        corr_kept.assign (static_cast<std::size_t> (old), false);
      for (int k = 0; k < pairs; ++k)
      {
        const Eigen::Index i = std::min<Eigen::Index> (n_limb - 1, (2 * k + 1) * n_limb / (2 * pairs));
        const int sidx = sampleOf (i);
        int v = s_col[s_start[sidx]];
        double wmax = -std::numeric_limits<double>::infinity ();
        for (int c = s_start[sidx]; c < s_start[sidx + 1]; ++c)
          if (s_w[c] > wmax)
          {
            wmax = s_w[c];
            v = s_col[c];
          }
        corr_vertex.push_back (v);
        corr_dst.row (old + k) = placed.row (i);
        corr_active.push_back (1);
        corr_kept.push_back (true);
      }
    }
    return any;
  };

  // Accelerated explicit gradient flow (FISTA, Beck & Teboulle 2009, with the gradient restart
  // of O'Donoghue & Candes 2015): the elastic force is explicit at the extrapolated point y, the
  // springs implicit (their proximal step). Without momentum (t = 1 always) this is the plain
  // semi-implicit Euler step of dx/dt = -(1/m) dE/dx; momentum only makes the flow reach the
  // same minimiser in ~sqrt of the iterations. See doc/posing.md.
  Eigen::MatrixX3d x_prev = x, y = x;
  Eigen::MatrixX3d observed;
  result.energy_history.reserve (2 * par.max_iterations_per_stage);
  int last_stage = 2 + std::max (0, par.plastic_rounds);
  result.iterations[1] = 0;
  result.plastic_rounds = 0;
  result.rejected_correspondences = 0;
  bool rejected = !(par.correspondence_rejection > 0.0);  // true: no rejection pass (left)
  double rejection_threshold = std::numeric_limits<double>::infinity ();  // set by the rejection
  bool rechecked = false, rerun = false;  // the re-check after the first cloud stage
  bool limb_retry = false;  // a second missing-limb search after the re-checked flow (two missing, one placed)
  double last_cloud_energy = 0.0, first_cloud_energy = 0.0;
  Eigen::MatrixX3d x_first;
  result.rechecked_correspondences = 0;
  result.recheck_reverted = false;
  result.roll_searches.clear ();
  result.turned_regions = 0;
  // Newton's method on the same energy (pose_energy.h): the springs of one outer iteration are
  // frozen after their nearest neighbours are re-queried at the current positions, and one
  // Newton step with line search is taken on elastic + springs; a stage ends when the step and
  // the relative energy change are both below their tolerances twice in a row.
  if (newton_mode && !d.newton_ready)
  {
    d.newton.setStructure (fem, sample_rows);
    d.newton_ready = true;
  }
  FrozenSprings frozen;
  auto freezeSprings = [&] (int stage) {
    frozen.reset (nv, n_samples);
    const double corr_rate =
        par.correspondence_stiffness * (stage == 1 ? 1.0 : par.correspondence_weight_in_cloud_stage);
    for (Eigen::Index j = 0; j < nc && corr_rate > 0.0; ++j)
      if (corr_active[j])
      {
        const int v = corr_vertex[j];
        const double k = mass[v] * corr_rate;
        frozen.vertex_k[v] += k;
        frozen.vertex_b.row (v) += k * corr_dst.row (j);
        frozen.vertex_c[v] += k * corr_dst.row (j).squaredNorm ();
      }
    if (stage == 1)
      return;
    const double kc = par.alignment_stiffness * sample_mass;
    const double kp = par.alignment_stiffness * par.cloud_to_mesh_ratio * sample_mass / mean_count;
    frozen.falloff_sigma2 = sigma2;
    for (Eigen::Index r = 0; r < n_samples; ++r)
    {
      frozen.falloff_w[r] = mc_valid[r] * kc;
      frozen.falloff_anchor.row (r) = mc_anchor.row (r);
      frozen.sample_k[r] = kp * point_count[r];
      frozen.sample_b.row (r) = kp * point_sum.row (r);
      frozen.sample_c[r] = kp * point_sq[r];
    }
    const double kroll = par.roll_stiffness * kc;
    for (std::size_t i = 0; roll_active && i < roll_sample.size (); ++i)
    {
      const int r = roll_sample[i];
      const Eigen::RowVector3d a = roll_anchor.row (static_cast<Eigen::Index> (i));
      frozen.sample_k[r] += kroll;
      frozen.sample_b.row (r) += kroll * a;
      frozen.sample_c[r] += kroll * a.squaredNorm ();
    }
  };
  auto newtonStage = [&] (int stage, double tolerance_factor, int& it) {
    const PoseEnergy energy (fem, sample_rows, elastic_scale);
    d.newton.max_step = par.newton_max_step;
    int calm = 0;
    for (it = 0; it < par.newton_max_iterations;)
    {
      if (stage >= 2)
      {
        if (it > 0)
          assignCloudToMesh ();
        last_cloud_energy = buildCloudSprings (x, true);
      }
      freezeSprings (stage);
      const NewtonStepResult step = d.newton.step (energy, frozen, x);
      ++it;
      result.energy_history.push_back (step.energy_after);
      if (observer_)
      {
        observed = (x * LRt).rowwise () + centre;
        GradientFlowIterationInfo info;
        info.stage = stage;
        info.iteration = it - 1;
        info.energy = step.energy_after;
        info.rms_speed = step.step_rms;
        observer_ (info, observed);
      }
      if (step.step_length == 0.0)
        return true;  // no descent left along the Newton direction: a minimum of these springs
      const double change = (step.energy_before - step.energy_after) / std::max (std::abs (step.energy_after), 1e-300);
      if (change < tolerance_factor * par.energy_tolerance && step.step_rms < tolerance_factor * par.newton_step_tolerance)
        ++calm;
      else
        calm = 0;
      // Stage 1's springs are fixed: one calm step is a minimum; the cloud stages re-query, so twice.
      if (calm >= (stage == 1 ? 1 : 2))
        return true;
    }
    return false;
  };

  for (int stage = warm ? 2 : 1; stage <= last_stage; ++stage)
  {
    roll_active = false;
    if (stage == 3 && !warm && !roll_searched && par.roll_angles > 0 && !d.roll_regions.empty () && d.sample_weights.rows () > 0)
    {
      // Roll search after the (final) first cloud stage, before the first plastic update: each
      // labelled extremity's region (the template's rest shape of it) turned about its limb's
      // axis and scored against the scan points around its labelled scan point; a clear winner
      // gets springs to its turned positions in this first plastic round, whose rest update
      // afterwards keeps the turn. doc/posing.md "Roll search".
      roll_searched = true;
      samplePositions (rest);  // the template's shape (pre-aligned, normalised frame)
      const Eigen::MatrixX3d rest_sample_pos = sample_pos;
      samplePositions (x);
      Eigen::MatrixX3d points, turned;
      const double radius2 = par.roll_region_radius * par.roll_region_radius;
      for (const RollRegion& region : d.roll_regions)
      {
        RollRegion valid;
        for (int sidx : region.samples)
          if (sidx >= 0 && sidx < n_samples)
            valid.samples.push_back (sidx);
        for (int sidx : region.ring)
          if (sidx >= 0 && sidx < n_samples)
            valid.ring.push_back (sidx);
        // The region's scan points: within the region radius of its labelled scan point (the
        // tip, e.g. a finger tip: the ball holds the hand and not the forearm beyond the wrist).
        // Better than the points whose nearest sample is in the region: a turned hand's samples
        // do not lie on its own scan points.
        points.resize (0, 3);
        if (region.correspondence >= 0 && region.correspondence < nc)
        {
          const Eigen::RowVector3d tip = corr_dst.row (region.correspondence);
          Eigen::Index count = 0;
          for (Eigen::Index q = 0; q < np; ++q)
            count += (scan.row (q) - tip).squaredNorm () <= radius2;
          points.resize (count, 3);
          for (Eigen::Index q = 0, c = 0; q < np; ++q)
            if ((scan.row (q) - tip).squaredNorm () <= radius2)
              points.row (c++) = scan.row (q);
        }
        RollSearchResult rs = searchRoll (sample_pos, rest_sample_pos, valid, points, par.roll_angles, par.roll_truncation, turned);
        rs.turned = !rs.scores.empty () && rs.angle != 0.0 && rs.score_best < (1.0 - par.roll_margin) * rs.score_current;
        if (rs.turned)
        {
          const Eigen::Index old = roll_anchor.rows ();
          roll_anchor.conservativeResize (old + turned.rows (), 3);
          roll_anchor.bottomRows (turned.rows ()) = turned;
          roll_sample.insert (roll_sample.end (), valid.samples.begin (), valid.samples.end ());
          ++result.turned_regions;
        }
        result.roll_searches.push_back (rs);
      }
      roll_active = !roll_sample.empty ();
    }
    // A warm start begins as a plastic round from the previous frame's pose: the elastic energy
    // then resists the change since that frame, its stretch still bounded against the template.
    if (stage >= 3 || (warm && stage == 2))
    {
      // Plastic continuation: accept the converged shape as the new rest state (bounded stretch),
      // so the next cloud stage is resisted only by the change from here.
      fem.updateRestShape (x, par.plastic_min_stretch, par.plastic_max_stretch);
      elastic_scale *= par.plastic_stiffness_factor;
      if (par.plastic_poisson_ratio >= 0.0 && par.plastic_poisson_ratio != par.poisson_ratio)
      {
        // Same shear modulus (keeps the surface from sliding), lower bulk modulus (lets the body
        // take the scan's volume): E' = 2 mu (1 + nu').
        InvertibleFEMParameters m = material;
        m.poisson_ratio = par.plastic_poisson_ratio;
        m.youngs_modulus = material.youngs_modulus / (1.0 + material.poisson_ratio) * (1.0 + m.poisson_ratio);
        fem.setMaterial (m);
      }
      const double step = newton_mode ? 0.0 : stableStep (x);
      if (std::isfinite (step) && step > 0.0)  // else keep the last stable step
        dt = std::min (step, par.max_step_growth * dt0);
      ++result.plastic_rounds;
    }
    if (stage >= 2)
      assignCloudToMesh ();
    // The initial alignment only prepares the cloud stage: looser tolerances (see the parameter).
    // The re-checked pass of stage 1 starts next to its goal and only has to shift the body off
    // the dropped pairs before the cloud takes over: the rough tolerances too (the same accuracy
    // in fewer iterations than flowing it to the real ones, doc/posing.md).
    const double tolerance_factor =
        stage == 1 && (!rejected || rerun) ? par.initial_alignment_tolerance_factor : 1.0;
    double previous_energy = std::numeric_limits<double>::infinity ();
    double t = 1.0;
    x_prev = x;
    int calm = 0;
    bool loose_pairs = false;  // an active pair that the rejection may drop (an extension pair)
    for (Eigen::Index j = 0; j < nc && !loose_pairs; ++j)
      loose_pairs = corr_active[j] && (corr_kept.empty () || !corr_kept[static_cast<std::size_t> (j)]);
    int it = 0;
    bool stage_converged = false;
    const bool newton_stage = newton_mode && (stage >= 2 || par.newton_initial_alignment);
    if (newton_stage)
      stage_converged = newtonStage (stage, tolerance_factor, it);
    for (; !newton_stage && it < par.max_iterations_per_stage; ++it)
    {
      spring_rate.setZero ();
      spring_target.setZero ();
      spring_energy_c.setZero ();
      const double t_next = 0.5 * (1.0 + std::sqrt (1.0 + 4.0 * t * t));
      const double beta = (t - 1.0) / t_next;
      y = x + beta * (x - x_prev);
      double cloud_energy = 0.0;
      if (stage == 1)
      {
        addCorrespondenceSprings (par.correspondence_stiffness);
        jac_rate.setZero ();
        jac_target.setZero ();
      }
      else
      {
        const bool requery = it % std::max (1, par.requery_interval) == 0;
        if (it > 0 && requery)
          assignCloudToMesh ();
        cloud_energy = buildCloudSprings (y, requery);
        last_cloud_energy = cloud_energy;
        addCorrespondenceSprings (par.correspondence_stiffness * par.correspondence_weight_in_cloud_stage);
      }
      const double elastic = elastic_scale * fem.computeForces (y, forces);
      const double energy = elastic + springEnergy (y) + cloud_energy;
      // x' = (y + dt (f(y)/m + sum k p)) / (1 + dt sum k)
      double speed2 = 0.0, restart = 0.0;
      x_prev = x;
#pragma omp parallel for schedule(static) reduction(+ : speed2, restart) if (nv > 20000)
      for (Eigen::Index v = 0; v < nv; ++v)
      {
        const Eigen::RowVector3d next =
            (y.row (v) + dt * (elastic_scale * inv_mass[v] * forces.row (v) + spring_target.row (v) + jac_target.row (v))) /
            (1.0 + dt * (spring_rate[v] + jac_rate[v]));
        speed2 += (next - x.row (v)).squaredNorm ();
        restart += mass[v] * (y.row (v) - next).dot (next - x.row (v));
        x.row (v) = next;
      }
      t = restart > 0.0 ? 1.0 : t_next;
      const double rms_speed = std::sqrt (speed2 / nv) / dt;
      result.energy_history.push_back (energy);
      if (observer_)
      {
        observed = (x * LRt).rowwise () + centre;
        GradientFlowIterationInfo info;
        info.stage = stage;
        info.iteration = it;
        info.energy = energy;
        info.rms_speed = rms_speed;
        observer_ (info, observed);
      }
      const double change = std::abs (previous_energy - energy) / std::max (energy, 1e-300);
      previous_energy = energy;
      // Calm for a few iterations in a row, so that a re-query does not end a stage early.
      if (rms_speed < tolerance_factor * par.speed_tolerance && change < tolerance_factor * par.energy_tolerance)
        ++calm;
      else
        calm = 0;
      // Creeping: still moving (a part sliding along the scan) but the energy fell by less than
      // 10x the per-iteration tolerance over the last 100 iterations; more flow gains nothing.
      // Not in the second pass of the initial alignment while a kept (labelled extremity) pair is
      // still farther from its scan point than the rejection threshold: the energy is dominated by
      // the loose extension pairs, so a limb still swinging a metre into place (arms_raised)
      // lowers it by less than that; the speed test and the iteration limit end it then.
      const std::size_t h = result.energy_history.size ();
      bool arriving = false;
      if (stage == 1 && rejected && !corr_kept.empty () && it >= 200)
        for (Eigen::Index j = 0; j < nc && !arriving; ++j)
          arriving = corr_kept[j] && (x.row (corr_vertex[j]) - corr_dst.row (j)).norm () > rejection_threshold;
      const bool creeping = !arriving && it >= 200 && std::abs (result.energy_history[h - 101] - energy) <
                                                          10.0 * tolerance_factor * par.energy_tolerance * std::max (energy, 1e-300);
      if (calm >= std::max (3, par.requery_interval + 1) || creeping)
      {
        stage_converged = true;
        ++it;
        break;
      }
    }
    result.iterations[std::min (stage, 2) - 1] += it;
    // Three labelled, posed with its labels only (limb_labels_only_two_missing): nothing to
    // reject, so no second pass, which would only creep about the near-collinear head-feet line to
    // the iteration limit.
    if (stage == 1 && !rejected && !loose_pairs && d.limbs.size () >= 2)
      rejected = true;
    if (stage == 1 && !rejected)
    {
      // Residual rejection: after a rough initial alignment a wrong correspondence is the one
      // its spring cannot bring home against the elastic energy: drop residuals above
      // median + k * 1.4826 MAD (robust sigma), then flow stage 1 again to the real tolerances.
      std::vector<double> r (nc), dev (nc);
      for (Eigen::Index j = 0; j < nc; ++j)
        r[j] = (x.row (corr_vertex[j]) - corr_dst.row (j)).norm ();
      std::vector<double> sorted = r;
      std::nth_element (sorted.begin (), sorted.begin () + nc / 2, sorted.end ());
      const double median = sorted[nc / 2];
      for (Eigen::Index j = 0; j < nc; ++j)
        dev[j] = std::abs (r[j] - median);
      std::nth_element (dev.begin (), dev.begin () + nc / 2, dev.end ());
      // Floor of 0.5 % of L (~1 cm on a body): residuals that small are never a wrong pair, and
      // a near-zero MAD (exact pairs) must not turn noise into rejections.
      const double threshold = std::max (median + par.correspondence_rejection * 1.4826 * dev[nc / 2], 0.005);
      rejection_threshold = threshold;
      for (Eigen::Index j = 0; j < nc; ++j)
        if (r[j] > threshold && (corr_kept.empty () || !corr_kept[j]))
        {
          corr_active[j] = 0;
          ++result.rejected_correspondences;
        }
      rejected = true;
      --stage;  // stage 1 again, with the inliers
      continue;
    }
    result.converged = result.converged && stage_converged;
    if (stage == 2 && rerun)
    {
      // The flow after the re-check must fit the scan about as well as the first one: if its
      // cloud energy is clearly higher, the scan-placed body the re-check trusted was wrong
      // somewhere (e.g. crossed arms, whose first cloud stage put a forearm on the other arm):
      // back to the first result.
      rerun = false;
      if (last_cloud_energy > (1.0 + par.recheck_fit_tolerance) * first_cloud_energy)
      {
        x = x_first;
        result.recheck_reverted = true;
      }
    }
    if (stage == 2 && limb_retry)
    {
      // Two limbs missing, one placed by the search after the first cloud stage and one not: the
      // re-checked flow has now fitted the placed one to its points, so the other one's data is
      // what is left unexplained; it is searched once more, and a placement flows once more.
      limb_retry = false;
      if (!result.recheck_reverted && searchLimb ())
      {
        rerun = true;
        x_first = x;
        first_cloud_energy = last_cloud_energy;
        stage = 0;
        if (last_stage > 2)
          --last_stage;
        continue;
      }
    }
    if (stage == 2 && !rechecked && par.recheck_distance > 0.0)
    {
      // Re-check after the first cloud stage: the correspondence springs are off there, so the
      // scan alone has placed the body, and the elastic energy has relaxed the local bumps that
      // wrong pairs pulled in stage 1; each pair's residual is now about its own error. A pair farther than recheck_distance from its
      // scan point (the cloud springs' own reach, falloff_width) is dropped, and stage 1 and the
      // first cloud stage flow again from here with the rest. Labelled extremities are kept.
      rechecked = true;
      const bool limb_placed = searchLimb ();
      limb_retry = limb_placed && std::find (limb_done.begin (), limb_done.end (), 0) != limb_done.end ();
      int dropped = 0;
      for (Eigen::Index j = 0; j < nc; ++j)
        if (corr_active[j] && (corr_kept.empty () || !corr_kept[j]) &&
            (x.row (corr_vertex[j]) - corr_dst.row (j)).norm () > par.recheck_distance)
        {
          corr_active[j] = 0;
          ++dropped;
        }
      result.rechecked_correspondences = dropped;
      if (dropped > 0 || limb_placed)
      {
        rerun = true;
        x_first = x;
        first_cloud_energy = last_cloud_energy;
        stage = 0;  // stage 1 (inliers, rough tolerances), then the first cloud stage again,
        if (last_stage > 2)  // which takes the place of one plastic round (time; same accuracy)
          --last_stage;
        continue;
      }
    }
  }
  // Two limbs missing: a limb with data that the flow misplaced and no search placed (doc/posing.md
  // "Unplaced limbs"): the pose is likely wrong there though it may lie on the scan (an arm on the
  // other arm's data), so it is reported, not hidden. A limb without data (hidden in a view) is not.
  if (d.limbs.size () >= 2 && par.limb_report_unplaced)
    for (std::size_t l = 0; l < d.limbs.size (); ++l)
      if (limb_misfit[l] && !limb_done[l])
      {
        result.unplaced_limbs.push_back (static_cast<int> (l));
        result.unplaced_limb_tips.conservativeResize (result.unplaced_limb_tips.rows () + 1, 3);
        result.unplaced_limb_tips.bottomRows (1) = d.limbs[l].tip;
      }
  // The cloud stage's energy at the end, its springs re-queried there: the same function for
  // both solvers (with plastic rounds it also depends on the rest state each path reached).
  assignCloudToMesh ();
  buildCloudSprings (x, true);
  roll_active = false;
  freezeSprings (2);
  result.final_energy = PoseEnergy (fem, sample_rows, elastic_scale).energy (x, frozen);
  result.elastic_energy = fem.computeEnergy (x);
  result.inverted_tetrahedra = fem.countInverted (x);
  result.positions = (x * LRt).rowwise () + centre;
}

} // namespace registration
} // namespace autopose

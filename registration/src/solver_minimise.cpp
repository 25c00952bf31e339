// One stage's minimisation of the posing energy: the accelerated explicit gradient flow (the
// paper's) or Newton's method (pose_energy.h) on the same energy.
#include "solver_stages.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace autopose {
namespace registration {
namespace detail {

namespace {

void
observe (SolverState& s, int stage, int iteration, double energy, double rms_speed)
{
  if (!s.observer)
    return;
  s.flow.observed = (s.flow.x * s.frame.to_world).rowwise () + s.frame.centre;
  GradientFlowIterationInfo info;
  info.stage = stage;
  info.iteration = iteration;
  info.energy = energy;
  info.rms_speed = rms_speed;
  s.observer (info, s.flow.observed);
}

/** Newton's method: the springs of one outer iteration are frozen after their nearest neighbours
  * are re-queried at the current positions, and one Newton step with line search is taken on
  * elastic + springs; the stage ends when the step and the relative energy change are both below
  * their tolerances (twice in a row when the springs are re-queried). */
bool
newtonStage (SolverState& s, int stage, double tolerance_factor, int& it)
{
  const GradientFlowParameters& par = s.par;
  const PoseEnergy energy (s.material.fem, s.samples.rows, s.material.elastic_scale);
  s.in.newton.max_step = par.newton.max_step;
  int calm = 0;
  for (it = 0; it < par.newton.max_iterations;)
  {
    if (stage >= 2)
    {
      if (it > 0)
        assignCloudToMesh (s);
      s.last_cloud_energy = buildCloudSprings (s, s.flow.x, true);
    }
    freezeSprings (s, stage);
    const NewtonStepResult step = s.in.newton.step (energy, s.frozen, s.flow.x);
    ++it;
    s.result.energy_history.push_back (step.energy_after);
    observe (s, stage, it - 1, step.energy_after, step.step_rms);
    if (step.step_length == 0.0)
      return true;  // no descent left along the Newton direction: a minimum of these springs
    const double change = (step.energy_before - step.energy_after) / std::max (std::abs (step.energy_after), 1e-300);
    if (change < tolerance_factor * par.tolerances.energy && step.step_rms < tolerance_factor * par.newton.step_tolerance)
      ++calm;
    else
      calm = 0;
    // Stage 1's springs are fixed: one calm step is a minimum; the cloud stages re-query, so twice.
    if (calm >= (stage == 1 ? 1 : 2))
      return true;
  }
  return false;
}

/** One iteration of the accelerated flow from the extrapolated point y: the elastic force
  * explicit at y, the springs implicit (their proximal step). Returns the energy at y and sets
  * the RMS speed. */
double
explicitIteration (SolverState& s, int stage, int it, double& t, double& rms_speed)
{
  const GradientFlowParameters& par = s.par;
  FlowState& f = s.flow;
  CloudSprings& c = s.cloud;
  const SolverMaterial& m = s.material;
  const Eigen::Index nv = s.num_vertices;
  f.spring_rate.setZero ();
  f.spring_target.setZero ();
  f.spring_energy_c.setZero ();
  const double t_next = 0.5 * (1.0 + std::sqrt (1.0 + 4.0 * t * t));
  const double beta = (t - 1.0) / t_next;
  f.y = f.x + beta * (f.x - f.x_prev);
  double cloud_energy = 0.0;
  if (stage == 1)
  {
    addCorrespondenceSprings (s, par.springs.correspondence_stiffness);
    c.jac_rate.setZero ();
    c.jac_target.setZero ();
  }
  else
  {
    const bool requery = it % std::max (1, par.explicit_flow.requery_interval) == 0;
    if (it > 0 && requery)
      assignCloudToMesh (s);
    cloud_energy = buildCloudSprings (s, f.y, requery);
    s.last_cloud_energy = cloud_energy;
    addCorrespondenceSprings (s, par.springs.correspondence_stiffness * par.springs.correspondence_weight_in_cloud_stage);
  }
  const double elastic = m.elastic_scale * m.fem.computeForces (f.y, f.forces);
  const double energy = elastic + springEnergy (s, f.y) + cloud_energy;
  // x' = (y + dt (f(y)/m + sum k p)) / (1 + dt sum k)
  const double dt = f.dt;
  double speed2 = 0.0, restart = 0.0;
  f.x_prev = f.x;
#pragma omp parallel for schedule(static) reduction(+ : speed2, restart) if (nv > 20000)
  for (Eigen::Index v = 0; v < nv; ++v)
  {
    const Eigen::RowVector3d next =
        (f.y.row (v) + dt * (m.elastic_scale * m.inv_mass[v] * f.forces.row (v) + f.spring_target.row (v) + c.jac_target.row (v))) /
        (1.0 + dt * (f.spring_rate[v] + c.jac_rate[v]));
    speed2 += (next - f.x.row (v)).squaredNorm ();
    restart += m.mass[v] * (f.y.row (v) - next).dot (next - f.x.row (v));
    f.x.row (v) = next;
  }
  t = restart > 0.0 ? 1.0 : t_next;
  rms_speed = std::sqrt (speed2 / nv) / dt;
  return energy;
}

/** A labelled extremity's pair still farther from its scan point than the rejection threshold,
  * in the final pass of stage 1: its limb is still swinging into place. */
bool
extremityArriving (const SolverState& s)
{
  const CorrespondenceSprings& corr = s.corr;
  for (Eigen::Index j = 0; j < corr.count; ++j)
    if (corr.kept[j] && (s.flow.x.row (corr.vertex[j]) - corr.target.row (j)).norm () > s.rejection_threshold)
      return true;
  return false;
}

/** Accelerated explicit gradient flow (FISTA, Beck & Teboulle 2009, with the gradient restart of
  * O'Donoghue & Candes 2015). Without momentum (t = 1 always) this is the plain semi-implicit
  * Euler step of dx/dt = -(1/m) dE/dx; momentum only makes the flow reach the same minimiser in
  * ~sqrt of the iterations. */
bool
explicitStage (SolverState& s, int stage, double tolerance_factor, int& it)
{
  const GradientFlowParameters& par = s.par;
  double previous_energy = std::numeric_limits<double>::infinity ();
  double t = 1.0;
  int calm = 0;
  for (it = 0; it < par.explicit_flow.max_iterations_per_stage; ++it)
  {
    double rms_speed = 0.0;
    const double energy = explicitIteration (s, stage, it, t, rms_speed);
    s.result.energy_history.push_back (energy);
    observe (s, stage, it, energy, rms_speed);
    const double change = std::abs (previous_energy - energy) / std::max (energy, 1e-300);
    previous_energy = energy;
    // Calm for a few iterations in a row, so that a re-query does not end a stage early.
    if (rms_speed < tolerance_factor * par.explicit_flow.speed_tolerance && change < tolerance_factor * par.tolerances.energy)
      ++calm;
    else
      calm = 0;
    // Creeping: still moving (a part sliding along the scan) but the energy fell by less than 10x
    // the per-iteration tolerance over the last 100 iterations; more flow gains nothing. Not in
    // the final pass of stage 1 while a labelled extremity is still arriving: the energy is
    // dominated by the loose extension pairs, so a limb still swinging a metre into place lowers
    // it by less than that; the speed test and the iteration limit end it then.
    const std::size_t h = s.result.energy_history.size ();
    const bool arriving = stage == 1 && s.rejection_done && !s.corr.kept.empty () && it >= 200 && extremityArriving (s);
    const bool creeping = !arriving && it >= std::max (100, par.explicit_flow.creep_from_iteration) && std::abs (s.result.energy_history[h - 101] - energy) <
                                                        10.0 * tolerance_factor * par.tolerances.energy * std::max (energy, 1e-300);
    if (calm >= std::max (3, par.explicit_flow.requery_interval + 1) || creeping)
    {
      ++it;
      return true;
    }
  }
  return false;
}

} // namespace

bool
minimiseStage (SolverState& s, int stage, double tolerance_factor)
{
  s.flow.x_prev = s.flow.x;
  int it = 0;
  const bool newton_stage = s.newton_mode && (stage >= 2 || s.par.newton.initial_alignment);
  const bool converged =
      newton_stage ? newtonStage (s, stage, tolerance_factor, it) : explicitStage (s, stage, tolerance_factor, it);
  s.result.iterations[std::min (stage, 2) - 1] += it;
  return converged;
}

} // namespace detail
} // namespace registration
} // namespace autopose

#include <autopose/registration/gradient_flow_solver.h>

#include <autopose/common/exceptions.h>

#include "solver_stages.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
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

namespace detail {

/** One solve's state, kept together so that it can pause after the first cloud stage and resume:
  * the state refers to the parameters, observer and result held beside it. */
struct SolveInProgress
{
  SolveInProgress (const GradientFlowParameters& p, SolverInputs& in, const GradientFlowSolver::Observer& o)
    : par (p), observer (o), state (par, in, observer, result) {}
  SolveInProgress (const SolveInProgress&) = delete;
  SolveInProgress& operator= (const SolveInProgress&) = delete;

  const GradientFlowParameters par;
  const GradientFlowSolver::Observer observer;
  GradientFlowResult result;
  SolverState state;
  int plastic_rounds = 0;  // left to run; a re-checked flow takes the place of one
};

} // namespace detail

/** The setters' inputs (solver_state.h), and a solve paused at the first cloud stage. */
struct GradientFlowSolver::Impl : detail::SolverInputs
{
  std::unique_ptr<detail::SolveInProgress> paused;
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
GradientFlowSolver::setTetStiffness (const Eigen::VectorXd& scale)
{
  impl_->tet_stiffness = scale;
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

namespace {

void
resetResult (const detail::SolverState& s, GradientFlowResult& result)
{
  result = GradientFlowResult ();
  result.converged = true;  // until a stage does not
  result.time_step = s.flow.dt;
  result.body_size = s.frame.body_size;
  result.pre_alignment = s.frame.pre_alignment;
  result.scale = s.frame.scale;
  result.energy_history.reserve (2 * s.par.explicit_flow.max_iterations_per_stage);
}

/** The figures at the end: the cloud stage's energy with its springs re-queried there, the same
  * function for both solvers (with plastic rounds it also depends on the rest state each path
  * reached), and the posed control volume in the scan's frame. */
void
finishResult (detail::SolverState& s)
{
  GradientFlowResult& result = s.result;
  detail::reportUnplacedLimbs (s);
  detail::assignCloudToMesh (s);
  detail::buildCloudSprings (s, s.flow.x, true);
  s.roll.active = false;
  detail::freezeSprings (s, 2);
  const InvertibleFEM& fem = s.material.fem;
  result.final_energy = PoseEnergy (fem, s.samples.rows, s.material.elastic_scale).energy (s.flow.x, s.frozen);
  result.elastic_energy = fem.computeEnergy (s.flow.x);
  result.inverted_tetrahedra = fem.countInverted (s.flow.x);
  result.positions = (s.flow.x * s.frame.to_world).rowwise () + s.frame.centre;
}

} // namespace

namespace {

/** The solve's first part: set-up, stage 1 (or the warm start's plastic update), the first cloud stage. */
void
solveFirstCloudStage (detail::SolveInProgress& run, detail::SolverInputs& in)
{
  detail::SolverState& s = run.state;
  const GradientFlowParameters& par = run.par;
  s.num_surface = in.volume.num_surface_vertices;
  s.num_vertices = in.volume.numVertices ();
  s.rejection_done = !(par.rejection.residual_sigmas > 0.0);
  s.warm = in.initial_positions.rows () > 0;
  detail::preAlign (s);
  detail::setUpMaterial (s);
  detail::setUpSamples (s);
  detail::setUpBuffers (s);
  resetResult (s, run.result);
  if (s.newton_mode && !in.newton_ready)
  {
    in.newton.setStructure (s.material.fem, s.samples.rows);
    in.newton_ready = true;
  }
  run.plastic_rounds = std::max (0, par.plastic.rounds);
  // A warm start begins as a plastic round from the previous frame's pose: the elastic energy then
  // resists the change since that frame, its stretch still bounded against the template.
  if (s.warm)
    detail::plasticUpdate (s);
  else
    detail::initialAlignmentStage (s);
  detail::cloudStage (s);
}

/** The solve's second part: the re-check, the plastic rounds and the final figures. */
void
solveToEnd (detail::SolveInProgress& run)
{
  detail::recheckStage (run.state, run.plastic_rounds);
  detail::plasticRounds (run.state, run.plastic_rounds);
  finishResult (run.state);
}

} // namespace

void
GradientFlowSolver::solve (GradientFlowResult& result)
{
  impl_->paused.reset ();
  detail::validateSolverInputs (parameters_, *impl_);
  detail::SolveInProgress run (parameters_, *impl_, observer_);
  try
  {
    solveFirstCloudStage (run, *impl_);
    solveToEnd (run);
  }
  catch (...)
  {
    result = std::move (run.result);  // what the stages reached (an observer may end a solve early)
    throw;
  }
  result = std::move (run.result);
}

void
GradientFlowSolver::solveToFirstCloudStage (GradientFlowResult& result)
{
  impl_->paused.reset ();
  detail::validateSolverInputs (parameters_, *impl_);
  auto run = std::make_unique<detail::SolveInProgress> (parameters_, *impl_, observer_);
  solveFirstCloudStage (*run, *impl_);
  // The figures at the pause from const evaluations only, so that resume continues from exactly
  // the state the full solve has here.
  const detail::SolverState& s = run->state;
  result = run->result;
  result.final_energy = std::numeric_limits<double>::quiet_NaN ();
  result.elastic_energy = s.material.fem.computeEnergy (s.flow.x);
  result.inverted_tetrahedra = s.material.fem.countInverted (s.flow.x);
  result.positions = (s.flow.x * s.frame.to_world).rowwise () + s.frame.centre;
  impl_->paused = std::move (run);
}

void
GradientFlowSolver::resume (GradientFlowResult& result)
{
  if (!impl_->paused)
    throw InputError ("GradientFlowSolver::resume: no solve is paused (call solveToFirstCloudStage first)");
  const std::unique_ptr<detail::SolveInProgress> run = std::move (impl_->paused);
  solveToEnd (*run);
  result = std::move (run->result);
}

} // namespace registration
} // namespace autopose

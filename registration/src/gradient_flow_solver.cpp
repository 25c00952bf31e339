#include <autopose/registration/gradient_flow_solver.h>

#include <autopose/common/exceptions.h>

#include "solver_stages.h"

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

/** The setters' inputs (solver_state.h). */
struct GradientFlowSolver::Impl : detail::SolverInputs
{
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

void
GradientFlowSolver::solve (GradientFlowResult& result)
{
  const GradientFlowParameters par = parameters_;
  detail::validateSolverInputs (par, *impl_);
  detail::SolverState s (par, *impl_, observer_, result);
  s.num_surface = impl_->volume.num_surface_vertices;
  s.num_vertices = impl_->volume.numVertices ();
  s.rejection_done = !(par.rejection.residual_sigmas > 0.0);
  s.warm = impl_->initial_positions.rows () > 0;
  detail::preAlign (s);
  detail::setUpMaterial (s);
  detail::setUpSamples (s);
  detail::setUpBuffers (s);
  resetResult (s, result);
  if (s.newton_mode && !impl_->newton_ready)
  {
    impl_->newton.setStructure (s.material.fem, s.samples.rows);
    impl_->newton_ready = true;
  }
  int plastic_rounds = std::max (0, par.plastic.rounds);  // a re-checked flow takes the place of one
  // A warm start begins as a plastic round from the previous frame's pose: the elastic energy then
  // resists the change since that frame, its stretch still bounded against the template.
  if (s.warm)
    detail::plasticUpdate (s);
  else
    detail::initialAlignmentStage (s);
  detail::cloudStage (s);
  detail::recheckStage (s, plastic_rounds);
  detail::plasticRounds (s, plastic_rounds);
  finishResult (s);
}

} // namespace registration
} // namespace autopose

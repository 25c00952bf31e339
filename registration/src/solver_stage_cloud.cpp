// The cloud stages of one solve: the first cloud stage and the plastic rounds (doc/posing.md
// "The stages of one solve").
#include "solver_stages.h"

#include <algorithm>
#include <cmath>

namespace autopose {
namespace registration {
namespace detail {

/** Plastic continuation: the converged shape becomes the new rest state (bounded stretch), so
  * the next cloud stage is resisted only by the change from here. */
void
plasticUpdate (SolverState& s)
{
  const GradientFlowParameters& par = s.par;
  SolverMaterial& m = s.material;
  m.fem.updateRestShape (s.flow.x, par.plastic.min_stretch, par.plastic.max_stretch);
  m.elastic_scale *= par.plastic.stiffness_factor;
  if (par.plastic.poisson_ratio >= 0.0 && par.plastic.poisson_ratio != par.material.poisson_ratio)
  {
    // Same shear modulus (keeps the surface from sliding), lower bulk modulus (lets the body take
    // the scan's volume): E' = 2 mu (1 + nu').
    InvertibleFEMParameters plastic = m.parameters;
    plastic.poisson_ratio = par.plastic.poisson_ratio;
    plastic.youngs_modulus = m.parameters.youngs_modulus / (1.0 + m.parameters.poisson_ratio) * (1.0 + plastic.poisson_ratio);
    m.fem.setMaterial (plastic);
  }
  const bool explicit_later = !s.newton_mode || par.newton.first_stage > 3;  // a later round by the explicit flow
  const double step = explicit_later ? stableStep (s, s.flow.x) : 0.0;
  if (std::isfinite (step) && step > 0.0)  // else keep the last stable step
    s.flow.dt = std::min (step, par.explicit_flow.max_step_growth * s.flow.dt0);
  ++s.result.plastic_rounds;
}

void
cloudStage (SolverState& s)
{
  assignCloudToMesh (s);
  const bool converged = minimiseStage (s, 2, 1.0);
  s.result.converged = s.result.converged && converged;
}

void
plasticRounds (SolverState& s, int plastic_rounds)
{
  const GradientFlowParameters& par = s.par;
  for (int round = 0; round < plastic_rounds; ++round)
  {
    s.roll.active = false;
    // The roll search before the first plastic update: a turn it finds gets springs in this
    // round, whose rest update afterwards keeps it.
    if (round == 0 && !s.warm && par.roll.angles > 0 && !s.in.roll_regions.empty () && s.in.sample_weights.rows () > 0)
      searchRolls (s);
    plasticUpdate (s);
    assignCloudToMesh (s);
    const bool converged = minimiseStage (s, 3 + round, 1.0);
    s.result.converged = s.result.converged && converged;
  }
}

} // namespace detail
} // namespace registration
} // namespace autopose

#pragma once
// Private header of autopose_registration (posing): the stages and steps of
// GradientFlowSolver::solve (doc/posing.md "The stages of one solve"), each on the solve's state.

#include "solver_state.h"

namespace autopose {
namespace registration {
namespace detail {

// --- set-up (solver_setup.cpp) ------------------------------------------------------------

/** Throws InputError when an input or parameter is missing or out of range. */
void
validateSolverInputs (const GradientFlowParameters& par, const SolverInputs& in);

/** Pre-alignment (similarity or rigid, from the correspondences) and the normalised frame: fills
  * frame, rest, scan and the correspondence springs. */
void
preAlign (SolverState& s);

/** The FEM at the pre-aligned rest shape, the flow's masses and the first explicit step. */
void
setUpMaterial (SolverState& s);

/** Explicit stability bound of the elastic part linearised at base (power iteration on M^-1 K). */
double
stableStep (SolverState& s, const Eigen::MatrixX3d& base);

/** The surface samples (CSR rows, or the control vertices themselves) and the normal-line rule. */
void
setUpSamples (SolverState& s);

/** Sizes the flow's and the cloud springs' buffers and the scan's kd-tree. */
void
setUpBuffers (SolverState& s);

// --- springs (solver_springs.cpp) ---------------------------------------------------------

/** Cloud->mesh assignment: the nearest sample of every scan point, at the current positions. */
void
assignCloudToMesh (SolverState& s);

/** Cloud springs at positions p: their energy, and per control vertex the diagonal (Jacobi)
  * spring with the same gradient (CloudSprings::jac_*). requery: mesh->cloud anchors anew. */
double
buildCloudSprings (SolverState& s, const Eigen::MatrixX3d& p, bool requery);

/** Adds the active correspondence springs at this rate to the flow's per-vertex springs. */
void
addCorrespondenceSprings (SolverState& s, double rate);

/** Energy of the flow's per-vertex springs at p. */
double
springEnergy (const SolverState& s, const Eigen::MatrixX3d& p);

/** Newton's frozen springs of stage `stage` (1: correspondences only) from the current anchors. */
void
freezeSprings (SolverState& s, int stage);

// --- one stage's minimisation (solver_minimise.cpp) -------------------------------------------

/** Minimises the energy of stage `stage` (1: correspondences, 2 and more: the cloud) from the
  * current positions, with the tolerances times tolerance_factor, by the explicit flow or
  * Newton; adds its iterations to the result. Returns whether it converged. */
bool
minimiseStage (SolverState& s, int stage, double tolerance_factor);

// --- stages (solver_stage_correspondence.cpp, solver_stage_cloud.cpp) ---------------------

/** Stage 1, the initial alignment by the correspondences alone, with the residual rejection
  * between its rough and its final pass. */
void
initialAlignmentStage (SolverState& s);

/** Stage 2, the first cloud stage. */
void
cloudStage (SolverState& s);

/** The re-check after the first cloud stage, with the missing-limb search: the stages 1 and 2
  * again with the pairs left, each such flow taking the place of a plastic round. */
void
recheckStage (SolverState& s, int& plastic_rounds);

/** Plastic continuation: the current shape becomes the FEM's rest state (bounded stretch), and
  * the explicit step bound is recomputed for it. */
void
plasticUpdate (SolverState& s);

/** The plastic rounds: the rest state set to the current shape, then the cloud stage again; the
  * roll search before the first. */
void
plasticRounds (SolverState& s, int plastic_rounds);

// --- searches between stages (solver_step_roll.cpp, solver_step_limb.cpp) -----------------

/** Roll search of the labelled extremities' regions: sets the roll springs of the turned ones. */
void
searchRolls (SolverState& s);

/** Missing-limb search: a placed limb's pairs replace its correspondences. Returns whether one
  * was placed. */
bool
searchMissingLimbs (SolverState& s);

/** Fills the result's unplaced limbs (two missing: data that no search placed). */
void
reportUnplacedLimbs (SolverState& s);

} // namespace detail
} // namespace registration
} // namespace autopose

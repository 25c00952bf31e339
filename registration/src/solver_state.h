#pragma once
// Private header of autopose_registration (posing): the state of one GradientFlowSolver::solve,
// shared by its stages (solver_stages.h). Everything is sized once per solve; the iterations only
// write into it.

#include <autopose/registration/gradient_flow_solver.h>
#include <autopose/registration/pose_energy.h>

#include "moving_nearest_neighbour.h"
#include "nearest_neighbour.h"

#include <Eigen/Core>
#include <Eigen/StdVector>

#include <limits>
#include <vector>

namespace autopose {
namespace registration {
namespace detail {

/** What the solver's setters gave it (GradientFlowSolver::Impl). */
struct SolverInputs
{
  TetrahedralMesh volume;
  Eigen::MatrixX3d target;
  Eigen::MatrixX3d corr_template;
  Eigen::MatrixX3d corr_target;
  std::vector<bool> corr_kept;           // never dropped by the residual rejection (empty: none)
  Eigen::MatrixXf sample_weights;
  Eigen::MatrixX3d sample_normals;       // template normals at the samples, rest pose (empty: none)
  Eigen::VectorXd tet_stiffness;         // per-tet stiffness factor (empty: homogeneous)
  std::vector<RollRegion> roll_regions;  // labelled extremities for the roll search (empty: none)
  std::vector<LimbRegion> limbs;         // the missing extremities' limbs (empty: no missing-limb search)
  bool has_volume = false;
  Eigen::MatrixX3d initial_positions;  // warm start (empty: none), input units
  Eigen::Matrix4d initial_pre_alignment = Eigen::Matrix4d::Identity ();
  NewtonSolver newton;        // its Hessian pattern depends on the volume and samples only
  bool newton_ready = false;  // cleared when either changes
};

/** The normalised frame of one solve: lengths in units of the body size L, origin at the
  * pre-aligned volume's centroid, axes turned back to the template's own. x_world = x L R^T + centre. */
struct SolverFrame
{
  Eigen::Matrix4d pre_alignment = Eigen::Matrix4d::Identity ();  // similarity template -> scan
  double scale = 1.0;                                            // its scale factor
  double body_size = 1.0;                                        // L, scan units
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity ();       // R, the similarity's rotation
  Eigen::RowVector3d centre = Eigen::RowVector3d::Zero ();
  Eigen::Matrix3d to_world = Eigen::Matrix3d::Identity ();       // L R^T
};

/** The correspondence springs: each pair acts on the control surface vertex nearest its template
  * point; the placed limbs' pairs are appended. */
struct CorrespondenceSprings
{
  Eigen::Index count = 0;
  std::vector<int> vertex;   // control vertex of each pair
  Eigen::MatrixX3d target;   // scan point of each pair (normalised frame)
  std::vector<bool> kept;    // never rejected (empty: none)
  std::vector<char> active;  // cleared by the rejection, the re-check and a placed limb

  /** The rejection and the re-check may drop pair j (not a labelled extremity). */
  bool
  rejectable (Eigen::Index j) const { return kept.empty () || !kept[static_cast<std::size_t> (j)]; }
};

/** The elastic part: the FEM of the control volume, the flow's masses and the explicit step bound. */
struct SolverMaterial
{
  InvertibleFEMParameters parameters;  // of stage 1 and 2 (the plastic rounds may change the Poisson ratio)
  InvertibleFEM fem;
  Eigen::VectorXd mass;                // lumped, slivers raised (a metric of the flow, not physics)
  Eigen::VectorXd inv_mass;
  double elastic_scale = 1.0;          // lowered by plastic.stiffness_factor each plastic round
  Eigen::MatrixX3d power_v, power_f, power_f0, power_kv;  // power iteration of the step bound
};

/** The template surface samples where the cloud springs act, and their normal-line rule. */
struct SolverSamples
{
  SampleWeights rows;             // MVC weights over the control surface vertices (CSR)
  Eigen::Index count = 0;
  Eigen::VectorXd abs_sum;        // per sample, sum of |w| (Gershgorin bound)
  double mass = 0.0;              // each sample's share of the control surface's mass
  bool normal_rule = false;       // cloud_normal_angle applies
  double normal_cos = 0.0;
  std::vector<int> tet;           // per sample: the control tet that carries its normal
  std::vector<Eigen::Matrix3d, Eigen::aligned_allocator<Eigen::Matrix3d>> dm_inverse;  // that tet's rest edges, inverted
};

/** The cloud springs (mesh->cloud with falloff and normal-line rule, cloud->mesh) and their
  * nearest-neighbour buffers. */
struct CloudSprings
{
  // Both searches repeat only where the moved samples may have changed the answer (exact).
  MovingQueriesNearest scan_tree;  // the scan's tree, built once: the samples' nearest scan points
  MovingSitesNearest surface_tree; // every scan point's nearest sample
  std::vector<int> nn_index, mc_index;
  std::vector<float> nn_d2;
  int neighbours = 1;     // scan points averaged per mesh->cloud anchor
  double sigma2 = 0.0;    // squared falloff width
  double outlier2 = 0.0;  // squared outlier distance
  double mean_count = 1.0;  // scan points per used sample (K_p independent of the scan's density)
  Eigen::MatrixX3d sample_pos, sample_res, point_sum, anchor;
  Eigen::VectorXd sample_c, point_count, point_sq, valid;
  Eigen::MatrixX3d jac_target;  // per control vertex: the Jacobi spring's target ...
  Eigen::VectorXd jac_rate;     // ... and rate
};

/** The roll search's springs: the turned regions' samples towards their turned positions, during
  * the first plastic round only. */
struct RollSprings
{
  std::vector<int> sample;
  Eigen::MatrixX3d anchor = Eigen::MatrixX3d (0, 3);
  bool active = false;
};

/** The missing-limb search across its calls. */
struct LimbSearchState
{
  std::vector<char> done;     // per limb: placed (not searched again)
  std::vector<char> searched; // per limb: searched at least once
  std::vector<char> misfit;   // per limb: its first search found data the flow's placement did not fit
  Eigen::MatrixX3d denoised_scan;  // the two-limb search's scan (empty: not computed)
};

/** Positions and buffers of the flow. */
struct FlowState
{
  Eigen::MatrixX3d x, x_prev, y, forces, observed;
  Eigen::VectorXd spring_rate;      // sum of correspondence spring rates per vertex
  Eigen::MatrixX3d spring_target;   // sum of rate * anchor per vertex
  Eigen::VectorXd spring_energy_c;  // sum of rate * |anchor|^2 (for the energy)
  double dt = 0.0, dt0 = 0.0;       // explicit step, and the first stage's
};

/** Everything one solve works on. */
struct SolverState
{
  SolverState (const GradientFlowParameters& p, SolverInputs& i, const GradientFlowSolver::Observer& o, GradientFlowResult& r)
    : par (p), in (i), observer (o), result (r) {}

  const GradientFlowParameters& par;
  SolverInputs& in;
  const GradientFlowSolver::Observer& observer;
  GradientFlowResult& result;

  Eigen::Index num_surface = 0, num_vertices = 0, num_points = 0;
  bool newton_mode = false;
  bool warm = false;  // a warm start: no correspondences, stage 1 and searches skipped
  SolverFrame frame;
  Eigen::MatrixX3d rest;  // pre-aligned control volume (normalised frame)
  Eigen::MatrixX3d scan;  // the target (normalised frame)
  CorrespondenceSprings corr;
  SolverMaterial material;
  SolverSamples samples;
  CloudSprings cloud;
  RollSprings roll;
  LimbSearchState limb;
  FlowState flow;
  FrozenSprings frozen;  // Newton's springs of one outer iteration

  bool rejection_done = false;  // the residual rejection after the rough stage 1 ran (or is off)
  double rejection_threshold = std::numeric_limits<double>::infinity ();
  double last_cloud_energy = 0.0;  // cloud spring energy at the last cloud iteration
};

} // namespace detail
} // namespace registration
} // namespace autopose

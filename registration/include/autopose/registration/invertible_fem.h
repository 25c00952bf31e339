#pragma once

#include <autopose/surface/tetrahedral_mesh.h>

#include <Eigen/Core>
#include <Eigen/StdVector>

#include <vector>

namespace autopose {
namespace registration {

/** \brief Material of the control volume. Lengths do not enter: the stress is per unit of strain,
  * so the same numbers suit a body in metres or in millimetres (forces scale with volume).
  * \ingroup registration
  */
struct InvertibleFEMParameters
{
  /** Young's modulus E (stress units). Only its ratio to the alignment stiffness matters. */
  double youngs_modulus = 1.0;
  /** Poisson ratio nu in [0, 0.5). Large (paper §3.2) so that bending joints keep their volume. */
  double poisson_ratio = 0.45;
  /** Singular values of F below this are clamped (Irving et al. 2004 §5): an element flattened or
    * inverted beyond it feels the stress of this compression and no more, which keeps the force
    * bounded and well defined; its sign fix still pushes it back out. */
  double min_singular_value = 0.2;
};

/** \brief Invertible finite elements (Irving, Teran, Fedkiw 2004) with a corotated linear
  * material, on a TetrahedralMesh.
  *
  * F = Ds Dm^-1 is factored F = U Sigma V^T with U, V rotations (the sign of the smallest singular
  * value is flipped when det F < 0, so an inverted element has a negative sigma_3 and is pushed
  * back). The diagonal first Piola stress is P(Sigma) = 2 mu (Sigma - I) + lambda tr(Sigma - I) I,
  * the derivative of psi = mu |Sigma - I|^2 + lambda/2 tr(Sigma - I)^2, and P = U P(Sigma) V^T.
  * Node forces are f = -V0 P Dm^-T (columns for nodes 1..3, node 0 gets minus their sum).
  * Masses are lumped: a quarter of every incident rest volume (density 1).
  * The force loop runs in parallel (OpenMP) over tets into buffers allocated once, then gathers
  * per vertex in a fixed order (results independent of the thread count).
  * \author posing \ingroup registration
  */
class InvertibleFEM
{
public:
  InvertibleFEM () = default;

  /** \brief Precomputes Dm^-1, rest volumes and lumped masses from the rest shape.
    * \param[in] rest_vertices V x 3 rest positions
    * \param[in] tetrahedra T x 4 vertex indices (positively oriented or not: the rest
    *            orientation is taken as the reference)
    * \param[in] parameters the material
    * \throws InputError when an index is out of range or a tet has (near) zero volume
    */
  void
  setRestShape (const Eigen::MatrixX3d& rest_vertices, const Eigen::MatrixX4i& tetrahedra,
                const InvertibleFEMParameters& parameters = InvertibleFEMParameters ());

  /** \brief Convenience: setRestShape (mesh.vertices, mesh.tetrahedra, parameters). */
  void
  setRestShape (const TetrahedralMesh& mesh,
                const InvertibleFEMParameters& parameters = InvertibleFEMParameters ());

  /** \brief Elastic forces -dE/dx at positions x (V x 3), and the elastic energy.
    * \param[in] x current positions
    * \param[out] forces V x 3 (resized when needed, else written in place)
    * \return the elastic energy (clamped elements count with their clamped singular values)
    */
  double
  computeForces (const Eigen::MatrixX3d& x, Eigen::MatrixX3d& forces) const;

  /** \brief Elastic energy only (same clamping as computeForces). */
  double
  computeEnergy (const Eigen::MatrixX3d& x) const;

  /** \brief Plastic update of the rest state (continuation): every tet's rest shape becomes its
    * shape at x up to a rotation, i.e. its stretch V Sigma V^T relative to the ORIGINAL rest
    * shape (the one given to setRestShape), with the singular values clamped to
    * [min_stretch, max_stretch]. Rest volumes follow; masses do not change (they are the metric
    * of the gradient flow). An inverted tet's negative singular value is clamped to min_stretch,
    * so every rest state stays positively oriented. The elastic energy at x then measures only
    * the remaining stretch Sigma / clamp (Sigma).
    * \param[in] x current positions (V x 3)
    * \param[in] min_stretch, max_stretch bounds of the accumulated plastic stretch, 0 < min <= 1 <= max
    */
  void
  updateRestShape (const Eigen::MatrixX3d& x, double min_stretch, double max_stretch);

  /** \brief A per-tet stiffness factor s_t: tet t's energy is s_t V_t psi (F), its force and Hessian
    * follow (both minimisers see it), and so does the explicit step's bound. Kept by setMaterial and
    * updateRestShape; setRestShape resets it to 1.
    * \param[in] scale one finite value > 0 per tet, or empty for a homogeneous material
    * \throws InputError on a wrong size or a value <= 0 */
  void
  setStiffnessScale (const Eigen::VectorXd& scale);

  /** \brief The per-tet stiffness factor (all 1 unless setStiffnessScale gave one). */
  const Eigen::VectorXd&
  getStiffnessScale () const { return stiffness_scale_; }

  /** \brief Changes the material, keeping the rest state (e.g. between plastic rounds). */
  void
  setMaterial (const InvertibleFEMParameters& parameters);

  /** \brief Per-tet Hessians of the elastic energy at x (12 x 12, node-major: row 3a + c is
    * node a's coordinate c), each projected to be positive semi-definite (Teran et al. 2005:
    * in the SVD's diagonal space the Hessian splits into a 3 x 3 stretch block and three 2 x 2
    * twist/flip blocks, whose eigenvalues are clamped at 0). Clamped singular values count as
    * linear (no curvature), as in the energy. Used by the Newton solver; the gradient stays
    * computeForces'.
    * \param[in] x current positions (V x 3)
    * \param[out] hessians one per tet (resized when needed) */
  void
  computeProjectedHessians (const Eigen::MatrixX3d& x, std::vector<Eigen::Matrix<double, 12, 12>,
                            Eigen::aligned_allocator<Eigen::Matrix<double, 12, 12>>>& hessians) const;

  /** \brief computeForces and computeProjectedHessians at the same x from one SVD per tet (what a
    * Newton step needs); the forces and energy are computeForces' to the bit.
    * \param[in] x current positions (V x 3)
    * \param[out] forces V x 3 (resized when needed)
    * \param[out] hessians one per tet (resized when needed)
    * \return the elastic energy */
  double
  computeForcesAndProjectedHessians (const Eigen::MatrixX3d& x, Eigen::MatrixX3d& forces,
                                     std::vector<Eigen::Matrix<double, 12, 12>, Eigen::aligned_allocator<Eigen::Matrix<double, 12, 12>>>& hessians) const;

  /** \brief The tetrahedra as used (positively oriented at rest: two nodes of a negative one swapped). */
  const Eigen::MatrixX4i&
  getTetrahedra () const { return tets_; }

  /** \brief Number of tets with det F <= 0 at x. */
  int
  countInverted (const Eigen::MatrixX3d& x) const;

  /** \brief Lumped masses (quarter rest volumes), one per vertex; 0 for vertices in no tet. */
  const Eigen::VectorXd&
  getMasses () const { return masses_; }

  /** \brief Upper bound (Gershgorin) of the largest eigenvalue of M^-1 K per vertex for the
    * linearised material at rest; the explicit gradient-flow step must stay below 2 / max. */
  const Eigen::VectorXd&
  getStiffnessOverMass () const { return stiffness_over_mass_; }

  /** \brief Rest volume of each tet. */
  const Eigen::VectorXd&
  getRestVolumes () const { return volumes_; }

  /** \brief Vertices of the volume (set by setRestShape). */
  Eigen::Index
  numVertices () const { return masses_.size (); }

  /** \brief Tetrahedra of the volume. */
  Eigen::Index
  numTetrahedra () const { return tets_.rows (); }

  /** \brief The material parameters. */
  const InvertibleFEMParameters&
  getParameters () const { return parameters_; }

private:
  using Matrix3dVector = std::vector<Eigen::Matrix3d, Eigen::aligned_allocator<Eigen::Matrix3d>>;

  /** Energy density and (optionally) first Piola stress of one deformation gradient. */
  double
  stress (const Eigen::Matrix3d& F, Eigen::Matrix3d* P) const;

  /** stress from the deformation gradient's rotations U, V and signed singular values. */
  double
  stressFromSvd (const Eigen::Matrix3d& U, const Eigen::Vector3d& sigma, const Eigen::Matrix3d& V, Eigen::Matrix3d* P) const;

  /** Tet i's projected Hessian (computeProjectedHessians) from its deformation gradient's SVD. */
  void
  projectedHessian (Eigen::Index i, const Eigen::Matrix3d& U, const Eigen::Vector3d& sigma, const Eigen::Matrix3d& V,
                    Eigen::Matrix<double, 12, 12>& H) const;

  /** Tet i's nodal forces into tet_forces_ from its energy density's stress P. */
  void
  storeTetForces (Eigen::Index i, const Eigen::Matrix3d& P) const;

  /** The vertices' forces: the sum of their tets' entries of tet_forces_. */
  void
  gatherForces (Eigen::MatrixX3d& forces) const;

  /** Gershgorin bound of M^-1 K per vertex at the original rest state, with the stiffness factor. */
  void
  updateStiffnessBound ();

  Eigen::MatrixX4i tets_;
  Matrix3dVector dm_inverse_;
  Eigen::VectorXd volumes_;
  /** Rest state given to setRestShape (updateRestShape measures the plastic stretch from it). */
  Matrix3dVector dm_inverse_original_;
  Eigen::VectorXd volumes_original_;
  Eigen::VectorXd masses_;
  Eigen::VectorXd stiffness_over_mass_;
  /** Per-tet stiffness factor, and the rest volumes times it (what the energy integrates). */
  Eigen::VectorXd stiffness_scale_;
  Eigen::VectorXd weighted_volumes_;
  InvertibleFEMParameters parameters_;
  double mu_ = 0.0;
  double lambda_ = 0.0;
  /** Vertex -> entries (4 tet + local node) of tet_forces_, CSR. */
  std::vector<int> incidence_start_;
  std::vector<int> incidence_;
  /** Per-tet node forces and energies, sized once by setRestShape and reused by every call
    * (no allocation in the force loop; computeForces is therefore not re-entrant). */
  mutable Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> tet_forces_;
  mutable Eigen::VectorXd tet_energy_;
};

} // namespace registration
} // namespace autopose

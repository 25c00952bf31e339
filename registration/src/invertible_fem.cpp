#include <autopose/registration/invertible_fem.h>

#include <autopose/common/exceptions.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <sstream>

namespace autopose {
namespace registration {

namespace {

/** Throws InputError naming the first material parameter out of its range. */
void
checkMaterial (const InvertibleFEMParameters& parameters)
{
  if (!(parameters.youngs_modulus > 0.0))
    throw InputError ("InvertibleFEM: youngs_modulus must be > 0");
  if (!(parameters.poisson_ratio >= 0.0 && parameters.poisson_ratio < 0.5))
    throw InputError ("InvertibleFEM: poisson_ratio must be in [0, 0.5)");
  if (!(parameters.min_singular_value > 0.0 && parameters.min_singular_value < 1.0))
    throw InputError ("InvertibleFEM: min_singular_value must be in (0, 1)");
}

Eigen::Matrix3d
edgeMatrix (const Eigen::MatrixX3d& x, const Eigen::Vector4i& t)
{
  Eigen::Matrix3d d;
  const Eigen::RowVector3d x0 = x.row (t[0]);
  d.col (0) = (x.row (t[1]) - x0).transpose ();
  d.col (1) = (x.row (t[2]) - x0).transpose ();
  d.col (2) = (x.row (t[3]) - x0).transpose ();
  return d;
}

void
svdRotations (const Eigen::Matrix3d& F, Eigen::Matrix3d& U, Eigen::Vector3d& sigma, Eigen::Matrix3d& V)
{
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect (F.transpose () * F);
  // ascending -> descending
  V.col (0) = eig.eigenvectors ().col (2);
  V.col (1) = eig.eigenvectors ().col (1);
  V.col (2) = V.col (0).cross (V.col (1));
  // Re-orthonormalise: the closed-form solver loses orthogonality for close eigenvalues.
  V.col (0).normalize ();
  V.col (1) = (V.col (1) - V.col (1).dot (V.col (0)) * V.col (0)).normalized ();
  V.col (2) = V.col (0).cross (V.col (1));
  const Eigen::Vector3d f0 = F * V.col (0), f1 = F * V.col (1), f2 = F * V.col (2);
  sigma[0] = f0.norm ();
  const double tiny = 1e-12 * std::max (1.0, F.norm ());
  if (sigma[0] > tiny)
    U.col (0) = f0 / sigma[0];
  else
  {
    U.setIdentity ();
    sigma.setZero ();
    return;
  }
  Eigen::Vector3d u1 = f1 - f1.dot (U.col (0)) * U.col (0);
  if (u1.norm () > tiny)
    U.col (1) = u1.normalized ();
  else
  {
    // any unit vector orthogonal to u0
    Eigen::Vector3d a = std::abs (U (0, 0)) < 0.9 ? Eigen::Vector3d::UnitX () : Eigen::Vector3d::UnitY ();
    U.col (1) = (a - a.dot (U.col (0)) * U.col (0)).normalized ();
  }
  U.col (2) = U.col (0).cross (U.col (1));
  sigma[1] = U.col (1).dot (f1);
  sigma[2] = U.col (2).dot (f2);
}

} // namespace

void
InvertibleFEM::setRestShape (const TetrahedralMesh& mesh, const InvertibleFEMParameters& parameters)
{
  setRestShape (mesh.vertices, mesh.tetrahedra, parameters);
}

void
InvertibleFEM::setRestShape (const Eigen::MatrixX3d& rest, const Eigen::MatrixX4i& tetrahedra,
                             const InvertibleFEMParameters& parameters)
{
  checkMaterial (parameters);
  const Eigen::Index nv = rest.rows ();
  const Eigen::Index nt = tetrahedra.rows ();
  if (nt == 0)
    throw InputError ("InvertibleFEM: the tetrahedral mesh has no tetrahedra");
  if (tetrahedra.minCoeff () < 0 || tetrahedra.maxCoeff () >= nv)
    throw InputError ("InvertibleFEM: a tetrahedron indexes a vertex out of range [0, " +
                      std::to_string (nv) + ")");

  parameters_ = parameters;
  const double E = parameters.youngs_modulus, nu = parameters.poisson_ratio;
  mu_ = E / (2.0 * (1.0 + nu));
  lambda_ = E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));

  tets_ = tetrahedra;
  dm_inverse_.resize (nt);
  volumes_.resize (nt);
  masses_.setZero (nv);

  // Relative volume threshold: a sliver whose volume is 1e-12 of its edge cube has no usable Dm^-1.
  for (Eigen::Index i = 0; i < nt; ++i)
  {
    const Eigen::Vector4i t = tets_.row (i).transpose ();
    Eigen::Matrix3d dm = edgeMatrix (rest, t);
    double det = dm.determinant ();
    const double scale = dm.colwise ().norm ().maxCoeff ();
    if (!(std::abs (det) > 1e-12 * scale * scale * scale))
    {
      std::ostringstream s;
      s << "InvertibleFEM: tetrahedron " << i << " has zero volume at rest (degenerate control volume)";
      throw InputError (s.str ());
    }
    if (det < 0.0)
    {
      // Take the rest orientation as the reference: swap two nodes.
      std::swap (tets_ (i, 2), tets_ (i, 3));
      dm = edgeMatrix (rest, tets_.row (i).transpose ());
      det = -det;
    }
    dm_inverse_[i] = dm.inverse ();
    volumes_[i] = det / 6.0;
    for (int a = 0; a < 4; ++a)
      masses_[tets_ (i, a)] += volumes_[i] / 4.0;
  }
  // Vertex -> (tet, local node) incidence, so that forces are gathered per vertex in a fixed
  // order: the result does not depend on the number of threads.
  incidence_start_.assign (nv + 1, 0);
  for (Eigen::Index i = 0; i < nt; ++i)
    for (int a = 0; a < 4; ++a)
      ++incidence_start_[tets_ (i, a) + 1];
  for (Eigen::Index v = 0; v < nv; ++v)
    incidence_start_[v + 1] += incidence_start_[v];
  incidence_.resize (4 * nt);
  std::vector<int> fill (incidence_start_.begin (), incidence_start_.end () - 1);
  for (Eigen::Index i = 0; i < nt; ++i)
    for (int a = 0; a < 4; ++a)
      incidence_[fill[tets_ (i, a)]++] = static_cast<int> (4 * i + a);
  tet_forces_.resize (4 * nt, 3);
  tet_energy_.resize (nt);
  dm_inverse_original_ = dm_inverse_;
  volumes_original_ = volumes_;
  stiffness_scale_.setOnes (nt);
  weighted_volumes_ = volumes_;
  updateStiffnessBound ();
}

void
InvertibleFEM::updateStiffnessBound ()
{
  const Eigen::Index nv = masses_.size ();
  Eigen::VectorXd gershgorin = Eigen::VectorXd::Zero (nv);
  for (Eigen::Index i = 0; i < tets_.rows (); ++i)
  {
    // Shape-function gradients: rows of Dm^-1 for nodes 1..3, minus their sum for node 0.
    Eigen::Matrix<double, 4, 3> g;
    g.bottomRows<3> () = dm_inverse_original_[i];
    g.row (0) = -g.bottomRows<3> ().colwise ().sum ();
    double gsum = 0.0;
    for (int a = 0; a < 4; ++a)
      gsum += g.row (a).norm ();
    const double v = volumes_original_[i] * stiffness_scale_[i];
    // |K_ab| <= V s (2 mu + lambda) |g_a| |g_b|; sqrt(3) turns block norms into row sums.
    for (int a = 0; a < 4; ++a)
      gershgorin[tets_ (i, a)] += std::sqrt (3.0) * v * (2.0 * mu_ + lambda_) * g.row (a).norm () * gsum;
  }
  stiffness_over_mass_.setZero (nv);
  for (Eigen::Index v = 0; v < nv; ++v)
    stiffness_over_mass_[v] = masses_[v] > 0.0 ? gershgorin[v] / masses_[v] : 0.0;
}

void
InvertibleFEM::setStiffnessScale (const Eigen::VectorXd& scale)
{
  const Eigen::Index nt = tets_.rows ();
  if (scale.size () == 0)
    stiffness_scale_.setOnes (nt);
  else if (scale.size () != nt || !scale.allFinite () || !(scale.minCoeff () > 0.0))
    throw InputError ("InvertibleFEM::setStiffnessScale: " + std::to_string (scale.size ()) + " values for " + std::to_string (nt) +
                      " tetrahedra (need one finite value > 0 per tetrahedron, or none for a homogeneous material)");
  else
    stiffness_scale_ = scale;
  weighted_volumes_ = volumes_.cwiseProduct (stiffness_scale_);
  updateStiffnessBound ();
}

void
InvertibleFEM::setMaterial (const InvertibleFEMParameters& parameters)
{
  checkMaterial (parameters);
  parameters_ = parameters;
  const double E = parameters.youngs_modulus, nu = parameters.poisson_ratio;
  mu_ = E / (2.0 * (1.0 + nu));
  lambda_ = E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
}

void
InvertibleFEM::updateRestShape (const Eigen::MatrixX3d& x, double min_stretch, double max_stretch)
{
  const Eigen::Index nt = tets_.rows ();
  if (x.rows () != masses_.size ())
    throw InputError ("InvertibleFEM::updateRestShape: positions have " + std::to_string (x.rows ()) +
                      " rows, the rest shape has " + std::to_string (masses_.size ()));
  if (!(min_stretch > 0.0 && min_stretch <= 1.0 && max_stretch >= 1.0))
    throw InputError ("InvertibleFEM::updateRestShape: need 0 < min_stretch <= 1 <= max_stretch");
  for (Eigen::Index i = 0; i < nt; ++i)
  {
    // F0 = U Sigma V^T against the original rest; new rest edges Dm = V Sigma_p V^T Dm0, so that
    // F = Ds Dm^-1 = U (Sigma / Sigma_p) V^T: only the unaccepted stretch is left elastic.
    const Eigen::Matrix3d F0 = edgeMatrix (x, tets_.row (i).transpose ()) * dm_inverse_original_[i];
    Eigen::Matrix3d U, V;
    Eigen::Vector3d sigma;
    svdRotations (F0, U, sigma, V);
    const Eigen::Vector3d sp = sigma.cwiseMax (min_stretch).cwiseMin (max_stretch);
    dm_inverse_[i] = dm_inverse_original_[i] * V * sp.cwiseInverse ().asDiagonal () * V.transpose ();
    volumes_[i] = volumes_original_[i] * sp.prod ();
  }
  weighted_volumes_ = volumes_.cwiseProduct (stiffness_scale_);
}

double
InvertibleFEM::stress (const Eigen::Matrix3d& F, Eigen::Matrix3d* P) const
{
  // Irving et al. 2004 §4: V from the eigenvectors of F^T F (closed form, much faster than an
  // iterative SVD), U = F V Sigma^-1 for the two largest singular values, u3 = u1 x u2. U and V
  // are then rotations by construction and sigma_3 = u3 . F v3 carries the sign of det F, which
  // is exactly the sign fix for inverted elements.
  Eigen::Matrix3d U, V;
  Eigen::Vector3d sigma;
  svdRotations (F, U, sigma, V);
  return stressFromSvd (U, sigma, V, P);
}

double
InvertibleFEM::stressFromSvd (const Eigen::Matrix3d& U, const Eigen::Vector3d& sigma, const Eigen::Matrix3d& V,
                              Eigen::Matrix3d* P) const
{
  // Clamp: the stress is that of the clamped singular values; the energy is continued linearly
  // below the clamp (first-order Taylor at the clamped state) so that it stays consistent with
  // the force and keeps decreasing as an inverted element recovers.
  const double c = parameters_.min_singular_value;
  Eigen::Vector3d clamped = sigma.cwiseMax (c);
  const Eigen::Vector3d strain = clamped.array () - 1.0;
  const double trace = strain.sum ();
  const Eigen::Vector3d p_hat = 2.0 * mu_ * strain + Eigen::Vector3d::Constant (lambda_ * trace);
  const double psi = mu_ * strain.squaredNorm () + 0.5 * lambda_ * trace * trace +
                     p_hat.dot (sigma - clamped);
  if (P)
    *P = U * p_hat.asDiagonal () * V.transpose ();
  return psi;
}

void
InvertibleFEM::storeTetForces (Eigen::Index i, const Eigen::Matrix3d& P) const
{
  const Eigen::Matrix3d H = -weighted_volumes_[i] * P * dm_inverse_[i].transpose ();
  tet_forces_.row (4 * i + 1) = H.col (0).transpose ();
  tet_forces_.row (4 * i + 2) = H.col (1).transpose ();
  tet_forces_.row (4 * i + 3) = H.col (2).transpose ();
  tet_forces_.row (4 * i) = -(H.col (0) + H.col (1) + H.col (2)).transpose ();
}

void
InvertibleFEM::gatherForces (Eigen::MatrixX3d& forces) const
{
  const Eigen::Index nv = masses_.size ();
  if (forces.rows () != nv)
    forces.resize (nv, 3);
#pragma omp parallel for schedule(static) if (tets_.rows () > 20000)
  for (Eigen::Index v = 0; v < nv; ++v)
  {
    Eigen::RowVector3d f = Eigen::RowVector3d::Zero ();
    for (int k = incidence_start_[v]; k < incidence_start_[v + 1]; ++k)
      f += tet_forces_.row (incidence_[k]);
    forces.row (v) = f;
  }
}

double
InvertibleFEM::computeForces (const Eigen::MatrixX3d& x, Eigen::MatrixX3d& forces) const
{
  const Eigen::Index nt = tets_.rows ();
  const Eigen::Index nv = masses_.size ();
  if (x.rows () != nv)
    throw InputError ("InvertibleFEM::computeForces: positions have " + std::to_string (x.rows ()) +
                      " rows, the rest shape has " + std::to_string (nv));
#pragma omp parallel for schedule(static) if (nt > 20000)
  for (Eigen::Index i = 0; i < nt; ++i)
  {
    const Eigen::Vector4i t = tets_.row (i).transpose ();
    const Eigen::Matrix3d F = edgeMatrix (x, t) * dm_inverse_[i];
    Eigen::Matrix3d P;
    tet_energy_[i] = weighted_volumes_[i] * stress (F, &P);
    storeTetForces (i, P);
  }
  gatherForces (forces);
  return tet_energy_.sum ();
}

double
InvertibleFEM::computeForcesAndProjectedHessians (
    const Eigen::MatrixX3d& x, Eigen::MatrixX3d& forces,
    std::vector<Eigen::Matrix<double, 12, 12>, Eigen::aligned_allocator<Eigen::Matrix<double, 12, 12>>>& hessians) const
{
  const Eigen::Index nt = tets_.rows ();
  const Eigen::Index nv = masses_.size ();
  if (x.rows () != nv)
    throw InputError ("InvertibleFEM::computeForcesAndProjectedHessians: positions have " + std::to_string (x.rows ()) +
                      " rows, the rest shape has " + std::to_string (nv));
  hessians.resize (static_cast<std::size_t> (nt));
#pragma omp parallel for schedule(static) if (nt > 20000)
  for (Eigen::Index i = 0; i < nt; ++i)
  {
    const Eigen::Matrix3d F = edgeMatrix (x, tets_.row (i).transpose ()) * dm_inverse_[i];
    Eigen::Matrix3d U, V, P;
    Eigen::Vector3d sigma;
    svdRotations (F, U, sigma, V);
    tet_energy_[i] = weighted_volumes_[i] * stressFromSvd (U, sigma, V, &P);
    storeTetForces (i, P);
    projectedHessian (i, U, sigma, V, hessians[static_cast<std::size_t> (i)]);
  }
  gatherForces (forces);
  return tet_energy_.sum ();
}

double
InvertibleFEM::computeEnergy (const Eigen::MatrixX3d& x) const
{
  const Eigen::Index nt = tets_.rows ();
  double energy = 0.0;
#pragma omp parallel for schedule(static) if (nt > 20000) reduction(+ : energy)
  for (Eigen::Index i = 0; i < nt; ++i)
  {
    const Eigen::Matrix3d F = edgeMatrix (x, tets_.row (i).transpose ()) * dm_inverse_[i];
    energy += weighted_volumes_[i] * stress (F, nullptr);
  }
  return energy;
}

void
InvertibleFEM::computeProjectedHessians (
    const Eigen::MatrixX3d& x,
    std::vector<Eigen::Matrix<double, 12, 12>, Eigen::aligned_allocator<Eigen::Matrix<double, 12, 12>>>& hessians) const
{
  const Eigen::Index nt = tets_.rows ();
  if (x.rows () != masses_.size ())
    throw InputError ("InvertibleFEM::computeProjectedHessians: positions have " + std::to_string (x.rows ()) +
                      " rows, the rest shape has " + std::to_string (masses_.size ()));
  hessians.resize (static_cast<std::size_t> (nt));
#pragma omp parallel for schedule(static) if (nt > 20000)
  for (Eigen::Index i = 0; i < nt; ++i)
  {
    const Eigen::Matrix3d F = edgeMatrix (x, tets_.row (i).transpose ()) * dm_inverse_[i];
    Eigen::Matrix3d U, V;
    Eigen::Vector3d sigma;
    svdRotations (F, U, sigma, V);
    projectedHessian (i, U, sigma, V, hessians[static_cast<std::size_t> (i)]);
  }
}

void
InvertibleFEM::projectedHessian (Eigen::Index i, const Eigen::Matrix3d& U, const Eigen::Vector3d& sigma,
                                 const Eigen::Matrix3d& V, Eigen::Matrix<double, 12, 12>& H) const
{
  const double c = parameters_.min_singular_value;
  const Eigen::Matrix3d& Dinv = dm_inverse_[i];
  const Eigen::Vector3d clamped = sigma.cwiseMax (c);
  const Eigen::Vector3d active = (sigma.array () > c).cast<double> ();
  const double trace = (clamped.array () - 1.0).sum ();
  const Eigen::Vector3d p_hat = 2.0 * mu_ * (clamped.array () - 1.0).matrix () + Eigen::Vector3d::Constant (lambda_ * trace);
  // Modes of the Hessian in the diagonal space: dF = U D V^T, D diagonal for the stretch block and
  // a unit twist or flip pair otherwise, with its curvature (of psi along D, for unit D).
  // Stretch block: d2 psi / d sigma2 = 2 mu diag (active) + lambda a a^T, a = active: positive
  // semi-definite as it stands, so it enters as the sum of those rank-one terms (no projection).
  Eigen::Matrix<double, 10, 3> diagonal;  // rows 0-3: the diagonal D of modes 0-3
  Eigen::Matrix<double, 10, 1> curvature;
  diagonal.setZero ();
  for (int k = 0; k < 3; ++k)
  {
    diagonal (k, k) = 1.0;
    curvature[k] = 2.0 * mu_ * active[k];
  }
  diagonal.row (3) = active.transpose ();
  curvature[3] = lambda_;
  // Twist (antisymmetric) and flip (symmetric) pairs: (psi_i + psi_j) / (sigma_i + sigma_j) and
  // (psi_i - psi_j) / (sigma_i - sigma_j), with their limits where the denominators vanish; their
  // negative curvatures are replaced by their absolute value.
  const int pairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  for (int q = 0; q < 3; ++q)
  {
    const int a = pairs[q][0], b = pairs[q][1];
    const double sum = sigma[a] + sigma[b], diff = sigma[a] - sigma[b];
    curvature[4 + 2 * q] = std::abs (sum) > 1e-8 ? (p_hat[a] + p_hat[b]) / sum : 2.0 * mu_;
    curvature[5 + 2 * q] = std::abs (diff) > 1e-8 ? (p_hat[a] - p_hat[b]) / diff : mu_ * (active[a] + active[b]);
  }
  const Eigen::Matrix3d VtDinvT = V.transpose () * Dinv.transpose ();
  const double r = std::sqrt (0.5);
  H.setZero ();
  for (int m = 0; m < 10; ++m)
  {
    const double k = std::abs (curvature[m]);
    if (!(k > 0.0))
      continue;
    Eigen::Matrix3d D = Eigen::Matrix3d::Zero ();
    if (m < 4)
      D.diagonal () = diagonal.row (m).transpose ();
    else
    {
      const int q = (m - 4) / 2, a = pairs[q][0], b = pairs[q][1];
      D (a, b) = r;
      D (b, a) = (m - 4) % 2 == 0 ? -r : r;
    }
    // Node gradients of <P, Q> with Q = U D V^T: columns of Q Dm^-T for nodes 1..3.
    const Eigen::Matrix3d G = U * D * VtDinvT;
    Eigen::Matrix<double, 12, 1> g;
    g.segment<3> (3) = G.col (0);
    g.segment<3> (6) = G.col (1);
    g.segment<3> (9) = G.col (2);
    g.segment<3> (0) = -(G.col (0) + G.col (1) + G.col (2));
    H.noalias () += (weighted_volumes_[i] * k) * g * g.transpose ();
  }
}

int
InvertibleFEM::countInverted (const Eigen::MatrixX3d& x) const
{
  const Eigen::Index nt = tets_.rows ();
  int count = 0;
#pragma omp parallel for schedule(static) if (nt > 20000) reduction(+ : count)
  for (Eigen::Index i = 0; i < nt; ++i)
    if (edgeMatrix (x, tets_.row (i).transpose ()).determinant () <= 0.0)
      ++count;
  return count;
}

} // namespace registration
} // namespace autopose

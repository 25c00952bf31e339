#include <autopose/registration/pose_verification.h>
#include <autopose/registration/extrema_noise.h>
#include <autopose/registration/mesh_distance.h>
#include <autopose/common/exceptions.h>

#include "nearest_neighbour.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>

namespace autopose {
namespace registration {

namespace {

/** Shares of disagreement below this are outliers and sampling gaps, not a wrong part. */
constexpr double kUnexplainedFloor = 0.01;

/** Neighbours that decide whether an off-surface scan point belongs to an unexplained region: 12,
  * a patch ~20 mm across on a 20K-point scan, so that noise (each point off the surface alone, with
  * a few percent chance) almost never fills half of it. */
constexpr int kRegionNeighbours = 12;

/** Unit normal of every scan point: the least-variance direction of its k nearest points. */
Eigen::MatrixX3d
scanNormals (const Eigen::MatrixX3d& scan, int k)
{
  detail::NearestNeighbour nn;
  nn.build (scan, scan.rows ());
  std::vector<int> index;
  std::vector<float> d2;
  nn.queryK (scan, scan.rows (), k, index, d2);
  Eigen::MatrixX3d normals (scan.rows (), 3);
  for (Eigen::Index i = 0; i < scan.rows (); ++i)
  {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero ();
    for (int j = 0; j < k; ++j)
      mean += scan.row (index[static_cast<std::size_t> (i * k + j)]).transpose ();
    mean /= k;
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero ();
    for (int j = 0; j < k; ++j)
    {
      const Eigen::Vector3d d = scan.row (index[static_cast<std::size_t> (i * k + j)]).transpose () - mean;
      covariance += d * d.transpose ();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver (covariance);
    normals.row (i) = solver.eigenvectors ().col (0).transpose ();
  }
  return normals;
}

/** Share of the scan points off the posed surface (to_mesh > r) with at least half of their
  * neighbours off it too (unexplained_region_fraction). */
double
unexplainedRegionFraction (const Eigen::MatrixX3d& scan, const Eigen::VectorXd& to_mesh, double r, int k)
{
  std::vector<Eigen::Index> off;
  for (Eigen::Index i = 0; i < scan.rows (); ++i)
    if (!(to_mesh[i] <= r))
      off.push_back (i);
  if (off.empty () || scan.rows () <= k)
    return 0.0;
  Eigen::MatrixX3d queries (static_cast<Eigen::Index> (off.size ()), 3);
  for (std::size_t j = 0; j < off.size (); ++j)
    queries.row (static_cast<Eigen::Index> (j)) = scan.row (off[j]);
  detail::NearestNeighbour nn;
  nn.build (scan, scan.rows ());
  std::vector<int> index;
  std::vector<float> d2;
  nn.queryK (queries, queries.rows (), k + 1, index, d2);  // the point itself and its k nearest
  Eigen::Index region = 0;
  for (std::size_t j = 0; j < off.size (); ++j)
  {
    int neighbours_off = 0;
    for (int m = 0; m <= k; ++m)
    {
      const int n = index[j * static_cast<std::size_t> (k + 1) + static_cast<std::size_t> (m)];
      neighbours_off += n != off[j] && !(to_mesh[n] <= r);
    }
    region += 2 * neighbours_off >= k;
  }
  return static_cast<double> (region) / static_cast<double> (scan.rows ());
}

void
requireFinite (const TriangleMesh& posed, const Eigen::MatrixX3d& scan, int k)
{
  if (posed.numVertices () == 0 || posed.numFaces () == 0 || !posed.vertices.allFinite ())
    throw InputError ("verifyPose: the posed template is empty or has non-finite vertices");
  if (scan.rows () < std::max (k, 1) || !scan.allFinite ())
    throw InputError ("verifyPose: the scan needs at least " + std::to_string (std::max (k, 1)) +
                      " finite points (got " + std::to_string (scan.rows ()) + ")");
}

} // namespace

void
vertexSupport (const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3d& scan, double support_distance,
               Eigen::VectorXd& distance, std::vector<std::uint8_t>& supported)
{
  distance.setConstant (vertices.rows (), std::numeric_limits<double>::infinity ());
  supported.assign (static_cast<std::size_t> (vertices.rows ()), 0);
  if (scan.rows () == 0 || vertices.rows () == 0)
    return;
  detail::NearestNeighbour nn;
  nn.build (scan, scan.rows ());
  std::vector<int> index;
  std::vector<float> d2;
  nn.query (vertices, vertices.rows (), index, d2);
  for (Eigen::Index v = 0; v < vertices.rows (); ++v)
  {
    distance[v] = (vertices.row (v) - scan.row (index[static_cast<std::size_t> (v)])).norm ();
    supported[static_cast<std::size_t> (v)] = distance[v] <= support_distance ? 1 : 0;
  }
}

PoseVerification
verifyPose (const TriangleMesh& posed, const Eigen::MatrixX3d& scan, double elastic_energy,
            const PoseVerificationParameters& parameters)
{
  requireFinite (posed, scan, parameters.normal_neighbours);
  PoseVerification out;
  out.elastic_energy = elastic_energy;
  const double height = (posed.vertices.colwise ().maxCoeff () - posed.vertices.colwise ().minCoeff ()).maxCoeff ();
  out.support_distance = parameters.support_fraction * height;
  const double r = out.support_distance;

  vertexSupport (posed.vertices, scan, r, out.vertex_scan_distance, out.vertex_supported);
  const Eigen::Index nv = posed.numVertices ();
  // Shares of the surface (vertex areas: a third of each incident triangle's), not of the vertex
  // count: a template's vertices crowd on the face and hands.
  Eigen::VectorXd area = Eigen::VectorXd::Zero (nv);
  for (Eigen::Index f = 0; f < posed.numFaces (); ++f)
  {
    const Eigen::Vector3d a = posed.vertices.row (posed.faces (f, 0)).transpose ();
    const double third = ((posed.vertices.row (posed.faces (f, 1)).transpose () - a)
                              .cross (posed.vertices.row (posed.faces (f, 2)).transpose () - a))
                             .norm () / 6.0;
    for (int j = 0; j < 3; ++j)
      area[posed.faces (f, j)] += third;
  }
  double supported = 0.0, near_miss = 0.0;
  for (Eigen::Index v = 0; v < nv; ++v)
  {
    const double d = out.vertex_scan_distance[v];
    supported += out.vertex_supported[static_cast<std::size_t> (v)] ? area[v] : 0.0;
    near_miss += (d > r && d <= 4.0 * r) ? area[v] : 0.0;
  }
  const double total_area = std::max (area.sum (), std::numeric_limits<double>::min ());
  out.supported_fraction = supported / total_area;
  out.near_miss_fraction = near_miss / total_area;

  out.scan_distance = pointToMeshDistances (posed, scan);
  const Eigen::VectorXd& to_mesh = out.scan_distance;
  out.scan_to_mesh = to_mesh.mean ();
  // Normal agreement: each covered scan point against the normal of its nearest posed vertex.
  Eigen::MatrixX3d normals, vertex_normals;
  if (parameters.normal_neighbours > 0)
  {
    normals = scanNormals (scan, parameters.normal_neighbours);
    areaWeightedVertexNormals (posed, vertex_normals);
  }
  std::vector<int> nearest;  // each scan point's nearest posed vertex, for the normal agreement
  if (parameters.normal_neighbours > 0)
  {
    detail::NearestNeighbour mesh_nn;
    mesh_nn.build (posed.vertices, nv);
    std::vector<float> d2;
    mesh_nn.query (scan, scan.rows (), nearest, d2);
  }
  double agreement = 0.0;
  Eigen::Index covered = 0;
  for (Eigen::Index i = 0; i < scan.rows (); ++i)
  {
    if (!(to_mesh[i] <= r))
      continue;
    ++covered;
    if (parameters.normal_neighbours <= 0)
      continue;
    const Eigen::Vector3d n = vertex_normals.row (nearest[static_cast<std::size_t> (i)]).transpose ();
    agreement += n.norm () > 0.0 ? std::abs (n.normalized ().dot (normals.row (i).transpose ())) : 0.0;
  }
  out.scan_covered = static_cast<double> (covered) / static_cast<double> (scan.rows ());
  // A point within 3 sigma of the surface is what the scan's own noise puts there, not a region
  // that no part explains: the region's distance is never below that.
  const double region_distance = std::max (r, 3.0 * estimateNoise (scan).sigma);
  out.unexplained_region_fraction = unexplainedRegionFraction (scan, to_mesh, region_distance, kRegionNeighbours);
  out.normal_agreement = covered > 0 ? agreement / static_cast<double> (covered) : 0.0;
  // Each factor rises for a wrong reading: bending against the template's shape (elastic), misfit
  // (mean scan -> mesh), and disagreement both ways (scan points no surface explains, surface
  // hovering beside the data). The floor: below 1 % those shares are outliers and sampling gaps.
  out.unexplained = (1.0 - out.scan_covered) + out.near_miss_fraction;
  out.score = std::max (elastic_energy, 1e-300) * out.scan_to_mesh * (out.unexplained + kUnexplainedFloor);
  return out;
}

double
verificationScore (const PoseHypothesis&, HypothesisOutcome& outcome, const Eigen::MatrixX3d& scan)
{
  const PoseVerification v = verifyPose (outcome.posed_template, scan, outcome.flow.elastic_energy);
  outcome.scan_to_mesh = v.scan_to_mesh;
  return v.score;
}

std::array<double, 5>
extremitySupport (const TriangleMesh& rest_template, const std::vector<std::uint8_t>& supported,
                  const std::array<Eigen::Vector3d, 5>& tips, double radius_fraction)
{
  std::array<double, 5> share;
  share.fill (std::numeric_limits<double>::quiet_NaN ());
  if (rest_template.numVertices () == 0 || supported.size () != static_cast<std::size_t> (rest_template.numVertices ()))
    return share;
  const double height = (rest_template.vertices.colwise ().maxCoeff () - rest_template.vertices.colwise ().minCoeff ()).maxCoeff ();
  const double radius = radius_fraction * height;
  for (std::size_t e = 0; e < tips.size (); ++e)
  {
    if (!tips[e].allFinite ())
      continue;
    int near = 0, seen = 0;
    for (Eigen::Index v = 0; v < rest_template.numVertices (); ++v)
      if ((rest_template.vertices.row (v).transpose () - tips[e]).norm () <= radius)
      {
        ++near;
        seen += supported[static_cast<std::size_t> (v)];
      }
    if (near > 0)
      share[e] = static_cast<double> (seen) / near;
  }
  return share;
}

double
hypothesisConfidence (double kept_score, double competitor_score)
{
  if (!(competitor_score > 0.0) || !std::isfinite (competitor_score))
    return 1.0;
  if (!(kept_score >= 0.0) || !std::isfinite (kept_score))
    return 0.0;
  return std::min (1.0, std::max (0.0, 1.0 - kept_score / competitor_score));
}

} // namespace registration
} // namespace autopose

#include <autopose/surface/tetrahedral_mesh.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace autopose {

namespace {

constexpr double kRadToDeg = 57.29577951308232;

Eigen::Vector3d
corner (const TetrahedralMesh& mesh, Eigen::Index t, int k)
{
  return mesh.vertices.row (mesh.tetrahedra (t, k)).transpose ();
}

} // namespace

double
tetrahedronVolume (const TetrahedralMesh& mesh, Eigen::Index t)
{
  const Eigen::Vector3d a = corner (mesh, t, 0);
  return (corner (mesh, t, 1) - a).dot ((corner (mesh, t, 2) - a).cross (corner (mesh, t, 3) - a)) / 6.0;
}

double
totalVolume (const TetrahedralMesh& mesh)
{
  double volume = 0.0;
  for (Eigen::Index t = 0; t < mesh.numTetrahedra (); ++t)
    volume += tetrahedronVolume (mesh, t);
  return volume;
}

TetrahedralQuality
computeTetrahedralQuality (const TetrahedralMesh& mesh)
{
  TetrahedralQuality q;
  if (mesh.numTetrahedra () == 0)
    return q;
  q.min_dihedral_angle = 180.0;
  q.min_volume = std::numeric_limits<double>::infinity ();
  // Edges (i, j) of a tet and the two other corners (k, l): the dihedral angle at edge ij is the
  // angle between the faces ijk and ijl.
  static const int edges[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                  {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
  for (Eigen::Index t = 0; t < mesh.numTetrahedra (); ++t) {
    Eigen::Vector3d p[4];
    for (int k = 0; k < 4; ++k)
      p[k] = corner (mesh, t, k);
    const double volume = (p[1] - p[0]).dot ((p[2] - p[0]).cross (p[3] - p[0])) / 6.0;
    q.total_volume += volume;
    q.min_volume = std::min (q.min_volume, volume);
    if (!(volume > 0.0))
      ++q.non_positive;
    double shortest = std::numeric_limits<double>::infinity ();
    for (const auto& e : edges) {
      const Eigen::Vector3d axis = (p[e[1]] - p[e[0]]).normalized ();
      shortest = std::min (shortest, (p[e[1]] - p[e[0]]).norm ());
      Eigen::Vector3d a = p[e[2]] - p[e[0]];
      Eigen::Vector3d b = p[e[3]] - p[e[0]];
      a -= axis * axis.dot (a);
      b -= axis * axis.dot (b);
      const double angle = std::atan2 (a.cross (b).norm (), a.dot (b)) * kRadToDeg;
      q.min_dihedral_angle = std::min (q.min_dihedral_angle, angle);
      q.max_dihedral_angle = std::max (q.max_dihedral_angle, angle);
    }
    // Circumcentre of the tet relative to p0: solves 2 (pi - p0) . c = |pi - p0|^2.
    Eigen::Matrix3d A;
    Eigen::Vector3d rhs;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d r = p[k + 1] - p[0];
      A.row (k) = 2.0 * r.transpose ();
      rhs[k] = r.squaredNorm ();
    }
    const double radius = A.fullPivLu ().solve (rhs).norm ();
    if (shortest > 0.0 && std::isfinite (radius))
      q.max_radius_edge_ratio = std::max (q.max_radius_edge_ratio, radius / shortest);
    else
      q.max_radius_edge_ratio = std::numeric_limits<double>::infinity ();
  }
  return q;
}

} // namespace autopose

#include "recheck_rejection.h"

#include <algorithm>

namespace autopose {
namespace registration {
namespace detail {

void
controlSurfaceNormals (const TetrahedralMesh& volume, const Eigen::MatrixX3d& positions, Eigen::MatrixX3d& normals)
{
  normals.setZero (volume.num_surface_vertices, 3);
  for (Eigen::Index f = 0; f < volume.surface_faces.rows (); ++f)
  {
    const Eigen::Vector3i t = volume.surface_faces.row (f).transpose ();
    const Eigen::Vector3d a = positions.row (t[0]).transpose (), b = positions.row (t[1]).transpose (),
                          c = positions.row (t[2]).transpose ();
    const Eigen::RowVector3d n = (b - a).cross (c - a).transpose ();  // twice the area, outward
    for (int k = 0; k < 3; ++k)
      if (t[k] < volume.num_surface_vertices)
        normals.row (t[k]) += n;
  }
  for (Eigen::Index v = 0; v < normals.rows (); ++v)
  {
    const double len = normals.row (v).norm ();
    if (len > 0.0)
      normals.row (v) /= len;
  }
}

bool
recheckContradicts (const SolverState& s, const Eigen::MatrixX3d& normals, Eigen::Index j)
{
  const int v = s.corr.vertex[static_cast<std::size_t> (j)];
  const Eigen::Vector3d d = (s.corr.target.row (j) - s.flow.x.row (v)).transpose ();
  const double reach = s.par.rejection.recheck_distance;
  if (!s.par.rejection.recheck_across_surface || v >= normals.rows ())
    return d.norm () > reach;
  const double across = std::abs (d.dot (normals.row (v).transpose ()));
  return across > reach || d.norm () > std::max (reach, s.par.springs.outlier_distance);
}

} // namespace detail
} // namespace registration
} // namespace autopose

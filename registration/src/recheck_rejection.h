#pragma once
// The re-check's test of one correspondence against the scan-placed body (doc/posing.md, stage 5).

#include "solver_state.h"

#include <vector>

namespace autopose {
namespace registration {
namespace detail {

/** Outward unit normals of the posed control surface at its vertices (area-weighted face normals),
  * one row per surface vertex of positions (normalised frame). */
void
controlSurfaceNormals (const TetrahedralMesh& volume, const Eigen::MatrixX3d& positions, Eigen::MatrixX3d& normals);

/** Whether the scan-placed body contradicts pair j: the part of its residual across the posed
  * surface (along the vertex normal) exceeds recheck_distance, or the whole residual exceeds the
  * cloud springs' outlier distance. A residual along the surface alone is not evidence: sliding a
  * limb's surface along the limb costs the cloud springs nothing, so the first cloud stage leaves
  * such a slide where stage 1 put it, and a pair that disagrees only along the surface may be the
  * one that is right (CorrespondenceRejectionParameters::recheck_across_surface). */
bool
recheckContradicts (const SolverState& s, const Eigen::MatrixX3d& normals, Eigen::Index j);

} // namespace detail
} // namespace registration
} // namespace autopose

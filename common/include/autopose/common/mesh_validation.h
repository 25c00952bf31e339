#pragma once

#include <autopose/common/triangle_mesh.h>

#include <string>
#include <vector>

namespace autopose {

/** \brief What validateMesh found. Every count is exact; every example is the first one found.
  * \ingroup common
  */
struct MeshValidationReport
{
  Eigen::Index num_vertices = 0;         ///< vertex count of the mesh checked
  Eigen::Index num_faces = 0;            ///< triangle count of the mesh checked
  Eigen::Index boundary_edges = 0;       ///< edges in exactly one triangle (holes)
  Eigen::Index non_manifold_edges = 0;   ///< edges in three or more triangles
  Eigen::Index non_manifold_vertices = 0;///< vertices whose triangle fan is not one disk
  Eigen::Index inconsistent_edges = 0;   ///< edges used twice in the same direction (a flipped face)
  Eigen::Index degenerate_faces = 0;     ///< repeated index or (near) zero area
  Eigen::Index unreferenced_vertices = 0;///< vertices in no triangle (isolated)
  int components = 0;                    ///< connected components (by shared edges)
  int vertex_components = 0;             ///< connected components by shared vertices ("pieces")
  int genus = -1;                        ///< set only when every check passed (closed, orientable, connected); else -1
  std::vector<std::string> problems;     ///< one sentence per failed check, with counts and an example

  /** Watertight, one component, manifold, consistently oriented, no degenerate triangle, no isolated vertex. */
  bool isValidTemplate () const { return problems.empty (); }
};

/** \brief Checks a mesh against everything a template must be (see MeshValidationReport). */
MeshValidationReport
validateMesh (const TriangleMesh& mesh);

/** \brief Validates a template; throws InputError naming source (a file name) with every failed
  * check when it is not a valid template. Genus > 0 is accepted with a PCL_WARN that reports
  * the genus (a handle usually means touching body parts). Inward-facing orientation is fixed
  * by flipping all faces (reported with PCL_WARN).
  * \param[in,out] mesh the template
  * \param[in] source what to call the mesh in messages (usually its file name)
  * \return the report
  */
MeshValidationReport
requireTemplateMesh (TriangleMesh& mesh, const std::string& source);

} // namespace autopose

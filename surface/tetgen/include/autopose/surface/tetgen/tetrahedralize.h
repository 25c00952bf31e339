#pragma once

#include <autopose/common/exceptions.h>
#include <autopose/common/triangle_mesh.h>
#include <autopose/surface/tetrahedral_mesh.h>

#include <string>

namespace autopose {
namespace tetgen {

/** \brief Thrown when TetGen refuses or fails on its input (self-intersecting or degenerate
  * surface, internal error); the message says which and what to do. \ingroup surface */
class TetGenError : public pcl::PCLException
{
public:
  explicit TetGenError (const std::string& message) : pcl::PCLException (message) {}
};

/** \brief Quality bounds of the volume mesh (TetGen's -q switch). */
struct TetrahedralizeOptions
{
  /** Largest radius-edge ratio of a tet (TetGen -q first value; >= 1.1 terminates, 2 is TetGen's
    * default; smaller means more interior Steiner points). */
  double max_radius_edge_ratio = 1.5;
  /** Smallest dihedral angle in degrees TetGen aims at (-q second value). With -Y the surface
    * triangles are fixed, so tets touching the surface may stay below this bound. */
  double min_dihedral_angle = 10.0;
  /** Extra TetGen switches appended verbatim (expert use; e.g. "V" for a verbose log). */
  std::string extra_switches;
};

/** \brief The TetGen switches used for options (e.g. "pYzQq1.5/10"). */
std::string
switchesFor (const TetrahedralizeOptions& options);

/** \brief Tetrahedralizes the volume enclosed by a closed, outward-oriented triangle surface with
  * TetGen: no vertex is added on the surface (-Y), interior Steiner points only for quality (-q).
  *
  * Output vertices [0, surface.numVertices ()) are the surface's vertices in its order (checked:
  * TetGen keeps input points first); tets are positively oriented (reoriented if TetGen's are
  * not); out.surface_faces are surface.faces. TetGen runs quietly (-Q); its exit codes (it
  * throws int in library mode) become TetGenError.
  * \param[in] surface closed, manifold, outward-oriented triangle mesh without self-intersections
  * \param[in] options quality bounds
  * \param[out] out the volume mesh; previous content replaced
  * \throws InputError for an empty surface or out-of-range indices
  * \throws TetGenError when TetGen fails, returns no tet, changes the surface, or gives a
  *         zero-volume tet
  */
void
tetrahedralize (const TriangleMesh& surface, const TetrahedralizeOptions& options, TetrahedralMesh& out);

} // namespace tetgen
} // namespace autopose

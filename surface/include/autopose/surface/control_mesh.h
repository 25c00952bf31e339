#pragma once

#include <autopose/common/triangle_mesh.h>

#include <Eigen/Core>

#include <string>

namespace autopose {

/** \brief Parameters of the control mesh (paper §3.1: "about 1000 triangles"). \ingroup surface */
struct ControlMeshOptions
{
  int target_faces = 1000;  ///< stop when the mesh has this many triangles or fewer (>= 8)
  /** A collapse may turn no remaining triangle's normal by more than this (degrees): keeps the
    * surface from folding over itself locally. */
  double max_normal_change = 60.0;
  /** A collapse may create no triangle of quality 4 sqrt(3) area / sum of squared edges below
    * this (1 = equilateral): no needle or sliver triangles, so thin parts stay tubes. */
  double min_triangle_quality = 0.1;
  /** Refuse a collapse whose new triangles would cross another triangle (exact test against the
    * triangles in the neighbourhood, through a spatial grid): no self-intersection. */
  bool prevent_self_intersections = true;
  /** VTK's quadric decimation (vtkQuadricDecimation) first brings a larger template to this many
    * times target_faces; our checked collapse (decimateQuadric) makes the last step. VTK alone
    * leaves holes at 1000 triangles (doc/surface.md); at 8x the target its result is a closed
    * manifold on every benchmark template. A pass whose result is not a closed manifold of the
    * template's genus, or a final mesh that fails a check, is retried with twice the factor,
    * and without the VTK pass at last. 0 = no VTK pass. */
  double presimplify_factor = 8.0;
  /** The VTK pass runs only on templates of more triangles than this: below it the checked
    * collapse alone takes seconds, and templates of that size keep the control mesh it gives. */
  Eigen::Index presimplify_above_faces = 40000;
  /** Templates above this many triangles are first clustered (vtkQuadricClustering, linear time)
    * on a grid of cluster_cell_edges x their mean edge length, checked like the VTK pass and
    * skipped when it fails the check. 0 = never, the default: on the 428K-triangle test template
    * clustering at 1.5 edges left hundreds of non-manifold and boundary edges (doc/surface.md). */
  Eigen::Index cluster_above_faces = 0;
  double cluster_cell_edges = 1.5;  ///< clustering cell / mean edge length (1.5: about a 3-to-1 reduction)
  /** Print one line per step with its time (PCL_INFO). */
  bool verbose = false;
};

/** \brief How well a control mesh represents its template. Distances in mesh units. */
struct ControlMeshReport
{
  Eigen::Index template_vertices = 0 /**< template vertex count */, template_faces = 0; ///< template triangle count
  Eigen::Index control_vertices = 0 /**< control mesh vertex count */, control_faces = 0; ///< control triangle count
  int template_genus = -1 /**< template genus (-1: unknown) */, control_genus = -1; ///< control genus (-1: unknown)
  /** Largest distance of a template vertex to the control surface. */
  double max_template_to_control = 0.0;
  /** Largest distance of a control vertex to the template surface. */
  double max_control_to_template = 0.0;
  /** Mean distance of the template vertices to the control surface. */
  double mean_template_to_control = 0.0;
  /** Fraction of template vertices outside the control volume (winding number < 1/2); MVC
    * handles them, but they mark where the control mesh cuts into the body. */
  double fraction_outside = 0.0;
  Eigen::Index self_intersections = 0;  ///< intersecting pairs of non-adjacent control triangles
  int collapses = 0;                    ///< edge collapses made
  int refused_collapses = 0;            ///< collapses refused by a topology or geometry check
  Eigen::Index clustered_faces = 0;     ///< triangles after the clustering pass (0: not run or not kept)
  Eigen::Index presimplified_faces = 0; ///< triangles after the VTK pass that was kept (0: none)
  int attempts = 0;                     ///< simplification attempts (1 + retries)
  double seconds_cluster = 0.0, seconds_presimplify = 0.0; ///< time of the VTK passes (all attempts)
  double seconds_decimate = 0.0, seconds_check = 0.0;      ///< time of decimateQuadric and the checks
};

/** \brief Quadric edge-collapse simplification (Garland and Heckbert 1997) of a closed manifold
  * mesh that keeps it a closed manifold of the same genus: every collapse passes the link
  * condition (Dey et al. 1999), turns no normal by more than max_normal_change, creates no
  * triangle below min_triangle_quality and, if asked, no self-intersection. Stops at the target
  * or when no admissible collapse is left. Deterministic.
  * \param[in] mesh closed, manifold, consistently oriented triangle mesh
  * \param[in] options target and checks
  * \param[out] report collapse counts (the distance fields are left for measureControlMesh)
  * \return the simplified mesh (unreferenced vertices removed, orientation kept)
  */
TriangleMesh
decimateQuadric (const TriangleMesh& mesh, const ControlMeshOptions& options, ControlMeshReport* report = nullptr);

/** \brief Builds the control mesh of a template: validates the template (closed, manifold,
  * one piece), simplifies it (clustering for huge templates, VTK's quadric decimation to
  * presimplify_factor x the target, decimateQuadric for the last step, each pass checked and
  * retried as ControlMeshOptions says), and checks the result (closed, manifold, same genus, no
  * self-intersection). Fills report's counts, genera and self-intersections (the distances are
  * measureControlMesh's, which costs more than the build).
  * \throws InputError naming the failed check (e.g. "the template has 12 holes") and what would
  *         be right; the same for a control mesh that fails a check
  */
TriangleMesh
buildControlMesh (const TriangleMesh& template_mesh, const ControlMeshOptions& options,
                  ControlMeshReport* report = nullptr);

/** \brief Template <-> control distances (vertex to surface, both ways), the fraction of template
  * vertices outside the control volume and the control mesh's self-intersections (OpenMP). */
void
measureControlMesh (const TriangleMesh& template_mesh, const TriangleMesh& control, ControlMeshReport& report);

/** \brief Number of intersecting pairs of triangles that share no vertex, plus pairs sharing one
  * vertex whose opposite edges cross the other triangle (counting stops at max_count). */
Eigen::Index
countSelfIntersections (const TriangleMesh& mesh, Eigen::Index max_count = 1000000);

/** \brief Generalized winding number of a point with respect to a closed mesh (1 inside, 0
  * outside; van Oosterom and Strackee solid angles). */
double
windingNumber (const TriangleMesh& mesh, const Eigen::Vector3d& point);

/** \brief Distance of a point to a triangle. */
double
pointTriangleDistance (const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                       const Eigen::Vector3d& c);

} // namespace autopose

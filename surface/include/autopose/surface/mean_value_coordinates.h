#pragma once

#include <autopose/common/triangle_mesh.h>
#include <autopose/surface/template_bundle.h>

#include <Eigen/Core>

namespace autopose {

/** \brief Tolerances of the mean value coordinates, relative so that they do not depend on units.
  * \ingroup surface */
struct MeanValueOptions
{
  /** A point closer than this times the control surface's bounding-box diagonal to a control
    * vertex takes that vertex's coordinates (weight 1). */
  double vertex_tolerance = 1e-10;
  /** A point closer than this times the diagonal to a control face (or edge) takes the 2D
    * barycentric coordinates of its closest point on that face. Near an edge the closed-form
    * coordinates lose accuracy like 1e-20 / distance^2 (doc/surface.md gives the figures), so
    * snapping within 1e-6 bounds the error of linear precision by 1e-6 of the diagonal everywhere
    * instead of letting it grow without bound. */
  double surface_tolerance = 1e-6;
  /** A point whose spherical triangle has half-perimeter within this of pi lies on that face
    * (Ju et al. 2005, Fig. 4): 2D barycentric coordinates. pi - h grows like the square of the
    * distance to the face, so 1e-14 means about 1e-7 face sizes (inside surface_tolerance). */
  double face_tolerance = 1e-14;
  /** A triangle seen with |s_i| below this (the point is in the triangle's plane, outside it)
    * contributes nothing (Ju et al. 2005, Fig. 4); its true contribution is as small as s_i,
    * and the formula's round-off grows as 1e-16 / s_i, so 1e-8 balances the two. */
  double coplanar_tolerance = 1e-8;
};

/** \brief What the mean value coordinates of any point need from the control surface: edges,
  * face planes and the scale; built once per control surface. \ingroup surface */
struct MeanValueControl
{
  Eigen::MatrixX3d vertices;     ///< n x 3
  Eigen::MatrixX3i faces;        ///< F x 3, outward
  Eigen::MatrixX3i face_edges;   ///< F x 3: edge index opposite each corner
  Eigen::MatrixX2i edges;        ///< E x 2 vertex indices
  Eigen::MatrixX4d planes;       ///< F x 4: unit outward normal, offset (n . x = offset)
  double diagonal = 0.0;         ///< bounding-box diagonal (the scale of the tolerances)

  /** \brief Precomputes everything for a closed triangle mesh.
    * \throws InputError for an empty mesh, bad indices or a degenerate (zero-area) triangle */
  explicit MeanValueControl (const TriangleMesh& control);
};

/** \brief Per-thread work space of meanValueCoordinates, so the hot loop allocates nothing. */
struct MeanValueScratch
{
  /** Per vertex: u_j (unit direction to vertex j), d_j (its distance); row-major, so one
    * vertex is one cache line. */
  Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor> vertex;
  /** Per edge: theta, sin theta, cos theta, sin theta/2, cos theta/2, 1 / sin theta (seen from
    * the point). */
  Eigen::Matrix<double, Eigen::Dynamic, 8, Eigen::RowMajor> edge;
};

/** \brief Mean value coordinates of one point with respect to a closed triangle mesh (Ju,
  * Schaefer, Warren 2005, "Mean value coordinates for closed triangular meshes", the stable
  * formulation of their Fig. 4): exact linear precision inside, on and outside the surface.
  * \param[in] control the precomputed control surface
  * \param[in] point the point
  * \param[in] options tolerances
  * \param[out] weights n coordinates, summing to 1 (resized if needed)
  * \param[in,out] scratch work space (resized if needed)
  */
void
meanValueCoordinates (const MeanValueControl& control, const Eigen::Vector3d& point,
                      const MeanValueOptions& options, Eigen::VectorXd& weights, MeanValueScratch& scratch);

/** \brief Mean value coordinates of many points (OpenMP over points): out.weights is
  * points.rows () x control.numVertices (), so that points = out.weights * control.vertices.
  * \param[in] control closed, outward-oriented control surface
  * \param[in] points the points (e.g. template vertices)
  * \param[out] out the weights
  * \param[in] options tolerances
  * \throws InputError when the control surface is empty or has out-of-range indices
  */
void
computeMeanValueWeights (const TriangleMesh& control, const Eigen::MatrixX3d& points,
                         MeanValueWeights& out, const MeanValueOptions& options = MeanValueOptions ());

} // namespace autopose

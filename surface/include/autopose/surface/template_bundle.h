#pragma once

#include <autopose/common/triangle_mesh.h>
#include <autopose/surface/mesh_sampling.h>
#include <autopose/surface/tetrahedral_mesh.h>

#include <Eigen/Core>

#include <string>

namespace autopose {

/** \brief Mean value coordinates (Ju, Schaefer, Warren 2005) of template vertices with respect
  * to the control surface: posed template = weights * posed control vertices. \ingroup surface */
struct MeanValueWeights
{
  Eigen::MatrixXf weights;  ///< template V x control-surface V, rows sum to 1

  /** \brief out = weights * control (OpenMP). control holds at least the surface vertices of the
    * control volume (extra interior rows are ignored). */
  void
  apply (const Eigen::MatrixX3d& control, Eigen::MatrixX3d& out) const;
};

/** \brief Everything that depends only on the template (paper §3.1), built once and cached.
  * \ingroup surface */
struct TemplateBundle
{
  TriangleMesh template_mesh;   ///< the template as given (validated)
  TriangleMesh control_mesh;    ///< decimated control surface; vertices == volume.vertices.topRows(n)
  TetrahedralMesh volume;       ///< TetGen volume of the control surface
  MeanValueWeights weights;     ///< template vertices from control surface vertices
  /** The template's GPS resampling (paper: 25K), when computed; empty otherwise. */
  MeshSamples samples;
  Eigen::MatrixXd sample_embedding;    ///< samples x k GPS embedding (empty when not computed)
  Eigen::VectorXd sample_eigenvalues;  ///< k eigenvalues of the samples' Laplacian
};

} // namespace autopose

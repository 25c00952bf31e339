#pragma once

#include <autopose/common/triangle_mesh.h>

#include <Eigen/Core>

namespace autopose {
namespace registration {

/** \brief Parameters of fitSurfaceDetail. Lengths are fractions of the mesh's bounding-box
  * diagonal L (scale-free). \ingroup registration */
struct SurfaceDetailParameters
{
  int rounds = 3;                ///< offset rounds (normals and neighbours re-computed each); 0 = off
  /** Scan points averaged per vertex. 1 (the nearest): an average over several flattens template
    * detail finer than the scan's spacing (nose, ears, fingers; measured in doc/posing.md); the
    * smoothing below averages the noise instead. */
  int neighbours = 1;
  double radius = 0.02;          ///< scan points farther than this (x L) from a vertex are ignored
  double max_offset = 0.01;      ///< per round, no vertex moves more than this (x L)
  int smoothing_iterations = 10; ///< Jacobi sweeps of the offset field over the 1-ring
  /** Offsets within this (x L) are left alone (0: none; a dead zone of 0.003 kept the vertex
    * error of averaged neighbours but lost half the fit, doc/posing.md). */
  double dead_zone = 0.0;
  /** A scan point counts only when it lies within this angle of the vertex's normal line
    * (cosine): the nearest point of a vertex that no camera saw is on the silhouette rim, off to
    * the side, and says nothing about that vertex. 0 = any direction. */
  double min_normal_cosine = 0.5;
};

/** \brief Moves the vertices of a posed template along their normals onto the scan: the detail
  * that a coarse control cage cannot carry (another person's clothing, build).
  *
  * Each round, every vertex's offset is the mean normal component of its nearest scan points
  * within the radius (none nearby, e.g. occlusion: no data, offset 0), the offsets are smoothed
  * over the mesh (1-ring averages, data-weighted) and clamped, and the vertices move by them.
  * Normal only: the pose (tangential placement) stays the cage's. doc/posing.md.
  * \param[in,out] mesh the posed template
  * \param[in] scan N x 3 scan points
  * \param[in] parameters see SurfaceDetailParameters
  * \return mean |offset| applied over all rounds (input units)
  * \ingroup registration */
double
fitSurfaceDetail (TriangleMesh& mesh, const Eigen::MatrixX3d& scan, const SurfaceDetailParameters& parameters);

} // namespace registration
} // namespace autopose

#pragma once

#include <autopose/common/triangle_mesh.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace autopose {
namespace registration {

/** \brief The surface samples of one labelled extremity (e.g. a hand) whose turn about the limb's
  * axis the roll search tests, and the ring of samples just beyond it (e.g. the wrist end of the
  * forearm) that gives the axis and the pivot. Indices are rows of the solver's surface samples.
  * \ingroup registration
  */
struct RollRegion
{
  std::vector<int> samples;  ///< the extremity: geodesically within the radius of its tip
  std::vector<int> ring;     ///< beyond it: between the radius and radius + ring width
  int correspondence = -1;   ///< the solver's correspondence whose scan point is the tip (-1: none, no search)
};

/** \brief What the roll search found for one region (lengths in the solver's normalised frame). */
struct RollSearchResult
{
  std::vector<double> scores;   ///< symmetric truncated Chamfer score per tested angle (angle k = 360 k / n degrees)
  double angle = 0.0;           ///< best angle, degrees in (-180, 180]
  double score_current = 0.0;   ///< score of the current placement (angle 0)
  double score_best = 0.0;      ///< score at the best angle
  int samples = 0;              ///< region samples used
  int points = 0;               ///< scan points of the region used
  bool turned = false;          ///< the best turn beat the current placement by the margin (springs added)
};

/** \brief Regions for the roll search: for each tip (a point on or near the template, rest pose),
  * the samples whose template vertex lies within a geodesic distance (Dijkstra along the mesh
  * edges, from the vertex nearest the tip) of radius, and the ring of those within
  * (radius, radius + ring_width]. Geodesic, not Euclidean: the template's A-pose hands lie a few
  * cm from its thighs. \param[in] mesh the template at rest \param[in] sample_vertex the template
  * vertex of every surface sample \param[in] tips one row per region \param[in] radius
  * \param[in] ring_width lengths in the mesh's units \param[out] regions one per tip
  */
void
geodesicRollRegions (const TriangleMesh& mesh, const std::vector<int>& sample_vertex, const Eigen::MatrixX3d& tips,
                     double radius, double ring_width, std::vector<RollRegion>& regions);

/** \brief Roll search of one region: the template's rest shape of the region is placed rigidly
  * (least squares) on its posed samples, turned about the axis from the ring's centroid to the
  * region's centroid (pivot: the ring's centroid) by 360 k / n degrees, settled by three rigid
  * ICP steps, and scored by the symmetric Chamfer fit (mean nearest distance, each truncated at
  * truncation, samples -> points plus points -> samples) against the region's scan points.
  * \param[in] sample_pos all surface samples, current positions \param[in] rest_pos the same
  * samples on the rest shape (same frame and scale) \param[in] region the region
  * \param[in] points the scan points of the region \param[in] angles n (>= 2) \param[in] truncation
  * \param[out] turned the region's samples at the best angle (one row per region sample)
  * \return the scores; turned is left empty when the region, its ring or its points are too small
  * (then scores is empty and angle 0)
  */
RollSearchResult
searchRoll (const Eigen::MatrixX3d& sample_pos, const Eigen::MatrixX3d& rest_pos, const RollRegion& region,
            const Eigen::MatrixX3d& points, int angles, double truncation, Eigen::MatrixX3d& turned);

} // namespace registration
} // namespace autopose

#pragma once

#include <autopose/registration/extrema_types.h>

#include <Eigen/Core>

#include <vector>

namespace autopose {
namespace registration {

/** \brief Neighbour graph of a body cloud on which geodesic distances are measured.
  *
  * The cloud is averaged on a voxel grid sized for about BodyGraphParameters::target_nodes nodes
  * (which also averages noise down and makes the stage independent of the input density), linked
  * to the nodes of the 26 adjacent voxels; overlong edges (outliers) are cut, small pieces dropped, and the
  * remaining pieces bridged at their closest points (occlusion gaps). \ingroup registration */
struct BodyGraph
{
  Eigen::MatrixX3d nodes;             ///< node positions (voxel centroids)
  std::vector<int> representative;    ///< per node: the input point nearest its centroid
  std::vector<int> node_of_point;     ///< per input point: its node, -1 when dropped
  std::vector<int> offsets;           ///< CSR: edges of node i are [offsets[i], offsets[i+1])
  std::vector<int> targets;           ///< CSR neighbour indices
  std::vector<double> lengths;        ///< CSR edge lengths
  double voxel_size = 0.0;            ///< edge of the averaging voxel (input units)
  double diagonal = 0.0;              ///< bounding-box diagonal of the kept nodes in their principal frame
  int pieces = 0;                     ///< pieces before bridging (after dropping clutter)
  int dropped_points = 0;             ///< input points in dropped pieces

  /** Number of nodes. */
  int
  size () const
  {
    return static_cast<int> (nodes.rows ());
  }
};

/** \brief Builds the body graph of points (rows with a NaN are ignored).
  * \param[in] points N x 3
  * \param[in] parameters see BodyGraphParameters
  * \param[out] graph the graph (empty when fewer than k+1 usable points)
  */
void
buildBodyGraph (const Eigen::MatrixX3d& points, const BodyGraphParameters& parameters, BodyGraph& graph);

/** \brief Cuts the graph's contact edges: edges that span the air between two surface sheets (a
  * forearm against the torso, a hand against a thigh, closer than the voxel adjacency reaches),
  * which shorten geodesic distances through the contact. An edge (of at least 1.2 voxels) is cut
  * when the midpoint of its nodes' representative points lies farther than gap x the voxel size from
  * every input point; on one sheet, even around a curved limb, it lies on or near the surface. Cuts
  * that would split a piece off are restored (a contact is a second connection).
  * \param[in] points the points the graph was built from
  * \param[in] gap see above (BodyGraphParameters::contact_gap)
  * \return the number of edges cut */
int
cutContactEdges (const Eigen::MatrixX3d& points, BodyGraph& graph, double gap);

/** \brief Single-source shortest paths (Dijkstra) on the graph; unreachable = +inf.
  * \param[out] distance resized to graph.size () */
void
geodesicDistances (const BodyGraph& graph, int source, std::vector<double>& distance);

/** \brief Mean of the rows of values (per input point) over the points of each node, ignoring
  * rows with a NaN; NaN rows where no valid value exists. */
Eigen::MatrixXd
averageOverNodes (const BodyGraph& graph, const Eigen::MatrixXd& values);

/** \brief Peaks of f on the graph with their persistence (0-dimensional persistent homology of
  * the superlevel sets: a peak dies where its region merges into that of a higher peak). The
  * global maximum gets persistence f_max - f_min. Sorted by decreasing persistence.
  * \param[in] f one value per node (non-finite values are ignored)
  * \param[in] min_persistence peaks below this are not returned */
std::vector<std::pair<int, double>>
persistentPeaks (const BodyGraph& graph, const std::vector<double>& f, double min_persistence);

} // namespace registration
} // namespace autopose

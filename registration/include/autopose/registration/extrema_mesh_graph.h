#pragma once

#include <autopose/common/triangle_mesh.h>
#include <autopose/registration/extrema_body_graph.h>
#include <autopose/registration/extrema_detection.h>
#include <autopose/surface/mesh_sampling.h>

namespace autopose {
namespace registration {

/** \brief The body graph of a template's samples, connected by the template mesh's own edges.
  *
  * A scan has no connectivity, so its graph links nearby voxels (buildBodyGraph) and a hand 15 mm
  * from a thigh shares edges, even voxels, with it. A template is a mesh: here the faces are grouped
  * by the voxel of their centroid (the voxel size buildBodyGraph chooses for the same samples) and,
  * within a voxel, into pieces joined by shared mesh edges; a piece is a node (its samples' mean) and
  * two nodes are linked when a mesh edge joins their faces. Geodesics then run over the surface only,
  * and parts that nearly touch but are not joined by the mesh stay apart, however close. Pieces
  * without a sample are merged into a neighbouring piece (along a mesh edge). Only the largest
  * connected part is kept (a template is one piece). \ingroup registration
  * \param[in] mesh the template (vertices and faces)
  * \param[in] samples samples of that mesh (MeshSamples::locations give each one's face)
  * \param[in] parameters target_nodes and k_neighbours as for buildBodyGraph; the edge and bridge
  *            limits do not apply (every edge is a mesh edge)
  * \param[out] graph the graph over the sample points (empty when the samples give none) */
void
buildMeshBodyGraph (const TriangleMesh& mesh, const MeshSamples& samples, const BodyGraphParameters& parameters,
                    BodyGraph& graph);

/** \brief Analyses template samples as a scan's points are (the point graph, so that the template's
  * and the scan's distance fields, from which the correspondences' descriptors come, are alike),
  * and over mesh_graph instead when the point graph shows fewer than five geodesic candidates of
  * labelling strength (parts that nearly touch merged there; the mesh graph keeps them apart).
  * \param[in] mesh_graph buildMeshBodyGraph of the same samples, or nullptr (point graph only)
  * \return true when the mesh graph was used */
bool
analyseTemplateBody (const Eigen::MatrixX3d& points, const Eigen::MatrixXd* embedding,
                     const ExtremaParameters& parameters, const BodyGraph* mesh_graph, BodyAnalysis& body);

} // namespace registration
} // namespace autopose

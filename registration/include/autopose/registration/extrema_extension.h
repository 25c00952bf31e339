#pragma once

#include <autopose/registration/extrema_body_graph.h>
#include <autopose/registration/extrema_detection.h>

#include <vector>

namespace autopose {
namespace registration {

/** \brief Farthest-point sampling of graph nodes in model space, seeded with seeds (kept first).
  * On the template's rest pose this spreads the samples evenly over the body (paper §2.3 samples
  * the embedding instead, which crowds the limb tips; see doc/correspondence.md).
  * \return count nodes (fewer when the graph is smaller), seeds first */
std::vector<int>
farthestPointNodes (const BodyGraph& graph, const std::vector<int>& seeds, int count);

/** \brief Extends the five extremity pairs (paper §2.3): each template node gets the scan node of
  * nearest 5-distance descriptor (geodesic distances to the five labelled extremities, template
  * distances multiplied by the scan/template scale), by Manhattan distance, searched over every
  * scan node rather than over a second farthest-point set (that removes the sampling floor).
  * \param[out] scan_nodes matched scan node per template node
  * \param[out] residual Manhattan descriptor distance / (scale x template head-foot distance) */
void
matchByDescriptor (const LabelledBody& template_body, const LabelledBody& scan_body, double scale,
                   const std::vector<int>& template_nodes, std::vector<int>& scan_nodes, std::vector<double>& residual);

/** \brief For each scan node, the template node (among candidates) of nearest descriptor; used
  * for reciprocal correspondences. */
void
matchScanToTemplate (const LabelledBody& template_body, const LabelledBody& scan_body, double scale,
                     const std::vector<int>& template_candidates, const std::vector<int>& scan_nodes,
                     std::vector<int>& template_nodes);

} // namespace registration
} // namespace autopose

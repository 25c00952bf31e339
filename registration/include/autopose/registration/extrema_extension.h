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

/** \brief Finds the front landmark of a labelled body: the node of the chest (geodesic distance
  * from the head 0.22-0.32 x head-foot, within 0.06 x head-foot of the mid-plane left/right) that
  * lies farthest along forward (from the toes). Distances to it differ between the front and the
  * back of the torso by about the torso's depth, where the five distances to the extremities are
  * nearly equal (the 90th-percentile error of the extension came from such front/back swaps).
  * Sets body.front and body.front_distance (left unset when no such node exists). */
void
addFrontLandmark (const BodyGraph& graph, LabelledBody& body);

/** \brief Extends the five extremity pairs (paper §2.3): each template node gets the scan node of
  * nearest 5-distance descriptor (geodesic distances to the five labelled extremities, template
  * distances multiplied by the scan/template scale), by Manhattan distance, searched over every
  * scan node rather than over a second farthest-point set (that removes the sampling floor).
  * When both bodies have a front landmark, its distance is a sixth descriptor component.
  * \param[out] scan_nodes matched scan node per template node
  * \param[out] residual Manhattan descriptor distance / (scale x template head-foot distance)
  * \param[in] threads OpenMP threads over the template nodes (ExtremaParameters::threads) */
void
matchByDescriptor (const LabelledBody& template_body, const LabelledBody& scan_body, double scale,
                   const std::vector<int>& template_nodes, std::vector<int>& scan_nodes, std::vector<double>& residual,
                   int threads = 1);

/** \brief For each scan node, the template node (among candidates) of nearest descriptor; used
  * for reciprocal correspondences. */
void
matchScanToTemplate (const LabelledBody& template_body, const LabelledBody& scan_body, double scale,
                     const std::vector<int>& template_candidates, const std::vector<int>& scan_nodes,
                     std::vector<int>& template_nodes);

} // namespace registration
} // namespace autopose

#pragma once
// Private header of autopose_registration (correspondences): what the scan's labelling
// (extrema_scan_labelling.cpp) shares with the body analysis (extrema_detection.cpp).

#include <autopose/registration/extrema_detection.h>

#include <array>
#include <vector>

namespace autopose {
namespace registration {
namespace detail {

constexpr int kH = static_cast<int> (Extremity::kHead);
constexpr int kLH = static_cast<int> (Extremity::kLeftHand);
constexpr int kRH = static_cast<int> (Extremity::kRightHand);
constexpr int kLF = static_cast<int> (Extremity::kLeftFoot);
constexpr int kRF = static_cast<int> (Extremity::kRightFoot);

/** Centroid of the nodes whose distance from a tip lies within band of a: the cross-section of
  * a limb at that geodesic distance (NaN when there is none). */
Eigen::Vector3d
ringCentroid (const BodyGraph& graph, const std::vector<double>& distance, double a, double band);

/** Geodesic distance between nodes a and b from their two distance fields (the mean of both ways). */
double
geodesicBetween (const std::vector<double>& from_a, const std::vector<double>& from_b, int a, int b);

/** Head-foot geodesic distance of a complete labelled body (mean of the two feet). */
double
headFootLength (const LabelledBody& body);

/** The nodes, distance fields and geodesic matrix of a labelling given as candidate index per
  * extremity (-1 = missing: no node, no field). */
void
fillLabelled (const BodyAnalysis& body, const std::array<int, kNumExtremities>& candidate_of_label, LabelledBody& out);

/** Side evidence and tip areas. With an extremity missing (node -1) the partial evidence is used;
  * template_body and scale then supply the lengths the missing head would give. */
void
computeSides (const BodyGraph& graph, LabelledBody& out, const LabelledBody* template_body = nullptr, double scale = 1.0);

/** The squeezed embedding at the labelled nodes (when the analysis has one). */
void
fillEmbedding (const BodyAnalysis& body, LabelledBody& out);

/** Moves the head from its geodesic peak to its crown (see extrema_detection.cpp) and recomputes
  * its distance field and geodesic row; template_body nullptr for the template itself. */
void
refineHead (const BodyGraph& graph, LabelledBody& out, const LabelledBody* template_body);

} // namespace detail
} // namespace registration
} // namespace autopose

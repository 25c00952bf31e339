#pragma once

#include <autopose/registration/extrema_body_graph.h>
#include <autopose/registration/extrema_types.h>

#include <array>
#include <limits>
#include <string>
#include <vector>

namespace autopose {
namespace registration {

/** \brief Is a labelled hand or foot the tip of a limb? A limb is a part longer than it is wide:
  * the graph nodes at geodesic distance r from its tip (a level set: the limb's cross-section) lie
  * within a width well below r. Near a point of a round body (a ball, a Gaussian blob, a sphere)
  * the level set at r is a cap's rim, about 2 r wide. \ingroup registration */
struct LimbShapeParameters
{
  /** The level set's geodesic distance from the tip, as a fraction of the head-foot geodesic
    * length L (0.15: 25 cm on a 1.7 m body, on the forearm or at the ankle, before the elbow or the
    * knee joins the limb to the body). */
  double radius_fraction = 0.15;
  /** Half-thickness of the level set, as a fraction of r (0.15: a band of ~4 cm, several voxels
    * of the 4000-node graph, so that a single-view scan's half ring has nodes). */
  double band_fraction = 0.15;
  /** A tip is a limb's when its level set's width (twice the RMS distance of its nodes from their
    * centroid: a ring's diameter) is below this x r (1: the part within r is longer than wide; a
    * cap's rim is 2 r wide on a sphere, 1.7 r on a solid ball). */
  double max_width_ratio = 1.0;
  /** At least this many of the labelled hands and feet must be limbs' tips (2: a hand may be
    * joined to the other or lie against a thigh, and two limbs are still no blob's). */
  int min_limbs = 2;
};

/** \brief The level-set width / r of each extremity's tip (NaN for the head and a missing one;
  * infinite when fewer than 3 nodes lie at r: no surface there). */
struct LimbShape
{
  std::array<double, kNumExtremities> width_ratio;
  int limbs = 0;           ///< hands and feet whose ratio is below LimbShapeParameters::max_width_ratio
  int measured = 0;        ///< hands and feet with a ratio
  std::string message;     ///< why the body is refused (empty when it has limbs)
};

/** \brief Measures the limb shape of the labelled hands and feet on a body's graph.
  * \param[in] graph the body's neighbour graph
  * \param[in] node graph node per Extremity (-1 = missing)
  * \param[in] distance the geodesic distance field of each extremity (empty for a missing one)
  * \param[in] head_foot_length the head-foot geodesic length (headToFeetLength)
  * \param[in] parameters see LimbShapeParameters */
LimbShape
measureLimbShape (const BodyGraph& graph, const std::array<int, kNumExtremities>& node,
                  const std::array<std::vector<double>, kNumExtremities>& distance, double head_foot_length,
                  const LimbShapeParameters& parameters = LimbShapeParameters ());

/** \brief Does the graph sample a surface? Around a point of a surface the nodes within distance
  * rho grow as rho^2 (as rho on a limb's tube), in a filled volume (a Gaussian blob, a solid) as
  * rho^3. \ingroup registration */
struct SurfaceTestParameters
{
  /** The two radii in voxels of the graph (3 and 6: beyond the ~1 voxel that noise of 20 mm
    * thickens a 4000-node body's surface by, below a limb's length). */
  double inner_voxels = 3.0;
  double outer_voxels = 6.0;
  int sample_stride = 17;      ///< every this many nodes the count is taken around (~240 of 4000)
  /** The median exponent above this is a volume's (2.5: halfway between a surface's 2 and a
    * volume's 3). */
  double max_exponent = 2.5;
};

/** \brief The median over sampled nodes of log (N(outer) / N(inner)) / log (outer / inner), N the
  * nodes within that Euclidean distance (NaN for an empty graph). */
double
surfaceGrowthExponent (const BodyGraph& graph, const SurfaceTestParameters& parameters = SurfaceTestParameters ());

} // namespace registration
} // namespace autopose

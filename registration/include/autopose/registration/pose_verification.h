#pragma once

#include <autopose/common/triangle_mesh.h>
#include <autopose/registration/pose_hypothesis.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace autopose {
namespace registration {

/** \brief Parameters of verifyPose. Lengths are fractions of the posed body's height H, so the
  * defaults hold for any unit and body size. \ingroup registration */
struct PoseVerificationParameters
{
  /** A template vertex is supported when a scan point lies within this x H of it (0.012: 20 mm on
    * a 1.7 m body, above three sigmas of 5 mm noise plus the ~10 mm spacing of a 20K-point scan). */
  double support_fraction = 0.012;
  /** Scan points whose normal is estimated from their k nearest (12: a plane fit that 5 mm noise
    * on a 10 mm spacing does not tilt by more than ~20 degrees); 0: no normals, normal_agreement 0. */
  int normal_neighbours = 12;
};

/** \brief The evidence about one posed hypothesis that scan -> mesh alone does not give, and the
  * per-vertex support (doc/verification.md). Distances are in the scan's units. */
struct PoseVerification
{
  double scan_to_mesh = 0.0;       ///< mean scan point -> posed surface distance
  Eigen::VectorXd scan_distance;   ///< per scan point: its distance to the posed surface (scan_to_mesh is their mean)
  double scan_covered = 0.0;       ///< fraction of scan points within the support distance of the posed surface
  double supported_fraction = 0.0; ///< share of the posed surface's area supported (a scan point within the support distance)
  /** Mean |n_scan . n_posed| over the scan points within the support distance (1: the posed
    * surface is parallel to the scan everywhere; a limb laid across the data, or a face on the back
    * of a head, tilts it). Unsigned: a depth scan's normals have no known outside. */
  double normal_agreement = 0.0;
  /** Share of the posed surface's area that hovers near the data without lying on it: nearest scan
    * point between 1 and 4 support distances (a wrong part beside its data; a part hidden from
    * every camera lies farther, a right one nearer). */
  double near_miss_fraction = 0.0;
  /** Share of the scan points that lie off the posed surface (beyond the support distance, or 3 x the
    * scan's estimated noise sigma when that is larger) together with at least half of their 12
    * nearest scan points: a region of the scan that no posed part
    * explains (a limb posed on other data, or not at all). Noise scatters its off-surface points
    * alone and adds almost nothing here, unlike to 1 - scan_covered. */
  double unexplained_region_fraction = 0.0;
  /** (1 - scan_covered) + near_miss_fraction: how much of the scan and of the posed surface
    * disagree, from both sides. */
  double unexplained = 0.0;
  double elastic_energy = 0.0;     ///< the pose's elastic energy (as given to verifyPose; normalised frame)
  double support_distance = 0.0;   ///< the support distance used (scan units)
  /** elastic_energy x scan_to_mesh x (unexplained + 0.01); smaller is better; comparable between
    * hypotheses posed to the same scan (doc/verification.md). */
  double score = 0.0;
  Eigen::VectorXd vertex_scan_distance;     ///< per template vertex: distance to the nearest scan point
  std::vector<std::uint8_t> vertex_supported; ///< per template vertex: 1 when a scan point is within the support distance
};

/** \brief Verifies a posed template against the scan it was posed to.
  * \param[in] posed the posed template (the control cage's MVC image, before any normal offset
  *            onto the scan: that offset hides a wrong part's misfit)
  * \param[in] scan N x 3 scan points (N >= normal_neighbours)
  * \param[in] elastic_energy the pose's elastic energy (CorrespondenceHypothesisFit::elastic_energy)
  * \param[in] parameters see PoseVerificationParameters
  * \throws InputError when the mesh or the scan is empty or not finite
  * \ingroup registration */
PoseVerification
verifyPose (const TriangleMesh& posed, const Eigen::MatrixX3d& scan, double elastic_energy,
            const PoseVerificationParameters& parameters = PoseVerificationParameters ());

/** \brief Per-vertex support of a final posed template (e.g. after the normal offset): distance of
  * every vertex to its nearest scan point, and 1 where it is within support_distance.
  * \param[in] vertices V x 3 posed template vertices
  * \param[in] scan N x 3 scan points
  * \param[in] support_distance scan units (PoseVerification::support_distance)
  * \param[out] distance V distances
  * \param[out] supported V flags */
void
vertexSupport (const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3d& scan, double support_distance,
               Eigen::VectorXd& distance, std::vector<std::uint8_t>& supported);

/** \brief A HypothesisScorer (PoseOptions::scorer's default): verifyPose's score of the outcome's
  * MVC image against the scan, with the flow's elastic energy; fills outcome.scan_to_mesh. */
double
verificationScore (const PoseHypothesis& hypothesis, HypothesisOutcome& outcome, const Eigen::MatrixX3d& scan);

/** \brief The supported share of the surface near each extremity: template vertices within
  * radius_fraction x the template's height of the extremity's tip at rest, weighted alike.
  * \param[in] rest_template the template at rest (template vertex order)
  * \param[in] supported per template vertex, as vertexSupport gives for the posed template
  * \param[in] tips the template's extremity tips at rest, LabelledExtremities order
  * \param[in] radius_fraction 0.12: a hand and forearm, a foot and lower leg, the head
  * \return per extremity the supported share in [0, 1] (NaN when no vertex is that near) */
std::array<double, 5>
extremitySupport (const TriangleMesh& rest_template, const std::vector<std::uint8_t>& supported,
                  const std::array<Eigen::Vector3d, 5>& tips, double radius_fraction = 0.12);

/** \brief The largest unexplained region (PoseVerification::unexplained_region_fraction of the kept
  * reading's MVC image) of a trusted pose: a hand's share of a body's surface (the default template's
  * surface within 0.06 x its height of a hand tip is 1.0 % of it). A larger region of the scan that
  * no posed part explains means a part as large as a hand is posed off its data. */
constexpr double kMaxUnexplainedRegion = 0.01;

/** \brief The confidence (hypothesisConfidence) below which a pose is not trusted: its best
  * competitor explains the scan within 20 % as well. On the development cases of
  * doc/benchmark_verification.md every right reading won by more (doc/verification.md). */
constexpr double kMinPoseConfidence = 0.2;

/** \brief Confidence in the kept hypothesis from its score and the best competitor's: 1 - kept /
  * competitor, in [0, 1] (0: the two explain the scan equally well, the choice is a coin toss).
  * competitor_score <= 0 or not finite (nothing competed) gives 1. */
double
hypothesisConfidence (double kept_score, double competitor_score);

} // namespace registration
} // namespace autopose

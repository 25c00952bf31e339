#pragma once

#include <autopose/common/triangle_mesh.h>

#include <Eigen/Core>

#include <vector>

namespace autopose {
namespace registration {

/** \brief The template region of an extremity that a partial labelling lacks (e.g. a hand tucked
  * against the body): the limb from its tip up to its root (the shoulder for a hand), split at
  * the joint (the elbow) into a distal and a proximal part, plus the rings of samples just beyond
  * the root and around the joint that give the two pivots. Indices are rows of the solver's
  * surface samples. doc/posing.md "Missing limb search". \ingroup registration
  */
struct LimbRegion
{
  std::vector<int> distal;    ///< geodesically within the joint radius of the missing tip (hand, forearm)
  std::vector<int> proximal;  ///< between the joint and the root radius (upper arm)
  std::vector<int> root;      ///< ring beyond the root radius, to 1.3 times it (the shoulder): the root pivot
  std::vector<int> joint;     ///< ring within 0.1 root radius of the joint radius (the elbow): the joint pivot
  std::vector<int> pairs;     ///< correspondences whose template point lies in the limb (distal or proximal)
  Eigen::RowVector3d tip = Eigen::RowVector3d::Zero (); ///< the missing tip on the template (its units)
};

/** \brief What the missing-limb search found (lengths in the solver's normalised frame). */
struct LimbSearchResult
{
  int unexplained_points = 0;  ///< scan points within the limb's reach that the rest of the body does not explain
  int starts = 0;              ///< placements tried
  double score_current = 0.0;  ///< symmetric truncated Chamfer score of the current placement
  double score_best = 0.0;     ///< of the best placement
  bool placed = false;         ///< the best one beat the current by the margin (the limb was moved)
};

/** \brief The region of the one template extremity not among the labelled tips: its tip is the
  * template vertex geodesically farthest from every labelled tip (the extremities are the peaks
  * of geodesic distance, and the four others are taken), its root radius root_fraction times its
  * geodesic distance to the nearest labelled tip (a hand: 0.6 x hand-head, up to the shoulder), its
  * joint radius joint_fraction times the root radius (0.75: the elbow; a hand is ~40 % of the
  * tip-shoulder path, the forearm ~35 %).
  * \param[in] mesh the template at rest \param[in] sample_vertex the template vertex of every
  * surface sample \param[in] labelled_tips the labelled extremities' template points (one per row)
  * \param[in] pair_points template points of the correspondences (one per row; region.pairs indexes them)
  * \param[in] root_fraction \param[in] joint_fraction see above (joint_fraction in (0, 1))
  * \param[out] region empty when the mesh has no faces, no tips or a fraction is out of range
  */
void
geodesicLimbRegion (const TriangleMesh& mesh, const std::vector<int>& sample_vertex, const Eigen::MatrixX3d& labelled_tips,
                    const Eigen::MatrixX3d& pair_points, double root_fraction, double joint_fraction, LimbRegion& region);

/** \brief The regions of the missing_count template extremities not among the labelled tips
  * (three labelled: two missing, e.g. both hands tucked against the body). The missing tips are
  * found in turn, each the vertex geodesically farthest from the labelled tips and the missing
  * ones before it; each root radius is root_fraction times the tip's geodesic distance to the
  * nearest other tip (labelled or missing), and a sample or pair within two limbs' radii belongs
  * to the nearer tip. With missing_count 1 this is geodesicLimbRegion.
  * \param[out] regions one per missing tip, in the order found; empty on the conditions of
  * geodesicLimbRegion or when missing_count < 1 */
void
geodesicLimbRegions (const TriangleMesh& mesh, const std::vector<int>& sample_vertex, const Eigen::MatrixX3d& labelled_tips,
                     const Eigen::MatrixX3d& pair_points, int missing_count, double root_fraction, double joint_fraction,
                     std::vector<LimbRegion>& regions);

/** \brief The labelled tip mirroring the missing one (a missing right hand: the left hand): the row
  * of labelled_tips whose geodesic distances to the other labelled tips differ least (sum of
  * absolute differences) from the missing tip's distances to them, on the template at rest.
  * \return -1 with fewer than two tips or an empty mesh */
int
mirrorTip (const TriangleMesh& mesh, const Eigen::MatrixX3d& labelled_tips, const Eigen::RowVector3d& missing_tip);

/** \brief Missing-limb search: the template's rest shape of the limb is swung about its root
  * pivot (upper part) and bent about its joint pivot (lower part) from directions x twists x 4
  * bends (0-135 degrees) starts, each scored by the symmetric Chamfer fit (mean nearest
  * distances, each truncated at truncation) to the unexplained scan points; the best 24 are
  * settled by articulated ICP (10 steps) and the best fit after it is returned.
  * \param[in] sample_pos all surface samples, current positions \param[in] rest_pos the same samples
  * on the rest shape (same frame and scale) \param[in] region the limb \param[in] points the
  * unexplained scan points within the limb's reach \param[in] directions starts of the upper part's
  * direction (Fibonacci sphere) \param[in] twists starts of its twist \param[in] truncation
  * \param[out] placed the limb's samples (distal then proximal) at the best placement
  * \return the scores; placed is left empty when the region, its rings or the points are too small
  */
LimbSearchResult
searchMissingLimb (const Eigen::MatrixX3d& sample_pos, const Eigen::MatrixX3d& rest_pos, const LimbRegion& region,
                   const Eigen::MatrixX3d& points, int directions, int twists, double truncation, Eigen::MatrixX3d& placed);

} // namespace registration
} // namespace autopose

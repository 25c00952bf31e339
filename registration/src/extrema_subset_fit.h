#pragma once
// Private header of autopose_registration (correspondences): geodesic fits of labellings of all
// five extremities or of some of them, against the template's extremity distances. Candidates are
// indices into the scan's usable (strong) candidates; gt is the template's 5 x 5 geodesic matrix,
// gs the usable candidates' one; scales are scan length per template length, searched in
// [min_scale, max_scale].

#include "extrema_labelling_detail.h"

#include <Eigen/Core>

#include <array>
#include <limits>
#include <vector>

namespace autopose {
namespace registration {
namespace detail {

/** Best labelling of k of the five extremities (the others missing) among the usable candidates. */
struct SubsetFit
{
  double best = std::numeric_limits<double>::infinity ();
  double second = std::numeric_limits<double>::infinity ();  ///< best of another structure
  std::array<int, kNumExtremities> pick{{-1, -1, -1, -1, -1}}; ///< usable index per label, -1 = missing
  double scale = 1.0;
};

/** Relative mismatch sum |s G_T - G_S| / (s sum G_T) of two k x k geodesic matrices over their
  * upper triangle, with the least-squares scale s clamped to [min_scale, max_scale]. */
double
matrixMismatch (const Eigen::MatrixXd& templ, const Eigen::MatrixXd& scan, double min_scale, double max_scale,
                double& scale);

/** As matrixMismatch over the present pairs of a labelling of some extremities (pick: usable index
  * per label, -1 = missing); no allocation. hands_joined: both hands at one candidate, their own
  * pair left out (contact only shortens a geodesic). */
double
subsetMismatch (const Eigen::MatrixXd& gt, const Eigen::MatrixXd& gs, const std::array<int, kNumExtremities>& pick,
                double min_scale, double max_scale, double& scale, bool hands_joined = false);

/** Surface around each usable candidate's tip, as LabelledBody::tip_area, for a body of head-foot
  * length `length`. */
std::vector<double>
candidateTipAreas (const BodyAnalysis& scan, const std::vector<int>& usable, double length);

/** Every labelling of k of the five by distinct usable candidates (never `excluded`) whose tip
  * areas are plausible (area empty: all): the best and the best of another structure (a left/right
  * swap is the same structure). head_like > 0 also checks a lone head, hand or foot against it. */
SubsetFit
fitSubsets (const Eigen::MatrixXd& gt, const Eigen::MatrixXd& gs, int k, double min_scale, double max_scale,
            const std::vector<double>& area = std::vector<double> (), double head_like = 0.0, int excluded = -1);

/** The head and both feet (both hands missing): the scale and most of the mismatch from the two
  * head-foot distances, the feet's own distance only bounded (contact at the crotch shortens it);
  * every other usable candidate must be within a hand's reach. best / second: the best labelling
  * and the best with another head or another pair of feet. */
SubsetFit
fitHeadAndFeet (const Eigen::MatrixXd& gt, const Eigen::MatrixXd& gs, double min_scale, double max_scale);

/** The head of a head-and-feet labelling has a head's tip area (at least head_like) or, seen from
  * one side only, more than either labelled foot. */
bool
headAreaPlausible (const std::array<int, kNumExtremities>& pick, const std::vector<double>& area, double head_like);

/** Per label: how far its distances to the other labelled ones fall short of the template's (scale
  * fitted without it), as a fraction of the head-foot length (positive = short; NaN = not labelled). */
std::array<double, kNumExtremities>
extremityShortfalls (const Eigen::MatrixXd& gt, const Eigen::MatrixXd& gs, const std::array<int, kNumExtremities>& pick,
                     double min_scale, double max_scale);

/** The label whose shortfall exceeds max_truncation the most (a truncated limb's stump), or -1;
  * 0 disables. */
int
truncatedExtremity (const Eigen::MatrixXd& gt, const Eigen::MatrixXd& gs, const std::array<int, kNumExtremities>& pick,
                    double max_truncation, double min_scale, double max_scale, double& shortfall);

} // namespace detail
} // namespace registration
} // namespace autopose

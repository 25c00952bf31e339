#pragma once
// Private header of autopose_registration (correspondences): the words of the scan labelling's
// messages (LabelledExtremities::message). They decide nothing: every decision is taken in
// extrema_scan_labelling.cpp, which passes the figures that explain it.

#include <autopose/registration/extrema_types.h>

#include <array>
#include <string>
#include <vector>

namespace autopose {
namespace registration {
namespace detail {

/** "<what> fit at <fit> > <max> (<parameter>)": a labelling's mismatch above its gate. */
std::string
looseFitReason (const char* what, double fit, double max, const char* parameter);

/** "<what> fits almost as well (<second> against <best>)": the margin gate. */
std::string
closeRivalReason (const char* what, double second, double best);

/** A labelled extremity of four whose distances fall short of the template's (a stump). */
std::string
truncatedFourReason (int extremity, double shortfall);

/** Why five were not labelled, as a partial labelling reports it (stump = -1: no five fit). */
std::string
noFiveReason (int stump, double five_error, double stump_shortfall, double max_error);

/** A head-and-feet labelling whose head has neither a head's tip area nor more than a foot's. */
std::string
headAreaReason (double head_area, double head_like);

/** A partial labelling whose head has less tip area than a labelled hand. */
std::string
headHandSwapMessage (int missing, int hand, double head_area, double hand_area);

/** A partial labelling whose left and right are not clear enough. */
std::string
partialSideUnclearMessage (bool three, const std::string& missing_names, double side_confidence, double min_confidence);

/** An accepted partial labelling: what is missing, why five were not labelled, its fit and margin. */
std::string
partialAcceptedMessage (bool three, const std::string& missing_names, const std::string& five_reason, double fit,
                        double next);

/** An accepted head-and-feet labelling (both hands missing). */
std::string
headAndFeetAcceptedMessage (int strong_candidates, double fit, double feet_ratio, double next);

/** Both hands labelled at one point (two forearms meet at the lone hand of four). */
std::string
handsJoinedMessage (double fit, double separation, double side_confidence);

/** Five labelled, but the paper's embedding fit takes a hand for a foot. */
std::string
embeddingCheckMessage (double other_error, double grouping_error);

/** Five labelled, left and right undecidable; hand_side / foot_side are the pairs' chirality votes. */
std::string
fiveSideUndecidedMessage (double side_confidence, double min_confidence, double hand_side, double foot_side);

/** Everything a refused labelling reports. */
struct RefusalReport
{
  int strong_candidates = 0;        ///< usable candidates on the scan
  double five_error = 0.0;          ///< best mismatch of five (infinite when fewer candidates)
  double max_error = 0.0;           ///< ExtremaParameters::max_geodesic_error
  int stump = -1;                   ///< the five's truncated extremity, -1 = none
  double stump_shortfall = 0.0;     ///< its shortfall (fraction of the head-foot length)
  double max_truncation = 0.0;      ///< ExtremaParameters::max_truncation
  std::vector<Extremity> present;   ///< what the best consistent subset labelled (may be empty)
  std::array<int, kNumExtremities> found{{-1, -1, -1, -1, -1}};  ///< that subset, -1 = not labelled
  double found_error = 0.0;         ///< its mismatch
  std::string partial_reason;       ///< why four were not accepted (empty: not tried)
  std::string three_reason;         ///< why the head and feet were not accepted (empty: not tried)
  std::vector<Extremity> missing;   ///< the extremities not labelled
};

/** The refusal message: why five were not labelled, what was found, why no partial labelling. */
std::string
refusalMessage (const RefusalReport& report);

} // namespace detail
} // namespace registration
} // namespace autopose

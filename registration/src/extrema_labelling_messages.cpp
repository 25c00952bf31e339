#include "extrema_labelling_messages.h"

#include <cmath>
#include <sstream>

namespace autopose {
namespace registration {
namespace detail {

std::string
looseFitReason (const char* what, double fit, double max, const char* parameter)
{
  std::ostringstream s;
  s << what << " fit at " << fit << " > " << max << " (" << parameter << ")";
  return s.str ();
}

std::string
closeRivalReason (const char* what, double second, double best)
{
  std::ostringstream s;
  s << what << " fits almost as well (" << second << " against " << best << ")";
  return s.str ();
}

std::string
truncatedFourReason (int extremity, double shortfall)
{
  std::ostringstream s;
  s << "its " << extremityName (extremity) << " falls short of the template's distances by " << shortfall
    << " of the body length (a truncated limb?)";
  return s.str ();
}

std::string
noFiveReason (int stump, double five_error, double stump_shortfall, double max_error)
{
  std::ostringstream s;
  if (stump >= 0)
    s << "the five fit at " << five_error << " but their " << extremityName (stump) << " falls short by "
      << stump_shortfall << " of the body length: a truncated limb";
  else
    s << "no five candidates fit: best mismatch " << five_error << " > " << max_error;
  return s.str ();
}

std::string
headAreaReason (double head_area, double head_like)
{
  std::ostringstream s;
  s << "the labelled head has less surface around its tip than a head (" << head_area << " < " << head_like
    << ") and than a foot";
  return s.str ();
}

std::string
headHandSwapMessage (int missing, int hand, double head_area, double hand_area)
{
  std::ostringstream s;
  s << "four extremities found (" << extremityName (missing) << " missing) but the labelled head has less surface "
    << "around its tip than the " << extremityName (hand) << " (" << head_area << " < " << hand_area
    << "; a head and a hand swapped?)";
  return s.str ();
}

std::string
partialSideUnclearMessage (bool three, const std::string& missing_names, double side_confidence, double min_confidence)
{
  std::ostringstream s;
  s << (three ? "three" : "four") << " extremities found (" << missing_names << " missing) but left and right are not clear enough "
    << "(side confidence " << side_confidence << " < " << min_confidence << ")";
  return s.str ();
}

std::string
partialAcceptedMessage (bool three, const std::string& missing_names, const std::string& five_reason, double fit,
                        double next)
{
  std::ostringstream s;
  s << "partial labelling: " << missing_names << " missing (" << five_reason << "; the " << (three ? "three" : "four")
    << " others fit at " << fit << ", the next choice of " << (three ? "three" : "four") << " at " << next << ")";
  return s.str ();
}

std::string
headAndFeetAcceptedMessage (int strong_candidates, double fit, double feet_ratio, double next)
{
  std::ostringstream s;
  s << "partial labelling: left_hand right_hand missing (only " << strong_candidates
    << " strong candidates and no four fit; the head and feet fit at " << fit << " (head-foot distances; the "
    << "feet's own distance " << feet_ratio << " x the template's), another head or pair of feet at " << next << ")";
  return s.str ();
}

std::string
handsJoinedMessage (double fit, double separation, double side_confidence)
{
  std::ostringstream s;
  s << "hands joined: left_hand and right_hand labelled at one point (one hand candidate where two forearms "
    << "meet, " << separation << " of the body length apart across the body; the five fit at " << fit
    << " without the hands' own distance, feet side confidence " << side_confidence << ")";
  return s.str ();
}

std::string
embeddingCheckMessage (double other_error, double grouping_error)
{
  std::ostringstream s;
  s << "the squeezed-embedding fit (paper: 4! limb assignments with the best rotation) takes a hand for a foot: "
       "residual "
    << other_error << " against " << grouping_error << " for the geodesic labelling";
  return s.str ();
}

std::string
fiveSideUndecidedMessage (double side_confidence, double min_confidence, double hand_side, double foot_side)
{
  std::ostringstream s;
  // Name the weaker pair: its chirality vote (|triple product|, 1 = clear) is what is missing.
  const bool hands_weaker = std::abs (hand_side) < std::abs (foot_side);
  s << "five extremities found but left and right are undecidable (side confidence " << side_confidence << " < "
    << min_confidence << "); weakest: " << (hands_weaker ? "left_hand / right_hand" : "left_foot / right_foot")
    << " (chirality " << std::abs (hands_weaker ? hand_side : foot_side) << "; hands " << std::abs (hand_side)
    << ", feet " << std::abs (foot_side) << "; toes not visible?)";
  return s.str ();
}

std::string
refusalMessage (const RefusalReport& r)
{
  constexpr int kLH = static_cast<int> (Extremity::kLeftHand), kRH = static_cast<int> (Extremity::kRightHand);
  constexpr int kLF = static_cast<int> (Extremity::kLeftFoot), kRF = static_cast<int> (Extremity::kRightFoot);
  std::ostringstream s;
  if (r.stump >= 0)
    s << "five candidates fit (mismatch " << r.five_error << "), but the " << extremityName (r.stump)
      << " falls short of the template's distances by " << r.stump_shortfall << " of the body length (max_truncation "
      << r.max_truncation << "): a truncated limb, not an extremity";
  else if (r.strong_candidates < kNumExtremities)
    s << "only " << r.strong_candidates
      << " extremity candidate(s) strong enough on the scan (5 needed, or 4 with one missing)";
  else
    s << "no five candidates match the template's extremity distances (best relative mismatch " << r.five_error
      << " > max " << r.max_error << ")";
  if (!r.present.empty ()) {
    s << "; found:";
    for (Extremity e : r.present)
      s << " " << extremityName (e);
    s << " (geodesic mismatch " << r.found_error;
    const std::array<int, kNumExtremities>& f = r.found;
    if ((f[kLH] >= 0) != (f[kRH] >= 0) || (f[kLF] >= 0) != (f[kRF] >= 0))
      s << "; left/right of a single hand or foot not decided, so a missing one may be its other side";
    s << ")";
  }
  else if (r.strong_candidates > 0)
    s << "; none of them fit as four extremities";
  if (!r.partial_reason.empty ())
    s << "; not accepted as a partial labelling: " << r.partial_reason;
  if (!r.three_reason.empty ())
    s << "; not accepted with both hands missing: " << r.three_reason;
  s << "; missing:";
  for (Extremity e : r.missing)
    s << " " << extremityName (e);
  return s.str ();
}

} // namespace detail
} // namespace registration
} // namespace autopose

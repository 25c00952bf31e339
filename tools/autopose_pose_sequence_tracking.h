#pragma once
// autopose_pose_sequence's tracking decisions: the lost-tracking test on a tracked frame's figures
// and the state a frame leaves for the next one (saved beside its posed mesh, so that a rerun
// continues the tracking where an interrupted run stopped). doc/sequence.md explains the test.
#include <autopose/registration/posing_pipeline.h>

#include <limits>
#include <string>
#include <vector>

namespace autopose {
namespace tools {

/** \brief The lost-tracking test's limits (doc/sequence.md "Lost tracking"). */
struct LostTrackingRules
{
  /** Lost when the share of scan points the tracked pose leaves unexplained (farther than the
    * support distance, 1.2 % of the height) is this much above that of the last frame the whole
    * pipeline posed. 0.03: a forearm and hand are ~4 % of the body's surface, so a limb the
    * tracking left behind shows at least about that; noise up to 5 mm and a scan's clutter are in
    * the reference already. */
  double max_uncovered_rise = 0.03;
  /** Lost when the tracked frame's elastic energy (the change since the previous frame) is more
    * than this times the median of the last tracked frames': 10 x the energy is ~3 x the strain of
    * the motion so far, a limb pulled onto other data rather than moved by the person. */
  double max_elastic_jump = 10.0;
  /** Tracked frames in that median; the jump is judged once there are at least 3. */
  int elastic_frames = 5;
};

/** \brief What the test compares a tracked frame with, carried from frame to frame. */
struct TrackingReference
{
  double uncovered = std::numeric_limits<double>::quiet_NaN (); ///< of the last frame posed by the whole pipeline
  std::vector<double> elastic;       ///< elastic energies of the tracked frames since then, oldest first
  int frames_since_pipeline = 0;     ///< frames since the whole pipeline last posed one (for -reinit_every)
};

/** \brief Share of the scan's points farther than the result's support distance from the posed
  * template (NaN when not posed). */
double
uncoveredShare (const registration::PoseResult& result);

/** \brief Empty when the tracked result holds; otherwise why tracking is judged lost (a clause
  * for the report, e.g. "8 % of the scan unexplained (reference 2 %)"). */
std::string
lostTrackingReason (const registration::PoseResult& tracked, const TrackingReference& reference, const LostTrackingRules& rules);

/** \brief The reference after a kept frame: posed by the whole pipeline (a new reference) or tracked. */
void
updateReference (const registration::PoseResult& kept, bool by_pipeline, const LostTrackingRules& rules,
                 TrackingReference& reference);

/** \brief What a posed frame leaves for the next one. */
struct TrackingState
{
  registration::WarmStart warm;
  TrackingReference reference;
};

/** \brief The state as text (full precision, so that a resumed run poses as an uninterrupted one). */
std::string
trackingStateText (const TrackingState& state);

/** \brief Reads a state written by trackingStateText for a control volume of vertices vertices.
  * \return false (why says what is wrong) when the text is not such a state */
bool
parseTrackingState (const std::string& text, Eigen::Index vertices, TrackingState& state, std::string& why);

} // namespace tools
} // namespace autopose

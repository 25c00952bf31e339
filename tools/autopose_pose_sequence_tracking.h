#pragma once
// autopose_pose_sequence's tracking decisions: the lost-tracking test on a tracked frame's figures
// and the state a frame leaves for the next one (saved beside its posed mesh, so that a rerun
// continues the tracking where an interrupted run stopped). doc/sequence.md explains the test.
#include <autopose/registration/posing_pipeline.h>

#include <functional>
#include <limits>
#include <optional>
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
  int frames_since_pipeline = 0;     ///< frames since the whole pipeline last posed one
  /** The pose this tracking descends from is uncertain (an uncertain pipeline or tracked pose, or
    * a check that disagreed) and no check has confirmed it since: its frames are uncertain too. */
  bool uncertain = false;
  int frames_since_check = 0;        ///< frames since the pipeline last ran on one (for -reinit_every)
  int unconfirmed_checks = 0;        ///< checks run since the tracking became uncertain, none confirming it
};

/** \brief Frames between two checks: reinit_every, or while the tracking is uncertain 1, 2, 4, ...
  * (at most reinit_every): a wrong start is re-examined at once, and the cost of a sequence the
  * pipeline cannot confirm stays a logarithm of its length. 0: no checks. */
int
checkInterval (const TrackingReference& reference, int reinit_every);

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
  /** The control volume's displacement over this frame when it was tracked from the one before
    * (scan units; empty after a pipeline frame, whose change from the tracked pose is a
    * correction, not motion): the next frame's constant-velocity prediction. */
  Eigen::MatrixX3d motion;
  TrackingReference reference;
};

/** \brief The state as text (full precision, so that a resumed run poses as an uninterrupted one). */
std::string
trackingStateText (const TrackingState& state);

/** \brief Reads a state written by trackingStateText for a control volume of vertices vertices.
  * \return false (why says what is wrong) when the text is not such a state */
bool
parseTrackingState (const std::string& text, Eigen::Index vertices, TrackingState& state, std::string& why);

/** \brief One frame's outcome: the kept result and how it was reached. */
struct FrameOutcome
{
  registration::PoseResult result;
  bool by_pipeline = false;         ///< the whole pipeline's pose was kept
  bool pipeline_ran = false;        ///< the whole pipeline was called on this frame
  bool predicted = false;           ///< the tracking started from the constant-velocity prediction
  std::string why;                  ///< why the pipeline's pose was kept, for the report
  std::vector<std::string> notes;   ///< warnings of the tracking itself
};

/** \brief The whole pipeline on a frame (poseTemplate with the options; a benchmark may pass a cached result). */
using PipelinePosing = std::function<registration::PoseResult (const registration::PoseOptions&)>;

/** \brief Two poses of one frame agree when their mean vertex distance is within this fraction
  * of the height: 1.75 %, the 30 mm failure line on a 1.7 m body. */
constexpr double kAgreementFraction = 0.0175;

/** \brief Poses one frame (doc/sequence.md): without a state by the pipeline (the reason is
  * no_state_why); with one by tracking from it (from the previous pose or its constant-velocity
  * prediction, chooseTrackingStart), the pipeline too when tracking is judged lost or when a check
  * is due (checkInterval). At a check, two poses that agree (kAgreementFraction) keep the
  * pipeline's; two that disagree are compared on the same evidence (poseEvidence's score: scan ->
  * mesh and what either side leaves unexplained): the pipeline's is kept when the scan supports it
  * better, else the tracked one, flagged uncertain. A frame the pipeline refuses while tracking
  * holds is tracked, with a note. A tracked frame of an uncertain tracking is uncertain. */
FrameOutcome
poseFrame (const TemplateBundle& bundle, const pcl::PointCloud<pcl::PointXYZ>& scan, const registration::PoseOptions& options,
           int reinit_every, const std::optional<TrackingState>& state, const std::string& no_state_why,
           const PipelinePosing& pipeline = PipelinePosing ());

/** \brief The state a kept frame leaves for the next one (its warm start, the reference updated). */
TrackingState
nextTrackingState (const FrameOutcome& outcome, const std::optional<TrackingState>& previous);

} // namespace tools
} // namespace autopose

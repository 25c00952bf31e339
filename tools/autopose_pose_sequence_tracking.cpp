// The lost-tracking test and the per-frame tracking state of autopose_pose_sequence.
#include "autopose_pose_sequence_tracking.h"

#include "autopose_pose_sequence_evidence.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace autopose {
namespace tools {

namespace {

std::string
percent (double share)
{
  char text[32];
  std::snprintf (text, sizeof (text), "%.1f %%", 100.0 * share);
  return text;
}

double
median (std::vector<double> values)
{
  std::nth_element (values.begin (), values.begin () + values.size () / 2, values.end ());
  return values[values.size () / 2];
}

} // namespace

double
uncoveredShare (const registration::PoseResult& result)
{
  if (result.status != registration::PoseStatus::posed || result.scan_to_mesh.size () == 0)
    return std::numeric_limits<double>::quiet_NaN ();
  return (result.scan_to_mesh.array () > result.support_distance).cast<double> ().mean ();
}

std::string
lostTrackingReason (const registration::PoseResult& tracked, const TrackingReference& reference, const LostTrackingRules& rules)
{
  if (tracked.status != registration::PoseStatus::posed)
    return "the tracked pose was refused (" + tracked.reason + ")";
  const double uncovered = uncoveredShare (tracked);
  if (std::isfinite (reference.uncovered) && uncovered > reference.uncovered + rules.max_uncovered_rise)
    return percent (uncovered) + " of the scan unexplained by the tracked pose (" + percent (reference.uncovered) +
           " when the pipeline last posed a frame)";
  if (reference.elastic.size () >= 3)
  {
    const double typical = median (reference.elastic);
    if (typical > 0.0 && tracked.flow.elastic_energy > rules.max_elastic_jump * typical)
    {
      char text[160];
      std::snprintf (text, sizeof (text), "the elastic energy jumped to %.1f x that of the last tracked frames",
                     tracked.flow.elastic_energy / typical);
      return text;
    }
  }
  return std::string ();
}

int
checkInterval (const TrackingReference& reference, int reinit_every)
{
  if (reinit_every <= 0 || !reference.uncertain)
    return reinit_every;
  return std::min (reinit_every, 1 << std::min (reference.unconfirmed_checks, 20));
}

void
updateReference (const registration::PoseResult& kept, bool by_pipeline, const LostTrackingRules& rules,
                 TrackingReference& reference)
{
  const bool was_uncertain = reference.uncertain;
  if (by_pipeline)
  {
    reference.uncovered = uncoveredShare (kept);
    reference.elastic.clear ();
    reference.frames_since_pipeline = 0;
    reference.uncertain = kept.uncertain;
  }
  else
  {
    reference.elastic.push_back (kept.flow.elastic_energy);
    if (static_cast<int> (reference.elastic.size ()) > std::max (1, rules.elastic_frames))
      reference.elastic.erase (reference.elastic.begin ());
    ++reference.frames_since_pipeline;
    reference.uncertain = reference.uncertain || kept.uncertain;
  }
  if (!reference.uncertain || !was_uncertain)
    reference.unconfirmed_checks = 0;
}

std::string
trackingStateText (const TrackingState& state)
{
  std::ostringstream out;
  out.precision (17);
  out << "autopose_pose_sequence tracking state 3\n";
  out << "uncovered " << state.reference.uncovered << "\n";
  out << "frames_since_pipeline " << state.reference.frames_since_pipeline << "\n";
  out << "uncertain " << state.reference.uncertain << " " << state.reference.frames_since_check << " "
      << state.reference.unconfirmed_checks << "\n";
  out << "elastic " << state.reference.elastic.size ();
  for (const double e : state.reference.elastic)
    out << " " << e;
  out << "\npre_alignment";
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      out << " " << state.warm.pre_alignment (r, c);
  out << "\nvertices " << state.warm.control_volume.rows () << "\n";
  for (Eigen::Index v = 0; v < state.warm.control_volume.rows (); ++v)
    out << state.warm.control_volume (v, 0) << " " << state.warm.control_volume (v, 1) << " " << state.warm.control_volume (v, 2)
        << "\n";
  out << "motion " << state.motion.rows () << "\n";
  for (Eigen::Index v = 0; v < state.motion.rows (); ++v)
    out << state.motion (v, 0) << " " << state.motion (v, 1) << " " << state.motion (v, 2) << "\n";
  return out.str ();
}

bool
parseTrackingState (const std::string& text, Eigen::Index vertices, TrackingState& state, std::string& why)
{
  std::istringstream in (text);
  std::string line, word;
  std::getline (in, line);
  if (line != "autopose_pose_sequence tracking state 3")
    return why = "not a tracking state of this version (first line '" + line + "', expected 'autopose_pose_sequence tracking state 3')",
           false;
  std::string uncovered;  // "nan" is not read by operator>>
  std::size_t elastic = 0;
  in >> word >> uncovered;
  state.reference.uncovered = word == "uncovered" ? std::strtod (uncovered.c_str (), nullptr) : 0.0;
  if (word != "uncovered" || !(in >> word >> state.reference.frames_since_pipeline) || word != "frames_since_pipeline" ||
      !(in >> word >> state.reference.uncertain >> state.reference.frames_since_check >> state.reference.unconfirmed_checks) ||
      word != "uncertain" || !(in >> word >> elastic) || word != "elastic" || elastic > 1000)
    return why = "its header is damaged", false;
  state.reference.elastic.assign (elastic, 0.0);
  for (double& e : state.reference.elastic)
    if (!(in >> e))
      return why = "its elastic energies are damaged", false;
  if (!(in >> word) || word != "pre_alignment")
    return why = "its pre_alignment is missing", false;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      if (!(in >> state.warm.pre_alignment (r, c)))
        return why = "its pre_alignment is damaged", false;
  Eigen::Index n = 0;
  if (!(in >> word >> n) || word != "vertices" || n != vertices)
    return why = "it holds " + std::to_string (n) + " control vertices, the template's control volume has " +
                 std::to_string (vertices) + " (another template?)",
           false;
  state.warm.control_volume.resize (n, 3);
  for (Eigen::Index v = 0; v < n; ++v)
    for (int c = 0; c < 3; ++c)
      if (!(in >> state.warm.control_volume (v, c)))
        return why = "its control vertices are cut short", false;
  Eigen::Index m = -1;
  if (!(in >> word >> m) || word != "motion" || (m != 0 && m != n))
    return why = "its motion is missing or not one displacement per control vertex", false;
  state.motion.resize (m, 3);
  for (Eigen::Index v = 0; v < m; ++v)
    for (int c = 0; c < 3; ++c)
      if (!(in >> state.motion (v, c)))
        return why = "its motion is cut short", false;
  if (!state.warm.control_volume.allFinite () || !state.warm.pre_alignment.allFinite () || !state.motion.allFinite ())
    return why = "it holds non-finite values", false;
  return true;
}

namespace {

/** Mean distance between two poses of the template (vertex i to vertex i). */
double
meanVertexDistance (const TriangleMesh& a, const TriangleMesh& b)
{
  return (a.vertices - b.vertices).rowwise ().norm ().mean ();
}

} // namespace

FrameOutcome
poseFrame (const TemplateBundle& bundle, const pcl::PointCloud<pcl::PointXYZ>& scan, const registration::PoseOptions& options,
           int reinit_every, const std::optional<TrackingState>& state, const std::string& no_state_why,
           const PipelinePosing& pipeline)
{
  const LostTrackingRules rules;
  FrameOutcome out;
  const auto posePipeline = [&] () {
    out.pipeline_ran = true;
    return pipeline ? pipeline (options) : registration::poseTemplate (bundle, scan, options);
  };
  if (!state)
  {
    out.result = posePipeline ();
    out.by_pipeline = true;
    out.why = no_state_why;
    return out;
  }
  const TrackingStart start = chooseTrackingStart (bundle, scan, state->warm, state->motion);
  out.predicted = start.predicted;
  registration::PoseResult tracked = registration::poseTemplate (bundle, scan, registration::trackingOptions (options, start.warm));
  const std::string lost = lostTrackingReason (tracked, state->reference, rules);
  const int interval = checkInterval (state->reference, reinit_every);
  const bool check = interval > 0 && state->reference.frames_since_check + 1 >= interval;
  // A tracked pose is as certain as the pose it descends from.
  const auto keepTracked = [&] (const std::string& why_uncertain) {
    out.result = std::move (tracked);
    if (!why_uncertain.empty () && out.result.status == registration::PoseStatus::posed)
    {
      out.result.uncertain = true;
      out.result.warnings.push_back ("the pose is UNCERTAIN: " + why_uncertain);
    }
    return out;
  };
  const std::string inherited = state->reference.uncertain ? "tracked from an uncertain pose that no check has confirmed" : "";
  if (lost.empty () && !check)
    return keepTracked (inherited);
  registration::PoseResult full = posePipeline ();
  if (lost.empty () && full.status != registration::PoseStatus::posed)
  {
    out.notes.push_back ("the pipeline refused this frame (" + full.reason + "); posed by tracking");
    return keepTracked (inherited);
  }
  if (lost.empty ())
  {
    // The check: two poses that agree (within the failure line, 30 mm of a 1.7 m body) keep the
    // pipeline's, which refreshes the reference; two that disagree are judged on the same
    // evidence, the verification of both mean value images against this scan.
    const double distance = meanVertexDistance (full.posed, tracked.posed);
    if (distance > kAgreementFraction * tracked.posed_height)
    {
      const PoseEvidence e_full = poseEvidence (bundle, full, tracked.scan), e_tracked = poseEvidence (bundle, tracked, tracked.scan);
      char text[320];
      std::snprintf (text, sizeof (text),
                     "check: the pipeline's pose is %.1f %% of the height from the tracked one; verification score %.3g "
                     "(%.1f %% unexplained) against the tracked %.3g (%.1f %%): %s kept",
                     100.0 * distance / tracked.posed_height, e_full.score, 100.0 * e_full.unexplained, e_tracked.score,
                     100.0 * e_tracked.unexplained, e_full.score < e_tracked.score ? "the pipeline's" : "tracking");
      out.notes.push_back (text);
      if (!(e_full.score < e_tracked.score))
        return keepTracked ("the pipeline's pose of this frame disagrees with the tracked one, and the scan supports it no better");
    }
  }
  out.result = std::move (full);
  out.by_pipeline = true;
  out.why = !lost.empty () ? "tracking lost: " + lost
                           : interval < reinit_every ? "check of an uncertain tracking" : "check every " + std::to_string (reinit_every) + " frames";
  return out;
}

TrackingState
nextTrackingState (const FrameOutcome& outcome, const std::optional<TrackingState>& previous)
{
  TrackingState next;
  next.warm = outcome.result.warmStart ();
  if (previous && !outcome.by_pipeline && next.warm.control_volume.rows () == previous->warm.control_volume.rows ())
    next.motion = next.warm.control_volume - previous->warm.control_volume;
  next.reference = previous ? previous->reference : TrackingReference ();
  const bool was_uncertain = next.reference.uncertain;
  updateReference (outcome.result, outcome.by_pipeline, LostTrackingRules (), next.reference);
  if (!outcome.pipeline_ran)
    ++next.reference.frames_since_check;
  else
  {
    next.reference.frames_since_check = 0;
    if (was_uncertain && next.reference.uncertain)
      ++next.reference.unconfirmed_checks;  // a check that did not confirm: the next one waits twice as long
  }
  return next;
}

} // namespace tools
} // namespace autopose

// The lost-tracking test and the per-frame tracking state of autopose_pose_sequence.
#include "autopose_pose_sequence_tracking.h"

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
  out << "autopose_pose_sequence tracking state 2\n";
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
  return out.str ();
}

bool
parseTrackingState (const std::string& text, Eigen::Index vertices, TrackingState& state, std::string& why)
{
  std::istringstream in (text);
  std::string line, word;
  std::getline (in, line);
  if (line != "autopose_pose_sequence tracking state 2")
    return why = "not a tracking state of this version (first line '" + line + "', expected 'autopose_pose_sequence tracking state 2')",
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
  if (!state.warm.control_volume.allFinite () || !state.warm.pre_alignment.allFinite ())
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
  registration::PoseResult tracked = registration::poseTemplate (bundle, scan, registration::trackingOptions (options, state->warm));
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
    // The check: the two poses agree (within the failure line, 30 mm of a 1.7 m body) and the
    // pipeline's refreshes the reference; when they disagree, the pipeline's is kept only when it
    // explains clearly more of the scan (the lost test's margin), else the continuity of the
    // tracking (which limb is which) is the better evidence.
    const double distance = meanVertexDistance (full.posed, tracked.posed);
    const double u_full = uncoveredShare (full), u_tracked = uncoveredShare (tracked);
    if (distance > kAgreementFraction * tracked.posed_height && !(u_full < u_tracked - rules.max_uncovered_rise))
    {
      char text[240];
      std::snprintf (text, sizeof (text),
                     "check: the pipeline's pose is %.1f %% of the height from the tracked one and leaves %.1f %% of the scan "
                     "unexplained (tracked: %.1f %%): tracking kept",
                     100.0 * distance / tracked.posed_height, 100.0 * u_full, 100.0 * u_tracked);
      out.notes.push_back (text);
      return keepTracked ("the pipeline's pose of this frame disagrees with the tracked one");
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

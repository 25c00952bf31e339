// The posing method's control flow: correspondences, hypotheses, their flows, the choice, acceptance.
#include <autopose/registration/posing_pipeline.h>
#include <autopose/registration/extrema_correspondence_estimation.h>
#include <autopose/registration/extrema_mesh_graph.h>
#include <autopose/registration/extrema_noise.h>
#include <autopose/registration/extremity_scale.h>
#include <autopose/registration/mesh_distance.h>
#include <autopose/common/body_components.h>
#include <autopose/common/cloud_downsampling.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/units.h>
#include <autopose/features/spectral_embedding.h>

#include <pcl/console/print.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <chrono>
#include <limits>

namespace autopose {
namespace registration {

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Estimation = ExtremaCorrespondenceEstimation<pcl::PointXYZ, pcl::PointXYZ>;
using Clock = std::chrono::steady_clock;

/** Another connected piece of the scan with at least this share of the largest piece's points is
  * another body (findSeparateBodies' default: a hand cut off by a shadow is less). */
constexpr double kSimilarBodyFraction = 0.3;

double
msSince (Clock::time_point start)
{
  return std::chrono::duration<double, std::milli> (Clock::now () - start).count ();
}

/** "the template" or "the template sphere.ply". */
std::string
named (const char* what, const std::string& name)
{
  return std::string (what) + (name.empty () ? "" : " " + name);
}

void
refuse (PoseResult& result, PoseRefusal why, const std::string& reason)
{
  result.status = PoseStatus::refused;
  result.refusal = why;
  result.reason = reason;
}

/** The correspondence stage's output: the primary hypotheses (left/right variants or the labelling). */
struct Correspondences
{
  std::vector<PoseHypothesis> primaries;
  double extremity_scale = 0.0;
  bool accepted = false;
  std::string message;
};

/** Labelled correspondences of the estimator's last call. */
PoseHypothesis
labelledHypothesis (const pcl::Correspondences& pairs, const std::vector<int>& labels, int swap_mask)
{
  PoseHypothesis h;
  h.kind = HypothesisKind::side_variant;
  h.swap_mask = swap_mask;
  h.correspondences.pairs = pairs;
  h.correspondences.labels = labels;
  return h;
}

/** Extremity correspondences on the template samples (paper §2.2-2.3) and the left/right variants
  * the evidence cannot exclude, each a primary hypothesis. */
Correspondences
estimateCorrespondences (const TriangleMesh& template_mesh, const MeshSamples& samples, const Cloud::ConstPtr& scan,
                         const PoseOptions& options, PoseResult& result)
{
  Correspondences out;
  Estimation est;
  est.setParameters (options.extrema);
  est.setSourceLocations (samples.locations);
  // The template's graph over its own mesh edges, for when its point graph joins a hand beside a
  // thigh to it.
  BodyGraph template_graph;
  buildMeshBodyGraph (template_mesh, samples, options.extrema.graph, template_graph);
  est.setSourceGraph (template_graph);
  const Cloud::Ptr source = pointsToCloud (samples.points);
  if (options.use_embeddings)
  {
    const Eigen::MatrixX3d scan_points = cloudToPoints (*scan);
    est.setSourceEmbedding (
        computeSpectralEmbedding (samples.points, noiseAdaptedEmbeddingParameters (samples.points)).gps.leftCols (3));
    est.setTargetEmbedding (computeSpectralEmbedding (scan_points, noiseAdaptedEmbeddingParameters (scan_points)).gps.leftCols (3));
  }
  est.setInputSource (source);
  est.setInputTarget (scan);
  pcl::Correspondences pairs;
  est.determineCorrespondences (pairs);
  const std::vector<int> labels = est.getCorrespondenceLabels ();
  result.template_extremities = est.getSourceExtremities ();
  result.scan_extremities = est.getTargetExtremities ();
  result.confidence = est.getConfidence ();
  result.side_confidence = result.scan_extremities.side_confidence;
  out.extremity_scale = extremityScale (est.getMatcher ());
  out.accepted = result.scan_extremities.accepted;
  out.message = est.getMessage ();
  std::vector<int> masks = options.side_hypotheses ? est.getSideHypotheses (options.side_max_gap) : std::vector<int> ();
  if (options.side_hypotheses && options.turned_reading && std::find (masks.begin (), masks.end (), 3) == masks.end ())
  {
    // The 180-degree turn beside the labelled reading, whatever the side margin: that margin is
    // the chirality of the tips, which a body read backwards inverts (doc/verification.md).
    const std::vector<int> all = est.getSideHypotheses (std::numeric_limits<double>::max ());
    if (std::find (all.begin (), all.end (), 3) != all.end ())
    {
      if (masks.empty ())
        masks.push_back (0);
      masks.push_back (3);
    }
  }
  if (masks.size () >= 2)
  {
    for (const int m : masks)
    {
      pcl::Correspondences variant;
      est.determineSideVariantCorrespondences (m, variant);
      out.primaries.push_back (labelledHypothesis (variant, est.getCorrespondenceLabels (), m));
    }
    result.side_undecided = true;
  }
  else if (!pairs.empty ())
    out.primaries.push_back (labelledHypothesis (pairs, labels, 0));
  return out;
}

/** The template sample tips named by the extremity nearest to each (template at rest). */
std::vector<std::string>
nearestExtremityNames (const Eigen::MatrixX3d& tips, const LabelledExtremities& template_extremities)
{
  std::vector<std::string> names;
  for (Eigen::Index r = 0; r < tips.rows (); ++r)
  {
    int best = 0;
    for (int e = 1; e < kNumExtremities; ++e)
      if ((template_extremities.position[static_cast<std::size_t> (e)] - tips.row (r).transpose ()).norm () <
          (template_extremities.position[static_cast<std::size_t> (best)] - tips.row (r).transpose ()).norm ())
        best = e;
    names.push_back (extremityName (best));
  }
  return names;
}

std::string
joined (const std::vector<std::string>& names)
{
  std::string s;
  for (const std::string& n : names)
    s += (s.empty () ? "" : ", ") + n;
  return s;
}

/** A left/right reading for people. */
std::string
swapName (int swap_mask)
{
  return swap_mask == 1 ? "the hands swapped" : swap_mask == 2 ? "the feet swapped" : swap_mask == 3 ? "the body turned 180 degrees"
                                                                                                     : "the labels as found";
}

/** Volume / area^1.5 of a closed mesh (scale-free); NaN when it has no area. */
double
compactness (const TriangleMesh& mesh)
{
  const double area = surfaceArea (mesh);
  return area > 0.0 ? signedVolume (mesh) / std::pow (area, 1.5) : std::numeric_limits<double>::quiet_NaN ();
}

/** AcceptanceRules::max_compactness_change: false (refused) when the posed template's volume for
  * its area is no longer its rest shape's. */
bool
acceptBodyShape (const PoseOptions& options, const TriangleMesh& template_mesh, PoseResult& result)
{
  const double factor = options.acceptance.max_compactness_change;
  if (!(factor > 1.0))
    return true;
  const double rest = compactness (template_mesh);
  result.compactness_ratio = compactness (result.posed) / rest;
  if (!(rest > 0.0) || (result.compactness_ratio >= 1.0 / factor && result.compactness_ratio <= factor))
    return true;
  char text[320];
  std::snprintf (text, sizeof (text),
                 "The fit failed: the posed template's volume for its surface area is %.2f x the template's "
                 "(a body's stays within %.2f..%.2f: it does not compress and its skin hardly stretches; "
                 "%d control tetrahedra inverted): it was stretched over more than one body or folded into itself.",
                 result.compactness_ratio, 1.0 / factor, factor, result.flow.inverted_tetrahedra);
  refuse (result, PoseRefusal::not_one_body,
          std::string (text) + " Is the scan one person, cropped from the room, with nothing else in it?");
  return false;
}

/** The acceptance rules, in order: unplaced limbs, the posed template on the scan, its body's
  * shape, its confidence. */
void
accept (const PoseOptions& options, PoseResult& result, const TriangleMesh* template_mesh)
{
  if (result.flow.unplaced_limb_tips.rows () > 0)
  {
    result.unplaced_limbs = nearestExtremityNames (result.flow.unplaced_limb_tips, result.template_extremities);
    if (options.acceptance.refuse_unplaced_limbs)
    {
      refuse (result, PoseRefusal::unplaced_limbs,
              "Refused: " + named ("the scan", options.scan_name) + " shows points of the missing limb(s) " +
                  joined (result.unplaced_limbs) +
                  ", but no search could place them; their pose would be a guess. Less noise or a view with the "
                  "hands apart from the body would help.");
      return;
    }
    result.warnings.push_back ("the scan shows the missing limb(s) " + joined (result.unplaced_limbs) +
                               " but no search could place them: their pose is a guess");
  }
  // What the scan supports of the posed surface (doc/verification.md "Per-vertex support"); its
  // scan -> mesh distances are the median test's (verifyPose needs a finite mesh).
  PoseVerificationParameters support;
  support.normal_neighbours = 0;
  const bool finite = result.posed.vertices.allFinite ();
  const PoseVerification v = finite ? verifyPose (result.posed, result.scan, result.flow.elastic_energy, support) : PoseVerification ();
  result.scan_to_mesh = finite ? v.scan_distance : pointToMeshDistances (result.posed, result.scan);
  if (result.tracked && finite)
    result.unexplained_region = v.unexplained_region_fraction;  // a tracked frame's one verification (poseTracked)
  Eigen::VectorXd sorted = result.scan_to_mesh;
  std::nth_element (sorted.data (), sorted.data () + sorted.size () / 2, sorted.data () + sorted.size ());
  result.median_scan_to_mesh = sorted[sorted.size () / 2];
  const double limit = options.acceptance.max_median_fraction * result.posed_height;
  if (!(result.median_scan_to_mesh <= limit))
  {
    const LengthUnit unit = guessLengthUnit (result.posed_height);
    char percent[32];
    std::snprintf (percent, sizeof (percent), "%g %%", 100.0 * options.acceptance.max_median_fraction);
    refuse (result, PoseRefusal::off_the_scan,
            "The fit failed: the median scan point is " + formatLength (result.median_scan_to_mesh, unit) +
                " from the posed template, more than " + percent + " of its height (" + formatLength (limit, unit) +
                "). Is the scan one person, cropped from the room?");
    return;
  }
  if (template_mesh && !acceptBodyShape (options, *template_mesh, result))
    return;
  result.vertex_scan_distance = v.vertex_scan_distance;
  result.vertex_supported = v.vertex_supported;
  result.support_distance = v.support_distance;
  result.supported_fraction = v.supported_fraction;
  if (template_mesh)
    result.extremity_support = extremitySupport (*template_mesh, v.vertex_supported, result.template_extremities.position);
  // Only a margin against a posed competitor is gated: with a single reading the confidence is the
  // labelling's, which its own acceptance gate has judged. A kept reading that breaks the body's
  // front/back structure, or leaves a region of the scan unexplained, is gated with or without
  // competitors.
  std::string why;
  char text[200];
  const auto& tip_index = result.template_extremities.index;
  const bool labelled = std::find (tip_index.begin (), tip_index.end (), -1) == tip_index.end ();
  if (template_mesh && options.acceptance.check_front_back && labelled)
  {
    // On the kept reading's MVC image (the detail step moves the surface, not the limbs).
    const bool chose = result.choice.chosen >= 0;
    result.front_back = checkFrontBack (
        *frontBackStructureOf (*template_mesh, result.template_extremities.position), template_mesh->vertices,
        chose ? result.choice.outcomes[static_cast<std::size_t> (result.choice.chosen)].posed_template.vertices : result.posed.vertices);
    if (!result.front_back.reversed_part.empty ())
      why = result.front_back.reason + ": the body, or part of it, is posed facing backwards";
  }
  if (why.empty () && result.competitor_swap_mask >= 0 && result.pose_confidence < options.acceptance.min_pose_confidence)
  {
    std::snprintf (text, sizeof (text), "(confidence %.2f < %.2f)", result.pose_confidence,
                   options.acceptance.min_pose_confidence);
    why = "the reading with " + swapName (result.competitor_swap_mask) + " explains the scan almost as well as the kept one " + text;
  }
  else if (why.empty () && result.unexplained_region > options.acceptance.max_unexplained_region)
  {
    std::snprintf (text, sizeof (text),
                   "%.1f %% of the scan lies in regions off the posed surface (more than a hand's %.1f %%)",
                   100.0 * result.unexplained_region, 100.0 * options.acceptance.max_unexplained_region);
    why = std::string (text) + ": a part is posed off its data";
  }
  if (!why.empty ())
  {
    result.uncertain = true;
    if (options.acceptance.refuse_uncertain)
    {
      refuse (result, PoseRefusal::uncertain,
              "Refused: the pose is uncertain: " + why +
                  ". A view that shows the face and the feet, or a pose with the limbs apart, would help.");
      return;
    }
    result.warnings.push_back ("the pose is UNCERTAIN: " + why + "; it may be mirrored, turned 180 degrees or have a part off its data");
  }
  result.status = PoseStatus::posed;
  result.refusal = PoseRefusal::none;
}

/** The flow's parameters with the pre-alignment scale the options ask for. */
/** What a posed reading leaves unexplained (PoseVerification::unexplained_region_fraction), on its
  * MVC image: the detail step would hide it. */
double
unexplainedRegion (const HypothesisOutcome& outcome, const Eigen::MatrixX3d& scan)
{
  PoseVerificationParameters evidence;
  evidence.normal_neighbours = 0;
  return verifyPose (outcome.posed_template, scan, outcome.flow.elastic_energy, evidence).unexplained_region_fraction;
}

GradientFlowParameters
flowParameters (const PoseOptions& options, double extremity_scale)
{
  GradientFlowParameters flow = options.flow;
  flow.pre_alignment.scale = options.scale == PreAlignmentScale::fixed ? options.fixed_scale
                             : options.scale == PreAlignmentScale::umeyama ? 0.0
                                                                           : extremity_scale;
  return flow;
}

/** Poses the primaries and keeps the chosen one's pose, with the surface detail, in result. */
void
poseChosen (const TemplateBundle& bundle, const Eigen::MatrixX3d& source, const std::vector<PoseHypothesis>& primaries,
            const PoseOptions& options, double extremity_scale, PoseResult& result)
{
  HypothesisPosingContext context;
  context.bundle = &bundle;
  context.source = &source;
  context.scan = &result.scan;
  context.flow = flowParameters (options, extremity_scale);
  context.policy = options.policy;
  context.scorer = options.scorer ? options.scorer : HypothesisScorer (elasticFitScore);
  context.on_iteration = options.on_iteration;
  context.race = options.race;
  result.pre_alignment_scale = context.flow.pre_alignment.scale;
  result.choice = poseHypotheses (context, primaries);
  if (result.choice.chosen < 0)
    return;
  const HypothesisOutcome& kept = result.choice.outcomes[static_cast<std::size_t> (result.choice.chosen)];
  // The confidence: the margin of the choice over the best competing reading (doc/verification.md).
  result.pose_confidence = result.confidence;
  const auto& fits = result.choice.fits;
  double competitor = std::numeric_limits<double>::infinity ();
  for (std::size_t h = 0; h < fits.size (); ++h)
    if (fits[h].posed && static_cast<int> (h) != result.choice.chosen_primary && fits[h].score < competitor)
    {
      competitor = fits[h].score;
      result.competitor_swap_mask = fits[h].swap_mask;
    }
  if (result.competitor_swap_mask >= 0)
    result.pose_confidence =
        hypothesisConfidence (fits[static_cast<std::size_t> (result.choice.chosen_primary)].score, competitor);
  result.unexplained_region = unexplainedRegion (kept, result.scan);
  result.flow = kept.flow;
  result.converged = kept.flow.converged;
  result.posed = kept.posed_template;
  result.correspondences = primaries[static_cast<std::size_t> (result.choice.chosen_primary)].correspondences.pairs;
  result.posed_control.faces = bundle.control_mesh.faces;
  result.posed_control.vertices = kept.flow.positions.topRows (bundle.volume.num_surface_vertices);
  if (options.detail.rounds > 0)
    fitSurfaceDetail (result.posed, result.scan, options.detail);
  result.posed_height = boundingBoxExtent (result.posed.vertices).maxCoeff ();
  if (result.flow.inverted_tetrahedra > 0)
    PCL_WARN ("[autopose::poseTemplate] %d inverted control tetrahedra at the end (of %ld)\n", result.flow.inverted_tetrahedra,
              static_cast<long> (bundle.volume.numTetrahedra ()));
  if (!result.converged)
    PCL_WARN ("[autopose::poseTemplate] not converged within %d iterations per stage\n", options.flow.explicit_flow.max_iterations_per_stage);
}

/** Refuses a scan of several separate bodies (findSeparateBodies); true when refused. */
bool
refuseSeparateBodies (const Cloud& target, const PoseOptions& options, PoseResult& result)
{
  const SeparateBodies bodies = findSeparateBodies (target, kSimilarBodyFraction);
  if (bodies.num_bodies <= 1)
    return false;
  refuse (result, PoseRefusal::not_a_body, "Refused: " + named ("the scan", options.scan_name) + ": " + bodies.message + ".");
  return true;
}

/** Tracking: the flow from the warm start's cage (no labelling, no hypotheses), the detail step,
  * the acceptance. Its unexplained region comes from the acceptance's verification of the final
  * surface, not from a second one of the MVC image as on a pipeline frame: a tracked frame's
  * scan is verified once (a third of its time each), and a tracked part off its data by more than
  * the detail step's reach (2 % of the body size) still shows. The separate-bodies test runs only when the tracked pose leaves enough of the
  * scan unexplained to hold another body: one posed body explains its own points, and another of
  * kSimilarBodyFraction of its size would be at least a fraction f / (1 + f) of the scan, 23 %,
  * unexplained; half of that leaves room for a pose drawn partly onto it. */
void
poseTracked (const TemplateBundle& bundle, const PoseOptions& options, const Cloud& target, PoseResult& result)
{
  const WarmStart& warm = options.warm_start;
  if (warm.control_volume.rows () != bundle.volume.numVertices () || warm.control_volume.cols () != 3)
    throw InputError ("poseTemplate: the warm start has " + std::to_string (warm.control_volume.rows ()) +
                      " control volume vertices, the template bundle " + std::to_string (bundle.volume.numVertices ()) +
                      " (seed it with PoseResult::warmStart of a posing with the same bundle)");
  result.tracked = true;
  auto start = Clock::now ();
  HypothesisPosingContext context;
  context.bundle = &bundle;
  context.scan = &result.scan;
  context.flow = options.flow;
  context.on_iteration = options.on_iteration;
  const HypothesisOutcome outcome = poseFromInitialState (context, warm.control_volume, warm.pre_alignment);
  if (!outcome.posed)
  {
    result.stage_times.push_back ({"gradient flow + MVC", msSince (start)});
    refuse (result, PoseRefusal::flow_failed, "Tracking failed: " + outcome.error + ".");
    return;
  }
  result.flow = outcome.flow;
  result.converged = outcome.flow.converged;
  result.posed = outcome.posed_template;
  result.pre_alignment_scale = outcome.flow.scale;
  result.posed_control.faces = bundle.control_mesh.faces;
  result.posed_control.vertices = outcome.flow.positions.topRows (bundle.volume.num_surface_vertices);
  if (options.detail.rounds > 0)
    fitSurfaceDetail (result.posed, result.scan, options.detail);
  result.posed_height = boundingBoxExtent (result.posed.vertices).maxCoeff ();
  result.stage_times.push_back ({"gradient flow + MVC", msSince (start)});
  start = Clock::now ();
  accept (options, result, &bundle.template_mesh);
  if (result.status == PoseStatus::posed)
  {
    const double unexplained = (result.scan_to_mesh.array () > result.support_distance).cast<double> ().mean ();
    if (unexplained > 0.5 * kSimilarBodyFraction / (1.0 + kSimilarBodyFraction))
      refuseSeparateBodies (target, options, result);
  }
  result.stage_times.push_back ({"acceptance", msSince (start)});
}

} // namespace

WarmStart
PoseResult::warmStart () const
{
  WarmStart w;
  w.control_volume = flow.positions;
  w.pre_alignment = flow.pre_alignment;
  return w;
}

PoseOptions
trackingOptions (const PoseOptions& base, const WarmStart& warm)
{
  PoseOptions options = base;
  options.warm_start = warm;
  options.flow.plastic.rounds = 0;
  options.flow.explicit_flow.creep_from_iteration = 100;
  // The warm start's rest is the template's, its stretch within +-5 % and its volume kept (the
  // material's Poisson ratio): a frame's change is motion, not shape, and a rest that took each
  // previous pose's plastic shape would carry every frame's error into the next one.
  options.flow.plastic.min_stretch = kTrackingRestStretch.first;
  options.flow.plastic.max_stretch = kTrackingRestStretch.second;
  options.flow.plastic.poisson_ratio = -1.0;
  // A frame's flow is cut at kTrackingIterations: one still moving then is continued by the next frame.
  options.flow.explicit_flow.max_iterations_per_stage = std::min (options.flow.explicit_flow.max_iterations_per_stage, kTrackingIterations);
  return options;
}

PoseOptions
trackingOptions (const PoseOptions& base, const PoseResult& previous)
{
  return trackingOptions (base, previous.warmStart ());
}

const CorrespondenceHypothesisFit*
PoseResult::chosenFit () const
{
  return choice.chosen_primary >= 0 ? &choice.fits[static_cast<std::size_t> (choice.chosen_primary)] : nullptr;
}

int
PoseResult::chosenSwapMask () const
{
  const CorrespondenceHypothesisFit* fit = chosenFit ();
  return fit && choice.fits.size () > 1 ? fit->swap_mask : 0;
}

void
savePosedTemplatePLY (const std::string& path, const PoseResult& result)
{
  if (result.vertex_supported.size () != static_cast<std::size_t> (result.posed.numVertices ()) ||
      result.vertex_scan_distance.size () != result.posed.numVertices ())
  {
    saveMeshPLY (path, result.posed);
    return;
  }
  Eigen::VectorXd flags (result.posed.numVertices ());
  for (Eigen::Index i = 0; i < flags.size (); ++i)
    flags[i] = result.vertex_supported[static_cast<std::size_t> (i)];
  saveMeshPLYWithVertexProperties (path, result.posed,
                                   {{"supported", flags, true}, {"scan_distance", result.vertex_scan_distance, false}});
}

PoseResult
poseTemplate (const TemplateBundle& bundle, const pcl::PointCloud<pcl::PointXYZ>& scan, const PoseOptions& options)
{
  PoseResult result;
  result.scan_points_given = scan.size ();
  if (bundle.volume.numTetrahedra () == 0 || bundle.template_mesh.empty ())
    throw InputError ("poseTemplate: the template bundle has no control volume (loadOrBuildTemplateBundle)");
  if (scan.size () < 1000)
  {
    refuse (result, PoseRefusal::not_a_body,
            "Refused: " + named ("the scan", options.scan_name) + " has " + std::to_string (scan.size ()) +
                " points; a whole body needs at least 1000.");
    return result;
  }
  auto start = Clock::now ();
  Cloud::ConstPtr target = scan.size () > 1.5 * static_cast<double> (options.max_scan_points)
                               ? Cloud::ConstPtr (voxelDownSample (scan, options.max_scan_points))
                               : Cloud::ConstPtr (new Cloud (scan));
  result.scan = cloudToPoints (*target);
  if (!result.scan.allFinite ())
    throw InputError ("poseTemplate: the scan has NaN or infinite points (remove them first, e.g. pcl::removeNaNFromPointCloud)");
  if (!options.warm_start.empty ())
  {
    poseTracked (bundle, options, *target, result);
    return result;
  }
  if (refuseSeparateBodies (*target, options, result))
    return result;
  auto samples = std::make_shared<MeshSamples> (
      sampleMeshUniform (bundle.template_mesh, static_cast<std::size_t> (options.template_samples), options.sample_seed));
  result.samples = samples;
  const Correspondences corr = estimateCorrespondences (bundle.template_mesh, *samples, target, options, result);
  result.stage_times.push_back ({"correspondences", msSince (start)});
  const auto& template_tips = result.template_extremities.index;
  if (std::find (template_tips.begin (), template_tips.end (), -1) != template_tips.end ())
  {
    refuse (result, PoseRefusal::template_unusable,
            "The " + named ("template", options.template_name) + " is not usable: " + corr.message +
                ". A template must be a whole body in a rest pose (limbs apart, Y up).");
    return result;
  }
  if ((!corr.accepted && !result.side_undecided) || corr.primaries.empty () ||
      corr.primaries.front ().correspondences.pairs.size () < 4)
  {
    refuse (result, PoseRefusal::not_a_body,
            "Refused: " + named ("the scan", options.scan_name) + " does not show a whole body: " + corr.message +
                ". A scan must show the head and both feet, and the hands unless they rest against the body or are hidden.");
    return result;
  }

  start = Clock::now ();
  // The samples as the flow sees them: the cloud's float coordinates.
  const Eigen::MatrixX3d source = cloudToPoints (*pointsToCloud (samples->points));
  poseChosen (bundle, source, corr.primaries, options, corr.extremity_scale, result);
  result.stage_times.push_back ({"gradient flow + MVC", msSince (start)});
  if (result.choice.chosen < 0)
  {
    refuse (result, PoseRefusal::flow_failed, "Posing failed: " + result.choice.error + ".");
    return result;
  }
  start = Clock::now ();
  accept (options, result, &bundle.template_mesh);
  result.stage_times.push_back ({"acceptance", msSince (start)});
  return result;
}

} // namespace registration
} // namespace autopose

// autopose_benchmark_verification: does the pose verification score (pose_verification.h) tell a
// right pose from a wrong one where scan -> mesh cannot? Every simulated scan is posed with each
// of its labelling's four left/right variants (as labelled, hands swapped = an arm on the wrong
// side, feet swapped, both swapped = the body turned 180 degrees); each pose is judged against the
// simulator's truth and scored. Held-out poses are reported apart. Prints the tables and writes
// them to doc/benchmark_verification.md (doc/verification.md explains the score).
#include <autopose/common/command_line.h>
#include <autopose/common/default_template.h>
#include <autopose/common/text_io.h>
#include <autopose/common/triangle_mesh.h>
#include <autopose/registration/extrema_correspondence_estimation.h>
#include <autopose/registration/extremity_scale.h>
#include <autopose/registration/mesh_distance.h>
#include <autopose/registration/non_rigid_gradient_flow_registration.h>
#include <autopose/registration/pose_verification.h>
#include <autopose/simulation/depth_camera.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/scan_simulation.h>
#include <autopose/surface/mesh_sampling.h>
#include <autopose/surface/template_bundle.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <functional>
#include <limits>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace pcl::console;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Estimation = autopose::registration::ExtremaCorrespondenceEstimation<pcl::PointXYZ, pcl::PointXYZ>;
using Registration = autopose::registration::NonRigidGradientFlowRegistration<pcl::PointXYZ, pcl::PointXYZ>;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
/** The failure limit: a pose whose vertex error is above it is wrong. */
constexpr double kWrongMm = 30.0;

Eigen::Quaterniond
rotX (double deg)
{
  return Eigen::Quaterniond (Eigen::AngleAxisd (deg * kDeg, Eigen::Vector3d::UnitX ()));
}

/** A pose by name: the simulator's presets, "random<seed>", and kneeling variants built from
  * joint angles (thighs upright, shins back on the floor, feet pointed). */
autopose::Pose
poseByName (const autopose::PoseableTemplate& poseable, const std::string& name)
{
  if (name.rfind ("random", 0) == 0)
    return poseable.randomPose (std::stoull (name.substr (6)), 0.7);
  if (name.rfind ("kneel_", 0) != 0)
    return poseable.presetPose (name);
  autopose::Pose pose = name == "kneel_arms_up" ? poseable.presetPose ("arms_raised") : autopose::Pose ();
  if (name == "kneel_arms_forward")
  {
    pose.rotations[autopose::left_shoulder] = rotX (-85);
    pose.rotations[autopose::right_shoulder] = rotX (-85);
  }
  for (const int side : {0, 1})
  {
    pose.rotations[side == 0 ? autopose::left_hip : autopose::right_hip] = rotX (-5);
    pose.rotations[side == 0 ? autopose::left_knee : autopose::right_knee] = rotX (95);
    pose.rotations[side == 0 ? autopose::left_ankle : autopose::right_ankle] = rotX (55);
  }
  return pose;
}

struct Case
{
  std::string pose, cameras;
  int shape = 0;            ///< 0 the template's, 1 another person, else a seeded random person
  std::uint64_t seed = 1;   ///< rigid motion and noise
  bool held_out = false;    ///< decided nothing on it
  bool preset19 = false;    ///< held out: one of issue 19's presets made by the simulation module (-set issue19)
};

/** One posed hypothesis. */
struct Trial
{
  int mask = 0;
  bool posed = false, labelled_as = false;  ///< labelled_as: mask 0, the labelling the estimator chose
  bool labels_right = false;  ///< every labelled scan extremity within 0.1 x height of its template extremity's truth
  double vertex_mm = 0.0, scan_to_mesh_detail_mm = 0.0;
  autopose::registration::PoseVerification v;
};

struct Result
{
  Case c;
  std::string refused;  ///< the estimator's message when it labelled nothing
  double side_confidence = 0.0;
  bool accepted = false, side_undecided = false;  ///< the labelling as the estimator decided it
  std::array<double, 4> side_gap{};               ///< its margin against each variant
  std::vector<Trial> trials;
  double ms = 0.0;
};

const char*
maskName (int mask)
{
  static const char* names[] = {"as labelled", "hands swapped", "feet swapped", "turned 180"};
  return names[mask & 3];
}

Result
runCase (const Case& c, const autopose::PoseableTemplate& poseable, const std::shared_ptr<const autopose::TemplateBundle>& bundle,
         Estimation& est, const Cloud::Ptr& source)
{
  Result res;
  res.c = c;
  const auto t0 = std::chrono::steady_clock::now ();
  const autopose::ShapeVariation shape = c.shape == 0   ? autopose::ShapeVariation ()
                                         : c.shape == 1 ? autopose::ShapeVariation::anotherPerson ()
                                                        : autopose::ShapeVariation::random (static_cast<std::uint64_t> (c.shape));
  const autopose::TriangleMesh person = poseable.posed (poseByName (poseable, c.pose), shape);
  autopose::ScanOptions opt;
  opt.noise.sigma = c.cameras == "complete" ? 0.0 : 0.005;
  opt.seed = c.seed;
  opt.motion = autopose::randomRigidMotion (c.seed);
  const autopose::SimulatedScan sim = autopose::simulateScan (person, autopose::cameraPreset (c.cameras, person), opt);
  const Cloud::Ptr scan = autopose::scanToCloud (sim);
  const Eigen::MatrixX3d truth =
      ((sim.motion.linear () * person.vertices.transpose ()).colwise () + sim.motion.translation ()).transpose ();

  est.setInputTarget (scan);
  pcl::Correspondences corr;
  est.determineCorrespondences (corr);
  res.side_confidence = est.getTargetExtremities ().side_confidence;
  res.accepted = est.getTargetExtremities ().accepted;
  res.side_undecided = est.getTargetExtremities ().side_undecided;
  res.side_gap = est.getTargetExtremities ().side_gap;
  const double scale = autopose::registration::extremityScale (est.getMatcher ());
  for (int mask = 0; mask < 4; ++mask)
  {
    pcl::CorrespondencesPtr set (new pcl::Correspondences);
    est.determineSideVariantCorrespondences (mask, *set);
    if (set->size () < 4)
    {
      if (mask == 0)
        res.refused = est.getMessage ();
      break;
    }
    Registration reg;
    reg.setTemplateBundle (bundle);
    reg.setInputSource (source);
    reg.setInputTarget (scan);
    reg.setCorrespondences (set);
    autopose::registration::GradientFlowParameters gp = reg.getParameters ();
    gp.pre_alignment.scale = scale;
    reg.setParameters (gp);
    autopose::registration::SurfaceDetailParameters detail = reg.getSurfaceDetail ();
    const int detail_rounds = detail.rounds;
    detail.rounds = 0;  // verified on the cage's MVC image
    reg.setSurfaceDetail (detail);
    pcl::PolygonMesh out;
    reg.align (out);
    Trial t;
    t.mask = mask;
    {
      // The reading's labels against the truth: the scan point labelled e must lie near where the
      // template's extremity e landed (0.1 x height: a swap moves a tip by a shoulder or hip width or more).
      const double height = (truth.colwise ().maxCoeff () - truth.colwise ().minCoeff ()).maxCoeff ();
      double worst = 0.0;
      int labelled = 0;
      for (int e = 0; e < autopose::registration::kNumExtremities; ++e)
      {
        const int target = est.getTargetExtremities ().index[static_cast<std::size_t> (e)];
        const int vertex = est.getSourceVertex (poseable.restMesh (), est.getSourceExtremities ().index[static_cast<std::size_t> (e)]);
        if (target < 0 || vertex < 0)
          continue;
        ++labelled;
        const auto& q = (*scan)[static_cast<std::size_t> (target)];
        worst = std::max (worst, (Eigen::RowVector3d (q.x, q.y, q.z) - truth.row (vertex)).norm ());
      }
      t.labels_right = labelled >= 3 && worst < 0.1 * height;
    }
    t.labelled_as = mask == 0;
    t.posed = !out.polygons.empty ();
    if (t.posed)
    {
      const autopose::TriangleMesh& posed = reg.getPosedTemplate ();
      t.vertex_mm = 1000.0 * (posed.vertices - truth).rowwise ().norm ().mean ();
      const Eigen::MatrixX3d points = autopose::cloudToPoints (*scan);
      t.v = autopose::registration::verifyPose (posed, points, reg.getResult ().elastic_energy);
      autopose::TriangleMesh detailed = posed;
      detail.rounds = detail_rounds;
      autopose::registration::fitSurfaceDetail (detailed, points, detail);
      t.scan_to_mesh_detail_mm = 1000.0 * autopose::registration::pointToMeshDistances (detailed, points).mean ();
    }
    res.trials.push_back (t);
  }
  res.ms = std::chrono::duration<double, std::milli> (std::chrono::steady_clock::now () - t0).count ();
  return res;
}

std::vector<Case>
cases (const std::string& set)
{
  // Development poses (every decision was made on them) and held-out poses (none), each under the
  // camera set-ups listed; the person's shape cycles over the template's, another person and a
  // seeded random one; the rigid motion (any yaw) and the noise are seeded per case.
  const std::vector<std::pair<std::string, std::vector<std::string>>> dev = {
      {"kneel_arms_up", {"complete", "three"}}, {"arms_raised", {"complete", "three"}},
      {"walking", {"three", "front"}}, {"knee_raised", {"complete"}}};
  const std::vector<std::pair<std::string, std::vector<std::string>>> held = {
      {"kneel_arms_forward", {"complete", "three"}}, {"crouch", {"three"}}, {"t_pose", {"front"}},
      {"random7", {"complete"}}, {"random8", {"three"}}};
  std::vector<Case> out;
  if (set == "issue19")
  {
    // Issue 19's classes as the simulation module poses them (PoseableTemplate::hardPresetNames),
    // built apart from this tool's kneeling; complete and three-camera scans in turn.
    std::uint64_t seed = 201;
    int shape = 0;
    for (const std::string& pose : autopose::PoseableTemplate::hardPresetNames ())
    {
      Case c;
      c.pose = pose;
      c.cameras = seed % 2 == 1 ? "complete" : "three";
      c.shape = shape == 2 ? 1000 + static_cast<int> (seed) : shape;
      shape = (shape + 1) % 3;
      c.seed = seed++;
      c.held_out = c.preset19 = true;
      out.push_back (c);
    }
    return out;
  }
  std::uint64_t seed = 101;
  int shape = 0;
  for (int h = 0; h < 2; ++h)
    for (const auto& [pose, cams] : h == 0 ? dev : held)
      for (const auto& cam : cams)
      {
        Case c;
        c.pose = pose;
        c.cameras = cam;
        c.shape = shape == 2 ? 1000 + static_cast<int> (seed) : shape;
        shape = (shape + 1) % 3;
        c.seed = seed++;
        c.held_out = h == 1;
        if (set.empty () || (set == "dev") == !c.held_out)
          out.push_back (c);
      }
  return out;
}


/** Which trial a scorer keeps (least score among the posed), and its confidence against the next. */
struct Choice
{
  int kept = -1;
  double confidence = 0.0;
};

template <typename Score>
Choice
choose (const Result& r, Score score)
{
  Choice c;
  double best = 0.0, second = std::numeric_limits<double>::infinity ();
  for (std::size_t i = 0; i < r.trials.size (); ++i)
  {
    if (!r.trials[i].posed)
      continue;
    const double x = score (r.trials[i]);
    if (c.kept < 0 || x < best)
    {
      second = c.kept < 0 ? second : best;
      best = x;
      c.kept = static_cast<int> (i);
    }
    else
      second = std::min (second, x);
  }
  c.confidence = autopose::registration::hypothesisConfidence (best, second);
  return c;
}

/** A kept reading is right when its labels are right (a vertex error above 30 mm with the right
  * labels is the flow's inaccuracy, counted apart). */
bool
keptRight (const Result& r, const Choice& c)
{
  return c.kept >= 0 && r.trials[static_cast<std::size_t> (c.kept)].labels_right;
}

struct Scorer
{
  const char* name;
  std::function<double (const Trial&)> score;
};

std::vector<Scorer>
scorers ()
{
  return {{"scan -> mesh (after the detail step)", [] (const Trial& t) { return t.scan_to_mesh_detail_mm; }},
          {"scan -> mesh (MVC image)", [] (const Trial& t) { return t.v.scan_to_mesh; }},
          {"elastic x scan -> mesh (elasticFitScore)", [] (const Trial& t) { return t.v.elastic_energy * t.v.scan_to_mesh; }},
          {"verification score (verifyPose)", [] (const Trial& t) { return t.v.score; }}};
}

/** The separation table: per scorer and set, how often the reading with the right labels ranks first,
  * and what keeping the first with the confidence gate gives. */
std::string
separationTable (const std::vector<Result>& results)
{
  std::ostringstream out;
  out << "| score | set | scans with a right reading | right reading ranked first | accepted right (of which vertex mean > 30 mm) | "
         "refused (confidence < " << autopose::registration::kMinPoseConfidence << ") | accepted wrong reading | "
         "median confidence when right |\n|---|---|---|---|---|---|---|---|\n";
  for (const Scorer& scorer : scorers ())
    for (const bool held : {false, true})
    {
      int with_right = 0, first = 0, right = 0, refused = 0, wrong = 0, coarse = 0, scans = 0;
      std::vector<double> confidences;
      for (const Result& r : results)
      {
        if (r.c.held_out != held || r.trials.empty ())
          continue;
        ++scans;
        const bool has_right = std::any_of (r.trials.begin (), r.trials.end (), [] (const Trial& t) { return t.posed && t.labels_right; });
        const Choice c = choose (r, scorer.score);
        with_right += has_right;
        const bool labels = c.kept >= 0 && r.trials[static_cast<std::size_t> (c.kept)].labels_right;
        first += has_right && labels;
        if (labels)
          confidences.push_back (c.confidence);
        if (c.confidence < autopose::registration::kMinPoseConfidence)
          ++refused;
        else if (keptRight (r, c))
        {
          ++right;
          coarse += r.trials[static_cast<std::size_t> (c.kept)].vertex_mm > kWrongMm;
        }
        else
          ++wrong;
      }
      if (scans == 0)
        continue;
      std::sort (confidences.begin (), confidences.end ());
      char line[512];
      std::snprintf (line, sizeof (line), "| %s | %s | %d | %d | %d (%d) | %d | %d | %s |\n", scorer.name,
                     held ? "held out" : "development", with_right, first, right, coarse, refused, wrong,
                     confidences.empty () ? "-" : std::to_string (confidences[confidences.size () / 2]).substr (0, 4).c_str ());
      out << line;
    }
  return out.str ();
}

/** One row per scan: every reading's vertex error (labels right or not) and verification score
  * relative to the least, the kept one and its confidence. */
std::string
caseTable (const std::vector<Result>& results)
{
  std::ostringstream out;
  out << "| set | pose | cameras | shape | labelling (side confidence) | as labelled | hands swapped | feet swapped | "
         "turned 180 | kept | confidence | time |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Result& r : results)
  {
    if (r.trials.empty ())
    {
      out << "| " << (r.c.preset19 ? "issue 19 preset" : r.c.held_out ? "held out" : "dev") << " | " << r.c.pose << " | "
          << r.c.cameras << " | " << (r.c.shape == 0 ? "template" : r.c.shape == 1 ? "another person" : "random")
          << " | refused by the labelling | - | - | - | - | - | - | - |\n";
      continue;
    }
    const Choice c = choose (r, [] (const Trial& t) { return t.v.score; });
    double least = std::numeric_limits<double>::infinity ();
    for (const Trial& t : r.trials)
      if (t.posed)
        least = std::min (least, t.v.score);
    char head[256];
    std::snprintf (head, sizeof (head), "| %s | %s | %s | %s | %s (%.2f) |", r.c.preset19 ? "issue 19 preset" : r.c.held_out ? "held out" : "dev", r.c.pose.c_str (),
                   r.c.cameras.c_str (), r.c.shape == 0 ? "template" : r.c.shape == 1 ? "another person" : "random",
                   r.accepted ? "accepted" : r.side_undecided ? "side undecided" : "refused", r.side_confidence);
    out << head;
    for (int m = 0; m < 4; ++m)
    {
      const auto it = std::find_if (r.trials.begin (), r.trials.end (), [m] (const Trial& t) { return t.mask == m; });
      char cell[96];
      if (it == r.trials.end () || !it->posed)
        std::snprintf (cell, sizeof (cell), " - |");
      else
        std::snprintf (cell, sizeof (cell), " %.0f mm%s, x%.1f |", it->vertex_mm, it->labels_right ? "" : " (labels wrong)",
                       it->v.score / least);
      out << cell;
    }
    char tail[160];
    std::snprintf (tail, sizeof (tail), " %s%s | %.2f%s | %.0f s |\n",
                   c.kept < 0 ? "-" : maskName (r.trials[static_cast<std::size_t> (c.kept)].mask),
                   c.kept >= 0 && keptRight (r, c) ? "" : " **wrong**", c.confidence,
                   c.confidence < autopose::registration::kMinPoseConfidence ? " (refused)" : "", r.ms / 1000.0);
    out << tail;
  }
  return out.str ();
}

} // namespace

int
main (int argc, char** argv)
{
  if (find_switch (argc, argv, "-h"))
  {
    print_info ("Syntax: %s [-set dev|held_out|issue19] [-only pose] [-out doc/benchmark_verification.md]\n"
                "  Poses simulated scans of the default template with each left/right variant of their labelling\n"
                "  and prints the verification score beside the vertex error (doc/verification.md).\n", argv[0]);
    return 0;
  }
  static const autopose::CommandLineOptions command_line{{"-only", "-out", "-set"}, {}};
  const std::string bad = autopose::checkCommandLine (argc, argv, command_line);
  if (!bad.empty ())
  {
    print_error ("%s\n", bad.c_str ());
    return 1;
  }
  std::string only, out_path, set;
  parse_argument (argc, argv, "-set", set);
  parse_argument (argc, argv, "-only", only);
  parse_argument (argc, argv, "-out", out_path);
  if (!out_path.empty ())
  {
    const std::string why = autopose::checkOutputPath (out_path);
    if (!why.empty ())
    {
      print_error ("-out: %s\n", why.c_str ());
      return 1;
    }
  }
  const autopose::PoseableTemplate poseable = autopose::PoseableTemplate::fromDefaultTemplate ();
  const autopose::TriangleMesh& mesh = poseable.restMesh ();
  autopose::TemplateBundleOptions options;
  const auto bundle = std::make_shared<const autopose::TemplateBundle> (
      autopose::loadOrBuildTemplateBundle (mesh, autopose::defaultTemplateBundleCachePath (mesh, options), options));
  const autopose::MeshSamples samples = autopose::sampleMeshUniform (mesh, 20000, 42);
  const Cloud::Ptr source = autopose::pointsToCloud (samples.points);
  Estimation est;
  est.setSourceLocations (samples.locations);
  est.setInputSource (source);

  std::vector<Result> results;
  for (const Case& c : cases (set))
  {
    if (!only.empty () && c.pose != only)
      continue;
    results.push_back (runCase (c, poseable, bundle, est, source));
    const Result& r = results.back ();
    print_info ("%s %s %s shape %d seed %llu side conf %.2f %s, gaps %.2f %.2f %.2f (%.0f ms)%s\n",
                r.c.held_out ? "[held out]" : "[dev]", r.c.pose.c_str (), r.c.cameras.c_str (), r.c.shape,
                static_cast<unsigned long long> (r.c.seed), r.side_confidence,
                r.accepted ? "accepted" : r.side_undecided ? "side undecided" : "refused", r.side_gap[1], r.side_gap[2],
                r.side_gap[3], r.ms, r.refused.empty () ? "" : (" refused: " + r.refused).c_str ());
    for (const Trial& t : r.trials)
      print_info ("  %-14s vertex %6.1f mm | s2m %5.1f (detail %4.1f) mm  elastic %8.4g  covered %.3f  supported %.3f  "
                  "normals %.3f  near-miss %.3f  score %.4g\n",
                  maskName (t.mask), t.vertex_mm, 1000.0 * t.v.scan_to_mesh, t.scan_to_mesh_detail_mm, t.v.elastic_energy,
                  t.v.scan_covered, t.v.supported_fraction, t.v.normal_agreement, t.v.near_miss_fraction, t.v.score);
    std::fflush (stdout);
  }
  const std::string separation = separationTable (results), per_case = caseTable (results);
  print_info ("\n%s\n%s", separation.c_str (), per_case.c_str ());
  if (!out_path.empty ())
  {
    std::ostringstream doc;
    doc << "# Benchmark: pose verification\n\n"
        << "Written by `autopose_benchmark_verification" << (set.empty () ? "" : " -set " + set)
        << (only.empty () ? "" : " -only " + only) << " -out " << out_path << "` (doc/verification.md explains the score). "
        << "Each simulated scan of the default template (20,000 points; three cameras and one camera with sigma 5 mm "
           "noise; a random rigid motion with any yaw) is posed with each of its labelling's four left/right readings; "
           "a reading's labels are right when every labelled scan extremity lies within 0.1 x height of where its "
           "template extremity truly landed, and a kept reading is right when its labels are right and its vertex "
           "mean is at most 30 mm. The held-out poses decided nothing.\n\n"
        << "## Does the score rank the right reading first?\n\n" << separation
        << "\n## Every scan\n\nPer reading: vertex mean against the truth, and the verification score as a multiple "
           "of the least on that scan (x1.0 is the kept one).\n\n" << per_case;
    autopose::saveTextFile (out_path, doc.str ());
    print_info ("Wrote %s\n", out_path.c_str ());
  }
  return 0;
}

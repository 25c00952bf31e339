// autopose_benchmark_motion: the labelling and the posing on real human motion (the CMU clips of
// Debian's assimp-testmodels, retargeted onto the default template, doc/simulation.md) and on
// issue 19's presets, body shape cycled over three people, under four scan conditions. Counts
// right / refused / accepted wrong per class and condition; Boxing_Toes.bvh is held out (its own
// rows, decided nothing on). Prints the tables and writes them to doc/benchmark_motion.md.
#include <autopose/common/tool_main.h>
#include <autopose/common/command_line.h>
#include <autopose/common/cloud_io.h>
#include <autopose/common/default_template.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/progress.h>
#include <autopose/registration/extrema_correspondence_estimation.h>
#include <autopose/registration/pose_verification.h>
#include <autopose/registration/posing_pipeline.h>
#include <autopose/simulation/motion_retargeting.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/scan_simulation.h>
#include <autopose/surface/mesh_sampling.h>
#include <autopose/surface/template_bundle.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include "motion_dump.h"
#include "tool_run.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

using namespace pcl::console;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Estimation = autopose::registration::ExtremaCorrespondenceEstimation<pcl::PointXYZ, pcl::PointXYZ>;
using autopose::tools::finiteMedian;
using autopose::tools::fixedCell;

namespace {

const char* const kClips[] = {"01_01.bvh", "01_03.bvh", "Boxing_Toes.bvh"};
const char* const kHeldOut = "Boxing_Toes.bvh";

/** A scan condition of the issue. */
struct Condition
{
  std::string name, cameras;
  double sigma_mm;
};
const Condition kConditions[] = {
    {"complete", "complete", 0.0}, {"sigma8", "complete", 8.0}, {"three", "three", 0.0}, {"front", "front", 0.0}};

/** One scan to run. */
struct Case
{
  std::string group;  ///< clip file name, or the preset's name
  int frame = -1;     ///< clip frame (-1 for a preset)
  int shape = 0;      ///< 0 template, 1 another person, 2 ShapeVariation::random (3)
  const Condition* condition = nullptr;
  std::uint64_t seed = 1;
};

/** A posing's outcome. Uncertain: posed with poseTemplate's uncertainty warning (autopose_pose's
  * exit 3), so not silent; split by whether the pose is right. Wrong: accepted wrong with confidence. */
enum class Outcome
{
  right,
  uncertain_right,
  uncertain_wrong,
  refused,
  wrong
};

bool
isUncertain (Outcome o)
{
  return o == Outcome::uncertain_right || o == Outcome::uncertain_wrong;
}

struct Result
{
  Case c;
  Outcome outcome = Outcome::refused;
  std::string why;  ///< refusal message or the kind of wrong
  double vertex_mm = NAN;
  double ms = 0.0;
  double confidence = NAN;  ///< the pose's confidence (PoseResult::pose_confidence)
};

autopose::ShapeVariation
shapeOf (int k)
{
  if (k == 1)
    return autopose::ShapeVariation::anotherPerson ();
  if (k == 2)
    return autopose::ShapeVariation::random (3);
  return autopose::ShapeVariation ();
}

/** The scanned person, its scan and the truth (template vertex i in the scan frame). */
struct Scan
{
  Cloud::Ptr cloud;
  Eigen::MatrixX3d clean;       ///< noise-free scan points
  autopose::TriangleMesh truth;
  double height = 1.0;
};

Scan
simulate (const autopose::PoseableTemplate& poseable, const autopose::Pose& pose, const Case& c)
{
  const autopose::TriangleMesh person = poseable.posed (pose, shapeOf (c.shape));
  autopose::ScanOptions opt;  // 20,000 points, as the other benchmarks
  opt.noise.sigma = c.condition->sigma_mm / 1000.0;
  opt.seed = c.seed;
  opt.motion = autopose::randomRigidMotion (c.seed);
  const autopose::SimulatedScan sim = autopose::simulateScan (person, autopose::cameraPreset (c.condition->cameras, person), opt);
  Scan s;
  s.cloud = autopose::scanToCloud (sim);
  s.clean = sim.clean_points;
  s.truth = person;
  s.truth.vertices = ((sim.motion.linear () * person.vertices.transpose ()).colwise () + sim.motion.translation ()).transpose ();
  s.height = person.vertices.col (1).maxCoeff () - person.vertices.col (1).minCoeff ();
  return s;
}

/** The labelling as autopose_pose makes it (20,000 template samples, library defaults). */
struct Labelling
{
  bool accepted = false;
  std::string message;
  pcl::CorrespondencesPtr corr{new pcl::Correspondences};
  std::vector<pcl::CorrespondencesConstPtr> variants;
  std::vector<int> masks;
  autopose::registration::LabelledExtremities scan_tips, template_tips;
};

/** est: one estimator for every scan, its source set once, so that the template is analysed once. */
Labelling
label (Estimation& est, const Cloud::Ptr& scan)
{
  Labelling l;
  est.setInputTarget (scan);
  est.determineCorrespondences (*l.corr);
  l.message = est.getMessage ();
  l.scan_tips = est.getTargetExtremities ();
  l.template_tips = est.getSourceExtremities ();
  est.determineSideHypotheses (l.variants, l.masks, 0.0);
  if (!l.variants.empty () && l.corr->empty ())
    *l.corr = *l.variants.front ();
  l.accepted = !l.variants.empty () || (l.scan_tips.accepted && l.corr->size () >= 4);
  return l;
}

/** Right when every labelled extremity is within 5 % of the height of its truth and each hand
  * and foot is nearer its own side's truth (autopose_benchmark_correspondence's rule). */
std::string
labellingError (const Labelling& l, const autopose::MeshSamples& samples, const Scan& s)
{
  const std::vector<autopose::SurfaceLocation> tips = [&] {
    std::vector<autopose::SurfaceLocation> t;
    for (int e = 0; e < 5; ++e)
      t.push_back (samples.locations[static_cast<std::size_t> (l.template_tips.index[static_cast<std::size_t> (e)])]);
    return t;
  }();
  const Eigen::MatrixX3d truth = autopose::locationsToPoints (s.truth, tips);
  auto err = [&] (int label, int truth_label) {
    return (s.clean.row (l.scan_tips.index[static_cast<std::size_t> (label)]) - truth.row (truth_label)).norm ();
  };
  for (int e = 0; e < 5; ++e) {
    if (l.scan_tips.index[static_cast<std::size_t> (e)] < 0)
      continue;  // missing (a partial labelling): not an error
    // On the other side: nearer the twin's truth, and off its own (joined hands are a few
    // centimetres apart: either label is right there).
    const int twin = e == 0 ? 0 : (e % 2 == 1 ? e + 1 : e - 1);
    if (e > 0 && err (e, twin) < err (e, e) && err (e, e) > 0.05 * s.height)
      return std::string (autopose::registration::extremityName (e)) + " on the other side";
    if (err (e, e) > 0.05 * s.height)
      return std::string (autopose::registration::extremityName (e)) + " off by " + std::to_string (static_cast<int> (1000 * err (e, e))) + " mm";
  }
  return "";
}

/** Rotation angle (degrees) between the truth's and the pose's trunk (best rigid fit of the
  * trunk vertices): above 90, the body is turned round. */
double
trunkTurn (const autopose::TriangleMesh& posed, const autopose::TriangleMesh& truth, const std::vector<int>& dom)
{
  std::vector<Eigen::Index> trunk;
  for (Eigen::Index v = 0; v < posed.numVertices (); ++v)
    if (dom[static_cast<std::size_t> (v)] == autopose::spine || dom[static_cast<std::size_t> (v)] == autopose::chest)
      trunk.push_back (v);
  Eigen::Matrix3Xd a (3, static_cast<Eigen::Index> (trunk.size ())), b (3, static_cast<Eigen::Index> (trunk.size ()));
  for (std::size_t k = 0; k < trunk.size (); ++k) {
    a.col (static_cast<Eigen::Index> (k)) = truth.vertices.row (trunk[k]).transpose ();
    b.col (static_cast<Eigen::Index> (k)) = posed.vertices.row (trunk[k]).transpose ();
  }
  const Eigen::Matrix4d t = Eigen::umeyama (a, b, false);
  return Eigen::AngleAxisd (Eigen::Matrix3d (t.topLeftCorner<3, 3> ())).angle () * 180.0 / M_PI;
}

std::string
caseName (const Case& c)
{
  return c.group + (c.frame >= 0 ? " frame " + std::to_string (c.frame) : "") + " shape " + std::to_string (c.shape) + " " +
         c.condition->name;
}

/** A posed mesh against the truth: empty when right, else the kind of wrong. Right: vertex mean
  * <= 30 mm, not turned round (trunk > 90 deg off), not mirrored (both tips of a pair nearer the
  * other side's truth and off their own by > 5 % of the height: joined hands are right either way). */
std::string
judge (const autopose::TriangleMesh& posed, const Scan& s, const std::vector<int>& dom, const autopose::TemplateExtremities& tips,
       double& vertex_mm)
{
  vertex_mm = 1000.0 * (posed.vertices - s.truth.vertices).rowwise ().norm ().mean ();
  const double turn = trunkTurn (posed, s.truth, dom);
  auto d = [&] (int a, int b) { return (posed.vertices.row (a) - s.truth.vertices.row (b)).norm (); };
  auto swapped = [&] (int left, int right) {
    return d (left, right) < d (left, left) && d (right, left) < d (right, right) &&
           std::max (d (left, left), d (right, right)) > 0.05 * s.height;
  };
  const bool hands_swapped = swapped (tips.left_hand, tips.right_hand);
  const bool feet_swapped = swapped (tips.left_foot, tips.right_foot);
  if (turn > 90.0)
    return "turned round (" + std::to_string (static_cast<int> (turn)) + " deg)";
  if (hands_swapped || feet_swapped)
    return std::string ("mirrored: ") + (hands_swapped ? "hands " : "") + (feet_swapped ? "feet" : "");
  if (vertex_mm > 30.0)
    return "vertex mean > 30 mm";
  return "";
}

/** -dump: the scan, the truth and every posed reading's MVC image of one case, and a CSV row per
  * reading with its verification evidence and its error against the truth (for the analysis of
  * doc/benchmark_motion.md's wrong poses; files in the build folder, never in git; the columns: motion_dump.h). */
void
dumpReadings (const std::string& dir, const std::string& name, const Scan& s, const autopose::registration::PoseResult& result,
              const std::vector<int>& dom, const autopose::TemplateExtremities& tips)
{
  namespace reg = autopose::registration;
  const std::string base = dir + "/" + autopose::tools::dumpFileName (name);
  autopose::saveCloudPCD (base + "_scan.pcd", *s.cloud);
  autopose::saveMeshPLY (base + "_truth.ply", s.truth);
  std::ofstream csv (dir + "/readings.csv", std::ios::app);
  const Eigen::MatrixX3d scan = autopose::cloudToPoints (*s.cloud);
  for (std::size_t h = 0; h < result.choice.outcomes.size (); ++h) {
    const reg::HypothesisOutcome& o = result.choice.outcomes[h];
    if (!o.posed)
      continue;
    autopose::saveMeshPLY (base + "_reading" + std::to_string (h) + ".ply", o.posed_template);
    double vertex_mm = NAN;
    const std::string why = judge (o.posed_template, s, dom, tips, vertex_mm);
    const reg::PoseVerification v = reg::verifyPose (o.posed_template, scan, o.flow.elastic_energy);
    csv << name << "," << h << "," << reg::hypothesisKindName (result.choice.hypotheses[h].kind) << ","
        << result.choice.hypotheses[h].swap_mask << "," << (static_cast<int> (h) == result.choice.chosen) << "," << o.score << ","
        << v.score << "," << v.elastic_energy << "," << v.scan_to_mesh << "," << v.scan_covered << "," << v.near_miss_fraction << ","
        << v.supported_fraction << "," << v.normal_agreement << "," << vertex_mm << "," << (why.empty () ? "right" : why) << ","
        << result.pose_confidence << "," << result.uncertain << ","
        << (h < result.choice.checkpoint_scores.size () ? result.choice.checkpoint_scores[h][0] : NAN) << ","
        << (h < result.choice.checkpoint_scores.size () ? result.choice.checkpoint_scores[h][1] : NAN) << "\n";
  }
}

/** -hypotheses full|race: how the readings compete (PoseOptions::race; default: the library's). */
autopose::registration::HypothesisSchedule hypothesis_schedule = autopose::registration::PoseOptions ().race.schedule;
/** -recheck_across: CorrespondenceRejectionParameters::recheck_across_surface (default: the library's). */
bool recheck_across = autopose::registration::GradientFlowParameters ().rejection.recheck_across_surface;

/** The posing as autopose_pose runs it (the library's poseTemplate, default options); the
  * outcome against the truth. */
void
pose (const autopose::TemplateBundle& bundle, const Scan& s, const std::vector<int>& dom,
      const autopose::TemplateExtremities& tips, const std::string& dump_dir, Result& r)
{
  autopose::registration::PoseOptions options;
  options.race.schedule = hypothesis_schedule;
  options.flow.rejection.recheck_across_surface = recheck_across;
  options.race.measure_both = !dump_dir.empty ();  // the race's evidence, in readings.csv
  const autopose::registration::PoseResult result = autopose::registration::poseTemplate (bundle, *s.cloud, options);
  if (!dump_dir.empty ())
    dumpReadings (dump_dir, caseName (r.c), s, result, dom, tips);
  if (result.status != autopose::registration::PoseStatus::posed) {
    r.outcome = Outcome::refused;
    r.why = result.reason;
    return;
  }
  r.confidence = result.pose_confidence;
  r.why = judge (result.posed, s, dom, tips, r.vertex_mm);
  if (result.uncertain)
    r.outcome = r.why.empty () ? Outcome::uncertain_right : Outcome::uncertain_wrong;
  else
    r.outcome = r.why.empty () ? Outcome::right : Outcome::wrong;
}

/** -dump: one row per posed case in cases.csv: its name and outcome (right, uncertain, refused, WRONG). */
void
dumpOutcome (const std::string& dir, const Result& r)
{
  std::ofstream csv (dir + "/cases.csv", std::ios::app);
  csv << caseName (r.c) << ","
      << (r.outcome == Outcome::right ? "right" : r.outcome == Outcome::refused ? "refused" : isUncertain (r.outcome) ? "uncertain" : "WRONG")
      << "\n";
}

}  // namespace

namespace {

void
printHelp (const char* name)
{
  print_info ("Syntax is: %s [options]\n", name);
  print_info ("  The labelling and the posing on real motion (the three CMU clips, retargeted) and on issue 19's\n"
              "  nine presets, body shape cycled over 3 people; per class and condition: right / refused / accepted\n"
              "  wrong, median vertex error, time. Boxing_Toes.bvh is held out (its own rows). Writes the tables to\n"
              "  doc/benchmark_motion.md. The full run (every 5th frame labelled, every 50th posed, all conditions)\n"
              "  simulates ~8,500 scans and poses ~930: many hours on 2 cores; choose a subset with the options.\n");
  print_info ("     -clips dir          = folder of 01_01.bvh, 01_03.bvh, Boxing_Toes.bvh (default: "); print_value ("/usr/share/assimp/models/BVH"); print_info (")\n");
  print_info ("     -label_stride n     = label every n-th frame of each clip (default: "); print_value ("5"); print_info (")\n");
  print_info ("     -pose_stride n      = pose every n-th frame, a multiple of -label_stride; 0 = no posing (default: "); print_value ("50"); print_info (")\n");
  print_info ("     -conditions list    = comma-separated: complete, sigma8, three, front (default: all four)\n");
  print_info ("     -pose_conditions list = conditions of the posing part (default: as -conditions)\n");
  print_info ("     -presets 0/1        = include the nine presets x 3 shapes (default: "); print_value ("1"); print_info (")\n");
  print_info ("     -pose_presets 0/1   = pose them too (default: "); print_value ("1"); print_info (")\n");
  print_info ("     -pose_preset_shapes n = pose the presets in the first n shapes only, 1..3 (default: "); print_value ("3"); print_info (")\n");
  print_info ("     -recheck_across = the re-check by the residual across the posed surface (doc/posing.md)\n");
  print_info ("     -hypotheses full|race = every left/right reading posed to the end, or raced (doc/posing.md; default: the library's)\n");
  print_info ("     -dump dir           = also write every posed case's scan, truth and readings there, with readings.csv and\n"
              "                           cases.csv (for autopose_benchmark_motion_readings)\n");
  print_info ("     -o file.md          = output (default: "); print_value ("doc/benchmark_motion.md"); print_info (" of the source tree)\n");
  print_info ("     -h                  = this help\n");
}

std::vector<const Condition*>
parseConditions (const std::string& list, std::string& bad)
{
  std::vector<const Condition*> out;
  std::stringstream in (list);
  std::string name;
  while (std::getline (in, name, ',')) {
    const Condition* found = nullptr;
    for (const Condition& c : kConditions)
      if (c.name == name)
        found = &c;
    if (!found)
      bad = name;
    else
      out.push_back (found);
  }
  return out;
}

bool
contains (const std::vector<const Condition*>& v, const Condition* c)
{
  return std::find (v.begin (), v.end (), c) != v.end ();
}

/** Row groups of the tables: each clip, the CMU pair, the held-out clip, the presets. */
std::vector<std::pair<std::string, std::function<bool (const Case&)>>>
rowGroups (bool per_preset)
{
  std::vector<std::pair<std::string, std::function<bool (const Case&)>>> g;
  g.emplace_back ("01_01.bvh", [] (const Case& c) { return c.group == "01_01.bvh"; });
  g.emplace_back ("01_03.bvh", [] (const Case& c) { return c.group == "01_03.bvh"; });
  g.emplace_back ("**CMU 01_01 + 01_03**", [] (const Case& c) { return c.group == "01_01.bvh" || c.group == "01_03.bvh"; });
  g.emplace_back ("**Boxing_Toes.bvh (held out)**", [] (const Case& c) { return c.group == kHeldOut; });
  g.emplace_back ("**presets (9 x 3 shapes)**", [] (const Case& c) { return c.frame < 0; });
  if (per_preset)
    for (const auto& name : autopose::PoseableTemplate::hardPresetNames ())
      g.emplace_back (name, [name] (const Case& c) { return c.group == name; });
  return g;
}

std::string
table (const std::vector<Result>& results, const std::vector<const Condition*>& conditions, bool posing)
{
  std::ostringstream md;
  md << "| class | condition | cases | right | " << (posing ? "uncertain (of them wrong) | " : "") << "refused | accepted wrong | "
     << (posing ? "median vertex mm | " : "") << "median ms |\n|---|---|---|---|---|---|" << (posing ? "---|---|" : "") << "---|\n";
  for (const auto& group : rowGroups (posing))
    for (const Condition* cond : conditions) {
      int n = 0, right = 0, uncertain = 0, uncertain_wrong = 0, refused = 0, wrong = 0;
      std::vector<double> vertex, ms;
      for (const Result& r : results)
        if (r.c.condition == cond && group.second (r.c)) {
          ++n;
          right += r.outcome == Outcome::right;
          uncertain += isUncertain (r.outcome);
          uncertain_wrong += r.outcome == Outcome::uncertain_wrong;
          refused += r.outcome == Outcome::refused;
          wrong += r.outcome == Outcome::wrong;
          vertex.push_back (r.vertex_mm);
          ms.push_back (r.ms);
        }
      if (n == 0)
        continue;
      auto pc = [n] (int k) { return std::to_string (k) + " (" + fixedCell (100.0 * k / n, 0) + " %)"; };
      md << "| " << group.first << " | " << cond->name << " | " << n << " | " << pc (right) << " | "
         << (posing ? pc (uncertain) + " (" + std::to_string (uncertain_wrong) + ") | " : "") << pc (refused) << " | "
         << pc (wrong) << " | " << (posing ? fixedCell (finiteMedian (vertex), 1) + " | " : "") << fixedCell (finiteMedian (ms), posing ? 0 : 1) << " |\n";
    }
  return md.str ();
}

/** The targets against the CMU clips and the held-out clip (and the presets). */
std::string
summary (const std::vector<Result>& results, bool posing)
{
  struct Share { int n = 0, wrong = 0, refused = 0, uncertain = 0, uncertain_wrong = 0; std::vector<double> vertex; };
  auto collect = [&] (const std::function<bool (const Case&)>& in_class, const std::vector<std::string>& conds) {
    Share s;
    for (const Result& r : results)
      if (in_class (r.c) && std::find (conds.begin (), conds.end (), r.c.condition->name) != conds.end ()) {
        ++s.n;
        s.wrong += r.outcome == Outcome::wrong;
        s.refused += r.outcome == Outcome::refused;
        s.uncertain += isUncertain (r.outcome);
        s.uncertain_wrong += r.outcome == Outcome::uncertain_wrong;
        if (r.outcome != Outcome::refused)
          s.vertex.push_back (r.vertex_mm);
      }
    return s;
  };
  auto pc = [] (int k, int n) { return n > 0 ? fixedCell (100.0 * k / n, 1) + " % (" + std::to_string (k) + "/" + std::to_string (n) + ")" : std::string ("-"); };
  const std::vector<std::pair<std::string, std::function<bool (const Case&)>>> classes = {
      {"CMU 01_01 + 01_03", [] (const Case& c) { return c.group == "01_01.bvh" || c.group == "01_03.bvh"; }},
      {"Boxing_Toes (held out)", [] (const Case& c) { return c.group == kHeldOut; }},
      {"presets", [] (const Case& c) { return c.frame < 0; }}};
  std::ostringstream md;
  md << "| target | CMU 01_01 + 01_03 | Boxing_Toes (held out) | presets |\n|---|---|---|---|\n";
  auto line = [&] (const std::string& name, const std::function<std::string (const Share&)>& cell, const std::vector<std::string>& conds) {
    md << "| " << name;
    for (const auto& c : classes)
      md << " | " << cell (collect (c.second, conds));
    md << " |\n";
  };
  const std::vector<std::string> all = {"complete", "sigma8", "three", "front"};
  line (posing ? "accepted wrong (confident) <= 1 % overall" : "accepted wrong <= 1 % overall",
        [&] (const Share& s) { return pc (s.wrong, s.n); }, all);
  if (posing) {
    line ("uncertain (posed with the warning, exit 3), all conditions", [&] (const Share& s) { return pc (s.uncertain, s.n); }, all);
    line ("of them wrong (the warning was due)", [&] (const Share& s) { return pc (s.uncertain_wrong, s.uncertain); }, all);
  }
  line ("refused <= 5 %, complete (clean, sigma 8) and three cameras", [&] (const Share& s) { return pc (s.refused, s.n); }, {"complete", "sigma8", "three"});
  line ("refused <= 20 %, one camera", [&] (const Share& s) { return pc (s.refused, s.n); }, {"front"});
  if (posing) {
    line ("median vertex <= 15 mm, complete (clean and sigma 8)", [&] (const Share& s) { return fixedCell (finiteMedian (s.vertex), 1) + " mm"; }, {"complete", "sigma8"});
    line ("median vertex <= 20 mm, three cameras", [&] (const Share& s) { return fixedCell (finiteMedian (s.vertex), 1) + " mm"; }, {"three"});
  }
  return md.str ();
}


std::string
wrongList (const std::vector<Result>& results, Outcome which = Outcome::wrong)
{
  std::ostringstream md;
  int shown = 0;
  for (const Result& r : results)
    if ((r.outcome == which || (which == Outcome::uncertain_right && isUncertain (r.outcome))) && shown++ < 40)
      md << "- " << caseName (r.c) << ": " << (r.why.empty () ? "right" : r.why)
         << (std::isfinite (r.vertex_mm) ? ", vertex mean " + fixedCell (r.vertex_mm, 1) + " mm" : "")
         << (std::isfinite (r.confidence) ? ", confidence " + fixedCell (r.confidence, 2) : "") << "\n";
  if (shown == 0)
    md << "- none\n";
  else if (shown > 40)
    md << "- ... and " << shown - 40 << " more\n";
  return md.str ();
}

/** A case with its pose and whether the posing part runs it. */
struct Planned
{
  Case c;
  autopose::Pose pose;
  bool do_pose;
};

/** The cases: every label_stride-th frame of each clip (shape cycled along the labelled frames),
  * then the presets x 3 shapes, each under every condition; seeds fixed by case. */
std::vector<Planned>
planCases (const autopose::PoseableTemplate& poseable, const std::vector<std::unique_ptr<autopose::MotionRetargeter>>& motions,
           int label_stride, int pose_stride, const std::vector<const Condition*>& conditions,
           const std::vector<const Condition*>& pose_conditions, bool presets, bool pose_presets, int pose_preset_shapes)
{
  std::vector<Planned> plan;
  for (std::size_t k = 0; k < motions.size (); ++k)
    for (int f = 0; f < motions[k]->clip ().numFrames (); f += label_stride)
      for (std::size_t ci = 0; ci < 4; ++ci) {
        const Condition* cond = &kConditions[ci];
        if (!contains (conditions, cond))
          continue;
        Case c{kClips[k], f, (f / label_stride) % 3, cond, 1 + 100000ull * k + 4ull * static_cast<unsigned> (f) + ci};
        plan.push_back ({c, motions[k]->pose (f), pose_stride > 0 && f % pose_stride == 0 && contains (pose_conditions, cond)});
      }
  if (!presets)
    return plan;
  const auto names = autopose::PoseableTemplate::hardPresetNames ();
  for (std::size_t p = 0; p < names.size (); ++p)
    for (int shape = 0; shape < 3; ++shape)
      for (std::size_t ci = 0; ci < 4; ++ci) {
        const Condition* cond = &kConditions[ci];
        if (!contains (conditions, cond))
          continue;
        Case c{names[p], -1, shape, cond, 900001ull + 16ull * p + 4ull * static_cast<unsigned> (shape) + ci};
        plan.push_back ({c, poseable.presetPose (names[p]), pose_presets && shape < pose_preset_shapes && contains (pose_conditions, cond)});
      }
  return plan;
}

/** The Markdown of doc/benchmark_motion.md. */
std::string
report (const std::string& clips_dir, const std::string& run_line, std::size_t scans, long to_pose, double minutes,
        const std::vector<Result>& labelled, const std::vector<const Condition*>& conditions, const std::vector<Result>& posed,
        const std::vector<const Condition*>& pose_conditions)
{
  std::ostringstream md;
  md << "# Real-motion benchmark\n\n"
     << "Written by `autopose_benchmark_motion` (tools/autopose_benchmark_motion.cpp). The three CMU clips of Debian's\n"
     << "`assimp-testmodels` (" << clips_dir << ": 01_01, 01_03, Boxing_Toes; \"free for use in research and commercial\n"
     << "projects\") retargeted onto the default template (doc/simulation.md), and issue 19's nine presets; body shape\n"
     << "cycled over 3 people (the template, `ShapeVariation::anotherPerson`, `ShapeVariation::random (3)`); every scan\n"
     << "20,000 points, seeded, moved by a seeded random rigid motion. Conditions: `complete` (the whole surface, clean),\n"
     << "`sigma8` (the whole surface, Gaussian sigma 8 mm), `three` (three cameras, clean), `front` (one camera, clean).\n"
     << "**Boxing_Toes.bvh is held out**: nothing was decided on it; its rows stand apart.\n\n"
     << "Run: `autopose_benchmark_motion " << run_line << "` (" << scans << " scans labelled, " << to_pose << " posed, "
     << fixedCell (minutes, 1) << " min on a shared 2-core machine).\n\n"
     << "## Labelling (extremities, `autopose_correspond`'s stage)\n\n"
     << "Right: every labelled extremity within 5 % of the body height of its truth, hands and feet on their own side\n"
     << "(a side left undecided, posed both ways by autopose_pose, is not counted wrong here). Refused: no labelling.\n\n"
     << summary (labelled, false) << "\n" << table (labelled, conditions, false) << "\nAccepted wrong labellings (first 40):\n\n"
     << wrongList (labelled)
     << "\n## Posing (the library's `poseTemplate`, posing_pipeline.h, with autopose_pose's defaults)\n\n"
     << "Right: posed, vertex mean error <= 30 mm, neither turned round (trunk rotation against the truth > 90 deg) nor\n"
     << "mirrored (both hands or both feet nearer the other side's truth, each off its own by > 5 % of the height).\n"
     << "Uncertain: posed with poseTemplate's uncertainty warning (the kept reading breaks the front/back structure, its\n"
     << "confidence is below kMinPoseConfidence against a posed competing reading, or it leaves a region of the scan\n"
     << "unexplained; doc/verification.md; autopose_pose writes it and exits 3), right or wrong (in brackets: how many\n"
     << "wrong); not silent, so not counted as accepted wrong. Accepted wrong: posed with confidence and wrong. Refused: poseTemplate refused\n"
     << "(its reason). Median vertex error over the posed cases (uncertain included); time: the whole poseTemplate call\n"
     << "(labelling included).\n\n"
     << (posed.empty () ? std::string ("(not run)\n")
                        : summary (posed, true) + "\n" + table (posed, pose_conditions, true) +
                              "\nAccepted wrong poses, confident (first 40):\n\n" + wrongList (posed) +
                              "\nUncertain poses (first 40):\n\n" + wrongList (posed, Outcome::uncertain_right));
  return md.str ();
}

using Clock = std::chrono::steady_clock;

/** The command line, read and checked before the long work starts. */
struct Arguments
{
  std::string clips_dir = "/usr/share/assimp/models/BVH", conditions_arg = "complete,sigma8,three,front", pose_conditions_arg;
  std::string out_path = std::string (AUTOPOSE_SOURCE_DIR) + "/doc/benchmark_motion.md";
  int label_stride = 5, pose_stride = 50, presets = 1, pose_presets = 1, pose_preset_shapes = 3;
  std::string dump_dir;
  std::vector<const Condition*> conditions, pose_conditions;
};

/** Whether -o can be written, checked without leaving a file behind, so that a bad path fails before the long work. */
bool
outputWritable (const std::string& out_path)
{
  const bool existed = std::ifstream (out_path).good ();
  std::ofstream probe (out_path, std::ios::app);
  if (!probe)
    return false;
  probe.close ();
  if (!existed)
    std::remove (out_path.c_str ());
  return true;
}

/** Reads and checks the command line into a (and sets hypothesis_schedule from -hypotheses).
  * \return tools::kGoOn, or the exit code (help, or a message printed) */
int
parseArguments (int argc, char** argv, Arguments& a)
{
  if (find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help")) {
    printHelp (argv[0]);
    return 0;
  }
  static const autopose::CommandLineOptions command_line{
      {"-clips", "-conditions", "-dump", "-hypotheses", "-label_stride", "-o", "-pose_conditions", "-pose_preset_shapes", "-pose_presets", "-pose_stride", "-presets"}, {"-recheck_across"}};
  if (const std::string bad = autopose::checkCommandLine (argc, argv, command_line); !bad.empty ()) {
    print_error ("%s\n", bad.c_str ());
    return 1;
  }
  parse_argument (argc, argv, "-clips", a.clips_dir);
  parse_argument (argc, argv, "-conditions", a.conditions_arg);
  parse_argument (argc, argv, "-pose_conditions", a.pose_conditions_arg);
  parse_argument (argc, argv, "-label_stride", a.label_stride);
  parse_argument (argc, argv, "-pose_stride", a.pose_stride);
  parse_argument (argc, argv, "-presets", a.presets);
  parse_argument (argc, argv, "-pose_presets", a.pose_presets);
  parse_argument (argc, argv, "-pose_preset_shapes", a.pose_preset_shapes);
  if (a.pose_preset_shapes < 1 || a.pose_preset_shapes > 3) {
    print_error ("-pose_preset_shapes must be 1, 2 or 3 (got %d).\n", a.pose_preset_shapes);
    return 1;
  }
  parse_argument (argc, argv, "-o", a.out_path);
  std::string hypotheses = hypothesis_schedule == autopose::registration::HypothesisSchedule::race ? "race" : "full";
  parse_argument (argc, argv, "-hypotheses", hypotheses);
  if (hypotheses != "full" && hypotheses != "race") {
    print_error ("-hypotheses must be full or race (got '%s').\n", hypotheses.c_str ());
    return 1;
  }
  hypothesis_schedule = hypotheses == "race" ? autopose::registration::HypothesisSchedule::race : autopose::registration::HypothesisSchedule::full;
  parse_argument (argc, argv, "-dump", a.dump_dir);
  if (find_switch (argc, argv, "-recheck_across"))
    recheck_across = true;
  if (a.label_stride < 1 || a.pose_stride < 0 || (a.pose_stride > 0 && a.pose_stride % a.label_stride != 0)) {
    print_error ("-label_stride must be >= 1 and -pose_stride 0 or a multiple of it (got %d, %d).\n", a.label_stride, a.pose_stride);
    return 1;
  }
  std::string bad;
  a.conditions = parseConditions (a.conditions_arg, bad);
  a.pose_conditions = a.pose_conditions_arg.empty () ? a.conditions : parseConditions (a.pose_conditions_arg, bad);
  if (!bad.empty () || a.conditions.empty ()) {
    print_error ("Unknown condition '%s'; use complete, sigma8, three, front (comma-separated).\n", bad.c_str ());
    return 1;
  }
  if (!outputWritable (a.out_path)) {
    print_error ("Cannot write '%s' (-o): give a writable file.\n", a.out_path.c_str ());
    return 1;
  }
  return autopose::tools::kGoOn;
}

/** Milliseconds since t0, the unit of the per-case times. */
double
msSince (Clock::time_point t0)
{
  return std::chrono::duration<double, std::milli> (Clock::now () - t0).count ();
}

/** Labels one scan and judges the labelling against the truth (a side left undecided is not counted
  * wrong, as the posing decides it), timed. */
Result
labelCase (Estimation& estimation, const autopose::MeshSamples& samples, const Scan& s, const Case& c)
{
  Result lr;
  lr.c = c;
  const auto t0 = Clock::now ();
  const Labelling l = label (estimation, s.cloud);
  lr.ms = msSince (t0);
  if (!l.accepted) {
    lr.outcome = Outcome::refused;
    lr.why = l.message;
  }
  else {
    lr.why = labellingError (l, samples, s);
    // A side left undecided is posed both ways (the posing decides): only the rest counts here.
    if (l.variants.size () > 1 && lr.why.find ("other side") != std::string::npos)
      lr.why.clear ();
    lr.outcome = lr.why.empty () ? Outcome::right : Outcome::wrong;
  }
  return lr;
}

/** The template analysed once for labelling and posing: the poseable template, its bundle and the
  * source samples of the correspondence estimation. */
struct Setup
{
  const autopose::PoseableTemplate poseable = autopose::PoseableTemplate::fromDefaultTemplate ();
  std::shared_ptr<const autopose::TemplateBundle> bundle;
  autopose::MeshSamples samples;
  Estimation estimation;  // library defaults, as poseTemplate's; the template analysed once
};

/** Simulates every planned scan, labels it and, where planned, poses it, printing progress and each
  * posed case's outcome as it goes. */
void
runPlan (const Arguments& a, const std::vector<Planned>& plan, long to_pose, Clock::time_point started, Setup& setup,
         std::vector<Result>& labelled, std::vector<Result>& posed)
{
  const std::vector<int> dom = setup.poseable.dominantJoint ();
  long done_pose = 0;
  autopose::Progress progress ("autopose_benchmark_motion");
  progress.stage ("labelling " + std::to_string (plan.size ()) + " scans, posing " + std::to_string (to_pose));
  for (std::size_t i = 0; i < plan.size (); ++i) {
    const Planned& p = plan[i];
    progress.fraction (static_cast<double> (i) / static_cast<double> (plan.size ()), caseName (p.c));
    const Scan s = simulate (setup.poseable, p.pose, p.c);
    labelled.push_back (labelCase (setup.estimation, setup.samples, s, p.c));
    if (p.do_pose) {
      Result pr;
      pr.c = p.c;
      const auto t0 = Clock::now ();
      pose (*setup.bundle, s, dom, setup.poseable.extremities (), a.dump_dir, pr);
      if (!a.dump_dir.empty ())
        dumpOutcome (a.dump_dir, pr);
      pr.ms = msSince (t0);
      posed.push_back (pr);
      ++done_pose;
      progress.clear ();
      print_info ("[%ld/%ld posed, %zu/%zu labelled, %.0f s] %s: %s %s%s\n", done_pose, to_pose, i + 1, plan.size (),
                  msSince (started) / 1000.0, caseName (p.c).c_str (),
                  pr.outcome == Outcome::right ? "right" : pr.outcome == Outcome::refused ? "refused"
                                                        : isUncertain (pr.outcome) ? "uncertain" : "WRONG",
                  std::isfinite (pr.vertex_mm) ? (fixedCell (pr.vertex_mm, 1) + " mm ").c_str () : "", pr.why.c_str ());
    }
  }
  progress.finish ("every scan labelled");
}

/** The options of this run as the report quotes them, so that the run can be repeated. */
std::string
runLine (const Arguments& a)
{
  return "-label_stride " + std::to_string (a.label_stride) + " -pose_stride " + std::to_string (a.pose_stride) +
         " -conditions " + a.conditions_arg + (a.pose_conditions_arg.empty () ? "" : " -pose_conditions " + a.pose_conditions_arg) +
         " -presets " + std::to_string (a.presets) + " -pose_presets " + std::to_string (a.pose_presets) +
         " -pose_preset_shapes " + std::to_string (a.pose_preset_shapes);
}

/** Writes md to out_path whole or not at all (beside the target, then renamed over it).
  * \return whether it was written (a message printed otherwise) */
bool
writeWhole (const std::string& out_path, const std::string& md)
{
  const std::string partial = out_path + ".partial";
  {
    std::ofstream out (partial);
    out << md;
    if (!out) {
      print_error ("Could not write '%s'.\n", partial.c_str ());
      return false;
    }
  }
  if (std::rename (partial.c_str (), out_path.c_str ()) != 0) {
    print_error ("Could not rename '%s' to '%s'.\n", partial.c_str (), out_path.c_str ());
    return false;
  }
  return true;
}

/** The benchmark once the arguments are checked: the template analysed, the clips loaded, the cases
  * planned and run, the report written and printed. \return the exit code */
int
runBenchmark (const Arguments& a)
{
  const auto started = Clock::now ();
  Setup setup;
  const autopose::TriangleMesh& mesh = setup.poseable.restMesh ();
  autopose::TemplateBundleOptions bundle_options;
  setup.bundle = std::make_shared<const autopose::TemplateBundle> (
      autopose::loadOrBuildTemplateBundle (mesh, autopose::defaultTemplateBundleCachePath (mesh, bundle_options), bundle_options));
  setup.samples = autopose::sampleMeshUniform (mesh, 20000, 42);
  const Cloud::Ptr source = autopose::pointsToCloud (setup.samples.points);
  setup.estimation.setSourceLocations (setup.samples.locations);
  setup.estimation.setInputSource (source);

  std::vector<std::unique_ptr<autopose::MotionClip>> clips;
  std::vector<std::unique_ptr<autopose::MotionRetargeter>> motions;
  for (const char* name : kClips) {
    clips.push_back (std::make_unique<autopose::MotionClip> (autopose::loadMotionClip (a.clips_dir + "/" + name)));
    motions.push_back (std::make_unique<autopose::MotionRetargeter> (setup.poseable, *clips.back ()));
  }
  const std::vector<Planned> plan = planCases (setup.poseable, motions, a.label_stride, a.pose_stride, a.conditions, a.pose_conditions,
                                               a.presets != 0, a.pose_presets != 0, a.pose_preset_shapes);
  const long to_pose = std::count_if (plan.begin (), plan.end (), [] (const Planned& p) { return p.do_pose; });
  print_info ("%zu scans to label, %ld to pose\n", plan.size (), to_pose);

  std::vector<Result> labelled, posed;
  runPlan (a, plan, to_pose, started, setup, labelled, posed);

  const std::string md = report (a.clips_dir, runLine (a), plan.size (), to_pose, msSince (started) / 60000.0, labelled, a.conditions,
                                 posed, a.pose_conditions);
  if (!writeWhole (a.out_path, md))
    return 1;
  std::printf ("%s", md.c_str ());
  print_info ("Wrote "); print_value ("%s\n", a.out_path.c_str ());
  return 0;
}

}  // namespace

/** The tool; main runs it through autopose::runToolMain (any exception: a sentence, exit 1). */
static int
runTool (int argc, char** argv)
{
  Arguments a;
  if (const int stop = parseArguments (argc, argv, a); stop != autopose::tools::kGoOn)
    return stop;
  try {
    return runBenchmark (a);
  }
  catch (const std::exception& e) {
    print_error ("%s\n", e.what ());
    return 1;
  }
}

int
main (int argc, char** argv)
{
  return autopose::runToolMain (argc, argv, runTool);
}

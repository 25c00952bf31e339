// autopose_benchmark_motion_readings: reads what `autopose_benchmark_motion -dump dir` wrote (each
// posed case's scan, truth and every posed reading's MVC image, readings.csv) and measures, per
// reading, the verification evidence against its error: does the evidence separate right poses from
// wrong ones? Prints a table per reading and a summary of right against wrong kept readings.
#include <autopose/common/tool_main.h>
#include <autopose/common/command_line.h>
#include <autopose/common/cloud_io.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/text_io.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/default_template.h>
#include <autopose/registration/mesh_distance.h>
#include <autopose/registration/limb_hinges.h>
#include <autopose/registration/pose_verification.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/skeleton.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include "motion_dump.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace pcl::console;

namespace {

using Reading = autopose::tools::DumpedReading;
using autopose::tools::dumpFileName;
using autopose::tools::finiteMedian;
using autopose::tools::fixedCell;

/** The evidence of one reading, and where its error against the truth sits. */
struct Evidence
{
  autopose::registration::PoseVerification v;
  autopose::registration::FrontBackCheck front_back;        ///< checkFrontBack of the reading
  autopose::registration::FrontBackCheck truth_front_back;  ///< checkFrontBack of the case's truth
  std::string worst_part;  ///< the skeleton part with the largest mean vertex error against the truth
  double worst_part_mm = 0.0;
};

/** Where a reading's error sits: the part (dominant joint) with the largest mean vertex error. */
void
worstPart (const autopose::TriangleMesh& posed, const autopose::TriangleMesh& truth, const std::vector<int>& dom, Evidence& e)
{
  std::map<int, std::pair<double, int>> sum;
  for (Eigen::Index i = 0; i < posed.numVertices (); ++i) {
    auto& s = sum[dom[static_cast<std::size_t> (i)]];
    s.first += (posed.vertices.row (i) - truth.vertices.row (i)).norm ();
    ++s.second;
  }
  for (const auto& [joint, s] : sum)
    if (s.second > 0 && 1000.0 * s.first / s.second > e.worst_part_mm) {
      e.worst_part_mm = 1000.0 * s.first / s.second;
      e.worst_part = autopose::jointName (joint);
    }
}

/** Development (decisions made on them): the CMU pair and the presets; held out: Boxing_Toes. */
std::string
setOf (const std::string& name)
{
  return name.rfind ("Boxing_Toes", 0) == 0 ? "held out (Boxing_Toes)" : name.rfind ("01_0", 0) == 0 ? "CMU 01_01 + 01_03" : "presets";
}

/** The least hinge flexion (degrees, negative: against the joint) and the largest twist of a check. */
double
leastFlexion (const autopose::registration::FrontBackCheck& c)
{
  double least = NAN;
  for (const double f : c.flexion_degrees)
    if (std::isfinite (f) && !(f >= least))
      least = f;
  return least;
}

double
largestTwist (const autopose::registration::FrontBackCheck& c)
{
  double largest = c.head_twist_degrees;
  for (const double t : c.thigh_twist_degrees)
    if (std::isfinite (t) && !(t <= largest))
      largest = t;
  return largest;
}

/** The judged kind of a reading: right, turned round, mirrored, or another wrong pose (vertex mean > 30 mm). */
std::string
kindOf (const std::string& why)
{
  return why == "right" ? "right" : why.rfind ("turned", 0) == 0 ? "turned round" : why.rfind ("mirrored", 0) == 0 ? "mirrored" : "vertex mean > 30 mm";
}

/** readings.csv's rows with their evidence. */
struct Measured
{
  Reading row;
  Evidence e;
};

const char* const kSets[] = {"CMU 01_01 + 01_03", "presets", "held out (Boxing_Toes)"};

/** Right against wrong readings: how each piece of evidence separates them, per set. */
std::string
separationTable (const std::vector<Measured>& all)
{
  std::ostringstream md;
  md << "| set | readings | n | unexplained region median / max | above " << fixedCell (100.0 * autopose::registration::kMaxUnexplainedRegion, 1)
     << " % | uncovered (1 - scan_covered) median | confidence median (kept) |\n|---|---|---|---|---|---|---|\n";
  for (const char* set : kSets)
    for (int kind = 0; kind < 4; ++kind) {
      const bool kept = kind < 2, right = kind % 2 == 0;
      std::vector<double> region, uncovered, confidence;
      int above = 0;
      for (const Measured& m : all)
        if (setOf (m.row.name) == set && m.row.chosen == kept && (m.row.why == "right") == right) {
          region.push_back (m.e.v.unexplained_region_fraction);
          uncovered.push_back (1.0 - m.e.v.scan_covered);
          confidence.push_back (m.row.confidence);
          above += m.e.v.unexplained_region_fraction > autopose::registration::kMaxUnexplainedRegion;
        }
      if (region.empty ())
        continue;
      md << "| " << set << " | " << (kept ? "kept, " : "not kept, ") << (right ? "right" : "wrong") << " | " << region.size () << " | "
         << fixedCell (100.0 * finiteMedian (region), 2) << " % / " << fixedCell (100.0 * *std::max_element (region.begin (), region.end ()), 2) << " % | "
         << above << " | " << fixedCell (100.0 * finiteMedian (uncovered), 2) << " % | " << (kept ? fixedCell (finiteMedian (confidence), 2) : "") << " |\n";
    }
  return md.str ();
}

/** The front/back check against the truth: per kind of reading, kept or not, how many it flags, on
  * the development set and apart on the held-out clip; the ground-truth bodies first. */
std::string
frontBackTable (const std::vector<Measured>& all)
{
  struct Cell { int n = 0, flagged = 0; double least = NAN, largest = NAN; };
  auto add = [] (Cell& c, const autopose::registration::FrontBackCheck& f) {
    ++c.n;
    c.flagged += !f.reversed_part.empty ();
    const double l = leastFlexion (f), t = largestTwist (f);
    if (std::isfinite (l) && !(l >= c.least))
      c.least = l;
    if (std::isfinite (t) && !(t <= c.largest))
      c.largest = t;
  };
  auto cells = [] (const Cell& c) {
    return c.n == 0 ? std::string ("0 | - | - | -") : std::to_string (c.n) + " | " + std::to_string (c.flagged) + " | " + fixedCell (c.least, 0) + " | " + fixedCell (c.largest, 0);
  };
  std::ostringstream md;
  md << "| readings | development: n | flagged | least flexion deg | largest twist deg | held out: n | flagged | least flexion deg | largest twist deg |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  {
    Cell dev, held;
    std::map<std::string, bool> seen;
    for (const Measured& m : all)
      if (!seen[m.row.name]) {
        seen[m.row.name] = true;
        add (setOf (m.row.name) == kSets[2] ? held : dev, m.e.truth_front_back);
      }
    md << "| ground truth (the simulated person) | " << cells (dev) << " | " << cells (held) << " |\n";
  }
  for (const char* kind : {"right", "turned round", "mirrored", "vertex mean > 30 mm"})
    for (int kept = 1; kept >= 0; --kept) {
      Cell dev, held;
      for (const Measured& m : all)
        if (kindOf (m.row.why) == kind && m.row.chosen == (kept == 1))
          add (setOf (m.row.name) == kSets[2] ? held : dev, m.e.front_back);
      md << "| " << kind << (kept ? ", kept" : ", not kept") << " | " << cells (dev) << " | " << cells (held) << " |\n";
    }
  return md.str ();
}

/** Before (the run) and after (the kept readings over kMaxUnexplainedRegion made uncertain). */
std::string
beforeAfterTable (const std::map<std::string, std::string>& outcomes, const std::map<std::string, const Measured*>& kept)
{
  std::ostringstream md;
  md << "| set | when | cases | right (confident) | uncertain (of them wrong) | refused | accepted wrong (confident) | of them turned or mirrored |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  for (const char* set : kSets)
    for (int after = 0; after < 3; ++after) {
      int n = 0, right = 0, uncertain = 0, uncertain_wrong = 0, refused = 0, wrong = 0, turned = 0;
      for (const auto& [name, outcome] : outcomes) {
        if (setOf (name) != set)
          continue;
        ++n;
        const auto k = kept.find (name);
        const bool is_right = k != kept.end () && k->second->row.why == "right";
        const bool gated = k != kept.end () &&
                           ((after >= 1 && k->second->e.v.unexplained_region_fraction > autopose::registration::kMaxUnexplainedRegion) ||
                            (after >= 2 && !k->second->e.front_back.reversed_part.empty ()));
        if (outcome == "refused")
          ++refused;
        else if (outcome == "uncertain" || gated) {
          ++uncertain;
          uncertain_wrong += !is_right;
        }
        else if (outcome == "right")
          ++right;
        else {
          ++wrong;
          turned += k != kept.end () && (kindOf (k->second->row.why) == "turned round" || kindOf (k->second->row.why) == "mirrored");
        }
      }
      auto pc = [n] (int k) { return std::to_string (k) + " (" + fixedCell (100.0 * k / std::max (n, 1), 1) + " %)"; };
      md << "| " << set << " | " << (after == 2 ? "+ the front/back gate" : after == 1 ? "+ the unexplained-region gate" : "as run") << " | " << n << " | "
         << pc (right) << " | " << pc (uncertain) << " (" << uncertain_wrong << ") | " << pc (refused) << " | " << pc (wrong) << " | "
         << pc (turned) << " |\n";
    }
  return md.str ();
}

} // namespace

static int
runTool (int argc, char** argv)
{
  if (find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help") || argc < 2) {
    print_info ("Syntax is: %s -dump dir [-o file.md]\n  Per reading of every case autopose_benchmark_motion -dump wrote: the verification\n"
                "  evidence (verifyPose on the reading's MVC image) against the reading's error; right against wrong\n"
                "  readings per set; the outcomes with the unexplained-region gate applied to the kept readings.\n", argv[0]);
    return 0;
  }
  static const autopose::CommandLineOptions command_line{{"-dump", "-o"}, {}};
  if (const std::string bad = autopose::checkCommandLine (argc, argv, command_line); !bad.empty ()) {
    print_error ("%s\n", bad.c_str ());
    return 1;
  }
  std::string dir, out_path;
  parse_argument (argc, argv, "-dump", dir);
  parse_argument (argc, argv, "-o", out_path);
  const std::vector<Reading> rows = autopose::tools::readDumpedReadings (dir);
  const std::map<std::string, std::string> outcomes = autopose::tools::readDumpedOutcomes (dir);
  const autopose::PoseableTemplate poseable = autopose::PoseableTemplate::fromDefaultTemplate ();
  const std::vector<int> dom = poseable.dominantJoint ();
  const autopose::TriangleMesh& rest = poseable.restMesh ();
  std::array<Eigen::Vector3d, 5> rest_tips;
  for (std::size_t e = 0; e < 5; ++e)
    rest_tips[e] = rest.vertices.row (poseable.extremities ().asArray ()[e]).transpose ();
  const autopose::registration::FrontBackStructure front_back = autopose::registration::findFrontBackStructure (rest, rest_tips);
  std::map<std::string, Eigen::MatrixX3d> scans;
  std::map<std::string, autopose::TriangleMesh> truths;
  std::vector<Measured> all;
  std::vector<std::string> unreadable;
  for (const Reading& row : rows) {
    const std::string base = dir + "/" + dumpFileName (row.name);
    autopose::TriangleMesh posed;
    try {
      if (!truths.count (row.name)) {
        scans[row.name] = autopose::cloudToPoints (*autopose::loadCloud (base + "_scan.pcd"));
        truths[row.name] = autopose::loadMesh (base + "_truth.ply");
      }
      posed = autopose::loadMesh (base + "_reading" + std::to_string (row.index) + ".ply");
    }
    catch (const std::exception& e) {
      // A file the mesh loader refuses (e.g. a posed triangle collapsed to a segment): named, not measured.
      unreadable.push_back (row.name + " reading " + std::to_string (row.index) + ": " + e.what ());
      continue;
    }
    Measured m{row, {}};
    m.e.v = autopose::registration::verifyPose (posed, scans[row.name], row.elastic);
    worstPart (posed, truths[row.name], dom, m.e);
    m.e.front_back = autopose::registration::checkFrontBack (front_back, rest.vertices, posed.vertices);
    m.e.truth_front_back = autopose::registration::checkFrontBack (front_back, rest.vertices, truths[row.name].vertices);
    all.push_back (m);
    if (all.size () % 20 == 0)
      print_info ("[%zu/%zu readings]\n", all.size (), rows.size ());
  }
  std::map<std::string, const Measured*> kept;
  for (const Measured& m : all)
    if (m.row.chosen)
      kept[m.row.name] = &m;
  std::ostringstream md;
  md << "# Benchmark: the verification evidence on real motion\n\n"
     << "Written by `autopose_benchmark_motion_readings -dump DIR -o doc/benchmark_verification_motion.md` from what\n"
     << "`autopose_benchmark_motion ... -dump DIR` wrote (doc/benchmark_motion.md gives its command): every posed case's scan,\n"
     << "truth and the MVC image of each reading poseTemplate posed (the labelled one, the 180-degree turn, the single\n"
     << "swaps and partial-labelling alternatives where posed). Each reading is measured again with verifyPose\n"
     << "(doc/verification.md) and judged against the truth as the benchmark judges a pose (right: vertex mean <= 30 mm,\n"
     << "not turned round, not mirrored). Development: the CMU pair and the presets; Boxing_Toes is held out (decided\n"
     << "nothing). Unexplained region: PoseVerification::unexplained_region_fraction; uncovered: 1 - scan_covered.\n"
     << "The outcomes table applies the gates (kept reading's unexplained region > kMaxUnexplainedRegion, or its front/back\n"
     << "check flags a part: uncertain) to the kept readings of the same run; the gates change no choice, so this is what\n"
     << "poseTemplate returns with them (a run that already had them shows no change).\n\n"
     << "## The front/back check (checkFrontBack) against the truth\n\n"
     << "Every reading's MVC image (and every case's ground truth) checked as poseTemplate checks the kept one: flagged when a\n"
     << "knee or an elbow bends against its joint by more than " << fixedCell (autopose::registration::kMaxHingeReversalDegrees, 0)
     << " degrees or the head or a thigh is turned against the chest by more than\n" << fixedCell (autopose::registration::kMaxPartTwistDegrees, 0)
     << " degrees (doc/verification.md). Least flexion: the smallest hinge flexion (negative: against the joint); largest\n"
     << "twist: the largest of the three twists.\n\n" << frontBackTable (all)
     << "\n## Right against wrong readings\n\n" << separationTable (all) << "\n## Outcomes\n\n" << beforeAfterTable (outcomes, kept)
     << "\n## Every kept reading\n\n| set | case | outcome | judged | vertex mm | confidence | unexplained region | uncovered | near miss | front/back | worst part |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [name, m] : kept)
    md << "| " << setOf (name) << " | " << name << " | " << (outcomes.count (name) ? outcomes.at (name) : "?") << " | " << m->row.why << " | "
       << fixedCell (m->row.vertex_mm, 1) << " | " << fixedCell (m->row.confidence, 2) << " | " << fixedCell (100.0 * m->e.v.unexplained_region_fraction, 2)
       << " % | " << fixedCell (100.0 * (1.0 - m->e.v.scan_covered), 2) << " % | " << fixedCell (100.0 * m->e.v.near_miss_fraction, 1) << " % | "
       << (m->e.front_back.reversed_part.empty () ? "flexion >= " + fixedCell (leastFlexion (m->e.front_back), 0) + ", twist <= " + fixedCell (largestTwist (m->e.front_back), 0)
                                                  : "**" + m->e.front_back.reversed_part + "** (" + fixedCell (leastFlexion (m->e.front_back), 0) + " / " + fixedCell (largestTwist (m->e.front_back), 0) + ")")
       << " | " << m->e.worst_part << " " << fixedCell (m->e.worst_part_mm, 0) << " mm |\n";
  for (const std::string& u : unreadable)
    md << "\nNot measured (its files could not be read): " << u << "\n";
  std::printf ("%s", md.str ().c_str ());
  if (!out_path.empty ())
    autopose::saveTextFile (out_path, md.str ());  // whole or not at all; a FileError names the file
  return 0;
}

int
main (int argc, char** argv)
{
  return autopose::runToolMain (argc, argv, runTool);
}

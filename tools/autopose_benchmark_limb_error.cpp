// autopose_benchmark_limb_error: where a posed limb's error sits. Reads what
// `autopose_benchmark_motion ... -dump dir` wrote (each posed case's truth and the MVC image of
// every reading) and measures, per limb of each kept reading, the error of the limb's cross-section
// centroids at its joints and mid-bones, split into the part along the limb (a slide) and across
// it, the twist of each bone about its axis, and how far the reading's bend lies from the truth's
// along the limb (a misplaced bend). Prints the tables and writes them to -o. With -stages it poses
// named cases of the dump again and measures the arms after every stage of the flow.
#include <autopose/common/tool_main.h>
#include <autopose/common/command_line.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/text_io.h>
#include <autopose/common/exceptions.h>
#include <autopose/registration/limb_joints.h>
#include <autopose/registration/posing_pipeline.h>
#include <autopose/common/cloud_io.h>
#include <autopose/common/default_template.h>
#include <autopose/surface/template_bundle.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/skeleton.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include "motion_dump.h"

#include <Eigen/Geometry>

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

using autopose::tools::dumpFileName;
using autopose::tools::finiteMedian;
using autopose::tools::fixedCell;

/** One limb: its root, middle and distal joints and the end site (the skeleton's JointIds). */
struct Limb
{
  const char* name;
  int root, middle, distal, tip;
};

const Limb kLimbs[] = {{"left arm", autopose::left_shoulder, autopose::left_elbow, autopose::left_wrist, autopose::left_hand_tip},
                       {"right arm", autopose::right_shoulder, autopose::right_elbow, autopose::right_wrist, autopose::right_hand_tip},
                       {"left leg", autopose::left_hip, autopose::left_knee, autopose::left_ankle, autopose::left_toe},
                       {"right leg", autopose::right_hip, autopose::right_knee, autopose::right_ankle, autopose::right_toe}};

/** Stations along a limb from its root to its distal joint: kStationsPerBone per bone + the distal joint. */
constexpr int kStationsPerBone = 20;
constexpr int kStations = 2 * kStationsPerBone + 1;
/** Half thickness of a cross-section slab (m): about a third of the template's edge length on a limb. */
constexpr double kSlab = 0.012;

/** The rest-mesh vertices of each station of a limb (a cross-section ring) and its arc length from the root. */
struct LimbStations
{
  int tip_vertex = -1;
  std::array<std::vector<int>, kStations> ring;
  std::array<double, kStations> arc{};
};

LimbStations
stationsOf (const Limb& limb, const autopose::PoseableTemplate& poseable, const std::vector<int>& dom)
{
  const autopose::Skeleton& s = poseable.skeleton ();
  const Eigen::MatrixX3d& v = poseable.restMesh ().vertices;
  LimbStations out;
  const autopose::TemplateExtremities& x = poseable.extremities ();
  out.tip_vertex = limb.tip == autopose::left_hand_tip ? x.left_hand : limb.tip == autopose::right_hand_tip ? x.right_hand
                 : limb.tip == autopose::left_toe ? x.left_foot : x.right_foot;
  const double upper = (s[limb.middle] - s[limb.root]).norm (), lower = (s[limb.distal] - s[limb.middle]).norm ();
  for (int k = 0; k < kStations; ++k) {
    const bool first = k < kStationsPerBone;
    const int a = first ? limb.root : limb.middle, b = first ? limb.middle : limb.distal;
    const double f = first ? double (k) / kStationsPerBone : double (k - kStationsPerBone) / kStationsPerBone;
    const Eigen::Vector3d axis = (s[b] - s[a]).normalized (), p = s[a] + f * (s[b] - s[a]);
    const double radius = 0.6 * (first ? upper : lower);
    out.arc[static_cast<std::size_t> (k)] = first ? f * upper : upper + f * lower;
    for (Eigen::Index i = 0; i < v.rows (); ++i) {
      const int d = dom[static_cast<std::size_t> (i)];
      if (d != limb.root && d != limb.middle && d != limb.distal)
        continue;
      const Eigen::Vector3d r = v.row (i).transpose () - p;
      const double along = r.dot (axis);
      if (std::abs (along) < kSlab && (r - along * axis).norm () < radius)
        out.ring[static_cast<std::size_t> (k)].push_back (static_cast<int> (i));
    }
  }
  return out;
}

Eigen::Vector3d
centroid (const Eigen::MatrixX3d& x, const std::vector<int>& ring)
{
  Eigen::Vector3d c = Eigen::Vector3d::Zero ();
  for (int i : ring)
    c += x.row (i).transpose ();
  return ring.empty () ? c : Eigen::Vector3d (c / double (ring.size ()));
}

/** Twist (degrees) of a ring about the limb axis: the reading's ring turned so that its axis lies on
  * the truth's, then the 2-D Procrustes angle of its offsets from the centroid in the plane across the axis. */
double
twistDegrees (const Eigen::MatrixX3d& truth, const Eigen::MatrixX3d& reading, const std::vector<int>& ring,
              const Eigen::Vector3d& axis_truth, const Eigen::Vector3d& axis_reading)
{
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors (axis_reading, axis_truth);
  const Eigen::Vector3d ct = centroid (truth, ring), cr = centroid (reading, ring);
  double dot = 0.0, cross = 0.0;
  for (int i : ring) {
    Eigen::Vector3d a = truth.row (i).transpose () - ct, b = q * (reading.row (i).transpose () - cr);
    a -= a.dot (axis_truth) * axis_truth;
    b -= b.dot (axis_truth) * axis_truth;
    dot += a.dot (b);
    cross += axis_truth.dot (a.cross (b));
  }
  return std::atan2 (cross, dot) * 180.0 / M_PI;
}

/** The arc length (m) where a centroid chain bends: the station k whose two-segment polyline
  * c[1] -> c[k] -> c[last] lies nearest the chain (least squares); the bend's angle in *degrees. */
double
bendLocation (const std::array<Eigen::Vector3d, kStations>& c, const LimbStations& st, double* degrees)
{
  double best = INFINITY;
  int best_k = -1;
  for (int k = 3; k + 3 < kStations; ++k) {
    double cost = 0.0;
    for (int j = 1; j < kStations; ++j) {
      const Eigen::Vector3d& a = j <= k ? c[1] : c[k];
      const Eigen::Vector3d& b = j <= k ? c[k] : c[kStations - 1];
      cost += std::pow (autopose::segmentDistance (c[j], a, b), 2);
    }
    if (cost < best) {
      best = cost;
      best_k = k;
    }
  }
  const Eigen::Vector3d in = c[best_k] - c[1], out = c[kStations - 1] - c[best_k];
  *degrees = std::atan2 (in.cross (out).norm (), in.dot (out)) * 180.0 / M_PI;
  return st.arc[static_cast<std::size_t> (best_k)];
}

/** One limb of one reading. */
struct LimbError
{
  std::string case_name, limb, why;
  double root = 0, mid_upper = 0, middle = 0, mid_lower = 0, distal = 0;  ///< centroid error (mm)
  double tip = 0;  ///< error of the limb's extremity vertex (hand or toe tip, mm)
  double middle_along = 0, middle_across = 0, distal_along = 0, distal_across = 0;  ///< mm
  double twist_upper = 0, twist_lower = 0;  ///< degrees
  double root_along = 0, middle_signed = 0, distal_signed = 0;  ///< signed along-limb error (mm, + towards the tip)
  double length_ratio = 1;  ///< reading's root-middle-distal centroid chain length over the truth's
  double bend_truth_deg = 0, bend_offset_mm = NAN;  ///< the truth's total bend; reading's bend minus the truth's, along the limb
};

LimbError
measureLimb (const Limb& limb, const LimbStations& st, const Eigen::MatrixX3d& truth, const Eigen::MatrixX3d& reading)
{
  std::array<Eigen::Vector3d, kStations> ct, cr;
  for (int k = 0; k < kStations; ++k) {
    ct[k] = centroid (truth, st.ring[static_cast<std::size_t> (k)]);
    cr[k] = centroid (reading, st.ring[static_cast<std::size_t> (k)]);
  }
  // The limb's axis at station k: the direction of its bone (root to middle joint, middle to distal),
  // the two bones' mean direction at the middle joint.
  auto tangent = [] (const std::array<Eigen::Vector3d, kStations>& c, int k) {
    const Eigen::Vector3d upper = (c[kStationsPerBone] - c[1]).normalized (), lower = (c[kStations - 1] - c[kStationsPerBone]).normalized ();
    return k < kStationsPerBone ? upper : k > kStationsPerBone ? lower : Eigen::Vector3d ((upper + lower).normalized ());
  };
  auto err = [&] (int k) { return 1000.0 * (cr[k] - ct[k]).norm (); };
  LimbError e;
  e.limb = limb.name;
  const int mid_upper = kStationsPerBone / 2, middle = kStationsPerBone, mid_lower = kStationsPerBone + kStationsPerBone / 2,
            distal = kStations - 1;
  e.root = err (1);
  e.mid_upper = err (mid_upper);
  e.middle = err (middle);
  e.mid_lower = err (mid_lower);
  e.distal = err (distal);
  e.tip = 1000.0 * (reading.row (st.tip_vertex) - truth.row (st.tip_vertex)).norm ();
  for (const auto& [k, along, across] : {std::make_tuple (middle, &e.middle_along, &e.middle_across),
                                         std::make_tuple (distal, &e.distal_along, &e.distal_across)}) {
    const Eigen::Vector3d d = cr[k] - ct[k], t = tangent (ct, k);
    *along = 1000.0 * std::abs (d.dot (t));
    *across = 1000.0 * (d - d.dot (t) * t).norm ();
  }
  auto signedAlong = [&] (int k) { return 1000.0 * (cr[k] - ct[k]).dot (tangent (ct, k)); };
  e.root_along = signedAlong (1);
  e.middle_signed = signedAlong (middle);
  e.distal_signed = signedAlong (distal);
  e.length_ratio = ((cr[middle] - cr[1]).norm () + (cr[distal] - cr[middle]).norm ()) / ((ct[middle] - ct[1]).norm () + (ct[distal] - ct[middle]).norm ());
  e.twist_upper = twistDegrees (truth, reading, st.ring[mid_upper], tangent (ct, mid_upper), tangent (cr, mid_upper));
  e.twist_lower = twistDegrees (truth, reading, st.ring[mid_lower], tangent (ct, mid_lower), tangent (cr, mid_lower));
  double reading_deg = 0.0;
  const double bt = bendLocation (ct, st, &e.bend_truth_deg), br = bendLocation (cr, st, &reading_deg);
  e.bend_offset_mm = 1000.0 * (br - bt);
  return e;
}

std::string
setOf (const std::string& name)
{
  return name.rfind ("Boxing_Toes", 0) == 0 ? "held out (Boxing_Toes)" : "development (CMU 01_01 + 01_03, presets)";
}

/** Medians per set and limb kind (arms, legs), and over the limbs whose middle joint is > 40 mm off. */
std::string
summaryTable (const std::vector<LimbError>& all)
{
  std::ostringstream md;
  md << "| set | limbs | n | root | mid upper | middle joint | mid lower | distal joint | signed along: root / middle / distal "
        "| across: middle / distal | abs length change | abs twist upper / lower (deg) | abs bend offset (mm) |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  constexpr int kColumns = 14;
  for (const std::string set : {"development (CMU 01_01 + 01_03, presets)", "held out (Boxing_Toes)"})
    for (int group = 0; group < 3; ++group) {
      std::vector<double> c[kColumns];
      for (const LimbError& e : all) {
        const bool arm = e.limb.find ("arm") != std::string::npos;
        if (setOf (e.case_name) != set || (group == 0 && !arm) || (group == 1 && arm) || (group == 2 && e.middle <= 40.0))
          continue;
        const double v[kColumns] = {e.root, e.mid_upper, e.middle, e.mid_lower, e.distal, e.root_along, e.middle_signed, e.distal_signed,
                                    e.middle_across, e.distal_across, 100.0 * std::abs (e.length_ratio - 1.0), std::abs (e.twist_upper),
                                    std::abs (e.twist_lower), e.bend_truth_deg > 20.0 ? std::abs (e.bend_offset_mm) : NAN};
        for (int i = 0; i < kColumns; ++i)
          c[i].push_back (v[i]);
      }
      if (c[0].empty ())
        continue;
      md << "| " << set << " | " << (group == 0 ? "arms" : group == 1 ? "legs" : "middle joint > 40 mm off") << " | " << c[0].size ()
         << " | " << fixedCell (finiteMedian (c[0]), 0) << " | " << fixedCell (finiteMedian (c[1]), 0) << " | " << fixedCell (finiteMedian (c[2]), 0) << " | " << fixedCell (finiteMedian (c[3]), 0)
         << " | " << fixedCell (finiteMedian (c[4]), 0) << " | " << fixedCell (finiteMedian (c[5]), 0) << " / " << fixedCell (finiteMedian (c[6]), 0) << " / " << fixedCell (finiteMedian (c[7]), 0)
         << " | " << fixedCell (finiteMedian (c[8]), 0) << " / " << fixedCell (finiteMedian (c[9]), 0) << " | " << fixedCell (finiteMedian (c[10]), 1) << " % | " << fixedCell (finiteMedian (c[11]), 0)
         << " / " << fixedCell (finiteMedian (c[12]), 0) << " | " << fixedCell (finiteMedian (c[13]), 0) << " |\n";
    }
  return md.str ();
}

/** The geodesic fractions (LimbJointParameters) of the default template's rig joints: per limb
  * found by findTemplateLimbs, the median geodesic distance from its tip of the rest vertices within
  * kSlab of the plane across the bone at each joint, over the limb's length D. */
std::string
jointFractions (const autopose::PoseableTemplate& poseable, const std::vector<int>& dom)
{
  const autopose::TriangleMesh& mesh = poseable.restMesh ();
  const autopose::registration::TemplateLimbs limbs = autopose::registration::findTemplateLimbs (mesh);
  if (!limbs.valid ())
    throw autopose::InputError ("findTemplateLimbs found no five extremities on the default template.");
  const autopose::Skeleton& s = poseable.skeleton ();
  std::ostringstream md;
  md << "| limb (found) | rig limb | D (mm) | distal joint | middle joint | root joint |\n|---|---|---|---|---|---|\n";
  for (int l = 0; l < 4; ++l) {
    // The rig limb whose tip end site is nearest the found tip.
    const Limb* rig = &kLimbs[0];
    for (const Limb& limb : kLimbs)
      if ((mesh.vertices.row (limbs.tips[l]).transpose () - s[limb.tip]).norm () <
          (mesh.vertices.row (limbs.tips[l]).transpose () - s[rig->tip]).norm ())
        rig = &limb;
    md << "| " << (l < 2 ? "arm " : "leg ") << l % 2 << " | " << rig->name << " | " << fixedCell (1000.0 * limbs.length[l], 0);
    const int joints[3] = {rig->distal, rig->middle, rig->root};
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d axis = (s[autopose::jointBoneChild (joints[j])] - s[joints[j]]).normalized ();
      std::vector<double> g;
      for (Eigen::Index i = 0; i < mesh.numVertices (); ++i) {
        const int d = dom[static_cast<std::size_t> (i)];
        if ((d == rig->root || d == rig->middle || d == rig->distal || d == autopose::jointParent (joints[j])) &&
            std::abs ((mesh.vertices.row (i).transpose () - s[joints[j]]).dot (axis)) < kSlab &&
            (mesh.vertices.row (i).transpose () - s[joints[j]]).norm () < 0.15)
          g.push_back (limbs.geodesic[l][static_cast<std::size_t> (i)] / limbs.length[l]);
      }
      md << " | " << fixedCell (finiteMedian (g), 3);
    }
    md << " |\n";
  }
  return md.str ();
}


double
meanError (const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b)
{
  return (a - b).rowwise ().norm ().mean ();
}

/** The arms of one posed mesh against the truth, per stage snapshot: both arms' chain length ratio
  * and signed along-limb errors (mm, + towards the tip) at the root, middle and distal joints. */
std::string
armRow (const std::string& label, const std::vector<LimbStations>& stations, const Eigen::MatrixX3d& truth, const Eigen::MatrixX3d& posed)
{
  std::ostringstream row;
  row << "| " << label;
  for (int l = 0; l < 2; ++l) {
    const LimbError e = measureLimb (kLimbs[l], stations[static_cast<std::size_t> (l)], truth, posed);
    row << " | " << fixedCell (100.0 * (e.length_ratio - 1.0), 1) << " % | " << fixedCell (e.root_along, 0) << " / " << fixedCell (e.middle_signed, 0) << " / "
        << fixedCell (e.distal_signed, 0) << " | " << fixedCell (e.tip, 0);
  }
  row << " |\n";
  return row.str ();
}

/** The chosen primary's pairs on the arms (their template sample's nearest vertex dominated by an arm
  * joint): the median along-limb offset (mm, + towards the tip) of each pair's scan point from its
  * sample's truth position, along the truth bone the vertex belongs to, the median across, the count. */
std::string
pairRow (const autopose::registration::PoseResult& r, const autopose::PoseableTemplate& poseable, const std::vector<int>& dom,
         const std::vector<LimbStations>& stations, const autopose::TriangleMesh& truth)
{
  std::ostringstream row;
  if (!r.samples)
    return "| pairs | - |\n";
  const autopose::TriangleMesh& rest = poseable.restMesh ();
  for (int l = 0; l < 2; ++l) {
    const Limb& limb = kLimbs[l];
    const LimbStations& st = stations[static_cast<std::size_t> (l)];
    const Eigen::Vector3d root = centroid (truth.vertices, st.ring[1]), middle = centroid (truth.vertices, st.ring[kStationsPerBone]),
                          distal = centroid (truth.vertices, st.ring[kStations - 1]);
    std::vector<double> along, across;
    for (const pcl::Correspondence& c : r.correspondences) {
      const int v = r.samples->nearestVertex (rest, static_cast<std::size_t> (c.index_query));
      const int d = dom[static_cast<std::size_t> (v)];
      if (d != limb.root && d != limb.middle && d != limb.distal)
        continue;
      const Eigen::Vector3d axis = d == limb.root ? Eigen::Vector3d ((middle - root).normalized ()) : Eigen::Vector3d ((distal - middle).normalized ());
      const Eigen::Vector3d off = r.scan.row (c.index_match).transpose () - r.samples->positionOn (truth, static_cast<std::size_t> (c.index_query));
      along.push_back (1000.0 * off.dot (axis));
      across.push_back (1000.0 * (off - off.dot (axis) * axis).norm ());
    }
    row << " | " << along.size () << " pairs: along " << fixedCell (finiteMedian (along), 0) << ", across " << fixedCell (finiteMedian (across), 0);
  }
  return row.str () + " |\n";
}

/** -stages: poses each named case of a dump (its _scan.pcd, one reading: no turned or side
  * variants) and measures both arms after every stage of the flow (the observer's last state of
  * each stage, MVC image), and the along-limb bias of the arms' pairs against the truth. */
std::string
stageTables (const std::string& dir, const std::vector<std::string>& cases, const autopose::PoseableTemplate& poseable,
             const std::vector<int>& dom, const std::vector<LimbStations>& stations, const autopose::registration::GradientFlowParameters& flow,
             const std::string& write_dir)
{
  const autopose::TriangleMesh mesh = autopose::loadDefaultTemplate ();
  const autopose::TemplateBundleOptions bundle_options;
  const autopose::TemplateBundle bundle = autopose::loadOrBuildTemplateBundle (mesh, autopose::defaultTemplateBundleCachePath (mesh, bundle_options), bundle_options);
  std::ostringstream md;
  for (const std::string& name : cases) {
    const autopose::TriangleMesh truth = autopose::loadMesh (dir + "/" + name + "_truth.ply");
    const auto scan = autopose::loadCloud (dir + "/" + name + "_scan.pcd");
    autopose::registration::PoseOptions o;
    o.turned_reading = false;
    o.side_hypotheses = false;
    o.flow = flow;
    std::vector<std::pair<std::string, Eigen::MatrixX3d>> snaps;
    int last_stage = -1, last_it = -1, solve = 0;
    o.on_iteration = [&] (const autopose::registration::GradientFlowIterationInfo& info, const Eigen::MatrixX3d& x) {
      if (info.stage == 1 && last_stage > 1)
        ++solve;
      if (info.stage != last_stage || info.iteration < last_it)
        snaps.emplace_back ("solve " + std::to_string (solve) + " stage " + std::to_string (info.stage), x);
      else
        snaps.back ().second = x;
      last_stage = info.stage;
      last_it = info.iteration;
    };
    const autopose::registration::PoseResult r = autopose::registration::poseTemplate (bundle, *scan, o);
    if (r.status != autopose::registration::PoseStatus::posed) {
      md << "\n" << name << " (refused: " << r.reason << ")\n";
      continue;
    }
    md << "\n" << name << " (posed)\n\n"
       << "| after | left arm length change | left signed along root / middle / distal | left hand tip | right arm length change "
          "| right signed along root / middle / distal | right hand tip |\n|---|---|---|---|---|---|---|\n";
    Eigen::MatrixX3d posed;
    for (const auto& [label, x] : snaps) {
      bundle.weights.apply (x, posed);
      md << armRow (label, stations, truth.vertices, posed);
    }
    if (!write_dir.empty () && r.status == autopose::registration::PoseStatus::posed) {
      // The last state's MVC image and the truth, in the dump's layout (-dump write_dir reads them).
      autopose::TriangleMesh image = truth;
      image.vertices = posed;
      autopose::saveMeshPLY (write_dir + "/" + name + "_reading0.ply", image);
      autopose::saveMeshPLY (write_dir + "/" + name + "_truth.ply", truth);
      std::ofstream (write_dir + "/readings.csv", std::ios::app)
          << name << ",0,x,0,1,0,0,0,0,0,0,0,0,0," << fixedCell (1000.0 * meanError (truth.vertices, posed), 1) << ",0,0\n";
    }
    md << "\narm pairs (left, right)" << pairRow (r, poseable, dom, stations, truth) << "pairs " << r.correspondences.size ()
       << ", rejected " << r.flow.rejected_correspondences << ", re-checked " << r.flow.rechecked_correspondences
       << (r.flow.recheck_reverted ? " (reverted)" : "") << ", vertex mean " << fixedCell (1000.0 * meanError (truth.vertices, r.posed.vertices), 1) << " mm (after detail)\n";
  }
  return md.str ();
}

} // namespace

static int
runTool (int argc, char** argv)
{
  if (find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help") || argc < 2) {
    print_info ("Syntax is: %s -dump dir [-o file.md] | -fractions | -dump dir -stages case,case... [-write dir]\n"
                "  [-recheck_across] [-recheck_distance d] [-rounds n] [-bone_stiffness k]\n  Per limb of every kept reading autopose_benchmark_motion -dump wrote: the error of\n"
                "  the limb's cross-section centroids (mm) at the root joint, mid upper bone, middle joint (elbow/knee),\n"
                "  mid lower bone and distal joint (wrist/ankle), along and across the limb, the twist of each bone\n"
                "  and the offset of the reading's bend from the truth's along the limb (limbs bent > 20 deg).\n"
                "  -fractions: the geodesic fractions of the default template's rig joints (LimbJointParameters).\n"
                "  -stages: poses each named case's <dir>/<case>_scan.pcd (one reading: no turned or side variants)\n"
                "  and prints both arms' chain length change and signed along-limb errors after every flow stage,\n"
                "  the along-limb bias of the arms' pairs against the truth and the vertex mean; -write puts the\n"
                "  final MVC images in a folder that -dump reads; the other options set the flow's parameters.\n", argv[0]);
    return 0;
  }
  static const autopose::CommandLineOptions command_line{{"-dump", "-o", "-stages", "-bone_stiffness", "-recheck_distance", "-rounds", "-write"}, {"-fractions", "-recheck_across"}};
  if (const std::string bad = autopose::checkCommandLine (argc, argv, command_line); !bad.empty ()) {
    print_error ("%s\n", bad.c_str ());
    return 1;
  }
  std::string dir, out_path;
  parse_argument (argc, argv, "-dump", dir);
  parse_argument (argc, argv, "-o", out_path);
  const autopose::PoseableTemplate poseable = autopose::PoseableTemplate::fromDefaultTemplate ();
  const std::vector<int> dom = poseable.dominantJoint ();
  if (find_switch (argc, argv, "-fractions")) {
    print_info ("%s", jointFractions (poseable, dom).c_str ());
    return 0;
  }
  std::vector<LimbStations> stations;
  for (const Limb& limb : kLimbs)
    stations.push_back (stationsOf (limb, poseable, dom));
  std::string stage_cases;
  if (parse_argument (argc, argv, "-stages", stage_cases) > 0) {
    std::vector<std::string> names;
    std::stringstream ss (stage_cases);
    for (std::string c; std::getline (ss, c, ',');)
      names.push_back (c);
    autopose::registration::GradientFlowParameters flow;
    parse_argument (argc, argv, "-bone_stiffness", flow.material.limb_joints.bone_stiffness);
    parse_argument (argc, argv, "-recheck_distance", flow.rejection.recheck_distance);
    parse_argument (argc, argv, "-rounds", flow.plastic.rounds);
    if (find_switch (argc, argv, "-recheck_across"))
      flow.rejection.recheck_across_surface = true;
    std::string write_dir;
    parse_argument (argc, argv, "-write", write_dir);
    print_info ("%s", stageTables (dir, names, poseable, dom, stations, flow, write_dir).c_str ());
    return 0;
  }
  std::vector<autopose::tools::DumpedReading> rows = autopose::tools::readDumpedReadings (dir);
  rows.erase (std::remove_if (rows.begin (), rows.end (), [] (const autopose::tools::DumpedReading& r) { return !r.chosen; }), rows.end ());
  std::vector<LimbError> all;
  std::ostringstream cases;
  cases << "| case | judged | limb | root | mid upper | middle | mid lower | distal | tip | signed along root / middle / distal | across middle "
           "| length change | twist upper / lower | truth bend (deg) | bend offset (mm) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const autopose::tools::DumpedReading& row : rows) {
    const std::string base = dir + "/" + dumpFileName (row.name);
    autopose::TriangleMesh truth, posed;
    try {
      truth = autopose::loadMesh (base + "_truth.ply");
      posed = autopose::loadMesh (base + "_reading" + std::to_string (row.index) + ".ply");
    }
    catch (const std::exception& e) {
      print_warn ("Not measured: %s (%s)\n", row.name.c_str (), e.what ());
      continue;
    }
    if (truth.numVertices () != poseable.restMesh ().numVertices () || posed.numVertices () != truth.numVertices ())
      throw autopose::InputError ("'" + base + "': the truth and reading must have the default template's vertices.");
    for (std::size_t l = 0; l < stations.size (); ++l) {
      LimbError e = measureLimb (kLimbs[l], stations[l], truth.vertices, posed.vertices);
      e.case_name = row.name;
      e.why = row.why;
      all.push_back (e);
      cases << "| " << row.name << " | " << row.why << " | " << e.limb << " | " << fixedCell (e.root, 0) << " | " << fixedCell (e.mid_upper, 0) << " | "
            << fixedCell (e.middle, 0) << " | " << fixedCell (e.mid_lower, 0) << " | " << fixedCell (e.distal, 0) << " | " << fixedCell (e.tip, 0) << " | " << fixedCell (e.root_along, 0) << " / "
            << fixedCell (e.middle_signed, 0) << " / " << fixedCell (e.distal_signed, 0) << " | " << fixedCell (e.middle_across, 0) << " | "
            << fixedCell (100.0 * (e.length_ratio - 1.0), 1) << " % | " << fixedCell (e.twist_upper, 0) << " / " << fixedCell (e.twist_lower, 0) << " | " << fixedCell (e.bend_truth_deg, 0)
            << " | " << fixedCell (e.bend_offset_mm, 0) << " |\n";
    }
  }
  std::ostringstream md;
  md << "# Benchmark: where a posed limb's error sits\n\nWritten by `autopose_benchmark_limb_error -dump DIR -o FILE` from the dump of "
        "`autopose_benchmark_motion ... -dump DIR` (the kept reading of every posed case). Per limb: the error (mm) of the centroid of "
        "the limb's cross-section ring (the rest template's vertices within "
     << fixedCell (1000.0 * kSlab, 0) << " mm of the plane across the bone) between the reading and the truth, at the root joint (shoulder, hip; "
        "one tenth down the bone), mid upper bone, the middle joint (elbow, knee), mid lower bone and the distal joint (wrist, ankle); "
        "along / across: that error's part along the truth limb's axis and across it; twist: the bone's turn about its axis at mid "
        "bone; bend offset: the reading's bend location (the station whose two-segment polyline fits the centroid chain best) minus the "
        "truth's, along the limb, for limbs whose truth bends more than 20 deg. Medians.\n\n"
     << summaryTable (all) << "\n## Every limb\n\n" << cases.str ();
  print_info ("%s", md.str ().c_str ());
  if (!out_path.empty ())
    autopose::saveTextFile (out_path, md.str ());  // whole or not at all; a FileError names the file
  return 0;
}

int
main (int argc, char** argv)
{
  return autopose::runToolMain (argc, argv, runTool);
}

// autopose_benchmark_contact: two simulated people in contact (side by side 0-5 cm apart, a hand
// on the other's shoulder) and one person alone, posed with autopose_pose's defaults; a table of
// what the pipeline did and how the pose compares with both people's truth (contact_pairs.h).
// Usage: autopose_benchmark_contact [-out table.md] [-only design|held_out] [-cameras three|front]

#include "contact_pairs.h"

#include <autopose/common/exceptions.h>

#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>

using namespace autopose;
using namespace autopose::test;

namespace {

/** The cases: the design set (looked at while choosing the rule) and the held-out set. */
std::vector<ContactCase>
contactCases ()
{
  std::vector<ContactCase> cases;
  // Each case gets the next seed, so that every scan is seeded apart.
  const auto add = [&] (ContactCase c, bool held) {
    c.held_out = held;
    c.seed = static_cast<std::uint64_t> (cases.size () + 1);
    cases.push_back (c);
  };
  const auto side = [&] (const std::string& name, double gap, const std::string& pose, const ShapeVariation& b, bool held) {
    add (sideBySideCase (name, gap, pose, b), held);
  };
  const auto shoulder = [&] (const std::string& name, const Eigen::Vector3d& dir, const ShapeVariation& b, bool held) {
    add (handOnShoulderCase (name, dir, b), held);
  };
  const auto alone = [&] (const std::string& name, const std::string& pose, bool held) { add (aloneCase (name, pose), held); };
  ShapeVariation shorter;
  shorter.height_scale = 0.95;
  const Eigen::Vector3d level (1, 0, 0), down (1, -0.1, 0), forward (1, -0.2, 0.1);
  for (const char* cameras : {"three", "front"}) {
    const std::size_t first = cases.size ();
    for (const char* pose : {"rest", "walking", "hands_on_hips", "arms_crossed", "t_pose"})
      for (double gap : {0.0, 0.02, 0.05})
        side (std::string ("side by side, ") + pose + ", " + cameras, gap, pose, ShapeVariation (), false);
    for (const Eigen::Vector3d& dir : {down, level, forward})
      for (const ShapeVariation& b : {shorter, ShapeVariation::random (3, 0.5)})
        shoulder (std::string ("hand on shoulder, ") + cameras, dir, b, false);
    for (std::size_t i = first; i < cases.size (); ++i)
      cases[i].cameras = cameras;
  }
  alone ("one person, rest", "rest", false);
  alone ("one person, walking", "walking", false);
  // Held out: other bodies, gaps, poses and arm directions, never looked at while deciding.
  side ("side by side walking, 1 cm, another person", 0.01, "walking", ShapeVariation::anotherPerson (), true);
  side ("side by side, 3.5 cm, random shape", 0.035, "rest", ShapeVariation::random (11), true);
  side ("side by side hands on hips, 1 cm, random shape", 0.01, "hands_on_hips", ShapeVariation::random (21), true);
  side ("side by side arms crossed, touching, another person, front", 0.0, "arms_crossed", ShapeVariation::anotherPerson (), true);
  cases.back ().cameras = "front";
  side ("side by side fighting stance, touching, random shape", 0.0, "fighting_stance", ShapeVariation::random (8), true);
  shoulder ("hand on shoulder, arm forward, random shape", Eigen::Vector3d (1, -0.15, 0.25), ShapeVariation::random (5, 0.5), true);
  shoulder ("hand on shoulder, arm up, random shape, front", Eigen::Vector3d (1, 0.1, 0), ShapeVariation::random (6, 0.5), true);
  cases.back ().cameras = "front";
  alone ("one person, arms crossed", "arms_crossed", true);
  alone ("one person, fighting stance", "fighting_stance", true);
  return cases;
}

std::string
verdict (const ContactOutcome& o)
{
  if (!o.posed)
    return "refused";
  return o.uncertain ? "uncertain" : "**confident**";
}

} // namespace

int
main (int argc, char** argv)
{
  std::string out_path, only, cameras_only;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "-out")
      out_path = argv[i + 1];
    else if (key == "-cameras")
      cameras_only = argv[i + 1];
    else if (key == "-only")
      only = argv[i + 1];
    else {
      std::fprintf (stderr, "unknown option %s; use -out file.md, -only design|held_out, -cameras three|front\n", key.c_str ());
      return 1;
    }
  }
  try {
    const PoseableTemplate person = PoseableTemplate::fromDefaultTemplate ();
    const TemplateBundle bundle = defaultBundle ();
    std::ostringstream table;
    table << "| set | scene | gap mm | scan pieces | result | compactness | unexplained % | scan uncovered % | "
             "posed to | vertex mean mm | max mm | width / true | on the other % | CPU s |\n"
          << "|---|---|---:|---:|---|---:|---:|---:|---|---:|---:|---:|---:|---:|\n";
    for (const ContactCase& c : contactCases ()) {
      if ((only == "design" && c.held_out) || (only == "held_out" && !c.held_out) ||
          (!cameras_only.empty () && c.cameras != cameras_only))
        continue;
      const ContactScene scene = makeContactScene (person, c);
      const std::clock_t start = std::clock ();
      const registration::PoseResult r = registration::poseTemplate (bundle, scene.scan);
      const double cpu = static_cast<double> (std::clock () - start) / CLOCKS_PER_SEC;
      const ContactOutcome o = judgeContact (scene, r);
      char row[512];
      std::snprintf (row, sizeof (row), "| %s | %s | %s | %d | %s | %.2f | %.1f | %.1f | %c | %.0f | %.0f | %.2f | %.1f | %.0f |\n",
                     c.held_out ? "held-out" : "design", c.name.c_str (),
                     c.alone ? "-" : std::to_string (static_cast<int> (std::lround (1000.0 * scene.surface_gap))).c_str (),
                     o.scan_pieces, verdict (o).c_str (), o.compactness_ratio, 100.0 * o.unexplained_region,
                     100.0 * o.scan_uncovered, o.person, 1000.0 * o.mean_error, 1000.0 * o.max_error,
                     o.true_width > 0.0 ? o.width / o.true_width : 0.0, 100.0 * o.on_other, cpu);
      std::cout << row << "    " << o.message.substr (0, 300) << std::endl;
      table << row;
    }
    if (!out_path.empty ()) {
      std::ofstream f (out_path);
      f << table.str ();
      if (!f)
        throw FileError ("cannot write " + out_path);
    }
  }
  catch (const std::exception& e) {
    std::fprintf (stderr, "Error: %s\n", e.what ());
    return 1;
  }
  return 0;
}

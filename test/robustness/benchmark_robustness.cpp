// autopose_benchmark_robustness: a fork-per-trial mutation fuzzer of every reader (an AFL-style
// driver: a generated seed corpus, mutated by truncation, bit flips, hostile numbers in headers,
// byte insertion and deletion), then the peak memory of every tool on a 2M-point cloud. Each
// trial runs in a child process with a time and memory limit, so that a crash (a signal), a hang
// (the time limit) and an exception other than autopose's own are counted, not fatal; an accepted
// input is checked against the loader's guarantees (silent garbage: a non-finite or implausible
// point, a face index out of range). Writes the tables to -out (doc/benchmark_robustness.md).

#include "robustness_inputs.h"

#include <autopose/common/cloud_io.h>
#include <autopose/common/command_line.h>
#include <autopose/common/coordinate_checks.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/progress.h>
#include <autopose/common/tool_main.h>
#include <autopose/simulation/motion_clip.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include <sys/resource.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <tuple>

using namespace autopose;
using namespace autopose::test;
namespace fs = std::filesystem;

namespace {

enum Outcome { kAccepted = 0, kRefused = 1, kForeignException = 2, kGarbage = 3, kCrash = 4, kHang = 5 };

struct Tally
{
  long trials = 0, accepted = 0, refused = 0, foreign = 0, garbage = 0, crashes = 0, hangs = 0;
  long peak_kb = 0;
  double seconds = 0.0;
};

/** Runs load and tells how it ended: kAccepted when it returns, kRefused on autopose's own
  * refusals (FileError, InputError), kForeignException on any other exception. */
template <typename Load>
Outcome
loadOutcome (Load&& load)
{
  try {
    load ();
  }
  catch (const FileError&) {
    return kRefused;
  }
  catch (const InputError&) {
    return kRefused;
  }
  catch (...) {
    return kForeignException;
  }
  return kAccepted;
}

/** Child: load the file (FileError or InputError: refused), then check what came back against
  * the loaders' guarantees (finite, plausible coordinates; face indices in range). */
int
loadAndCheck (const std::string& path, bool as_mesh)
{
  TriangleMesh mesh;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud;
  const Outcome loaded = loadOutcome ([&] {
    if (as_mesh)
      mesh = loadMesh (path);
    else
      cloud = loadCloud (path);
  });
  if (loaded != kAccepted)
    return loaded;
  try {
    if (as_mesh) {
      if (mesh.numFaces () == 0 || !mesh.vertices.allFinite () || mesh.faces.minCoeff () < 0 ||
          mesh.faces.maxCoeff () >= mesh.numVertices ())
        return kGarbage;
      requirePlausibleCoordinates (mesh.vertices, path);
    }
    else {
      if (!cloud || cloud->empty ())
        return kGarbage;
      requirePlausibleCoordinates (*cloud, path);
    }
  }
  catch (...) {
    return kGarbage;
  }
  return kAccepted;
}

/** Child: the BVH reader (loadMotionClip, Assimp underneath); an accepted clip must have frames,
  * joints and finite numbers, and pose every frame. */
int
loadClipAndCheck (const std::string& path)
{
  MotionClip clip;
  const Outcome loaded = loadOutcome ([&] { clip = loadMotionClip (path); });
  if (loaded != kAccepted)
    return loaded;
  if (clip.numFrames () == 0 || clip.numJoints () == 0 || clip.root_positions.size () != clip.rotations.size ())
    return kGarbage;
  for (int f = 0; f < clip.numFrames (); ++f)
    for (const Eigen::Vector3d& x : clip.jointPositions (f))
      if (!x.allFinite ())
        return kGarbage;
  return kAccepted;
}

/** Runs f in a child with limits; returns its outcome and adds its peak memory. */
Outcome
inChild (const std::function<int ()>& f, int seconds, long memory_mb, long& peak_kb)
{
  const pid_t pid = ::fork ();
  if (pid == 0) {
#ifndef __SANITIZE_ADDRESS__  // ASan's shadow memory alone exceeds any address-space limit
    struct rlimit as = {static_cast<rlim_t> (memory_mb) << 20, static_cast<rlim_t> (memory_mb) << 20};
    ::setrlimit (RLIMIT_AS, &as);
#else
    (void) memory_mb;
#endif
    ::alarm (static_cast<unsigned> (seconds));
    std::_Exit (f ());
  }
  int status = 0;
  struct rusage usage;
  ::wait4 (pid, &status, 0, &usage);
  peak_kb = std::max (peak_kb, usage.ru_maxrss);
  if (WIFSIGNALED (status))
    return WTERMSIG (status) == SIGALRM ? kHang : kCrash;
  const int code = WEXITSTATUS (status);
  return code <= kGarbage ? static_cast<Outcome> (code) : kCrash;
}

std::string
mutate (const std::string& seed, std::mt19937& rng)
{
  std::string s = seed;
  const auto at = [&] (std::size_t n) { return std::uniform_int_distribution<std::size_t> (0, n ? n - 1 : 0) (rng); };
  static const char* hostile[] = {"-5", "4000000000", "0", "2147483648", "nan", "1e30", "-1", "99999999999999999999",
                                  "4294967296", "1e-40", "inf", "3.4e38", "", "x"};
  const int kind = static_cast<int> (at (6));
  const std::size_t header = std::min<std::size_t> (s.size (), 400);
  switch (kind) {
  case 0:  // truncation
    s.resize (at (s.size ()));
    break;
  case 1:  // bit flips
    for (int k = 0, n = 1 + static_cast<int> (at (8)); k < n && !s.empty (); ++k)
      s[at (s.size ())] ^= static_cast<char> (1 << at (8));
    break;
  case 2:  // a number of the header (or of a text line) replaced by a hostile one
  case 3: {
    const std::size_t limit = kind == 2 ? header : s.size ();
    for (int tries = 0; tries < 20; ++tries) {
      const std::size_t i = at (limit);
      if (i < s.size () && std::isdigit (static_cast<unsigned char> (s[i]))) {
        std::size_t b = i, e = i;
        while (b > 0 && (std::isdigit (static_cast<unsigned char> (s[b - 1])) || s[b - 1] == '.' || s[b - 1] == '-'))
          --b;
        while (e < s.size () && (std::isdigit (static_cast<unsigned char> (s[e])) || s[e] == '.' || s[e] == 'e'))
          ++e;
        s.replace (b, e - b, hostile[at (sizeof (hostile) / sizeof (hostile[0]))]);
        break;
      }
    }
    break;
  }
  case 4:  // random bytes inserted
    s.insert (at (s.size () + 1), std::string (1 + at (16), static_cast<char> (at (256))));
    break;
  default:  // a chunk deleted or duplicated
    if (s.size () > 2) {
      const std::size_t b = at (s.size ()), n = 1 + at (std::min<std::size_t> (s.size () - b, 512));
      if (at (2))
        s.erase (b, n);
      else
        s.insert (b, s.substr (b, n));
    }
  }
  return s;
}

/** 2M points of two stacked body clouds, written as binary PCD. */
std::string
largeCloud (const std::string& dir)
{
  const std::string path = dir + "/body_2M.pcd";
  if (!fs::exists (path)) {
    pcl::PointCloud<pcl::PointXYZ> cloud = bodyCloud (2000000, 7);
    pcl::io::savePCDFileBinary (path, cloud);
  }
  return path;
}

void
printHelp (const char* name)
{
  std::printf (
      "Syntax is: %s [options]\n"
      "  Fuzzes every reader (a mutated, generated seed corpus; one child process per trial, with a time and\n"
      "  memory limit), then measures each tool's peak memory on a 2M-point cloud; prints the tables.\n"
      "  where options are:\n"
      "     -seconds s      = fuzzing time per reader and format, in seconds (default: 20)\n"
      "     -seed n         = the mutation generator's seed (default: 1)\n"
      "     -corpus dir     = folder for the generated seed corpus and crashing inputs (default: robustness_corpus)\n"
      "     -tools dir      = folder of the autopose tools for the peak-memory rows (default: none, rows skipped)\n"
      "     -tool_seconds s = time limit of each tool run on the 2M-point cloud (default: 300)\n"
      "     -out file.md    = also write the tables there, e.g. doc/benchmark_robustness.md (default: none)\n"
      "     -h              = this help\n",
      name);
}

int
runBenchmark (int argc, char** argv)
{
  if (pcl::console::find_switch (argc, argv, "-h") || pcl::console::find_switch (argc, argv, "--help")) {
    printHelp (argv[0]);
    return 0;
  }
  static const autopose::CommandLineOptions command_line{
      {"-seconds", "-seed", "-tool_seconds", "-out", "-corpus", "-tools"}, {}};
  if (const std::string bad = autopose::checkCommandLine (argc, argv, command_line); !bad.empty ()) {
    pcl::console::print_error ("%s\n", bad.c_str ());
    return 1;
  }
  double seconds = 20.0;
  int seed = 1, tool_seconds = 300;
  std::string out, dir = "robustness_corpus", tools;
  autopose::parseOption (argc, argv, "-seconds", seconds, 0.1, 3600.0);
  autopose::parseOption (argc, argv, "-seed", seed, 0, 2147483647);
  autopose::parseOption (argc, argv, "-tool_seconds", tool_seconds, 10, 3600);
  pcl::console::parse_argument (argc, argv, "-out", out);
  pcl::console::parse_argument (argc, argv, "-corpus", dir);
  pcl::console::parse_argument (argc, argv, "-tools", tools);
  pcl::console::setVerbosityLevel (pcl::console::L_ALWAYS);
  fs::create_directories (dir + "/crashes");
  std::vector<std::string> seeds = writeEveryFormat (dir);
  // .txt is the .xyz reader under another name; .bvh the motion-clip reader (autopose_simulate -bvh).
  writeAll (dir + "/body.txt", xyzText (*verticesToCloud (bodyMesh ())));
  seeds.push_back (dir + "/body.txt");
  writeAll (dir + "/clip.bvh", bvhText ());
  seeds.push_back (dir + "/clip.bvh");
  std::mt19937 rng (static_cast<unsigned> (seed));
  std::map<std::string, Tally> tallies;
  std::vector<std::string> order;
  autopose::Progress progress ("autopose_benchmark_robustness");
  for (const std::string& seed_path : seeds)
    for (const bool as_mesh : {false, true}) {
      const std::string ext = fs::path (seed_path).extension ().string ();
      const bool clip = ext == ".bvh";
      if (as_mesh && (ext == ".pcd" || ext == ".xyz" || ext == ".txt" || clip))
        continue;
      const std::string name = fs::path (seed_path).filename ().string () +
                               (clip ? " (loadMotionClip)" : as_mesh ? " (loadMesh)" : " (loadCloud)");
      order.push_back (name);
      Tally& t = tallies[name];
      const std::string original = readAll (seed_path);
      const std::string trial = dir + "/trial" + ext;
      progress.stage (name);
      const auto start = std::chrono::steady_clock::now ();
      while (std::chrono::duration<double> (std::chrono::steady_clock::now () - start).count () < seconds) {
        progress.fraction (std::chrono::duration<double> (std::chrono::steady_clock::now () - start).count () / seconds,
                           std::to_string (t.trials) + " trials");
        const std::string input = mutate (original, rng);
        writeAll (trial, input);
        const Outcome o = inChild ([&] { return clip ? loadClipAndCheck (trial) : loadAndCheck (trial, as_mesh); }, 10, 4096,
                                   t.peak_kb);
        ++t.trials;
        (o == kAccepted ? t.accepted : o == kRefused ? t.refused : o == kForeignException ? t.foreign
         : o == kGarbage ? t.garbage : o == kCrash ? t.crashes : t.hangs)++;
        if (o >= kForeignException) {
          const std::string keep = dir + "/crashes/" + std::to_string (o) + "_" + std::to_string (t.trials) + "_" +
                                   fs::path (seed_path).filename ().string ();
          writeAll (keep, input);
          progress.clear ();
          std::fprintf (stderr, "%s: outcome %d, kept as %s\n", name.c_str (), o, keep.c_str ());
        }
      }
      t.seconds = std::chrono::duration<double> (std::chrono::steady_clock::now () - start).count ();
      progress.clear ();
      std::printf ("%-32s %7ld trials  accepted %6ld  refused %6ld  foreign exceptions %ld  garbage %ld  crashes %ld  hangs %ld  peak %ld MB\n",
                   name.c_str (), t.trials, t.accepted, t.refused, t.foreign, t.garbage, t.crashes, t.hangs, t.peak_kb / 1024);
      std::fflush (stdout);
    }

  // Peak memory (and time, exit code) of every tool on a 2M-point cloud.
  std::vector<std::string> tool_rows;
  if (!tools.empty ()) {
    const std::string cloud = largeCloud (dir);
    const std::vector<std::tuple<std::string, std::string, std::string>> runs = {
        {"autopose_gps", cloud + " " + dir + "/gps_out.pcd", dir + "/gps_out.pcd"},
        {"autopose_correspond", "default " + cloud + " " + dir + "/corr_out.txt", dir + "/corr_out.txt"},
        {"autopose_pose", "default " + cloud + " " + dir + "/pose_out.ply", dir + "/pose_out.ply"},
        {"autopose_pose_sequence", "default " + cloud + " -o " + dir + "/sequence_out", dir + "/sequence_out/body_2M.ply"}};
    for (const auto& [tool, args, output] : runs) {
      progress.stage (tool + " on a 2,000,000-point cloud");
      fs::remove (output);
      const std::string command = tools + "/" + tool + " " + args + " > " + dir + "/tool.log 2>&1";
      long peak = 0;
      const auto start = std::chrono::steady_clock::now ();
      int code = -1;
      const Outcome o = inChild ([&] {
        const int status = std::system (command.c_str ());
        return WIFEXITED (status) ? WEXITSTATUS (status) : 9;
      }, tool_seconds, 1 << 20, peak);
      code = o;
      const double s = std::chrono::duration<double> (std::chrono::steady_clock::now () - start).count ();
      char row[256];
      // A refusal must leave nothing (autopose_correspond writes its "# refused" report by design).
      const bool left = code != 0 && fs::exists (output);
      const bool report = tool == "autopose_correspond" || tool == "autopose_pose_sequence";
      std::snprintf (row, sizeof (row), "| %s | 2,000,000 | %d | %.1f | %ld | %s |", tool.c_str (), code, s, peak / 1024,
                     code == 0 ? "-" : !left ? "no" : report ? "its '# refused' report, by design" : "**yes**");
      tool_rows.push_back (row);
      progress.clear ();
      std::printf ("%s\n", row);
      std::fflush (stdout);
    }
  }
  progress.finish ("every reader and tool tried");

  Tally total;
  for (const auto& [name, t] : tallies) {
    total.trials += t.trials, total.accepted += t.accepted, total.refused += t.refused, total.foreign += t.foreign;
    total.garbage += t.garbage, total.crashes += t.crashes, total.hangs += t.hangs;
    total.peak_kb = std::max (total.peak_kb, t.peak_kb);
  }
  std::printf ("TOTAL %ld trials: crashes %ld, hangs %ld, foreign exceptions %ld, silent garbage %ld\n", total.trials, total.crashes,
               total.hangs, total.foreign, total.garbage);
  if (!out.empty ()) {
    std::string md = "# Robustness benchmark (issue 23)\n\n"
        "Written by `autopose_benchmark_robustness` (test/robustness/benchmark_robustness.cpp); rerun with\n\n"
        "    nice build/test/robustness/autopose_benchmark_robustness -seconds " + std::to_string (static_cast<int> (seconds)) +
        " -seed " + std::to_string (seed) + " -tools build/tools \\\n        -corpus build/robustness_corpus -out doc/benchmark_robustness.md\n\n"
        "## Readers: a mutation fuzzer\n\n"
        "An AFL-style driver built with g++ (no libFuzzer needed): the seed corpus is generated (a 642-vertex,\n"
        "1,280-triangle ellipsoid body of 0.5 x 1.7 x 0.3 m in every format the readers take, and a 12-frame,\n"
        "11-joint BVH clip), never committed;\n"
        "each trial mutates one seed (truncation at a random offset, 1-8 bit flips, a number of the header or\n"
        "of a text line replaced by a hostile one: -5, 4000000000, 2^31, 2^32, nan, inf, 1e30, 3.4e38, 1e-40, an\n"
        "empty string..., random bytes inserted, a chunk deleted or duplicated) and loads it with `loadCloud`,\n"
        "`loadMesh` or `loadMotionClip` (autopose_simulate -bvh; Assimp parses, autopose builds the clip) in a\n"
        "forked child limited to 10 s and 4 GB of address space. Counted: a **crash** is a\n"
        "signal, a **hang** the time limit, an **other exception** anything but autopose's FileError/InputError\n"
        "(e.g. `std::bad_alloc`, which a tool would print as a bare type name), **silent garbage** an accepted\n"
        "input that breaks the loaders' guarantees (a non-finite or implausible coordinate, a face index out of\n"
        "range, no triangle; a clip without frames or whose joints do not pose to finite positions). A mutation that stays a well-formed file of other numbers (a flipped bit in a\n"
        "binary coordinate) is accepted: no format without a checksum can tell, so it is not counted as garbage.\n"
        "A refused trial leaves no output (the loaders write nothing). Peak MB is the largest resident size of\n"
        "one trial. " + std::to_string (static_cast<int> (seconds)) + " s per reader, seed " + std::to_string (seed) + ".\n\n";
    char line[512];
    md += "| reader (seed file) | trials | accepted | refused | other exception | silent garbage | crashes | hangs | peak MB |\n";
    md += "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const std::string& name : order) {
      const Tally& t = tallies[name];
      std::snprintf (line, sizeof (line), "| %s | %ld | %ld | %ld | %ld | %ld | %ld | %ld | %ld |\n", name.c_str (), t.trials, t.accepted,
                     t.refused, t.foreign, t.garbage, t.crashes, t.hangs, t.peak_kb / 1024);
      md += line;
    }
    std::snprintf (line, sizeof (line), "| **all** | **%ld** | %ld | %ld | **%ld** | **%ld** | **%ld** | **%ld** | %ld |\n", total.trials,
                   total.accepted, total.refused, total.foreign, total.garbage, total.crashes, total.hangs, total.peak_kb / 1024);
    md += line;
    if (!tool_rows.empty ()) {
      md += "\n## Peak memory of the tools on a 2M-point cloud\n\n"
            "2,000,000 points on the same ellipsoid body (binary PCD, 24 MB), each tool that reads a cloud with\n"
            "its defaults (template and control_mesh read meshes, simulate and make_dataset nothing); peak MB\n"
            "is the largest resident size of the tool's process (wait4). autopose_gps, autopose_pose and\n"
            "autopose_pose_sequence voxel-down-sample such a cloud to about -max_points (25,000 and 20,000);\n"
            "exit code 1 is a refusal with a message (an ellipsoid has no limbs to label), which is the right\n"
            "answer for it, and 2 the sequence's \"a frame was refused\" with the refusal in its report.\n";
      md += "\n| tool | points | exit code | wall s | peak MB | output left on failure |\n|---|---:|---:|---:|---:|---|\n";
      for (const std::string& r : tool_rows)
        md += r + "\n";
    }
    md += "\n"
          "## The robustness suite (ctest)\n"
          "\n"
          "`test_robustness_readers` (every reader cut at ~57 offsets, malformed headers and counts, field types,\n"
          "NaN/inf/huge/tiny coordinates, far outliers, several bodies, the real scans), `test_robustness_tools`\n"
          "(every numeric option of gps, correspond, pose, pose_sequence, template, control_mesh, simulate and\n"
          "make_dataset, 43 options with five bad values each; the list options correspond -up / -extremities\n"
          "and simulate -motion, -frames a:b and -shard i/n of the batch and the sequence, numbered patterns\n"
          "wider than 18 digits; hostile inputs through five tools; output = input, hard link, symlink, fifo,\n"
          "missing folders, -truth missing, the batch's and the sequence's -report on a scan, -o on a file,\n"
          "stale temporaries) and `test_robustness_bodies` (a Gaussian blob of\n"
          "8,000 and of 50,000 points, two people 0.5 m apart, a body 1e-40 m tall; and a sigma-20 mm scan of one\n"
          "person that must pass the same checks) assert exit code 1, a message naming the problem, no output\n"
          "file and no stray temporary for every refused run; `fuzz_readers_bounded` runs this fuzzer for 1 s\n"
          "per reader.\n"
          "\n"
          "## Under AddressSanitizer and UndefinedBehaviorSanitizer\n"
          "\n"
          "    bash scripts/run_sanitized_tests.sh            # build-asan/, nice ninja -j1, only these targets\n"
          "    AUTOPOSE_SANITIZE_TOOLS=light bash scripts/run_sanitized_tests.sh  # + gps, simulate, make_dataset\n"
          "    AUTOPOSE_SANITIZE_TOOLS=hybrid bash scripts/run_sanitized_tests.sh # + every tool, registration library from build/\n"
          "    AUTOPOSE_SANITIZE_TOOLS=1 bash scripts/run_sanitized_tests.sh      # + every tool test_robustness_tools runs\n"
          "\n"
          "builds the tests and the tools they run with `-DAUTOPOSE_SANITIZE=ON` (RelWithDebInfo, every library\n"
          "sanitized too; `hybrid` links pose, correspond, template, control_mesh and pose_sequence against the\n"
          "Release registration library of build/, the one part left unsanitized, and runs build/'s\n"
          "test_robustness_tools driver on them) and runs them with `halt_on_error` and `exitcode=86`: a report ends the process with\n"
          "an exit code no tool uses, so a test that expects a refusal (exit 1) or any failure (WILL_FAIL) does\n"
          "not take it for one; the script fails on any ASan/LSan report file (`<build>/sanitizer_reports/`) and\n"
          "on any UBSan report in ctest's log (GCC's combined runtime writes UBSan's to stderr whatever its\n"
          "log_path). The fuzzer's children have no address-space limit (ASan's shadow memory exceeds any).\n"
          "LeakSanitizer's suppressions (test/common/lsan.supp) are third-party error paths only: Assimp's\n"
          "scene parts on a failed import, and VTK's error-message buffer, which loadMesh's observer leaves by\n"
          "throwing out of VTK's error macro on a cut file (the alternative is VTK reading past its buffer).\n"
          "\n"
          "Figures of the runs, and what was not covered: doc/benchmark_sanitized.md.\n"
          "\n"
          "## Scans that are no one person\n"
          "\n"
          "- Several bodies apart: `findSeparateBodies` (pieces of similar size farther apart than 4 point\n"
          "  spacings) refuses them in autopose_correspond and autopose_pose.\n"
          "- A blob, a ball, a filled volume: the labelling is refused when the scan's graph fills a volume\n"
          "  (the node count within 3 and 6 voxels of a point grows as r^2 on a surface, r^3 in a volume; the\n"
          "  median exponent above 2.5 is refused) or when fewer than two of its hands and feet are limbs' tips\n"
          "  (the level set 0.15 x head-foot from the tip narrower than that distance), `extremity_shape.h`.\n"
          "- Two people touching or overlapping, labelled as one: the template is stretched over both (28\n"
          "  simulated pairs in doc/benchmark_contact.md). A body keeps its volume and nearly its skin's area, so a\n"
          "  posed template whose volume / area^1.5 leaves [1/1.5, 1.5] x the template's is refused\n"
          "  (`AcceptanceRules::max_compactness_change`).\n"
          "- A subnormal or huge scale: `requirePlausibleCoordinates` refuses a body outside 1e-3 ... 1e5 units\n"
          "  across, naming the range (doc/input.md).\n"
          "\n"
          "## What this shows, and what it does not\n"
          "\n"
          "- Readers: no input of this corpus crashes, hangs, escapes as a foreign exception or is accepted as\n"
          "  garbage. The fuzzer found, and the suite covers: PCL 1.13's OBJ reader corrupting the heap on a\n"
          "  cut `v` line, VTK 9.1 filling a cut legacy file's points with zeros, Assimp keeping a cut OFF\n"
          "  file's first vertices, a BVH clip without frames or with non-finite channels.\n"
          "- Silent garbage is counted against the loaders' guarantees only; a mutated number inside a\n"
          "  well-formed file is read as that number. Formats without counts (OBJ, XYZ) cut at a line end cannot\n"
          "  be told from a shorter file: the count read is reported.\n"
          "- The mutations start from one small body per format; Collada, glTF and STL ASCII are not seeded.\n"
          "- The body checks' thresholds come from the geometry (2 vs 3, longer than wide, incompressible\n"
          "  tissue), checked on the real scans of ../shared/data and simulated noise up to sigma 30 mm. People\n"
          "  in contact whose posed template keeps its volume (a hand on the other's shoulder) are not refused\n"
          "  by them: they are flagged uncertain by the share of the scan left unexplained (doc/benchmark_contact.md).\n";
    writeAll (out, md);
    std::printf ("Wrote %s\n", out.c_str ());
  }
  return total.crashes + total.hangs + total.foreign + total.garbage == 0 ? 0 : 1;
}

} // namespace

int
main (int argc, char** argv)
{
  return autopose::runToolMain (argc, argv, runBenchmark);
}

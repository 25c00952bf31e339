// autopose_benchmark_sequence: tracking a captured motion (autopose_pose_sequence's poseFrame)
// against posing every frame independently, in one run: time per frame, vertex error, frames
// refused or wrong, temporal jitter; writes doc/benchmark_sequence.md.
#include <autopose/common/cloud_io.h>
#include <autopose/common/command_line.h>
#include <autopose/common/default_template.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/mesh_validation.h>
#include <autopose/common/text_io.h>
#include <autopose/common/tool_main.h>
#include <autopose/registration/posing_pipeline.h>
#include <autopose/simulation/depth_camera.h>
#include <autopose/simulation/motion_retargeting.h>
#include <autopose/simulation/scan_simulation.h>
#include <autopose/surface/template_bundle.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include "autopose_pose_sequence_tracking.h"
#include "batch/frame_list.h"
#include "tool_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <cstdlib>
#include <ctime>
#include <sstream>

using namespace pcl::console;
namespace reg = autopose::registration;
namespace tools = autopose::tools;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

const double kWrongMetres = 0.030;  // the failure line: mean vertex error over 30 mm

/** One frame of a sequence: the scan and, when simulated, the truth (template vertex i). */
struct Frame
{
  std::string name;
  Cloud::Ptr scan;
  Eigen::MatrixX3d truth;  ///< empty: no ground truth
};

/** One frame posed one way. */
struct Posed
{
  bool posed = false;
  bool uncertain = false;  ///< posed, flagged uncertain
  bool by_pipeline = false;
  bool pipeline_ran = false;  ///< the pipeline was called on the frame (its pose kept or not)
  bool predicted = false;     ///< tracked from the constant-velocity prediction
  double cpu_s = 0.0, wall_s = 0.0;
  double vertex_mean = NAN;   ///< metres
  double scan_to_mesh = NAN;  ///< mean, metres
  Eigen::VectorXd vertex_error;
  Eigen::MatrixX3d vertices;
  int iterations = 0;         ///< of the kept pose's flow
  double uncovered = NAN;     ///< share of the scan unexplained by the kept pose
};

struct Sequence
{
  std::string name, condition;
  bool held_out = false;
  std::vector<Frame> frames;
  std::vector<Posed> tracked, independent;
  bool with_independent = true;  ///< false: -independent 0, the tracked posing alone
};

double
cpuSeconds ()
{
  return static_cast<double> (std::clock ()) / CLOCKS_PER_SEC;
}

/** Frames start, start + stride, ... of a clip, scanned by a camera rig fixed for the sequence
  * (aimed at every frame's body at once), sigma in mm, each frame its own seed. */
std::vector<Frame>
simulateClip (const autopose::PoseableTemplate& poseable, const autopose::MotionRetargeter& motion, int start, int stride, int count,
              const std::string& cameras, double sigma_mm)
{
  std::vector<autopose::TriangleMesh> people;
  autopose::TriangleMesh all;
  for (int k = 0; k < count; ++k)
  {
    people.push_back (poseable.posed (motion.pose (start + k * stride)));
    const Eigen::Index n = all.vertices.rows ();
    all.vertices.conservativeResize (n + people.back ().vertices.rows (), 3);
    all.vertices.bottomRows (people.back ().vertices.rows ()) = people.back ().vertices;
  }
  all.faces = people.front ().faces;
  const std::vector<autopose::DepthCamera> rig = autopose::cameraPreset (cameras, all);
  std::vector<Frame> frames;
  for (int k = 0; k < count; ++k)
  {
    autopose::ScanOptions opt;
    opt.noise.sigma = sigma_mm / 1000.0;
    opt.seed = static_cast<std::uint64_t> (start + k * stride);
    const autopose::SimulatedScan sim = autopose::simulateScan (people[static_cast<std::size_t> (k)], rig, opt);
    frames.push_back ({"frame " + std::to_string (start + k * stride), autopose::scanToCloud (sim), people[static_cast<std::size_t> (k)].vertices});
  }
  return frames;
}

void
fillFigures (const reg::PoseResult& r, const Frame& f, Posed& p)
{
  p.posed = r.status == reg::PoseStatus::posed;
  if (!p.posed)
    return;
  p.uncertain = r.uncertain;
  p.scan_to_mesh = r.scan_to_mesh.mean ();
  p.vertices = r.posed.vertices;
  if (f.truth.rows () == r.posed.vertices.rows ())
  {
    p.vertex_error = (r.posed.vertices - f.truth).rowwise ().norm ();
    p.vertex_mean = p.vertex_error.mean ();
  }
}

/** Poses every frame independently and by tracking (the pipeline frames of the tracking reuse the
  * independent pose of the same frame, which is the same deterministic call; their time is added). */
void
runSequence (const autopose::TemplateBundle& bundle, const reg::PoseOptions& options, int reinit_every, bool with_independent, Sequence& s)
{
  std::optional<tools::TrackingState> state;
  s.with_independent = with_independent;
  for (std::size_t i = 0; i < s.frames.size (); ++i)
  {
    const Frame& f = s.frames[i];
    Posed ind, trk;
    double c0 = cpuSeconds ();
    auto w0 = std::chrono::steady_clock::now ();
    reg::PoseResult independent;
    if (with_independent)
      independent = reg::poseTemplate (bundle, *f.scan, options);
    ind.cpu_s = cpuSeconds () - c0;
    ind.wall_s = std::chrono::duration<double> (std::chrono::steady_clock::now () - w0).count ();
    fillFigures (independent, f, ind);
    c0 = cpuSeconds ();
    w0 = std::chrono::steady_clock::now ();
    const tools::PipelinePosing reuse = [&independent] (const reg::PoseOptions&) { return independent; };
    const tools::FrameOutcome out = tools::poseFrame (bundle, *f.scan, options, reinit_every, state, "first frame",
                                                      with_independent ? reuse : tools::PipelinePosing ());
    trk.cpu_s = cpuSeconds () - c0 + (out.pipeline_ran ? ind.cpu_s : 0.0);
    trk.wall_s = std::chrono::duration<double> (std::chrono::steady_clock::now () - w0).count () + (out.pipeline_ran ? ind.wall_s : 0.0);
    trk.iterations = out.result.flow.iterations[1];
    trk.uncovered = tools::uncoveredShare (out.result);
    trk.by_pipeline = out.by_pipeline;
    trk.pipeline_ran = out.pipeline_ran;
    trk.predicted = out.predicted;
    fillFigures (out.result, f, trk);
    if (trk.posed)
      state = tools::nextTrackingState (out, state);
    else
      state.reset ();
    print_info ("  %s %s %s: independent %s %.1f mm (%.1f s cpu), tracked %s%s%s%s %.1f mm (%.2f s cpu, %d iterations, %.1f %% "
                "unexplained)%s\n",
                s.name.c_str (), s.condition.c_str (), f.name.c_str (), !with_independent ? "not run" : ind.posed ? "posed" : "REFUSED",
                1000 * ind.vertex_mean, ind.cpu_s, trk.posed ? "" : "REFUSED ", out.by_pipeline ? "pipeline" : "tracked",
                trk.uncertain ? " uncertain" : "", out.predicted ? " predicted" : "", 1000 * trk.vertex_mean, trk.cpu_s, trk.iterations, 100.0 * trk.uncovered,
                out.why.empty () ? "" : (" (" + out.why + ")").c_str ());
    for (const std::string& note : out.notes)
      print_info ("    %s\n", note.c_str ());
    for (const std::string& warning : out.result.warnings)
      print_info ("    warning: %s\n", warning.c_str ());
    std::fflush (stdout);
    s.independent.push_back (std::move (ind));
    s.tracked.push_back (std::move (trk));
  }
}

double
percentile (std::vector<double> v, double q)
{
  if (v.empty ())
    return NAN;
  std::sort (v.begin (), v.end ());
  return v[static_cast<std::size_t> (std::min<double> (v.size () - 1, std::floor (q * (v.size () - 1) + 0.5)))];
}

/** Summary of one way of posing over sequences. */
struct Summary
{
  int frames = 0, refused = 0, uncertain = 0, wrong = 0, wrong_unflagged = 0, tracked_frames = 0;
  int checks_discarded = 0;  ///< frames whose pipeline pose was computed and not kept (tracked pose kept)
  double cpu_tracked = 0.0, cpu_all = 0.0, wall_all = 0.0;
  std::vector<double> vertex_errors;  // every posed vertex of every frame with truth
  std::vector<double> scan_to_mesh;   // per posed frame
  double acceleration = 0.0, truth_acceleration = 0.0, acceleration_error = 0.0;
  int triples = 0;
};

Summary
summarize (const std::vector<const Sequence*>& seqs, bool tracked)
{
  Summary m;
  for (const Sequence* s : seqs)
  {
    const std::vector<Posed>& p = tracked ? s->tracked : s->independent;
    for (std::size_t i = 0; i < p.size (); ++i)
    {
      ++m.frames;
      m.cpu_all += p[i].cpu_s;
      m.wall_all += p[i].wall_s;
      if (tracked && !p[i].pipeline_ran && p[i].posed)
      {
        ++m.tracked_frames;
        m.cpu_tracked += p[i].cpu_s;
      }
      else if (tracked && p[i].pipeline_ran && !p[i].by_pipeline)
        ++m.checks_discarded;
      if (!p[i].posed)
      {
        ++m.refused;
        continue;
      }
      m.scan_to_mesh.push_back (p[i].scan_to_mesh);
      m.uncertain += p[i].uncertain;
      if (p[i].vertex_error.size () > 0)
      {
        m.wrong += p[i].vertex_mean > kWrongMetres;
        m.wrong_unflagged += p[i].vertex_mean > kWrongMetres && !p[i].uncertain;
        m.vertex_errors.insert (m.vertex_errors.end (), p[i].vertex_error.data (), p[i].vertex_error.data () + p[i].vertex_error.size ());
      }
      // Jitter: the mean vertex acceleration |x(t+1) - 2 x(t) + x(t-1)| over three posed frames in a row.
      if (i >= 2 && p[i - 1].posed && p[i - 2].posed)
      {
        const Eigen::MatrixX3d a = p[i].vertices - 2.0 * p[i - 1].vertices + p[i - 2].vertices;
        m.acceleration += a.rowwise ().norm ().mean ();
        const Frame& f0 = s->frames[i - 2];
        if (f0.truth.rows () == a.rows ())
        {
          const Eigen::MatrixX3d t = s->frames[i].truth - 2.0 * s->frames[i - 1].truth + f0.truth;
          m.truth_acceleration += t.rowwise ().norm ().mean ();
          m.acceleration_error += (a - t).rowwise ().norm ().mean ();
        }
        ++m.triples;
      }
    }
  }
  return m;
}

std::string
fmt (double x, int precision = 1)
{
  if (!std::isfinite (x))
    return "–";
  std::ostringstream o;
  o.setf (std::ios::fixed);
  o.precision (precision);
  o << x;
  return o.str ();
}

std::string
tableRow (const std::string& label, const Summary& m, bool tracked, bool truth)
{
  std::ostringstream r;
  const double per_triple = m.triples > 0 ? 1000.0 / m.triples : NAN;
  r << "| " << label << " | " << (tracked ? "tracked" : "independent") << " | " << m.frames << " | "
    << (tracked ? fmt (m.tracked_frames > 0 ? m.cpu_tracked / m.tracked_frames : NAN, 2) + " (" + std::to_string (m.tracked_frames) + "; " +
                     std::to_string (m.checks_discarded) + " checks apart)" : "–")
    << " | " << fmt (m.frames > 0 ? m.cpu_all / m.frames : NAN, 2) << " | " << fmt (m.frames > 0 ? m.wall_all / m.frames : NAN, 1) << " | "
    << (truth ? fmt (1000.0 * percentile (m.vertex_errors, 0.5)) + " / " + fmt (1000.0 * percentile (m.vertex_errors, 0.95)) : "–") << " | "
    << fmt (1000.0 * percentile (m.scan_to_mesh, 0.5)) << " | " << m.refused << " / " << m.uncertain << " / "
    << (truth ? std::to_string (m.wrong) + " / " + std::to_string (m.wrong_unflagged) : "– / –") << " | "
    << fmt (m.acceleration * per_triple) << " | " << (truth ? fmt (m.truth_acceleration * per_triple) + " | " + fmt (m.acceleration_error * per_triple) : "– | –")
    << " |\n";
  return r.str ();
}

/** The command line, its defaults those of the help. */
struct Arguments
{
  int frames = 30, start = 60, stride = 4, reinit_every = 30;
  bool independent = true;  ///< -independent 0: the tracked posing alone (quicker, for measuring the tracking)
  std::string out_path = "doc/benchmark_sequence.md", clips_dir = "/usr/share/assimp/models/BVH", data_dir = AUTOPOSE_DATA_DIR;
  std::string conditions = "three,front", sequences = "01_01,01_03,ama";
  std::vector<std::string> condition_list;  ///< -conditions split at the commas
};

/** Prints the help with the defaults of a, so that the options and their defaults are read in one place. */
void
printHelp (const char* name, const Arguments& a)
{
  print_info ("Syntax is: %s <options>\n"
              "  Tracking (autopose_pose_sequence's) against posing every frame independently, in one run, on\n"
              "  simulated 30 fps windows of 01_01.bvh and 01_03.bvh (01_03 held out: nothing was decided on it) and on\n"
              "  ama_bouncing_partial (7 frames, no ground truth). Writes the tables to -o.\n"
              "     -frames n        = frames per clip and condition (default: %d; the issue's full run: 300)\n"
              "     -start f         = first frame of the 120 fps clips (default: %d; frame 0 is the T-pose)\n"
              "     -stride s        = clip frames per sequence frame (default: %d: 30 fps)\n"
              "     -conditions list = three (cameras, sigma 5 mm) and/or front (one camera, sigma 5 mm) (default: %s)\n"
              "     -reinit_every n  = as autopose_pose_sequence (default: %d)\n"
              "     -independent 0/1 = 0: the tracked posing alone, no independent posing to compare (default: 1)\n"
              "     -sequences list  = of 01_01, 01_03, ama (default: %s)\n"
              "     -clips dir       = folder of 01_01.bvh and 01_03.bvh (default: %s)\n"
              "     -data dir        = the shared data folder; ama_bouncing_partial skipped without it (default: %s)\n"
              "     -o file.md       = the report (default: %s)\n",
              name, a.frames, a.start, a.stride, a.conditions.c_str (), a.reinit_every, a.sequences.c_str (), a.clips_dir.c_str (),
              a.data_dir.c_str (), a.out_path.c_str ());
}

/** Reads and checks the command line into a, before any work starts. \return kGoOn, or the exit code (help, or a message printed) */
int
parseArguments (int argc, char** argv, Arguments& a)
{
  if (find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help"))
  {
    printHelp (argv[0], a);
    return 0;
  }
  const autopose::CommandLineOptions command_line{{"-frames", "-start", "-stride", "-conditions", "-reinit_every", "-independent", "-sequences", "-clips", "-data", "-o"}, {}};
  if (const std::string bad = autopose::checkCommandLine (argc, argv, command_line); !bad.empty ())
    return print_error ("%s\n", bad.c_str ()), 1;
  autopose::parseOption (argc, argv, "-frames", a.frames, 3, 100000);
  autopose::parseOption (argc, argv, "-start", a.start, 0, 100000);
  autopose::parseOption (argc, argv, "-stride", a.stride, 1, 1000);
  autopose::parseOption (argc, argv, "-reinit_every", a.reinit_every, 0, 100000);
  int independent = 1;
  autopose::parseOption (argc, argv, "-independent", independent, 0, 1);
  a.independent = independent == 1;
  parse_argument (argc, argv, "-conditions", a.conditions);
  parse_argument (argc, argv, "-sequences", a.sequences);
  parse_argument (argc, argv, "-clips", a.clips_dir);
  parse_argument (argc, argv, "-data", a.data_dir);
  parse_argument (argc, argv, "-o", a.out_path);
  std::string condition;
  for (std::stringstream in (a.conditions); std::getline (in, condition, ',');)
  {
    if (condition != "three" && condition != "front")
      return print_error ("-conditions: '%s' is not three or front.\n", condition.c_str ()), 1;
    a.condition_list.push_back (condition);
  }
  if (const std::string why = autopose::checkOutputPath (a.out_path); !why.empty ())
    return print_error ("-o: %s\n", why.c_str ()), 1;
  return tools::kGoOn;
}

/** Whether -sequences names this sequence (01_01, 01_03 or ama), so that a run can be limited to some. */
bool
wanted (const Arguments& a, const std::string& name)
{
  return ("," + a.sequences + ",").find ("," + name + ",") != std::string::npos;
}

/** Writes the report of the sequences run so far to -o (and prints it once complete), so that a run
  * stopped early still leaves its tables. */
void
writeReport (const Arguments& a, const std::vector<Sequence>& seqs, std::chrono::steady_clock::time_point started, bool complete)
{
  const double minutes = std::chrono::duration<double> (std::chrono::steady_clock::now () - started).count () / 60.0;
  double load[3] = {0, 0, 0};
  getloadavg (load, 3);

  std::ostringstream md;
  md << "# Sequence benchmark: tracking against independent posing\n\n"
     << "Written by `autopose_benchmark_sequence` (tools/autopose_benchmark_sequence.cpp). Each sequence is posed twice in\n"
     << "one run: **independent** (`poseTemplate` on every frame, autopose_pose's defaults) and **tracked**\n"
     << "(autopose_pose_sequence's `poseFrame`: the first frame by the pipeline, then each frame from the previous one's\n"
     << "cage, the pipeline again where tracking is judged lost or every " << a.reinit_every << " frames; doc/sequence.md).\n"
     << "Simulated: the default template retargeted to the CMU clips of `assimp-testmodels`, frames " << a.start << ", "
     << a.start + a.stride << ", ... (every " << a.stride << "th of 120 fps: 30 fps), " << a.frames
     << " frames per clip and condition, 20,000 points per scan, a camera rig fixed for the sequence. **01_03.bvh and\n"
     << "ama_bouncing_partial are held out**: nothing was decided on them (the tracking's choices were made on 01_01 frames\n"
     << "60-120 and 400-408). ama_bouncing_partial: its 7 frames with `ama_bouncing/source.obj` as the template, no ground\n"
     << "truth (scan->mesh only).\n\n"
     << "**A shorter window than the issue's 300 frames**: the machine is 2 cores shared by 8 engineers. The full run:\n"
     << "`autopose_benchmark_sequence -frames 300`. This run: `autopose_benchmark_sequence -frames " << a.frames << " -start " << a.start
     << " -reinit_every " << a.reinit_every << (a.independent ? "" : " -independent 0") << " -sequences " << a.sequences << " -conditions " << [&] { std::string c; for (const auto& x : a.condition_list) c += (c.empty () ? "" : ",") + x; return c; } ()
     << "`, " << fmt (minutes) << " min, load average " << fmt (load[0]) << " at the end"
     << (complete ? "" : " (**stopped early: the sequences below only**)") << ".\n\n"
     << "Columns: time per tracked frame (CPU s, frames posed by tracking alone, without the frames where the pipeline\n"
     << "ran as a check and its pose was discarded: those are counted apart) and per frame of the run (CPU s: the\n"
     << "process's CPU time, what an idle core would take; wall s on the shared machine); vertex error against the\n"
     << "simulator's truth, median / 95th percentile over every vertex of every posed frame (mm); scan->mesh: median over\n"
     << "frames of the mean (mm); frames refused, posed but flagged uncertain, wrong (mean vertex error > 30 mm,\n"
     << "uncertain or not) and wrong without the uncertain flag (confidently wrong); jitter: mean vertex acceleration\n"
     << "|x(t+1) - 2x(t) + x(t-1)| over three posed frames in a row (mm per frame^2), the truth's, and the mean of\n"
     << "|acceleration - truth's| (the jitter the posing adds).\n\n"
     << "| sequence | posing | frames | s / tracked frame | s / frame (CPU) | s / frame (wall) | vertex error median / p95 | scan->mesh | refused / uncertain / wrong / wrong not flagged | acceleration | truth's | |a - a_truth| |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  auto rows = [&] (const std::string& label, const std::vector<const Sequence*>& group, bool truth) {
    if (group.empty ())
      return;
    if (group.front ()->with_independent)
      md << tableRow (label, summarize (group, false), false, truth);
    md << tableRow (label, summarize (group, true), true, truth);
  };
  std::vector<const Sequence*> decided, held;
  for (const Sequence& s : seqs)
  {
    rows (s.name + ", " + s.condition, {&s}, !s.frames.empty () && s.frames.front ().truth.rows () > 0);
    if (s.name == "01_01.bvh")
      decided.push_back (&s);
    else if (s.name == "01_03.bvh")
      held.push_back (&s);
  }
  rows ("**01_01 (decisions made here)**", decided, true);
  rows ("**01_03 (held out)**", held, true);
  md << "\nTargets (issue 24): tracked <= 0.3 s per frame; vertex error tracked <= independent; refused or wrong tracked\n"
     << "<= 1/4 of independent; jitter lower. What is met is said in doc/sequence.md.\n";
  autopose::saveTextFile (a.out_path, md.str ());
  if (complete)
    print_info ("%s", md.str ().c_str ());
  print_info ("Wrote %s (%.1f min)%s\n", a.out_path.c_str (), minutes, complete ? "" : ", partial");
}

/** Simulates and poses the wanted CMU clips under every condition (every clip in the first condition
  * first), rewriting the partial report after each sequence. */
void
runSimulatedClips (const Arguments& a, const reg::PoseOptions& options, std::chrono::steady_clock::time_point started, std::vector<Sequence>& seqs)
{
  const autopose::TriangleMesh mesh = autopose::loadDefaultTemplate ();
  const autopose::TemplateBundle bundle =
      autopose::loadOrBuildTemplateBundle (mesh, autopose::defaultTemplateBundleCachePath (mesh, autopose::TemplateBundleOptions ()));
  const autopose::PoseableTemplate poseable = autopose::PoseableTemplate::fromDefaultTemplate ();
  std::vector<std::unique_ptr<autopose::MotionClip>> clips;
  std::vector<std::unique_ptr<autopose::MotionRetargeter>> motions;
  for (const std::string& clip_name : {std::string ("01_01.bvh"), std::string ("01_03.bvh")})
  {
    clips.push_back (std::make_unique<autopose::MotionClip> (autopose::loadMotionClip (a.clips_dir + "/" + clip_name)));
    motions.push_back (std::make_unique<autopose::MotionRetargeter> (poseable, *clips.back ()));
  }
  for (const std::string& c : a.condition_list)  // every clip in the first condition first
    for (std::size_t k = 0; k < clips.size (); ++k)
    {
      const std::string clip_name = k == 0 ? "01_01.bvh" : "01_03.bvh";
      if (!wanted (a, clip_name.substr (0, 5)))
        continue;
      const int count = std::min (a.frames, (clips[k]->numFrames () - a.start + a.stride - 1) / a.stride);
      Sequence s;
      s.name = clip_name;
      s.condition = c == "three" ? "three cameras, sigma 5 mm" : "one camera, sigma 5 mm";
      s.held_out = k == 1;
      s.frames = simulateClip (poseable, *motions[k], a.start, a.stride, count, c, 5.0);
      runSequence (bundle, options, a.reinit_every, a.independent, s);
      seqs.push_back (std::move (s));
      writeReport (a, seqs, started, false);
    }
}

/** Poses ama_bouncing_partial's real frames with its own template when -sequences wants it and the
  * data folder has it (a warning otherwise), the held-out case without ground truth. */
void
runAmaBouncing (const Arguments& a, const reg::PoseOptions& options, std::vector<Sequence>& seqs)
{
  const std::string ama = a.data_dir + "/ama_bouncing_partial";
  const bool have_ama = autopose::checkInputFile (a.data_dir + "/ama_bouncing/source.obj", "").empty ();
  if (have_ama && wanted (a, "ama"))
  {
    autopose::TriangleMesh mesh = autopose::loadMesh (a.data_dir + "/ama_bouncing/source.obj");
    autopose::requireTemplateMesh (mesh, "ama_bouncing/source.obj");
    const autopose::TemplateBundle bundle =
        autopose::loadOrBuildTemplateBundle (mesh, autopose::defaultTemplateBundleCachePath (mesh, autopose::TemplateBundleOptions ()));
    Sequence s;
    s.name = "ama_bouncing_partial";
    s.condition = "7 real partial frames (every 10th)";
    s.held_out = true;
    for (const std::string& file : tools::expandFrameArguments ({ama + "/color_mesh_%04d.ply"}))
      s.frames.push_back ({file.substr (file.rfind ('/') + 1), autopose::loadCloud (file), Eigen::MatrixX3d ()});
    runSequence (bundle, options, a.reinit_every, a.independent, s);
    seqs.push_back (std::move (s));
  }
  else if (wanted (a, "ama"))
    print_warn ("%s not found: ama_bouncing_partial skipped\n", ama.c_str ());
}

/** The tool: the arguments, the simulated clips, ama_bouncing_partial, then the complete report. */
int
runTool (int argc, char** argv)
{
  Arguments a;
  if (const int stop = parseArguments (argc, argv, a); stop != tools::kGoOn)
    return stop;
  const auto started = std::chrono::steady_clock::now ();
  const reg::PoseOptions options;  // autopose_pose's defaults
  std::vector<Sequence> seqs;
  runSimulatedClips (a, options, started, seqs);
  runAmaBouncing (a, options, seqs);
  writeReport (a, seqs, started, true);
  return 0;
}

} // namespace

int
main (int argc, char** argv)
{
  return autopose::runToolMain (argc, argv, runTool);
}

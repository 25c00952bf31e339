// autopose_benchmark_pose: accuracy and speed of the whole posing pipeline on ../shared/data
// (cases with and without ground truth), on the simulator's sets (pose presets, random poses,
// another person, noise, one and three cameras; exact per-vertex truth), the end-to-end time,
// and the paper's Figure 10 (fit against noise).
// Prints the tables and writes them to doc/benchmark_pose.md (+ doc/benchmark_pose_noise.png).
#include <autopose/common/tool_main.h>
#include <autopose/common/command_line.h>
#include <autopose/common/triangle_mesh.h>
#include <autopose/common/cloud_downsampling.h>
#include <autopose/common/cloud_io.h>
#include <autopose/common/default_template.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/progress.h>
#include <autopose/common/text_io.h>
#include <autopose/common/units.h>
#include <autopose/registration/extrema_correspondence_estimation.h>
#include <autopose/registration/extremity_scale.h>
#include <autopose/registration/mesh_distance.h>
#include <autopose/registration/non_rigid_gradient_flow_registration.h>
#include <autopose/registration/posing_pipeline.h>
#include <autopose/simulation/depth_camera.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/scan_simulation.h>
#include <autopose/surface/mesh_sampling.h>
#include <autopose/surface/template_bundle.h>

#include <pcl/common/common.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>


#include "benchmark_plot.h"

#include <vtkCamera.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>
#include "display_check.h"
#include "pose_result_view.h"
#include "tool_run.h"
#include "visualizer_teardown.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace pcl::console;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Estimation = autopose::registration::ExtremaCorrespondenceEstimation<pcl::PointXYZ, pcl::PointXYZ>;
using Registration = autopose::registration::NonRigidGradientFlowRegistration<pcl::PointXYZ, pcl::PointXYZ>;

namespace {

/** Which scan->mesh target of the issue a case is judged against. */
enum class Target
{
  none,          ///< diagnostic row, or noise larger than the target itself (see the doc)
  clean_full,    ///< scan->mesh mean <= 5 mm
  noisy_partial  ///< scan->mesh mean <= 10 mm
};

/** A scan made by the simulator in memory (doc/simulation.md), of the default template. */
struct Simulation
{
  bool on = false;
  std::string pose;               ///< preset name, or "random"
  std::uint64_t pose_seed = 0;    ///< for "random" (amount 0.7, as the dataset)
  bool another_person = false;    ///< ShapeVariation::anotherPerson ()
  std::string cameras = "complete";
  double sigma_mm = 0.0;          ///< Gaussian noise, per coordinate
  std::uint64_t seed = 1;         ///< scan sampling and its random rigid motion
};

struct Case
{
  std::string name, template_path, scan_path, truth_path;  // truth empty: no ground truth
  bool ground_truth_correspondences = false;               // vertex i <-> vertex i (posing alone)
  double noise_mm = 0.0;                                   // Gaussian noise added to the scan (RMS length)
  bool rigid = false;                                      // rigid pre-alignment (the template's own body)
  bool must_refuse = false;                                // a refusal is the right answer
  Target target = Target::none;
  Simulation sim;
  std::string set;  // simulated set, for the per-set summary
};

/** A case read from the data folder. */
Case
dataCase (const std::string& name, const std::string& template_path, const std::string& scan_path,
          const std::string& truth_path, Target target, bool ground_truth_correspondences = false)
{
  Case c;
  c.name = name;
  c.template_path = template_path;
  c.scan_path = scan_path;
  c.truth_path = truth_path;
  c.target = target;
  c.ground_truth_correspondences = ground_truth_correspondences;
  return c;
}

struct Row
{
  std::string name;
  bool ok = false;
  std::string note;
  std::size_t points = 0;
  double v_mean = NAN, v_rms = NAN, v_p95 = NAN;
  double s_mean = NAN, s_p95 = NAN, s_within = NAN;
  double clean_mean = NAN;  // clean (noise-free) scan points -> posed mesh, when noise was added here
  double cage_s_mean = NAN, cage_v_mean = NAN;  // the control mesh's MVC image alone (before the surface detail)
  int inverted = -1;
  int iterations = 0;
  double t_bundle = 0, t_corr = 0, t_flow = 0, cpu_flow = 0;
  double peak_mb = 0;
  bool failure = false;
  Target target = Target::none;
  bool diagnostic = false;  // ground-truth correspondences: posing measured alone, not a pipeline run
  std::string set;
  std::string picture;      // file name of its picture in picture_dir (failures only), or empty
};

/** How the tables link a picture: relative to the Markdown file when they sit in its images/. */
std::string picture_link_prefix;

double
peakMegabytes ()
{
  rusage u;
  getrusage (RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

std::string
loadAverage ()
{
  std::ifstream f ("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return f ? a + " " + b + " " + c : std::string ("unknown");
}

/** First line printed by a shell command ("" when it fails). */
std::string
firstLine (const std::string& cmd)
{
  std::string line;
  if (FILE* pipe = popen ((cmd + " 2>/dev/null").c_str (), "r"))
  {
    char buf[512];
    if (std::fgets (buf, sizeof (buf), pipe))
      line = buf;
    pclose (pipe);
  }
  while (!line.empty () && (line.back () == '\n' || line.back () == '\r'))
    line.pop_back ();
  return line;
}

/** Which source the figures come from: the commit, and the library folders with uncommitted
  * changes (the working tree is shared by several engineers). */
std::string
sourceState ()
{
  const std::string dir = AUTOPOSE_SOURCE_DIR;
  const std::string head = firstLine ("git -C '" + dir + "' rev-parse --short HEAD");
  if (head.empty ())
    return "unknown (not a git checkout)";
  std::string dirty;
  for (const char* d : {"common", "surface", "features", "registration", "simulation", "tools"})
    if (!firstLine ("git -C '" + dir + "' status --porcelain -- " + d).empty ())
      dirty += (dirty.empty () ? "" : ", ") + std::string (d) + "/";
  return "commit " + head + (dirty.empty () ? " (clean tree)" : " + uncommitted changes in " + dirty);
}

const autopose::PoseableTemplate&
poseableTemplate ()
{
  static const autopose::PoseableTemplate poseable = autopose::PoseableTemplate::fromDefaultTemplate ();
  return poseable;
}

/** The simulated scan of a case and the truth (template vertex i in the scan frame). */
void
simulate (const Simulation& s, Cloud::Ptr& scan, Eigen::MatrixX3d& clean, autopose::TriangleMesh& truth)
{
  const autopose::PoseableTemplate& poseable = poseableTemplate ();
  const autopose::Pose pose = s.pose == "random" ? poseable.randomPose (s.pose_seed, 0.7) : poseable.presetPose (s.pose);
  const autopose::TriangleMesh person =
      poseable.posed (pose, s.another_person ? autopose::ShapeVariation::anotherPerson () : autopose::ShapeVariation ());
  autopose::ScanOptions opt;  // 20,000 points (the paper's "about 20K")
  opt.noise.sigma = s.sigma_mm / 1000.0;
  opt.seed = s.seed;
  opt.motion = autopose::randomRigidMotion (s.seed);
  const autopose::SimulatedScan sim = autopose::simulateScan (person, autopose::cameraPreset (s.cameras, person), opt);
  scan = autopose::scanToCloud (sim);
  clean = sim.clean_points;
  truth = person;
  truth.vertices = ((sim.motion.linear () * person.vertices.transpose ()).colwise () + sim.motion.translation ()).transpose ();
}

std::map<std::string, std::shared_ptr<const autopose::TemplateBundle>> bundles;

std::shared_ptr<const autopose::TemplateBundle>
bundleFor (const std::string& key, const autopose::TriangleMesh& mesh)
{
  auto& bundle = bundles[key];
  if (!bundle)
  {
    autopose::TemplateBundleOptions options;
    bundle = std::make_shared<const autopose::TemplateBundle> (
        autopose::loadOrBuildTemplateBundle (mesh, autopose::defaultTemplateBundleCachePath (mesh, options), options));
  }
  return bundle;
}

/** -pictures dir: a picture of every failed posed case (pose_result_view.h) goes there. */
std::string picture_dir;

/** A failed case kept for its picture, rendered after every case is measured (the renderer's
  * memory would otherwise count in the later cases' peak memory). */
struct PendingPicture
{
  std::string path, title;
  autopose::TriangleMesh posed, truth;
  Eigen::MatrixX3d scan;
  autopose::registration::LabelledExtremities tips;
  int swap_mask = 0;
};
std::vector<PendingPicture> pending_pictures;

/** A file name from a case name ("arms_crossed, complete, σ 5 mm" -> "arms_crossed_complete_5_mm"). */
std::string
slug (const std::string& name)
{
  std::string out;
  for (const char ch : name)
  {
    if (std::isalnum (static_cast<unsigned char> (ch)))
      out += static_cast<char> (std::tolower (static_cast<unsigned char> (ch)));
    else if (!out.empty () && out.back () != '_')
      out += '_';
  }
  while (!out.empty () && out.back () == '_')
    out.pop_back ();
  return out;
}

/** Renders the posed case as autopose_pose -screenshot does (fit and vertex-error heat maps, the
  * labelled extremities in the kept variant) to path; false when it cannot (no display). */
bool
savePicture (const std::string& path, const autopose::TriangleMesh& posed, const Eigen::MatrixX3d& scan,
             const autopose::TriangleMesh& truth, const autopose::registration::LabelledExtremities& tips, int swap_mask,
             const std::string& title)
{
  if (!autopose::tools::hasDisplay ())
    return false;
  autopose::tools::PoseResultView view;
  view.posed = &posed;
  autopose::TriangleMesh points;
  points.vertices = scan;
  view.to_scan = autopose::tools::vertexToScanDistance (posed.vertices, scan);
  const auto fit = autopose::registration::summarizeDistances (
      autopose::registration::pointToMeshDistances (posed, scan), 0.010);
  char text[200];
  std::snprintf (text, sizeof (text), "%s: scan -> mesh mean %.1f mm, %.1f %% within 10 mm", title.c_str (), 1000 * fit.mean,
                 100 * fit.fraction_within);
  view.fit_text = text;
  if (truth.numVertices () == posed.numVertices ())
  {
    view.truth_error = (posed.vertices - truth.vertices).rowwise ().norm ();
    const auto v = autopose::registration::summarizeDistances (view.truth_error, 0.010);
    std::snprintf (text, sizeof (text), "vertex error mean %.1f mm, RMS %.1f mm, 95th percentile %.1f mm", 1000 * v.mean,
                   1000 * v.rms, 1000 * v.p95);
    view.truth_text = text;
  }
  autopose::tools::setLabelledExtremities (view, tips, swap_mask);
  autopose::tools::quietVtkWarnings ();
  pcl::visualization::PCLVisualizer viewer ("autopose_benchmark_pose");
  autopose::tools::showPoseResult (viewer, view);
  const bool ok = autopose::tools::saveScreenshotWhole (viewer, path);
  autopose::tools::releaseVisualizer (viewer);
  return ok;
}

/** Diagnostic (-side_variants): every case with five labelled is posed with each of its four
  * left/right variants separately, and the criteria are printed beside the vertex error. */
bool diagnose_side_variants = false;

/** -no_two_missing: refuse the head and both feet with both hands missing
  * (ExtremaParameters::allow_two_missing off), to measure the posing without it; -two_missing (the
  * default) is accepted for the commands quoted in doc/. */
bool allow_two_missing = true;

/** -write_posed dir: the posed template of every posed case is written there (<slug>.ply), so that
  * a test can compare it with autopose_pose's output for the same input. */
std::string posed_dir;

/** -solver explicit|newton: the posing energy's minimiser of every posed case (default: the
  * library's, GradientFlowParameters::solver, which is autopose_pose's). */
std::string solver_name;

/** The solver -solver names, or the library's default. */
autopose::registration::PoseSolver
poseSolver ()
{
  if (solver_name == "newton")
    return autopose::registration::PoseSolver::Newton;
  if (solver_name == "explicit")
    return autopose::registration::PoseSolver::Explicit;
  return autopose::registration::GradientFlowParameters ().solver;
}

/** -hypotheses full|race: how the left/right readings compete (PoseOptions::race; empty: the library's). */
std::string hypotheses_name;

/** The library's posing options for a case: its defaults, which are autopose_pose's; rigid for the
  * template's own body. */
autopose::registration::PoseOptions
poseOptions (bool rigid)
{
  autopose::registration::PoseOptions options;
  options.extrema.allow_two_missing = allow_two_missing;
  options.flow.pre_alignment.estimate_scale = !rigid;
  options.flow.solver = poseSolver ();
  if (!hypotheses_name.empty ())
    options.race.schedule = hypotheses_name == "race" ? autopose::registration::HypothesisSchedule::race
                                                      : autopose::registration::HypothesisSchedule::full;
  return options;
}

/** The registration for the ground-truth pairs and the side diagnostic (posing alone, no
  * correspondence stage): library defaults, the similarity with the given scale (0 = Umeyama's). */
void
setUpRegistration (Registration& reg, const std::shared_ptr<const autopose::TemplateBundle>& bundle, const Cloud::Ptr& source,
                   const Cloud::Ptr& scan, const pcl::CorrespondencesPtr& corr, bool rigid, double scale)
{
  reg.setTemplateBundle (bundle);
  reg.setInputSource (source);
  reg.setInputTarget (scan);
  reg.setCorrespondences (corr);
  reg.setCorrespondenceHypotheses (std::vector<pcl::CorrespondencesConstPtr> ());
  autopose::registration::GradientFlowParameters gp = reg.getParameters ();
  gp.pre_alignment.estimate_scale = !rigid;
  gp.pre_alignment.scale = scale;
  gp.solver = poseSolver ();
  reg.setParameters (gp);
}

/** A note without its trailing separator ("a; b; " -> "a; b"). */
std::string
trimNote (std::string note)
{
  while (!note.empty () && (note.back () == ' ' || note.back () == ';'))
    note.pop_back ();
  return note;
}

/** The scan of a case, its noise-free points and its truth (empty mesh when none). */
struct CaseScan
{
  Cloud::Ptr scan;
  Eigen::MatrixX3d clean;  ///< before noise: ground-truth lookup and the clean fit
  autopose::TriangleMesh truth;
  bool added_noise = false;
};

CaseScan
loadCaseScan (const Case& c)
{
  CaseScan s;
  s.added_noise = c.noise_mm > 0.0;
  if (c.sim.on)
  {
    simulate (c.sim, s.scan, s.clean, s.truth);
    s.added_noise = c.sim.sigma_mm > 0.0;
  }
  else
  {
    s.scan = autopose::loadCloud (c.scan_path);
    s.clean = autopose::cloudToPoints (*s.scan);
    if (!c.truth_path.empty ())
      s.truth = autopose::loadMesh (c.truth_path);
  }
  if (c.noise_mm > 0.0)
  {
    std::mt19937 rng (11);
    std::normal_distribution<float> g (0.0f, static_cast<float> (c.noise_mm / 1000.0 / std::sqrt (3.0)));
    for (auto& p : *s.scan)
      p.getVector3fMap () += Eigen::Vector3f (g (rng), g (rng), g (rng));
  }
  return s;
}

/** Diagnostic (-side_variants): each left/right variant posed alone, its criteria beside its vertex error. */
void
diagnoseSideVariants (const Case& c, const autopose::registration::PoseResult& r,
                      const std::shared_ptr<const autopose::TemplateBundle>& bundle, const CaseScan& s)
{
  const Cloud::Ptr source = autopose::pointsToCloud (r.samples->points);
  for (const auto& h : r.choice.hypotheses)
  {
    if (h.parent >= 0)
      continue;
    Registration reg;
    pcl::CorrespondencesPtr one (new pcl::Correspondences (h.correspondences.pairs));
    setUpRegistration (reg, bundle, source, s.scan, one, c.rigid, r.pre_alignment_scale);
    pcl::PointCloud<pcl::PointXYZ> o;
    reg.align (o);
    if (o.empty ())
      continue;
    const auto& f = reg.getResult ();
    autopose::TriangleMesh cage = reg.getPosedTemplate ();
    bundle->weights.apply (f.positions, cage.vertices);
    const double s2m = 1000 * autopose::registration::pointToMeshDistances (cage, autopose::cloudToPoints (*s.scan)).mean ();
    const double vm = s.truth.numVertices () == cage.numVertices ()
                          ? 1000 * (cage.vertices - s.truth.vertices).rowwise ().norm ().mean () : NAN;
    print_info ("SIDE\t%s\tmask %d\tenergy %.6g\telastic %.6g\tscan->cage %.2f mm\tinverted %d\tvertex mean %.1f mm\n",
                c.name.c_str (), h.swap_mask, f.energy_history.empty () ? NAN : f.energy_history.back (), f.elastic_energy, s2m,
                f.inverted_tetrahedra, vm);
  }
}

/** The 60 ground-truth pairs of a diagnostic case (posing measured alone), template vertex i to the
  * scan point at truth vertex i (looked up: the scan's point order need not be the truth's). */
pcl::CorrespondencesPtr
groundTruthPairs (const autopose::TriangleMesh& mesh, const CaseScan& s)
{
  pcl::CorrespondencesPtr corr (new pcl::Correspondences);
  std::mt19937 rng (3);
  std::uniform_int_distribution<int> u (0, static_cast<int> (mesh.numVertices ()) - 1);
  for (int j = 0; j < 60; ++j)
  {
    const int i = u (rng);
    Eigen::Index best;
    const double d2 = (s.clean.rowwise () - s.truth.vertices.row (i)).rowwise ().squaredNorm ().minCoeff (&best);
    if (d2 < 1e-12)
      corr->emplace_back (i, static_cast<int> (best), 0.0f);
  }
  return corr;
}

/** What the flow did, as a row's note: rejections, the re-check, the searches. */
std::string
flowNote (const autopose::registration::GradientFlowResult& f, bool converged, std::size_t pairs)
{
  std::string note;
  if (!converged)
    note += "not converged; ";
  if (f.rejected_correspondences > 0)
    note += std::to_string (f.rejected_correspondences) + " of " + std::to_string (pairs) + " correspondences rejected; ";
  if (f.rechecked_correspondences > 0)
    note += std::to_string (f.rechecked_correspondences) + " dropped by the re-check" +
            (f.recheck_reverted ? " (reverted: fitted worse)" : "") + "; ";
  if (f.turned_regions > 0)
    note += "roll search turned " + std::to_string (f.turned_regions) + " region(s); ";
  const long placed = f.limb_searches.empty () ? (f.limb_search.placed ? 1 : 0)
                                               : std::count_if (f.limb_searches.begin (), f.limb_searches.end (),
                                                                [] (const auto& l) { return l.placed; });
  if (placed == 1)
    note += "missing limb placed by the search; ";
  else if (placed > 1)
    note += std::to_string (placed) + " missing limbs placed by the search; ";
  return note;
}

/** What the pipeline did, as the row's note: variants, the flow, the kept reading, a refusal. */
std::string
pipelineNote (const autopose::registration::PoseResult& r)
{
  std::string note;
  if (r.choice.fits.size () > 1)
    note += "left/right undecided: " + std::to_string (r.choice.fits.size ()) + " variants posed, kept " +
            std::to_string (r.chosenFit ()->swap_mask) + "; ";
  const std::string flow = flowNote (r.flow, r.converged, r.correspondences.size ());
  // "not converged" first, as the registration's own note
  if (flow.rfind ("not converged; ", 0) == 0)
    note = "not converged; " + note + flow.substr (15);
  else
    note += flow;
  if (r.chosenFit ()->mirror_label_dropped)
    note += "kept the pose without the other hand's label; ";
  if (r.chosenFit ()->extension_pairs_dropped)
    note += "kept the pose with only the three labels' pairs; ";
  else if (r.chosenFit ()->limb_pairs_dropped)
    note += "kept the pose without the missing limbs' pairs; ";
  if (r.refusal == autopose::registration::PoseRefusal::unplaced_limbs)
    note += "refused by autopose_pose: " + std::to_string (r.unplaced_limbs.size ()) +
            " missing limb(s) with data not placed (figures of the pose it would have written); ";
  else if (r.refusal == autopose::registration::PoseRefusal::off_the_scan)
    note += "refused by autopose_pose: " + r.reason + " (figures of the pose it would have written); ";
  return note;
}

/** The posed case's figures (mm) against the scan, the clean points and the truth, and its verdict. */
void
measure (const Case& c, const autopose::TriangleMesh& mesh, const autopose::TriangleMesh& posed,
         const Eigen::MatrixX3d& control_image, const Eigen::MatrixX3d& scan_points, const CaseScan& s, Row& row)
{
  // Millimetres per scan unit: the data sets are in metres but one (bodies_apose/13.obj, 0.17
  // units tall); there, lengths are millimetres at the template's size (the posed height in the
  // scan's frame against the template's own), so that the 10 mm limits mean the same.
  const double posed_height = autopose::boundingBoxExtent (posed.vertices).maxCoeff ();
  const autopose::LengthUnit scan_unit = autopose::guessLengthUnit (posed_height);
  const double mm = scan_unit.name != "units" ? scan_unit.to_millimetres
                                              : 1000.0 * autopose::boundingBoxExtent (mesh.vertices).maxCoeff () / posed_height;
  if (scan_unit.name == "units")
  {
    char scale_text[32];
    std::snprintf (scale_text, sizeof (scale_text), "%.2f", mm / 1000.0);
    row.note += std::string ("unknown unit: lengths in mm at the template's size (scan lengths x ") + scale_text + " m); ";
  }
  namespace reg = autopose::registration;
  const Eigen::MatrixX3d& fit_points = s.added_noise ? s.clean : scan_points;
  {
    // The paper's output, the control mesh's MVC image, before the final surface-detail offset:
    // shows what the detail step adds to the fit.
    autopose::TriangleMesh cage = posed;
    cage.vertices = control_image;
    row.cage_s_mean = mm * reg::summarizeDistances (reg::pointToMeshDistances (cage, fit_points), 10.0 / mm).mean;
    if (s.truth.numVertices () > 0 && s.truth.numVertices () == cage.numVertices ())
      row.cage_v_mean = mm * (cage.vertices - s.truth.vertices).rowwise ().norm ().mean ();
  }
  const auto fit = reg::summarizeDistances (reg::pointToMeshDistances (posed, scan_points), 10.0 / mm);
  row.s_mean = mm * fit.mean;
  row.s_p95 = mm * fit.p95;
  row.s_within = 100 * fit.fraction_within;
  if (s.added_noise)
    row.clean_mean = mm * reg::summarizeDistances (reg::pointToMeshDistances (posed, s.clean), 10.0 / mm).mean;
  if (s.truth.numVertices () > 0 && s.truth.numVertices () == posed.numVertices ())
  {
    const auto v = reg::summarizeDistances ((posed.vertices - s.truth.vertices).rowwise ().norm (), 10.0 / mm);
    row.v_mean = mm * v.mean;
    row.v_rms = mm * v.rms;
    row.v_p95 = mm * v.p95;
  }
  // Failure as defined in the issue: mean vertex error > 30 mm or mean scan->mesh > 10 mm.
  // Where this benchmark added the noise itself, the scan->mesh criterion is taken on the clean
  // points: the noisy distance contains the noise (0.8 sigma along the normal for Gaussian noise).
  row.failure = (row.v_mean > 30.0) || ((s.added_noise ? row.clean_mean : row.s_mean) > 10.0);
  if (c.must_refuse)
  {
    row.failure = true;
    row.note += " posed a scan that must be refused";
  }
}

/** A ground-truth-pairs case: the registration alone, no correspondence stage nor acceptance rules. */
void
runGroundTruthPairs (const Case& c, const autopose::TriangleMesh& mesh, const std::shared_ptr<const autopose::TemplateBundle>& bundle,
                     const CaseScan& s, Row& row)
{
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now ();
  const std::clock_t cpu0 = std::clock ();
  Registration reg;
  const pcl::CorrespondencesPtr corr = groundTruthPairs (mesh, s);
  setUpRegistration (reg, bundle, autopose::pointsToCloud (mesh.vertices), s.scan, corr, c.rigid, 0.0);
  pcl::PointCloud<pcl::PointXYZ> out;
  reg.align (out);
  row.t_flow = std::chrono::duration<double, std::milli> (clock::now () - t0).count ();
  row.cpu_flow = 1000.0 * static_cast<double> (std::clock () - cpu0) / CLOCKS_PER_SEC;
  if (out.empty ())
  {
    row.note += "align failed: " + reg.getErrorMessage ();
    row.failure = true;
    return;
  }
  row.ok = true;
  row.iterations = reg.getResult ().iterations[0] + reg.getResult ().iterations[1];
  row.inverted = reg.getNumberOfInvertedTetrahedra ();
  row.note += flowNote (reg.getResult (), reg.hasConverged (), corr->size ());
  Eigen::MatrixX3d cage;
  bundle->weights.apply (reg.getResult ().positions, cage);
  measure (c, mesh, reg.getPosedTemplate (), cage, autopose::cloudToPoints (*s.scan), s, row);
}

/** A pipeline case: poseTemplate, as autopose_pose runs it. */
void
runPipeline (const Case& c, const autopose::TriangleMesh& mesh, const std::shared_ptr<const autopose::TemplateBundle>& bundle,
             CaseScan& s, Row& row)
{
  namespace reg = autopose::registration;
  reg::PoseOptions options = poseOptions (c.rigid);
  if (diagnose_side_variants)
    options.side_max_gap = std::numeric_limits<double>::max ();  // the diagnostic admits every variant
  const std::clock_t cpu0 = std::clock ();
  const reg::PoseResult r = reg::poseTemplate (*bundle, *s.scan, options);
  row.cpu_flow = 1000.0 * static_cast<double> (std::clock () - cpu0) / CLOCKS_PER_SEC;
  for (const reg::StageTime& t : r.stage_times)
    if (t.name == "correspondences")
      row.t_corr = t.ms;
    else if (t.name == "gradient flow + MVC")
      row.t_flow = t.ms;
  if (r.scan_points_given != static_cast<std::size_t> (r.scan.rows ()) && r.scan.rows () > 0)
  {
    row.note += "voxel-down-sampled from " + std::to_string (r.scan_points_given) + "; ";
    s.clean = r.scan;
  }
  row.points = static_cast<std::size_t> (r.scan.rows () > 0 ? r.scan.rows () : static_cast<Eigen::Index> (s.scan->size ()));
  if (r.choice.chosen < 0)
  {
    // A scan that must be refused and is refused is a success (doc/benchmark_pose.md).
    row.failure = !c.must_refuse;
    row.note += r.reason + (c.must_refuse ? " (refused as required)" : "");
    return;
  }
  if (diagnose_side_variants && r.choice.fits.size () > 1)
    diagnoseSideVariants (c, r, bundle, s);
  row.ok = true;
  row.iterations = r.flow.iterations[0] + r.flow.iterations[1];
  row.inverted = r.flow.inverted_tetrahedra;
  row.note += pipelineNote (r);
  measure (c, mesh, r.posed, r.choice.outcomes[static_cast<std::size_t> (r.choice.chosen)].posed_template.vertices, r.scan, s,
           row);
  // autopose_pose refuses what the acceptance rules refuse: counted as a refusal, figures shown.
  if (r.status != reg::PoseStatus::posed)
    row.failure = !c.must_refuse;
  if (r.status == reg::PoseStatus::posed && !posed_dir.empty ())
    autopose::registration::savePosedTemplatePLY (posed_dir + "/" + slug (c.name) + ".ply", r);
  if (row.failure && !picture_dir.empty ())
  {
    row.picture = "benchmark_pose_" + slug (c.name) + ".png";
    pending_pictures.push_back ({picture_dir + "/" + row.picture, c.name, r.posed, s.truth,
                                 s.added_noise ? s.clean : r.scan, r.scan_extremities, r.chosenSwapMask ()});
  }
}

Row
run (const Case& c)
{
  Row row;
  row.name = c.name;
  row.target = c.target;
  row.diagnostic = c.ground_truth_correspondences;
  row.set = c.set;
  using clock = std::chrono::steady_clock;
  try
  {
    const autopose::TriangleMesh mesh =
        c.template_path == "default" ? autopose::loadDefaultTemplate () : autopose::loadMesh (c.template_path);
    CaseScan s = loadCaseScan (c);
    row.points = s.scan->size ();
    const auto t0 = clock::now ();
    const auto bundle = bundleFor (c.template_path, mesh);
    row.t_bundle = std::chrono::duration<double, std::milli> (clock::now () - t0).count ();
    if (c.ground_truth_correspondences)
      runGroundTruthPairs (c, mesh, bundle, s, row);
    else
      runPipeline (c, mesh, bundle, s, row);
  }
  catch (const std::exception& e)
  {
    row.note += std::string ("error: ") + e.what ();
    row.failure = true;  // an error is never the right refusal
  }
  row.peak_mb = peakMegabytes ();
  return row;
}

/** End-to-end time of one posing (child process, so that its peak memory is its own). */
struct EndToEnd
{
  std::string name;
  bool ok = false;
  std::string note;
  int points = 0, vertices = 0;
  double wall = NAN, corr = NAN, flow = NAN, cpu = NAN, peak_mb = NAN;
};

/** The child side of the end-to-end measurement ("-e2e name"): loads (not timed), makes sure the
  * template bundle is cached, then times poseTemplate (correspondences, then flow, MVC, detail and
  * acceptance) three times and prints the median run as one "E2E ..." line. */
int
endToEndChild (const std::string& which, const std::string& data)
{
  try
  {
    autopose::TriangleMesh mesh;
    Cloud::Ptr scan;
    bool rigid = false;
    if (which == "ama_bouncing")
    {
      mesh = autopose::loadMesh (data + "/ama_bouncing/source.obj");
      scan = autopose::loadCloud (data + "/ama_bouncing/whole_target.obj");  // 10,002 points: inside 10-20K
    }
    else if (which == "simulated")
    {
      Simulation s;
      s.on = true;
      s.pose = "walking";
      s.cameras = "three";
      s.sigma_mm = 5.0;
      s.seed = 7;
      Eigen::MatrixX3d clean;
      autopose::TriangleMesh truth;
      simulate (s, scan, clean, truth);
      mesh = autopose::loadDefaultTemplate ();
      rigid = true;
    }
    else
    {
      print_error ("-e2e: unknown case '%s' (expected ama_bouncing or simulated).\n", which.c_str ());
      return 1;
    }
    const auto bundle = bundleFor (which, mesh);  // built (and cached) here when missing: not timed
    struct Run
    {
      double wall, corr, flow, cpu;
    };
    std::vector<Run> runs;
    using clock = std::chrono::steady_clock;
    for (int rep = 0; rep < 3; ++rep)
    {
      const auto t0 = clock::now ();
      const std::clock_t cpu0 = std::clock ();
      const autopose::registration::PoseResult r = autopose::registration::poseTemplate (*bundle, *scan, poseOptions (rigid));
      const auto t2 = clock::now ();
      if (r.status != autopose::registration::PoseStatus::posed)
      {
        std::printf ("E2E refused %s\n", r.reason.c_str ());
        return 0;
      }
      double corr_ms = 0.0;
      for (const auto& t : r.stage_times)
        if (t.name == "correspondences")
          corr_ms = t.ms;
      const auto t1 = t0 + std::chrono::duration_cast<clock::duration> (std::chrono::duration<double, std::milli> (corr_ms));
      runs.push_back ({std::chrono::duration<double, std::milli> (t2 - t0).count (),
                       std::chrono::duration<double, std::milli> (t1 - t0).count (),
                       std::chrono::duration<double, std::milli> (t2 - t1).count (),
                       1000.0 * static_cast<double> (std::clock () - cpu0) / CLOCKS_PER_SEC});
    }
    std::sort (runs.begin (), runs.end (), [] (const Run& a, const Run& b) { return a.wall < b.wall; });
    const Run& m = runs[runs.size () / 2];
    std::printf ("E2E ok %.1f %.1f %.1f %.1f %.1f %zu %ld\n", m.wall, m.corr, m.flow, m.cpu, peakMegabytes (), scan->size (),
                 static_cast<long> (mesh.numVertices ()));
    return 0;
  }
  catch (const std::exception& e)
  {
    std::printf ("E2E error %s\n", e.what ());
    return 0;
  }
}

EndToEnd
endToEnd (const std::string& name, const std::string& which, const std::string& data)
{
  EndToEnd r;
  r.name = name;
  char exe[4096] = {0};
  const ssize_t n = readlink ("/proc/self/exe", exe, sizeof (exe) - 1);
  if (n <= 0)
  {
    r.note = "cannot find this executable (/proc/self/exe)";
    return r;
  }
  const std::string cmd = "'" + std::string (exe, n) + "' -e2e " + which + " -data '" + data + "'" +
                          (solver_name.empty () ? std::string () : " -solver " + solver_name) +
                          (hypotheses_name.empty () ? std::string () : " -hypotheses " + hypotheses_name) + " 2>/dev/null";
  FILE* pipe = popen (cmd.c_str (), "r");
  if (!pipe)
  {
    r.note = "cannot run " + cmd;
    return r;
  }
  char line[4096];
  while (std::fgets (line, sizeof (line), pipe))
  {
    std::string l (line);
    if (l.compare (0, 4, "E2E ") != 0)
      continue;
    while (!l.empty () && (l.back () == '\n' || l.back () == '\r'))
      l.pop_back ();
    std::istringstream in (l.substr (4));
    std::string status;
    in >> status;
    if (status == "ok")
    {
      in >> r.wall >> r.corr >> r.flow >> r.cpu >> r.peak_mb >> r.points >> r.vertices;
      r.ok = static_cast<bool> (in);
    }
    else
      r.note = l.substr (4);
  }
  const int rc = pclose (pipe);
  if (!r.ok && r.note.empty ())
    r.note = "the measuring process ended without a result (exit status " + std::to_string (rc) + ")";
  return r;
}

std::string
fmt (double v, int precision = 1)
{
  if (std::isnan (v))
    return "–";
  std::ostringstream s;
  s.setf (std::ios::fixed);
  s.precision (precision);
  s << v;
  return s.str ();
}

std::string
table (const std::vector<Row>& rows)
{
  std::ostringstream t;
  t << "| case | scan points | vertex mean / RMS / p95 (mm) | scan→mesh mean / p95 (mm) | clean→mesh mean (mm) | within 10 mm | "
       "MVC image alone: scan→mesh / vertex mean (mm) | inverted tets | iterations | bundle / corr. / flow (ms) | flow CPU (ms) | peak MB | failure | note |\n";
  t << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows)
    t << "| " << r.name << " | " << r.points << " | " << fmt (r.v_mean) << " / " << fmt (r.v_rms) << " / " << fmt (r.v_p95)
      << " | " << fmt (r.s_mean) << " / " << fmt (r.s_p95) << " | " << fmt (r.clean_mean) << " | " << fmt (r.s_within)
      << " % | " << fmt (r.cage_s_mean) << " / " << fmt (r.cage_v_mean) << " | " << (r.inverted < 0 ? std::string ("–") : std::to_string (r.inverted)) << " | " << r.iterations << " | "
      << fmt (r.t_bundle, 0) << " / " << fmt (r.t_corr, 0) << " / " << fmt (r.t_flow, 0) << " | " << fmt (r.cpu_flow, 0)
      << " | " << fmt (r.peak_mb, 0) << " | " << (r.failure ? "**yes**" : "no") << " | " << trimNote (r.note)
      << (r.picture.empty () ? std::string () : " ([picture](" + picture_link_prefix + r.picture + "))") << " |\n";
  return t.str ();
}

double
median (std::vector<double> v)
{
  v.erase (std::remove_if (v.begin (), v.end (), [] (double x) { return std::isnan (x); }), v.end ());
  if (v.empty ())
    return NAN;
  std::sort (v.begin (), v.end ());
  return v.size () % 2 ? v[v.size () / 2] : 0.5 * (v[v.size () / 2 - 1] + v[v.size () / 2]);
}

/** One line per simulated set: how many were posed, failures, medians over the posed cases. */
std::string
setSummary (const std::vector<Row>& rows)
{
  std::vector<std::string> sets;
  for (const Row& r : rows)
    if (std::find (sets.begin (), sets.end (), r.set) == sets.end ())
      sets.push_back (r.set);
  std::ostringstream t;
  t << "| set | cases | posed | failures | median vertex mean / RMS (mm) | median scan→mesh mean (mm) | median inverted tets | "
       "median flow wall / CPU (ms) |\n|---|---|---|---|---|---|---|---|\n";
  for (const std::string& set : sets)
  {
    int n = 0, posed = 0, failures = 0;
    std::vector<double> vm, vr, sm, inv, tw, tc;
    for (const Row& r : rows)
      if (r.set == set)
      {
        ++n;
        failures += r.failure ? 1 : 0;
        if (!r.ok)
          continue;
        ++posed;
        vm.push_back (r.v_mean);
        vr.push_back (r.v_rms);
        sm.push_back (r.s_mean);
        inv.push_back (r.inverted);
        tw.push_back (r.t_flow);
        tc.push_back (r.cpu_flow);
      }
    t << "| " << set << " | " << n << " | " << posed << " | " << failures << " | " << fmt (median (vm)) << " / "
      << fmt (median (vr)) << " | " << fmt (median (sm)) << " | " << fmt (median (inv), 0) << " | " << fmt (median (tw), 0)
      << " / " << fmt (median (tc), 0) << " |\n";
  }
  return t.str ();
}

/** One posing of the paper's Figure 5: the alignment stiffness and what it gave. */
struct StiffnessRow
{
  double k = 0.0;
  bool ok = false;
  double s_mean = NAN, s_p95 = NAN, elastic = NAN;
  autopose::TriangleMesh posed;
};

/** The paper's Figure 5 redone: the default template posed to another person (ama_bouncing's full
  * target) with a small, the default and a large alignment stiffness (-k), side by side, coloured
  * by distance to the scan, to png (needs a display). */
std::vector<StiffnessRow>
stiffnessFigure (const std::string& data, const std::string& png, bool& png_ok)
{
  std::vector<StiffnessRow> rows;
  png_ok = false;
  const autopose::TriangleMesh mesh = autopose::loadDefaultTemplate ();
  const Cloud::Ptr scan = autopose::loadCloud (data + "/ama_bouncing/whole_target.obj");
  const auto bundle = bundleFor ("default", mesh);
  const Eigen::MatrixX3d scan_points = autopose::cloudToPoints (*scan);
  for (const double k : {0.1, 1.0, 10.0})
  {
    print_info ("  Figure 5: k = %g ...\n", k);
    StiffnessRow row;
    row.k = k;
    autopose::registration::PoseOptions options = poseOptions (false);
    options.flow.springs.alignment_stiffness = k;
    const autopose::registration::PoseResult r = autopose::registration::poseTemplate (*bundle, *scan, options);
    if (r.status == autopose::registration::PoseStatus::posed)
    {
      row.ok = true;
      row.posed = r.posed;
      const auto fit = autopose::registration::summarizeDistances (
          autopose::registration::pointToMeshDistances (row.posed, scan_points), 0.010);
      row.s_mean = 1000 * fit.mean;
      row.s_p95 = 1000 * fit.p95;
      row.elastic = r.flow.elastic_energy;
    }
    else
      print_error ("Figure 5, k = %g: %s\n", k, r.reason.c_str ());
    rows.push_back (row);
  }
  if (!autopose::tools::hasDisplay ())
    return rows;
  autopose::tools::quietVtkWarnings ();
  pcl::visualization::PCLVisualizer viewer ("Figure 5");
  const int panels = 1 + static_cast<int> (rows.size ());
  autopose::TriangleMesh scan_mesh;
  scan_mesh.vertices = scan_points;
  int first_port = 0;
  for (int p = 0; p < panels; ++p)
  {
    int port = 0;
    viewer.createViewPort (static_cast<double> (p) / panels, 0.0, static_cast<double> (p + 1) / panels, 1.0, port);
    if (p == 0)
      first_port = port;
    viewer.setBackgroundColor (1, 1, 1, port);
    const std::string id = "panel" + std::to_string (p);
    if (p == 0)
    {
      pcl::visualization::PointCloudColorHandlerCustom<pcl::PointXYZ> grey (scan, 110, 110, 110);
      viewer.addPointCloud<pcl::PointXYZ> (scan, grey, id, port);
      viewer.addText ("the scan (another person)", 10, 30, 14, 0, 0, 0, id + "_t", port);
      continue;
    }
    const StiffnessRow& r = rows[static_cast<std::size_t> (p - 1)];
    if (!r.ok)
      continue;
    const Eigen::VectorXd d = autopose::tools::vertexToScanDistance (r.posed.vertices, scan_points);
    viewer.addPolygonMesh (autopose::tools::heatMesh (r.posed, d, 0.010), id, port);
    char text[120];
    std::snprintf (text, sizeof (text), "k = %g: scan -> mesh %.1f mm", r.k, r.s_mean);
    viewer.addText (text, 10, 30, 14, 0, 0, 0, id + "_t", port);
  }
  viewer.resetCamera ();
  // Each panel holds one body: frame it closer than the reset does (the panels share one camera).
  auto renderers = viewer.getRendererCollection ();
  renderers->InitTraversal ();
  if (vtkRenderer* first = renderers->GetNextItem ())
    first->GetActiveCamera ()->Zoom (1.6);
  viewer.addText ("colour: blue 0 -> red >= 10 mm from the scan", 10, 10, 13, 0, 0, 0, "legend", first_port);
  viewer.setSize (350 * panels, 700);
  png_ok = autopose::tools::saveScreenshotWhole (viewer, png);
  autopose::tools::releaseVisualizer (viewer);
  return rows;
}

/** Every case of the benchmark: the data sets with and without ground truth, and the simulator's sets. */
void
benchmarkCases (const std::string& data, bool quick, bool noise_only, std::vector<Case>& gt, std::vector<Case>& nogt,
                std::vector<Case>& sim)
{
  const std::string ab = data + "/ama_bouncing/", aj = data + "/ama_jumping_noise/";
  const Target full = Target::clean_full, partial = Target::noisy_partial;
  const Target none = Target::none;
  gt = {
      dataCase ("ama_bouncing full (GT corr.)", ab + "source.obj", ab + "whole_target.obj", ab + "whole_target.obj", none, true),
      dataCase ("ama_bouncing partial cloud (GT corr.)", ab + "source.obj", ab + "target_pc.obj", ab + "whole_target.obj", none, true),
      dataCase ("ama_bouncing full", ab + "source.obj", ab + "whole_target.obj", ab + "whole_target.obj", full),
      dataCase ("ama_bouncing partial mesh", ab + "source.obj", ab + "target_mesh.obj", ab + "whole_target.obj", partial),
      dataCase ("ama_bouncing partial cloud", ab + "source.obj", ab + "target_pc.obj", ab + "whole_target.obj", partial),
      dataCase ("ama_jumping dense noise", aj + "mesh_0000_source.obj", aj + "mesh_0011_target_densenoise03.obj",
                aj + "mesh_0011_target_densenoise03.obj", partial),
      dataCase ("ama_jumping sparse noise", aj + "mesh_0000_source.obj", aj + "mesh_0018_target_sparsenoise005.obj",
                aj + "mesh_0018_target_sparsenoise005.obj", partial),
  };
  if (!quick)
  {
    for (const char* f : {"color_mesh_0020.ply", "color_mesh_0030.ply", "color_mesh_0040.ply", "color_mesh_0050.ply",
                          "color_mesh_0060.ply", "color_mesh_0070.ply", "color_mesh_0080.ply"})
      nogt.push_back (dataCase (std::string ("ama_bouncing_partial ") + f, ab + "source.obj", data + "/ama_bouncing_partial/" + f,
                                "", partial));
    nogt.push_back (dataCase ("single_view_capture target", ab + "source.obj", data + "/single_view_capture/target.obj", "", partial));
    nogt.push_back (dataCase ("default template → ama_bouncing full", "default", ab + "whole_target.obj", "", full));
    nogt.push_back (dataCase ("default template → ama_jumping source", "default", aj + "mesh_0000_source.obj", "", full));
    for (const char* f : {"01.obj", "09.obj", "13.obj", "20.obj"})
      nogt.push_back (dataCase (std::string ("default template → bodies_apose/") + f, "default", data + "/bodies_apose/" + f, "", full));
  }
  nogt.push_back (dataCase ("kinect_person (must refuse)", "default", data + "/kinect_person/person.pcd", "", none));
  nogt.back ().must_refuse = true;

  // The simulator's sets: the default template posed to its own simulated scans (rigid
  // pre-alignment), "another person" with the similarity; every scan 20,000 points and moved by
  // its own seeded random rigid motion (seed = scan seed).
  std::uint64_t seed = 100;
  std::string set;
  auto add = [&] (const std::string& name, const std::string& pose, std::uint64_t pose_seed, bool another, const std::string& cameras,
                  double sigma_mm, Target target) {
    Case c;
    c.name = name;
    c.set = set;
    c.template_path = "default";
    c.rigid = !another;
    c.target = target;
    c.sim.on = true;
    c.sim.pose = pose;
    c.sim.pose_seed = pose_seed;
    c.sim.another_person = another;
    c.sim.cameras = cameras;
    c.sim.sigma_mm = sigma_mm;
    c.sim.seed = ++seed;
    sim.push_back (c);
  };
  if (quick)
  {
    set = "quick subset";
    add ("walking, complete, clean", "walking", 0, false, "complete", 0, full);
    add ("random pose 1000, complete, clean", "random", 1000, false, "complete", 0, full);
    add ("another person walking, complete, clean", "walking", 0, true, "complete", 0, full);
    add ("walking, complete, σ 5 mm", "walking", 0, false, "complete", 5, partial);
    add ("arms_crossed, three cameras, clean", "arms_crossed", 0, false, "three", 0, partial);
    add ("walking, one camera, clean", "walking", 0, false, "front", 0, partial);
  }
  else if (!noise_only)
  {
    set = "pose presets, complete, clean";
    for (const auto& p : autopose::PoseableTemplate::presetNames ())
      add (p + ", complete, clean", p, 0, false, "complete", 0, full);
    set = "random poses, complete, clean";
    for (std::uint64_t k = 1000; k < 1005; ++k)
      add ("random pose " + std::to_string (k) + ", complete, clean", "random", k, false, "complete", 0, full);
    set = "another person, complete, clean";
    for (const char* p : {"t_pose", "walking", "arms_crossed"})
      add (std::string ("another person ") + p + ", complete, clean", p, 0, true, "complete", 0, full);
    set = "noise σ 2-20 mm, complete";
    for (const char* p : {"walking", "arms_crossed"})
      for (double s : {2.0, 5.0, 10.0, 20.0})
        // sigma 20 mm: the noise alone puts the scan 0.8 sigma = 16 mm off the surface on average,
        // above the 10 mm target: not judged against it (still counted for failures, on the clean points).
        add (std::string (p) + ", complete, σ " + fmt (s, 0) + " mm", p, 0, false, "complete", s, s < 15.0 ? partial : none);
    set = "three cameras, clean";
    for (const char* p : {"walking", "arms_crossed", "crouch"})
      add (std::string (p) + ", three cameras, clean", p, 0, false, "three", 0, partial);
    set = "one camera, clean";
    for (const char* p : {"walking", "t_pose", "knee_raised"})
      add (std::string (p) + ", one camera, clean", p, 0, false, "front", 0, partial);
  }
  if (noise_only)
  {
    gt.clear ();
    nogt.clear ();
    sim.clear ();
  }

}

/** What one benchmark run measured, for its Markdown report. */
struct BenchmarkRun
{
  bool quick, noise_only;
  std::string started, source, load_before;
  const std::vector<Row>&rows_gt, &rows_nogt, &rows_sim, &rows_noise;
  const std::vector<EndToEnd>& e2e_rows;
  const std::vector<double>& levels;
  std::string png;
  bool png_ok;
  const std::vector<StiffnessRow>& stiffness_rows;
  std::string stiffness_png;
  bool stiffness_png_ok;
};

/** One line of the targets table. */
struct Verdict
{
  std::string target, measured, verdict;
};

/** The targets against what was measured; failures counted over the pipeline runs. */
std::vector<Verdict>
targetVerdicts (const BenchmarkRun& b, int& failures, int& total, std::vector<std::string>& failed)
{
  const auto& rows_gt = b.rows_gt;
  const auto& rows_nogt = b.rows_nogt;
  const auto& rows_sim = b.rows_sim;
  const auto& e2e_rows = b.e2e_rows;
  const auto& png = b.png;
  const bool png_ok = b.png_ok;
  const auto& levels = b.levels;
  // Failure accounting over the pipeline runs (not the GT-corr. diagnostics): a refusal of a case
  // that must be refused is a success, any other refusal or error a failure.
  failures = 0;
  total = 0;
  failed.clear ();
  for (const auto* rows : {&rows_gt, &rows_nogt, &rows_sim})
    for (const Row& r : *rows)
      if (!r.diagnostic)
      {
        ++total;
        if (r.failure)
        {
          ++failures;
          failed.push_back (r.name);
        }
      }
  const double failure_pct = total > 0 ? 100.0 * failures / total : 0.0;

  // The targets table.
  std::vector<Verdict> verdicts;
  auto groupVerdict = [&] (Target t, double limit, const std::string& label) {
    int n = 0, within = 0;
    double worst = 0.0;
    std::string worst_name, misses;
    for (const auto* rows : {&rows_gt, &rows_nogt, &rows_sim})
      for (const Row& r : *rows)
        if (r.target == t && !r.diagnostic)
        {
          ++n;
          const bool in = !std::isnan (r.s_mean) && r.s_mean <= limit;
          within += in ? 1 : 0;
          if (!in)
            misses += (misses.empty () ? "" : "; ") + r.name + (std::isnan (r.s_mean) ? " (refused)" : " " + fmt (r.s_mean));
          if (!std::isnan (r.s_mean) && r.s_mean > worst)
          {
            worst = r.s_mean;
            worst_name = r.name;
          }
        }
    if (n == 0)
      return;
    std::ostringstream m;
    m << within << " of " << n << " cases within; worst posed " << fmt (worst) << " mm (" << worst_name << ")";
    if (!misses.empty ())
      m << "; missed: " << misses;
    verdicts.push_back ({label, m.str (), within == n ? "met" : "**missed**"});
  };
  groupVerdict (Target::clean_full, 5.0, "scan→mesh mean ≤ 5 mm, full clean scans");
  groupVerdict (Target::noisy_partial, 10.0, "scan→mesh mean ≤ 10 mm, noisy and partial scans");
  {
    std::ostringstream m;
    m << failures << " of " << total << " (" << fmt (failure_pct) << " %)";
    verdicts.push_back ({"failures ≤ 2 %", m.str (), failure_pct <= 2.0 ? "met" : "**missed**"});
  }
  for (const Row& r : rows_gt)
    if (r.name == "ama_bouncing partial cloud")
    {
      std::string ref;
      for (const Row& q : rows_gt)
        if (q.name == "ama_bouncing partial cloud (GT corr.)")
          ref = "; with 60 ground-truth pairs instead: " + fmt (q.v_rms) + " mm";
      verdicts.push_back ({"ama_bouncing partial cloud vertex RMS ≤ 12 mm", fmt (r.v_rms) + " mm (extrema correspondences)" + ref,
                           !std::isnan (r.v_rms) && r.v_rms <= 12.0 ? "met" : "**missed**"});
    }
  if (!e2e_rows.empty ())
  {
    // Judged on the target's own configuration (10K-vertex template, 10-20K scan): ama_bouncing.
    // The default template has 13,380 vertices, a third more than the target's: shown, not judged.
    std::ostringstream m;
    for (const EndToEnd& e : e2e_rows)
      m << (m.tellp () > 0 ? "; " : "") << e.name << ": "
        << (e.ok ? fmt (e.wall, 0) + " ms wall, " + fmt (e.cpu, 0) + " ms CPU" : e.note)
        << (&e == &e2e_rows.front () ? " (judged)" : " (larger template: not judged)");
    const EndToEnd& e = e2e_rows.front ();
    verdicts.push_back ({"end-to-end ≤ 2 s (10K template, 10–20K scan, bundle cached)", m.str (),
                         e.ok && e.wall <= 2000.0 ? "met" : "**missed**"});
  }
  verdicts.push_back ({"Figure 10 redone (0–25 mm) with the vertex error beside it",
                       png_ok ? "`" + png.substr (png.find_last_of ('/') + 1) + "`, " + std::to_string (levels.size ()) + " noise levels"
                              : "plot not written",
                       png_ok && levels.size () >= 6 ? "met" : "**missed**"});

  return verdicts;
}

/** The benchmark's Markdown report (doc/benchmark_pose.md). */
std::string
benchmarkMarkdown (const BenchmarkRun& b)
{
  const auto& rows_gt = b.rows_gt;
  const auto& rows_nogt = b.rows_nogt;
  const auto& rows_sim = b.rows_sim;
  const auto& rows_noise = b.rows_noise;
  const auto& e2e_rows = b.e2e_rows;
  const auto& png = b.png;
  const auto& stiffness_rows = b.stiffness_rows;
  const auto& stiffness_png = b.stiffness_png;
  const bool stiffness_png_ok = b.stiffness_png_ok, quick = b.quick, noise_only = b.noise_only;
  const std::string& started = b.started;
  const std::string& source = b.source;
  const std::string& load_before = b.load_before;
  int failures = 0, total = 0;
  std::vector<std::string> failed;
  const std::vector<Verdict> verdicts = targetVerdicts (b, failures, total, failed);
  const double failure_pct = total > 0 ? 100.0 * failures / total : 0.0;
  const std::string load_after = loadAverage ();
  std::ostringstream md;
  md << "# Posing benchmark (autopose_benchmark_pose)\n\n"
     << "Generated by `autopose_benchmark_pose" << (quick ? " -quick" : "") << (noise_only ? " -noise_only" : "") << "` on " << started << ", source " << source
     << ". **The machine is shared** (2 cores, several engineers building at the same time): load average "
     << "(/proc/loadavg, 1/5/15 min) " << load_before << " at the start, " << load_after << " at the end. Wall times grow with "
     << "the load; the flow CPU column is the process CPU time of the posing call (poseTemplate: correspondences, flow, acceptance; the registration alone for the GT-corr. rows; all threads). Template bundles come from "
     << "the cache when present (bundle column ≈ 0 then). Peak MB: the benchmark process's peak resident memory so far.\n\n"
     << "Vertex error: posed template vertex i against truth vertex i (the jumping targets carry their noise; simulated "
     << "scans: the simulator's posed mesh moved by the scan's rigid motion). scan→mesh: every scan point to the posed "
     << "template's surface; clean→mesh: the same for the noise-free points where this benchmark added the noise. "
     << "Failure (issue 7): mean vertex error > 30 mm or mean scan→mesh > 10 mm (on the clean points where the benchmark "
     << "added noise, since the noisy distance contains the noise); a refusal is a failure unless the case must be "
     << "refused, including a refusal by the acceptance rules (an unplaced limb, the median gate). Every case but the GT-corr. rows runs `poseTemplate`, the call `autopose_pose` makes, with its defaults (no tuning per case). 'GT corr.' = 60 ground-truth vertex pairs instead of the extrema correspondences (posing measured "
     << "alone; diagnostic rows, not counted). 'MVC image alone': the control mesh's mean value coordinate image, the "
     << "paper's output, before the final surface-detail offset onto the scan (doc/posing.md); its scan→mesh is on the "
     << "clean points where the benchmark added noise.\n\n";
  md << "Decisions (where the issue leaves room): (1) scan→mesh targets are judged per group, a case "
     << "within only if it was posed and its mean is under the limit (a wrong refusal misses); simulated σ = 20 mm is "
     << "not judged against the 10 mm target, as the noise alone puts the points 0.8σ = 16 mm off the surface on "
     << "average (it still counts for failures, on the clean points). (2) The failure count covers every pipeline run "
     << "(data sets and simulated sets), not the GT-corr. diagnostics nor the Figure 10 sweep. (3) Scans over 30,000 "
     << "points are voxel-down-sampled to ~20,000 first by `poseTemplate` (kinect_person). (4) The end-to-end "
     << "target is judged on ama_bouncing (the target's 10K template and a 10K scan); the default template is "
     << "larger (13,380 v) and shown beside it.\n\n";
  md << "## Against the issue's targets\n\n| target | measured | verdict |\n|---|---|---|\n";
  for (const Verdict& v : verdicts)
    md << "| " << v.target << " | " << v.measured << " | " << v.verdict << " |\n";
  md << "\nFailures: " << failures << " of " << total << " (" << fmt (failure_pct) << " %) against the ≤ 2 % target"
     << (failed.empty () ? std::string (".") : ": " + [&] {
           std::string s;
           for (const auto& f : failed)
             s += (s.empty () ? "" : ", ") + f;
           return s;
         }() + ".")
     << " Judged groups: full clean = ama_bouncing full, the default template → other people's full meshes, "
        "simulated complete clean scans; noisy and partial = the partial and noisy data sets, simulated σ ≤ 10 mm, one and three cameras.\n\n";
  if (!e2e_rows.empty ())
  {
    md << "## End-to-end time\n\n"
       << "One `poseTemplate` call: correspondences (20,000 template samples, extrema + extended), gradient flow, MVC, "
       << "surface detail and the acceptance rules (in the flow column), template bundle cached, file loading excluded; each case in its own process (peak memory "
       << "is that process's, loading included), median of 3 runs.\n\n"
       << "| case | template v | scan points | end-to-end wall (ms) | corr. / flow + MVC (ms) | process CPU (ms) | peak MB | note |\n"
       << "|---|---|---|---|---|---|---|---|\n";
    for (const EndToEnd& e : e2e_rows)
      md << "| " << e.name << " | " << e.vertices << " | " << e.points << " | " << fmt (e.wall, 0) << " | " << fmt (e.corr, 0)
         << " / " << fmt (e.flow, 0) << " | " << fmt (e.cpu, 0) << " | " << fmt (e.peak_mb, 0) << " | " << e.note << " |\n";
    md << "\n";
  }
  if (!rows_gt.empty ())
    md << "## Cases with ground truth\n\n" << table (rows_gt) << "\n";
  if (!rows_nogt.empty ())
    md << "## Cases without ground truth\n\n" << table (rows_nogt) << "\n";
  if (!rows_sim.empty ())
    md << "## The simulator's sets\n\n"
       << "The default template (13,380 vertices) posed to simulated scans of itself (rigid pre-alignment, "
       << "doc/posing.md) and of \"another person\" (`ShapeVariation::anotherPerson ()`, similarity pre-alignment), "
       << "generated in memory (doc/simulation.md): 20,000 points each, complete = area-uniform samples of the whole "
       << "surface, three cameras = the paper's Figure 6 set-up, one camera = front only; σ = Gaussian noise per "
       << "coordinate; every scan moved by its own seeded random rigid motion (yaw ±180°, tilt ≤ 10°, ±1 m); random "
       << "poses: `randomPose (seed, 0.7)`.\n\n"
       << setSummary (rows_sim) << "\n" << table (rows_sim) << "\n";
  md << "## Figure 10 of the paper: fit against noise\n\n"
     << "Gaussian noise (RMS displacement length as given) added to every point of the full ama_bouncing target; "
     << "ground-truth correspondences. Plot: `" << png.substr (png.find_last_of ('/') + 1)
     << "`: left, the paper's figure (red: mean noisy scan→mesh distance, orange: the clean points'); right, beside "
     << "it, the vertex error against the clean truth (blue: mean, teal: RMS); x: noise mm, grid every 5 mm, same y "
     << "scale.\n\n"
     << "![Figure 10](" << png.substr (png.find_last_of ('/') + 1) << ")\n\n"
     << table (rows_noise);
  if (!stiffness_rows.empty ())
  {
    md << "\n## Figure 5 of the paper: the stiffness knob\n\n"
       << "The default template posed to another person (ama_bouncing's full target, similarity pre-alignment) with "
       << "the alignment stiffness `-k` (GradientFlowParameters::springs.alignment_stiffness) small, default and large: "
       << "larger fits the scan closer, smaller keeps more of the template's own shape (elastic energy at the end, in "
       << "the flow's normalised units).\n\n";
    if (stiffness_png_ok)
      md << "![Figure 5](" << stiffness_png.substr (stiffness_png.find_last_of ('/') + 1) << ")\n\n";
    md << "| k | scan→mesh mean / p95 (mm) | elastic energy |\n|---|---|---|\n";
    for (const StiffnessRow& r : stiffness_rows)
      md << "| " << fmt (r.k, 1) << " | " << (r.ok ? fmt (r.s_mean) + " / " + fmt (r.s_p95) : std::string ("not posed"))
         << " | " << (r.ok ? [&] {
              char e[32];
              std::snprintf (e, sizeof (e), "%.3g", r.elastic);  // ~1e-8: fixed notation showed 0
              return std::string (e);
            }()
                         : std::string ("–"))
         << " |\n";
  }
  return md.str ();
}

void
printHelp (const char* name)
{
  print_error ("Syntax is: %s [-data dir] [-out doc/benchmark_pose.md] [-quick] [-noise_only] [-only a,b] [-pictures dir] [-solver s]\n", name);
  print_info ("  Runs the posing pipeline on every case of the data folder (default: ");
  print_value ("%s", AUTOPOSE_DATA_DIR);
  print_info (")\n  and on the simulator's sets (generated in memory), measures the end-to-end time, and writes\n"
              "  the tables (and <out>_noise.png, the paper's Figure 10 with the vertex error beside it).\n"
              "  -quick      = the ground-truth cases, 6 simulated cases, the end-to-end rows, three noise levels\n"
              "  -noise_only = only the Figure 10 sweep\n"
              "  -stiffness_only = only the Figure 5 picture (<out>_stiffness.png: the -k knob on another person)\n"
              "  -only a,b   = only the cases whose name contains one of these comma-separated strings\n"
              "                (e.g. -only arms_crossed,bodies_apose); prints their rows, writes nothing to doc/\n"
              "  -pictures dir = a picture of every failed posed case there (fit and vertex-error heat maps,\n"
              "                the labelled extremities); default on a full run with a display: <out folder>/images\n"
              "                (run under xvfb-run -a), linked from the tables\n"
              "  -side_variants = diagnostic: pose every case that has five labelled with each of its four\n"
              "                left/right variants too, and print their final energies and fits (SIDE lines)\n"
              "  -solver explicit|newton = the posing energy's minimiser (default: the library's, as autopose_pose)\n"
              "  -hypotheses full|race = every left/right reading posed to the end, or raced (doc/posing.md;\n"
              "                default: the library's, as autopose_pose)\n"
              "  -no_two_missing = refuse the head and both feet with both hands missing\n"
              "                (ExtremaParameters::allow_two_missing off; on by default, as -two_missing)\n"
              "  -write_posed dir = the posed template of every posed pipeline case there (<case>.ply; the folder must exist)\n"
              "  -e2e ama_bouncing|simulated = (internal) one end-to-end measurement, printed as an E2E line\n");
}

/** Pictures of the failed cases: -pictures dir, or beside the tables (images/) on a full run with a
  * display; false (message printed) when the folder cannot be made. */
bool
setUpPictures (int argc, char** argv, const std::string& out)
{
  // Pictures of the failed cases: -pictures dir, or beside the tables (images/) on a full run
  // with a display.
  if (parse_argument (argc, argv, "-pictures", picture_dir) >= 0)
    picture_link_prefix = picture_dir + "/";
  else if (autopose::tools::hasDisplay () && find_argument (argc, argv, "-only") < 0)
  {
    const std::size_t slash = out.find_last_of ('/');
    picture_dir = (slash == std::string::npos ? std::string (".") : out.substr (0, slash)) + "/images";
    picture_link_prefix = "images/";
  }
  if (!picture_dir.empty ())
  {
    std::error_code ec;
    std::filesystem::create_directories (picture_dir, ec);
    if (!std::filesystem::is_directory (picture_dir))
    {
      print_error ("-pictures: cannot create the folder '%s'.\n", picture_dir.c_str ());
      return false;
    }
  }
  else if (!autopose::tools::hasDisplay ())
    print_warn ("No display: no pictures of the failed cases (run under xvfb-run -a, or give -pictures dir with one).\n");
  return true;
}

/** -only a,b: the case-name parts; false (message printed) when the list is empty. */
bool
parseOnly (int argc, char** argv, std::vector<std::string>& only)
{
  std::string list;
  if (parse_argument (argc, argv, "-only", list) >= 0)
  {
    std::stringstream ss (list);
    for (std::string item; std::getline (ss, item, ',');)
      if (!item.empty ())
        only.push_back (item);
    if (only.empty ())
    {
      print_error ("-only needs comma-separated parts of case names (got '%s'), e.g. -only arms_crossed,09.obj\n", list.c_str ());
      return false;
    }
  }
  return true;
}

/** Figure 10: Gaussian noise of magnitude (RMS length of the displacement) on the full ama_bouncing
  * target, ground-truth correspondences so that only the deformation is measured. */
void
noiseSweep (const std::string& ab, const std::vector<double>& levels, std::vector<Row>& rows_noise, std::vector<double>& fit_mean,
            std::vector<double>& clean_mean, std::vector<double>& vertex_mean, std::vector<double>& vertex_rms)
{
  for (double mm : levels)
  {
    Case c = dataCase ("noise " + fmt (mm, 0) + " mm", ab + "source.obj", ab + "whole_target.obj", ab + "whole_target.obj", Target::none, true);
    c.noise_mm = mm;
    print_info ("  %s ...\n", c.name.c_str ());
    rows_noise.push_back (run (c));
    const Row& r = rows_noise.back ();
    fit_mean.push_back (r.s_mean);
    clean_mean.push_back (mm == 0.0 ? r.s_mean : r.clean_mean);  // no noise: the scan is the clean scan
    vertex_mean.push_back (r.v_mean);
    vertex_rms.push_back (r.v_rms);
  }
}

/** -only: keeps the cases whose name contains one of the parts; false (message printed) when none does. */
bool
keepOnly (const std::vector<std::string>& only, std::vector<Case>& gt, std::vector<Case>& nogt, std::vector<Case>& sim)
{
  const auto unwanted = [&] (const Case& c) {
    return std::none_of (only.begin (), only.end (), [&] (const std::string& o) { return c.name.find (o) != std::string::npos; });
  };
  for (auto* cases : {&gt, &nogt, &sim})
    cases->erase (std::remove_if (cases->begin (), cases->end (), unwanted), cases->end ());
  if (gt.empty () && nogt.empty () && sim.empty ())
  {
    print_error ("-only: no case name contains any of the given strings (see the case names in doc/benchmark_pose.md).\n");
    return false;
  }
  return true;
}

/** The end-to-end rows, each measured in its own process (its own peak memory). */
std::vector<EndToEnd>
endToEndRows (const std::string& data)
{
  std::vector<EndToEnd> rows;
  print_info ("  end-to-end: ama_bouncing ...\n");
  rows.push_back (endToEnd ("ama_bouncing source (10,002 v) → whole_target", "ama_bouncing", data));
  print_info ("  end-to-end: simulated ...\n");
  rows.push_back (endToEnd ("default template (13,380 v) → walking, three cameras, σ 5 mm", "simulated", data));
  return rows;
}

/** The command line, read and checked before any case runs (the solver, hypotheses, pictures and
  * posing switches are set in their globals from it). */
struct Arguments
{
  std::string data = AUTOPOSE_DATA_DIR, out = std::string (AUTOPOSE_SOURCE_DIR) + "/doc/benchmark_pose.md";
  bool e2e_child = false;  ///< -e2e: one end-to-end row, in this child process
  std::string e2e;
  bool quick = false, noise_only = false;
  bool stiffness_only = false;  ///< -stiffness_only: the Figure 5 picture only
  std::vector<std::string> only;  // case-name filters (-only): a subset run for development
};

/** Reads and checks the command line into a, stopping as soon as -e2e or -stiffness_only decides the
  * run (the options after them are not read then). \return autopose::tools::kGoOn, or the exit code */
int
parseArguments (int argc, char** argv, Arguments& a)
{
  if (find_switch (argc, argv, "-h"))
  {
    printHelp (argv[0]);
    return 0;
  }
  static const autopose::CommandLineOptions command_line{{"-data", "-e2e", "-only", "-out", "-pictures", "-write_posed", "-solver", "-hypotheses"}, {"-noise_only", "-quick", "-side_variants", "-stiffness_only", "-two_missing", "-no_two_missing"}};
  if (const std::string bad = autopose::checkCommandLine (argc, argv, command_line); !bad.empty ()) {
    pcl::console::print_error ("%s\n", bad.c_str ());
    return 1;
  }
  parse_argument (argc, argv, "-data", a.data);
  parse_argument (argc, argv, "-out", a.out);
  if (parse_argument (argc, argv, "-solver", solver_name) >= 0 && solver_name != "explicit" && solver_name != "newton")
  {
    print_error ("-solver: '%s' is not a solver (explicit or newton).\n", solver_name.c_str ());
    return 1;
  }
  if (parse_argument (argc, argv, "-hypotheses", hypotheses_name) >= 0 && hypotheses_name != "full" && hypotheses_name != "race")
  {
    print_error ("-hypotheses: '%s' is not full or race.\n", hypotheses_name.c_str ());
    return 1;
  }
  if (parse_argument (argc, argv, "-e2e", a.e2e) >= 0)
  {
    a.e2e_child = true;
    return autopose::tools::kGoOn;
  }
  a.quick = find_switch (argc, argv, "-quick");
  if (!setUpPictures (argc, argv, a.out))
    return 1;
  diagnose_side_variants = find_switch (argc, argv, "-side_variants");
  if (parse_argument (argc, argv, "-write_posed", posed_dir) >= 0 && !std::filesystem::is_directory (posed_dir))
  {
    print_error ("-write_posed: '%s' is not a folder.\n", posed_dir.c_str ());
    return 1;
  }
  allow_two_missing = !find_switch (argc, argv, "-no_two_missing");
  a.noise_only = find_switch (argc, argv, "-noise_only");  // only the Figure 10 sweep
  if (find_switch (argc, argv, "-stiffness_only"))
  {
    a.stiffness_only = true;
    return autopose::tools::kGoOn;
  }
  if (!parseOnly (argc, argv, a.only))
    return 1;
  if (!std::ifstream (a.data + "/ama_bouncing/source.obj").good ())
  {
    print_error ("The data folder %s has no ama_bouncing/source.obj (see ../shared/data/README.md; -data dir).\n", a.data.c_str ());
    return 1;
  }
  if (a.out.size () < 4 || a.out.substr (a.out.size () - 3) != ".md")
  {
    print_error ("-out must name a Markdown file ending in .md (got '%s'); the plot goes beside it.\n", a.out.c_str ());
    return 1;
  }
  return autopose::tools::kGoOn;
}

/** -stiffness_only: only the Figure 5 picture (beside the tables), its rows printed, for tuning the knob alone. */
int
stiffnessOnly (const Arguments& a)
{
  bool ok = false;
  const std::string stiffness_png = a.out.substr (0, a.out.find_last_of ('.')) + "_stiffness.png";
  for (const StiffnessRow& r : stiffnessFigure (a.data, stiffness_png, ok))
    print_info ("  k = %g: %s, scan -> mesh mean %.1f mm, p95 %.1f mm, elastic energy %.4g\n", r.k,
                r.ok ? "posed" : "not posed", r.s_mean, r.s_p95, r.elastic);
  if (ok)
    print_info ("Wrote %s\n", stiffness_png.c_str ());
  else
    print_warn ("No picture (no display: run under xvfb-run -a).\n");
  return 0;
}

/** Poses every case of the three groups in order, printing each row as it is measured. */
void
measureCases (const std::vector<Case>& gt, const std::vector<Case>& nogt, const std::vector<Case>& sim, std::vector<Row>& rows_gt,
              std::vector<Row>& rows_nogt, std::vector<Row>& rows_sim)
{
  const std::size_t n_cases = gt.size () + nogt.size () + sim.size ();
  int done = 0;
  autopose::Progress progress ("autopose_benchmark_pose");
  for (auto [cases, rows] : {std::make_pair (&gt, &rows_gt), std::make_pair (&nogt, &rows_nogt), std::make_pair (&sim, &rows_sim)})
    for (const Case& c : *cases)
    {
      progress.stage (c.name, ++done, static_cast<int> (n_cases));
      rows->push_back (run (c));
      progress.clear ();
      print_info ("%s", table ({rows->back ()}).c_str () + table ({}).size ());
      std::fflush (stdout);
    }
  progress.finish ("every case posed");
}

/** Renders the failed cases' pictures, once every case is measured (see PendingPicture); a row whose
  * picture could not be rendered loses its link. */
void
renderPendingPictures (std::vector<Row>& rows_gt, std::vector<Row>& rows_nogt, std::vector<Row>& rows_sim)
{
  for (const PendingPicture& p : pending_pictures)
  {
    const bool ok = savePicture (p.path, p.posed, p.scan, p.truth, p.tips, p.swap_mask, p.title);
    if (ok)
      print_info ("  picture: %s\n", p.path.c_str ());
    else
      print_warn ("  no picture of %s (no display?)\n", p.title.c_str ());
    if (!ok)
      for (auto* rows : {&rows_gt, &rows_nogt, &rows_sim})
        for (Row& r : *rows)
          if (r.name == p.title)
            r.picture.clear ();
  }
  pending_pictures.clear ();
}

/** -only: counts the subset's failures (diagnostic rows aside); the doc tables need the whole run, so nothing is written. */
void
printSubsetSummary (const std::vector<Row>& rows_gt, const std::vector<Row>& rows_nogt, const std::vector<Row>& rows_sim, const std::string& out)
{
  int failures = 0, total = 0;
  for (const auto* rows : {&rows_gt, &rows_nogt, &rows_sim})
    for (const Row& r : *rows)
      if (!r.diagnostic)
      {
        ++total;
        failures += r.failure ? 1 : 0;
      }
  print_info ("Subset (-only): %d of %d cases failed; nothing written to %s.\n", failures, total, out.c_str ());
}

/** Writes the report to out whole or not at all, then prints it. \return the exit code */
int
writeReport (const std::string& out, const BenchmarkRun& run_info, const std::string& png)
{
  std::ostringstream md;
  md << benchmarkMarkdown (run_info);
  try
  {
    autopose::saveTextFile (out, md.str ());  // whole or not at all
  }
  catch (const std::exception& e)
  {
    print_error ("Cannot write %s: %s\n", out.c_str (), e.what ());
    return 1;
  }
  print_info ("%s", md.str ().c_str ());
  print_highlight ("Wrote ");
  print_value ("%s", out.c_str ());
  print_info (" and ");
  print_value ("%s\n", png.c_str ());
  return 0;
}

/** The benchmark once the arguments are checked: the cases measured, then (unless -only) the
  * end-to-end rows, the noise sweep, the pictures, the stiffness figure, the plot and the report. */
int
runBenchmark (const Arguments& a)
{
  const std::string ab = a.data + "/ama_bouncing/";
  const std::string load_before = loadAverage ();
  const std::string source = sourceState ();
  std::time_t now = std::time (nullptr);
  char started[64];
  std::strftime (started, sizeof (started), "%Y-%m-%d %H:%M UTC", std::gmtime (&now));

  std::vector<Case> gt, nogt, sim;
  benchmarkCases (a.data, a.quick, a.noise_only, gt, nogt, sim);

  if (!a.only.empty () && !keepOnly (a.only, gt, nogt, sim))
    return 1;

  std::vector<Row> rows_gt, rows_nogt, rows_sim, rows_noise;
  measureCases (gt, nogt, sim, rows_gt, rows_nogt, rows_sim);

  if (!a.only.empty ())
  {
    renderPendingPictures (rows_gt, rows_nogt, rows_sim);
    // A development subset: the rows were printed above; the doc tables need the whole run.
    printSubsetSummary (rows_gt, rows_nogt, rows_sim, a.out);
    return 0;
  }

  // End-to-end time, each in its own process (its own peak memory).
  const std::vector<EndToEnd> e2e_rows = a.noise_only ? std::vector<EndToEnd> () : endToEndRows (a.data);

  // Figure 10, 0-25 mm.
  std::vector<double> levels = a.quick ? std::vector<double>{0, 10, 25} : std::vector<double>{0, 5, 10, 15, 20, 25};
  std::vector<double> fit_mean, clean_mean, vertex_mean, vertex_rms;
  noiseSweep (ab, levels, rows_noise, fit_mean, clean_mean, vertex_mean, vertex_rms);
  renderPendingPictures (rows_gt, rows_nogt, rows_sim);
  // The paper's Figure 5 (the stiffness knob), after every measured case (renderer memory).
  std::vector<StiffnessRow> stiffness_rows;
  bool stiffness_png_ok = false;
  const std::string stiffness_png = a.out.substr (0, a.out.find_last_of ('.')) + "_stiffness.png";
  if (!a.noise_only && !a.quick)
    stiffness_rows = stiffnessFigure (a.data, stiffness_png, stiffness_png_ok);
  const std::string png = a.out.substr (0, a.out.find_last_of ('.')) + "_noise.png";
  const bool png_ok = autopose::tools::plotPNG (png, levels, fit_mean, clean_mean, vertex_mean, vertex_rms);
  if (!png_ok)
    print_error ("Could not write the plot %s.\n", png.c_str ());

  BenchmarkRun run_info{a.quick, a.noise_only, started, source, load_before, rows_gt, rows_nogt, rows_sim, rows_noise,
                        e2e_rows, levels, png, png_ok, stiffness_rows, stiffness_png, stiffness_png_ok};
  return writeReport (a.out, run_info, png);
}

} // namespace

/** The tool; main runs it through autopose::runToolMain (any exception: a sentence, exit 1). */
static int
runTool (int argc, char** argv)
{
  Arguments a;
  if (const int stop = parseArguments (argc, argv, a); stop != autopose::tools::kGoOn)
    return stop;
  if (a.e2e_child)
    return endToEndChild (a.e2e, a.data);
  if (a.stiffness_only)
    return stiffnessOnly (a);
  return runBenchmark (a);
}

int
main (int argc, char** argv)
{
  return autopose::runToolMain (argc, argv, runTool);
}

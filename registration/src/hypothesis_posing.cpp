// Posing hypotheses: each one through the gradient flow, then the choice between them.
#include <autopose/registration/hypothesis_posing.h>
#include <autopose/registration/extremity_roll.h>
#include <autopose/registration/missing_limb.h>
#include <autopose/common/exceptions.h>

#include <pcl/console/print.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <ctime>
#include <limits>
#include <memory>
#include <string>

namespace autopose {
namespace registration {

namespace {

/** The pairs a flow starts from, as rows: template points a, scan points b, labelled flags. */
struct PairRows
{
  Eigen::MatrixX3d a, b;
  std::vector<bool> labelled;
  pcl::Correspondences used;
};

/** The usable pairs (indices in range) of a filtered hypothesis. */
PairRows
usablePairs (const LabelledCorrespondences& set, const Eigen::MatrixX3d& source, const Eigen::MatrixX3d& scan)
{
  PairRows rows;
  std::vector<std::size_t> keep;
  for (std::size_t j = 0; j < set.pairs.size (); ++j)
  {
    const pcl::Correspondence& c = set.pairs[j];
    if (c.index_query >= 0 && c.index_query < source.rows () && c.index_match >= 0 && c.index_match < scan.rows ())
      keep.push_back (j);
  }
  const Eigen::Index n = static_cast<Eigen::Index> (keep.size ());
  rows.a.resize (n, 3);
  rows.b.resize (n, 3);
  for (Eigen::Index r = 0; r < n; ++r)
  {
    const std::size_t j = keep[static_cast<std::size_t> (r)];
    rows.a.row (r) = source.row (set.pairs[j].index_query);
    rows.b.row (r) = scan.row (set.pairs[j].index_match);
    rows.labelled.push_back (set.isLabelled (j));
    rows.used.push_back (set.pairs[j]);
  }
  return rows;
}

/** Three labelled, a dropped reading: removes the extended pairs on the missing limbs (and, for
  * labels only, every extended pair). False when there was none to drop: the reading would repeat
  * the primary. */
bool
dropPairs (const std::vector<LimbRegion>& limbs, bool every_extended, PairRows& rows)
{
  const Eigen::Index nc = rows.a.rows ();
  std::vector<char> drop (static_cast<std::size_t> (nc), 0);
  bool any = false;
  for (const LimbRegion& limb : limbs)
    for (int j : limb.pairs)
      any = (drop[static_cast<std::size_t> (j)] = !rows.labelled[static_cast<std::size_t> (j)]) || any;
  if (every_extended)
    for (Eigen::Index j = 0; j < nc; ++j)
      any = (drop[static_cast<std::size_t> (j)] = !rows.labelled[static_cast<std::size_t> (j)]) || any;
  if (!any)
    return false;
  Eigen::Index kept = 0;
  pcl::Correspondences used;
  for (Eigen::Index j = 0; j < nc; ++j)
    if (!drop[static_cast<std::size_t> (j)])
    {
      rows.a.row (kept) = rows.a.row (j);
      rows.b.row (kept) = rows.b.row (j);
      rows.labelled[static_cast<std::size_t> (kept++)] = rows.labelled[static_cast<std::size_t> (j)];
      used.push_back (rows.used[static_cast<std::size_t> (j)]);
    }
  rows.a.conservativeResize (kept, 3);
  rows.b.conservativeResize (kept, 3);
  rows.labelled.resize (static_cast<std::size_t> (kept));
  rows.used = used;
  return true;
}

/** The cloud springs act on about 3,000 template vertices (every k-th), through their mean value
  * weights, with their rest normals for the normal-line rule: enough to cover the surface. */
void
setSurfaceSamples (const TemplateBundle& bundle, GradientFlowSolver& solver, std::vector<int>& sample_vertex)
{
  const Eigen::Index nt = bundle.weights.weights.rows ();
  const Eigen::Index stride = std::max<Eigen::Index> (1, nt / 3000);
  Eigen::MatrixXf rows ((nt + stride - 1) / stride, bundle.weights.weights.cols ());
  for (Eigen::Index i = 0, r = 0; i < nt; i += stride, ++r)
    rows.row (r) = bundle.weights.weights.row (i);
  solver.setSurfaceSamples (rows);
  const TriangleMesh& tm = bundle.template_mesh;
  sample_vertex.clear ();
  if (tm.numVertices () != nt)
    return;
  Eigen::MatrixX3d vn;
  areaWeightedVertexNormals (tm, vn);
  Eigen::MatrixX3d sample_normals (rows.rows (), 3);
  for (Eigen::Index i = 0, r = 0; i < nt; i += stride, ++r)
  {
    sample_normals.row (r) = vn.row (i);
    sample_vertex.push_back (static_cast<int> (i));
  }
  solver.setSurfaceSampleNormals (sample_normals);
}

/** Stiff bones, soft joints: the control volume's per-tet stiffness from the template's limbs. */
void
setLimbStiffness (const TemplateBundle& bundle, const LimbJointParameters& parameters, GradientFlowSolver& solver)
{
  if (parameters.bone_stiffness != 1.0)
    solver.setTetStiffness (templateLimbStiffnessScale (bundle.template_mesh, bundle.volume, parameters));
}

/** The searches between the flow's stages: missing limbs (three or four labelled) and rolls of the
  * labelled regions. Drops the missing limbs' pairs for a dropped reading; false when it has none. */
bool
setSearches (const TemplateBundle& bundle, const std::vector<int>& sample_vertex, const PoseHypothesis& hypothesis,
             const GradientFlowParameters& parameters, GradientFlowSolver& solver, PairRows& rows)
{
  const auto labelled = std::count (rows.labelled.begin (), rows.labelled.end (), true);
  if (sample_vertex.empty () || labelled <= 0 || labelled > 5)
    return true;  // no extremity tips: no search
  const TriangleMesh& tm = bundle.template_mesh;
  const auto tipRows = [&rows, labelled] (Eigen::MatrixX3d& tips, std::vector<int>& pair) {
    tips.resize (labelled, 3);
    pair.clear ();
    for (Eigen::Index j = 0, t = 0; j < rows.a.rows (); ++j)
      if (rows.labelled[static_cast<std::size_t> (j)])
      {
        tips.row (t++) = rows.a.row (j);
        pair.push_back (static_cast<int> (j));
      }
  };
  Eigen::MatrixX3d tips;
  std::vector<int> pair;
  tipRows (tips, pair);
  if (parameters.limb.directions > 0 && (labelled == 4 || labelled == 3))
  {
    // Each missing limb is the region around the template point farthest from the labelled ones.
    std::vector<LimbRegion> limbs;
    geodesicLimbRegions (tm, sample_vertex, tips, rows.a, static_cast<int> (5 - labelled), parameters.limb.root_fraction,
                         parameters.limb.joint_fraction, limbs);
    const bool dropped = hypothesis.kind == HypothesisKind::limb_pairs_dropped || hypothesis.kind == HypothesisKind::labels_only;
    if (limbs.size () >= 2 && dropped)
    {
      if (!dropPairs (limbs, hypothesis.kind == HypothesisKind::labels_only, rows))
        return false;
      for (LimbRegion& limb : limbs)
        limb.pairs.clear ();
      tipRows (tips, pair);  // the labelled pairs' rows, renumbered (never dropped)
    }
    solver.setMissingLimbs (limbs);
  }
  if (parameters.roll.angles > 0)
  {
    // The samples geodesically near each labelled extremity on the template at rest.
    const double size = (tm.vertices.colwise ().maxCoeff () - tm.vertices.colwise ().minCoeff ()).norm ();
    const double radius = parameters.roll.region_radius * size;
    std::vector<RollRegion> regions;
    geodesicRollRegions (tm, sample_vertex, tips, radius, 0.3 * radius, regions);
    for (std::size_t g = 0; g < regions.size (); ++g)
      regions[g].correspondence = pair[g];
    solver.setRollRegions (regions);
  }
  return true;
}

/** The control volume at the race checkpoints (RaceCheckpoint: the end of stage 1, the initial
  * alignment by the correspondence springs, and the end of the first cloud stage), captured from
  * the flow's iterations without an allocation per iteration. With stop_after_stage_1 the solve
  * ends at the first (CheckpointReached from the observer). */
struct CheckpointCapture
{
  Eigen::MatrixX3d state[2];
  int last_stage = 0;
  bool done = false;
  bool stop_after_stage_1 = false;

  void
  observe (int stage, const Eigen::MatrixX3d& x);

  /** The cage at checkpoint c, or null when the flow did not reach it. */
  const Eigen::MatrixX3d*
  at (RaceCheckpoint c) const
  {
    const int i = c == RaceCheckpoint::initial_alignment ? 0 : 1;
    const bool reached = i == 0 ? last_stage >= 2 || done : state[1].rows () > 0;
    return reached && state[i].rows () > 0 ? &state[i] : nullptr;
  }
};

/** Thrown by the observer to end a solve at the first checkpoint. */
struct CheckpointReached
{
};

void
CheckpointCapture::observe (int stage, const Eigen::MatrixX3d& x)
{
  if (done)
    return;
  if (stage == 1 && last_stage <= 1)
    state[0] = x;
  else if (stage == 2)
  {
    if (last_stage == 1 && stop_after_stage_1)
      throw CheckpointReached ();
    state[1] = x;
  }
  else
    done = true;  // the first cloud stage ended (a re-check's stage 1 or a plastic round begins)
  last_stage = stage;
}

/** Watchdog: a flow that runs away (a wrong left/right variant on a partial scan twists limbs and
  * inverts many tets) ends with an error instead of feeding far-away points to the neighbour search. */
void
setObserver (const HypothesisPosingContext& context, GradientFlowSolver& solver, CheckpointCapture* capture)
{
  const Eigen::MatrixX3d& scan = *context.scan;
  const Eigen::RowVector3d scan_centre = scan.colwise ().mean ();
  const Eigen::MatrixX3d& rest = context.bundle->volume.vertices;
  const double reach = 4.0 * (scan.colwise ().maxCoeff () - scan.colwise ().minCoeff ()).norm () +
                       2.0 * (rest.colwise ().maxCoeff () - rest.colwise ().minCoeff ()).norm ();
  const PoseIterationObserver on_iteration = context.on_iteration;
  solver.setObserver ([on_iteration, scan_centre, reach, capture] (const GradientFlowIterationInfo& info, const Eigen::MatrixX3d& x) {
    if (!x.allFinite () || (x.rowwise () - scan_centre).rowwise ().norm ().maxCoeff () > reach)
      throw InputError ("the gradient flow diverged (stage " + std::to_string (info.stage) + ", iteration " +
                        std::to_string (info.iteration) + "): control vertices left the scan's neighbourhood");
    if (capture)
      capture->observe (info.stage, x);
    if (on_iteration)
      on_iteration (info, x);
  });
}

/** How solveAndApply runs the solver: a whole solve, one paused at the first cloud stage, or the
  * rest of a paused one (whose observer is already set). */
enum class SolveMode
{
  whole,
  to_first_cloud_stage,
  resume
};

/** Solves with the watchdog observer and carries the posed cage to the template (MVC); a solver
  * error ends the outcome with its message instead. */
void
solveAndApply (const HypothesisPosingContext& context, GradientFlowSolver& solver, HypothesisOutcome& outcome,
               CheckpointCapture* capture = nullptr, SolveMode mode = SolveMode::whole)
{
  if (mode != SolveMode::resume)
    setObserver (context, solver, capture);
  try
  {
    if (mode == SolveMode::whole)
      solver.solve (outcome.flow);
    else if (mode == SolveMode::to_first_cloud_stage)
      solver.solveToFirstCloudStage (outcome.flow);
    else
      solver.resume (outcome.flow);
  }
  catch (const pcl::PCLException& e)
  {
    outcome.error = e.what ();
    return;
  }
  catch (const CheckpointReached&)
  {
    // Posed to the checkpoint: the flow's frame (set before stage 1) with the checkpoint's cage.
    outcome.flow.positions = capture->state[0];
    outcome.flow.converged = false;
  }
  const TemplateBundle& bundle = *context.bundle;
  outcome.posed_template.faces = bundle.template_mesh.faces;
  bundle.weights.apply (outcome.flow.positions, outcome.posed_template.vertices);
  outcome.posed = true;
}

/** The elastic energy of control volume positions x (input units) before any plastic round, in the
  * flow's normalised frame, as GradientFlowSolver measures it: the rest state is the template under
  * the flow's pre-alignment, centred and divided by L, in the template's axes. */
double
checkpointElasticEnergy (const TetrahedralMesh& volume, const GradientFlowParameters& parameters,
                         const GradientFlowResult& flow, const Eigen::MatrixX3d& x)
{
  const Eigen::Matrix4d& T = flow.pre_alignment;
  const Eigen::MatrixX3d rest = (volume.vertices * T.block<3, 3> (0, 0).transpose ()).rowwise () + T.block<3, 1> (0, 3).transpose ();
  const Eigen::Matrix3d R = T.block<3, 3> (0, 0) / flow.scale;
  const Eigen::RowVector3d centre = rest.colwise ().mean ();
  const double inv_L = 1.0 / flow.body_size;
  InvertibleFEMParameters material;
  material.youngs_modulus = parameters.material.youngs_modulus;
  material.poisson_ratio = parameters.material.poisson_ratio;
  InvertibleFEM fem;
  fem.setRestShape (((rest.rowwise () - centre) * inv_L) * R, volume.tetrahedra, material);
  return fem.computeEnergy (((x.rowwise () - centre) * inv_L) * R);
}

/** The scorer's value of a posed reading at a checkpoint (NaN when the flow did not reach it). */
double
checkpointScore (const HypothesisPosingContext& context, const PoseHypothesis& hypothesis, const GradientFlowParameters& parameters,
                 const HypothesisOutcome& outcome, const CheckpointCapture& capture, RaceCheckpoint checkpoint)
{
  const TemplateBundle& bundle = *context.bundle;
  const Eigen::MatrixX3d* x = capture.at (checkpoint);
  if (!outcome.posed || !x || x->rows () != bundle.volume.numVertices ())
    return std::numeric_limits<double>::quiet_NaN ();
  HypothesisOutcome early;
  early.posed = true;
  early.used = outcome.used;
  early.flow.positions = *x;
  early.flow.elastic_energy = checkpointElasticEnergy (bundle.volume, parameters, outcome.flow, *x);
  early.posed_template.faces = bundle.template_mesh.faces;
  bundle.weights.apply (*x, early.posed_template.vertices);
  return context.scorer (hypothesis, early, *context.scan);
}

/** The scores poseReading takes on the way, one per checkpoint (NaN where it took none). */
struct CheckpointScores
{
  std::array<double, 2> score{{std::numeric_limits<double>::quiet_NaN (), std::numeric_limits<double>::quiet_NaN ()}};
};

/** A reading solved to the race's first cloud stage checkpoint and paused there, kept while the
  * race decides whether it is posed further: resumed, it ends as the full solve would. */
struct PausedReading
{
  std::unique_ptr<GradientFlowSolver> solver;
  std::unique_ptr<CheckpointCapture> capture;
  GradientFlowParameters parameters;  // the reading's (hypothesisFlowParameters)
  pcl::Correspondences used;
};

/** The reading's scores at the checkpoints its solve passed: the race's, and with
  * HypothesisRace::measure_both on a whole solve the other one too. */
void
scoreCheckpoints (const HypothesisPosingContext& context, const PoseHypothesis& hypothesis, const GradientFlowParameters& parameters,
                  const HypothesisOutcome& outcome, const CheckpointCapture& capture, bool whole, CheckpointScores& scores)
{
  for (const RaceCheckpoint c : {RaceCheckpoint::initial_alignment, RaceCheckpoint::first_cloud_stage})
    if (c == context.race.checkpoint || (context.race.measure_both && whole))
      scores.score[c == RaceCheckpoint::initial_alignment ? 0 : 1] = checkpointScore (context, hypothesis, parameters, outcome, capture, c);
}

/** poseHypothesis, ended at the race's checkpoint with to_checkpoint; with scores, the reading's
  * score at the race's checkpoint (and at both with HypothesisRace::measure_both). Ended after the
  * first cloud stage, the solve is paused there, and kept in paused when one is given (resumeReading
  * poses it to the end). */
HypothesisOutcome
poseReading (const HypothesisPosingContext& context, const PoseHypothesis& hypothesis, bool to_checkpoint, CheckpointScores* scores,
             PausedReading* paused = nullptr)
{
  HypothesisOutcome outcome;
  const TemplateBundle& bundle = *context.bundle;
  const LabelledCorrespondences filtered =
      context.filter ? context.filter (hypothesis.correspondences) : hypothesis.correspondences;
  PairRows rows = usablePairs (filtered, *context.source, *context.scan);
  outcome.used = rows.used;
  if (rows.used.size () < 3)
  {
    outcome.error = "only " + std::to_string (rows.used.size ()) +
                    " usable correspondences (need at least 3; are the source and target the ones the "
                    "correspondences index?)";
    return outcome;
  }
  const GradientFlowParameters parameters = hypothesisFlowParameters (context.flow, hypothesis);
  const RaceCheckpoint checkpoint = context.race.checkpoint;
  const bool pause = to_checkpoint && checkpoint == RaceCheckpoint::first_cloud_stage;
  auto solver = std::make_unique<GradientFlowSolver> ();
  solver->setParameters (parameters);
  solver->setControlVolume (bundle.volume);
  solver->setTarget (*context.scan);
  std::vector<int> sample_vertex;
  setSurfaceSamples (bundle, *solver, sample_vertex);
  setLimbStiffness (bundle, parameters.material.limb_joints, *solver);
  if (!setSearches (bundle, sample_vertex, hypothesis, parameters, *solver, rows))
  {
    outcome.error = "no correspondence on the missing limbs to drop";
    return outcome;
  }
  outcome.used = rows.used;
  solver->setCorrespondences (rows.a, rows.b, rows.labelled);
  auto capture = std::make_unique<CheckpointCapture> ();
  capture->stop_after_stage_1 = to_checkpoint && checkpoint == RaceCheckpoint::initial_alignment;
  solveAndApply (context, *solver, outcome, scores || to_checkpoint ? capture.get () : nullptr,
                 pause ? SolveMode::to_first_cloud_stage : SolveMode::whole);
  if (scores)
    scoreCheckpoints (context, hypothesis, parameters, outcome, *capture, !to_checkpoint, *scores);
  if (pause && paused && outcome.posed)
  {
    paused->solver = std::move (solver);
    paused->capture = std::move (capture);
    paused->parameters = parameters;
    paused->used = outcome.used;
  }
  return outcome;
}

/** The rest of a paused reading: posed to the end, scored at its checkpoints as poseReading's whole
  * solve would be (its capture saw the same iterations). */
HypothesisOutcome
resumeReading (const HypothesisPosingContext& context, const PoseHypothesis& hypothesis, PausedReading& paused, CheckpointScores* scores)
{
  HypothesisOutcome outcome;
  outcome.used = paused.used;
  solveAndApply (context, *paused.solver, outcome, paused.capture.get (), SolveMode::resume);
  if (scores)
    scoreCheckpoints (context, hypothesis, paused.parameters, outcome, *paused.capture, true, *scores);
  paused.solver.reset ();
  paused.capture.reset ();
  return outcome;
}

} // namespace

HypothesisOutcome
poseHypothesis (const HypothesisPosingContext& context, const PoseHypothesis& hypothesis)
{
  return poseReading (context, hypothesis, false, nullptr);
}

HypothesisOutcome
poseFromInitialState (const HypothesisPosingContext& context, const Eigen::MatrixX3d& positions,
                      const Eigen::Matrix4d& pre_alignment)
{
  HypothesisOutcome outcome;
  const TemplateBundle& bundle = *context.bundle;
  GradientFlowSolver solver;
  solver.setParameters (context.flow);
  solver.setControlVolume (bundle.volume);
  solver.setTarget (*context.scan);
  std::vector<int> sample_vertex;
  setSurfaceSamples (bundle, solver, sample_vertex);
  setLimbStiffness (bundle, context.flow.material.limb_joints, solver);
  solver.setInitialState (positions, pre_alignment);
  solveAndApply (context, solver, outcome);
  return outcome;
}

namespace {

/** A primary's fit figures from the outcome of the reading kept for it. */
void
fillFit (const PoseHypothesis& hypothesis, const HypothesisOutcome& outcome, CorrespondenceHypothesisFit& fit)
{
  fit.posed = outcome.posed;
  fit.correspondences = outcome.used.size ();
  fit.error = outcome.error;
  if (!outcome.posed)
    return;
  fit.energy = outcome.flow.energy_history.empty () ? 0.0 : outcome.flow.energy_history.back ();
  fit.elastic_energy = outcome.flow.elastic_energy;
  fit.inverted_tetrahedra = outcome.flow.inverted_tetrahedra;
  fit.scan_to_mesh = std::isnan (outcome.scan_to_mesh) ? 0.0 : outcome.scan_to_mesh;
  fit.score = outcome.score;
  fit.limb_pairs_dropped =
      hypothesis.kind == HypothesisKind::limb_pairs_dropped || hypothesis.kind == HypothesisKind::labels_only;
  fit.extension_pairs_dropped = hypothesis.kind == HypothesisKind::labels_only;
  fit.mirror_label_dropped = hypothesis.kind == HypothesisKind::mirror_label_dropped;
}

/** Poses one primary and its alternative readings; returns the index (into choice) of the kept one,
  * or -1 when the primary was not posed. With several primaries every reading's early score is
  * taken too. */
int
posePrimary (const HypothesisPosingContext& context, const PoseHypothesis& primary, int index, bool several,
             HypothesisChoice& choice, PausedReading* paused = nullptr)
{
  const int first = static_cast<int> (choice.hypotheses.size ());
  const auto pose = [&context, several, &choice] (const PoseHypothesis& h, PausedReading* from) {
    CheckpointScores scores;
    choice.hypotheses.push_back (h);
    choice.outcomes.push_back (from && from->solver ? resumeReading (context, h, *from, several ? &scores : nullptr)
                                                    : poseReading (context, h, false, several ? &scores : nullptr));
    choice.checkpoint_scores.push_back (scores.score);
    return choice.outcomes.back ().posed;
  };
  if (!pose (primary, paused))
    return -1;
  const std::vector<PoseHypothesis> alternatives = partialLabellingAlternatives (
      primary, index, *context.source, context.bundle->template_mesh, context.flow, context.policy);
  const auto score = [&context] (const PoseHypothesis& h, HypothesisOutcome& o) { o.score = context.scorer (h, o, *context.scan); };
  if (several || !alternatives.empty ())
    score (choice.hypotheses[static_cast<std::size_t> (first)], choice.outcomes.back ());
  int kept = first;
  for (const PoseHypothesis& alt : alternatives)
  {
    const double current = choice.outcomes[static_cast<std::size_t> (kept)].score;
    if (!pose (alt, nullptr))
      continue;
    HypothesisOutcome& o = choice.outcomes.back ();
    score (alt, o);
    PCL_INFO ("[autopose::poseHypotheses] %s: fit score %g before, %g with this reading\n", hypothesisKindName (alt.kind),
              current, o.score);
    if (o.score < current && (!alt.require_converged || o.flow.converged))
      kept = static_cast<int> (choice.hypotheses.size ()) - 1;
  }
  return kept;
}

/** The score at the race's checkpoint among one reading's checkpoint scores (NaN where none was taken). */
double
raceScore (const HypothesisRace& race, const std::array<double, 2>& scores)
{
  return scores[race.checkpoint == RaceCheckpoint::initial_alignment ? 0 : 1];
}

/** The race's first round for a primary: solved to the checkpoint and scored there. True (and the
  * reading recorded in choice) when it is not to be posed further: beyond the margin of the best
  * early score, or not posed at all (the full solve has the same prefix and would fail alike). */
bool
racedOut (const HypothesisPosingContext& context, const PoseHypothesis& primary, double best_early, HypothesisChoice& choice,
          PausedReading& paused)
{
  CheckpointScores scores;
  HypothesisOutcome outcome = poseReading (context, primary, true, &scores, &paused);
  const double early = raceScore (context.race, scores.score);
  if (outcome.posed && !(early > context.race.margin * best_early))
    return false;
  if (outcome.posed)
    PCL_INFO ("[autopose::poseHypotheses] early score %g > %g x the best %g: not posed further\n", early,
              context.race.margin, best_early);
  choice.hypotheses.push_back (primary);
  choice.outcomes.push_back (std::move (outcome));
  choice.checkpoint_scores.push_back (scores.score);
  return true;
}

double
cpuMsSince (std::clock_t start)
{
  return 1000.0 * static_cast<double> (std::clock () - start) / CLOCKS_PER_SEC;
}

/** A raced-out primary's score, estimated from the kept reading's: the kept score x its early ratio
  * to the kept reading to the power final_exponent (HypothesisRace). */
void
estimateRacedOutScores (const HypothesisRace& race, HypothesisChoice& choice)
{
  if (choice.chosen_primary < 0)
    return;
  const CorrespondenceHypothesisFit& kept = choice.fits[static_cast<std::size_t> (choice.chosen_primary)];
  if (!(kept.early_score > 0.0))
    return;
  std::size_t primary = 0;
  for (std::size_t h = 0; h < choice.hypotheses.size (); ++h)
    if (choice.hypotheses[h].parent < 0)
    {
      CorrespondenceHypothesisFit& fit = choice.fits[primary++];
      if (fit.raced_out)
        choice.outcomes[h].score = fit.score = kept.score * std::pow (fit.early_score / kept.early_score, race.final_exponent);
    }
}

} // namespace

HypothesisChoice
poseHypotheses (const HypothesisPosingContext& context, const std::vector<PoseHypothesis>& primaries)
{
  HypothesisChoice choice;
  const bool several = primaries.size () > 1;
  const bool racing = several && context.race.schedule == HypothesisSchedule::race;
  double best_early = std::numeric_limits<double>::infinity ();
  for (std::size_t h = 0; h < primaries.size (); ++h)
  {
    if (several)
      PCL_INFO ("[autopose::poseHypotheses] correspondence hypothesis %zu of %zu (left/right variant %d)\n", h + 1,
                primaries.size (), primaries[h].swap_mask);
    const std::clock_t start = std::clock ();
    const std::size_t first = choice.hypotheses.size ();
    PausedReading paused;  // a reading the race keeps resumes from its checkpoint
    const bool out = racing && std::isfinite (best_early) && racedOut (context, primaries[h], best_early, choice, paused);
    const int kept = out ? (choice.outcomes.back ().posed ? static_cast<int> (first) : -1)
                         : posePrimary (context, primaries[h], static_cast<int> (h), several, choice, &paused);
    CorrespondenceHypothesisFit fit;
    fit.swap_mask = primaries[h].swap_mask;
    const std::size_t shown = kept >= 0 ? static_cast<std::size_t> (kept) : first;
    fillFit (choice.hypotheses[shown], choice.outcomes[shown], fit);
    fit.checkpoint_scores = choice.checkpoint_scores[shown];
    fit.early_score = raceScore (context.race, fit.checkpoint_scores);
    fit.raced_out = out && fit.posed;
    if (!out)
      for (std::size_t r = first; r < choice.hypotheses.size (); ++r)
        if (choice.outcomes[r].posed && raceScore (context.race, choice.checkpoint_scores[r]) > 0.0)
          best_early = std::min (best_early, raceScore (context.race, choice.checkpoint_scores[r]));
    fit.cpu_ms = cpuMsSince (start);
    if (!fit.posed)
    {
      if (choice.error.empty ())
        choice.error = fit.error;
      if (several)
        PCL_WARN ("[autopose::poseHypotheses] hypothesis %zu not posed: %s\n", h + 1, fit.error.c_str ());
    }
    choice.fits.push_back (fit);
    if (fit.posed && !fit.raced_out &&
        (choice.chosen < 0 || fit.score < choice.fits[static_cast<std::size_t> (choice.chosen_primary)].score))
    {
      choice.chosen_primary = static_cast<int> (h);
      choice.chosen = kept;
    }
  }
  estimateRacedOutScores (context.race, choice);
  if (choice.chosen < 0 && choice.error.empty ())
    choice.error = "no correspondence set could be posed";
  if (choice.chosen >= 0)
    choice.error.clear ();
  return choice;
}

} // namespace registration
} // namespace autopose

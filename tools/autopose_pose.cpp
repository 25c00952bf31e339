// autopose_pose: poses a template mesh to a scan of a person (the whole pipeline of the paper:
// extremity correspondences -> gradient-flow deformation of the control volume -> MVC).
#include <autopose/common/triangle_mesh.h>
#include <autopose/common/cloud_downsampling.h>
#include <autopose/common/cloud_io.h>
#include <autopose/common/command_line.h>
#include <autopose/common/default_template.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/text_io.h>
#include <autopose/common/mesh_validation.h>
#include <autopose/common/units.h>
#include <autopose/features/spectral_embedding.h>
#include <autopose/registration/extrema_correspondence_estimation.h>
#include <autopose/registration/extrema_noise.h>
#include <autopose/registration/extremity_scale.h>
#include <autopose/registration/mesh_distance.h>
#include <autopose/registration/non_rigid_gradient_flow_registration.h>
#include <autopose/surface/mesh_sampling.h>
#include <autopose/surface/template_bundle.h>

#include <pcl/common/common.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>
#include <pcl/visualization/pcl_visualizer.h>

#include "pose_result_view.h"
#include "display_check.h"
#include "visualizer_teardown.h"

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

using namespace pcl::console;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Estimation = autopose::registration::ExtremaCorrespondenceEstimation<pcl::PointXYZ, pcl::PointXYZ>;
using Registration = autopose::registration::NonRigidGradientFlowRegistration<pcl::PointXYZ, pcl::PointXYZ>;

namespace {

void
printHelp (const char* name)
{
  print_error ("Syntax is: %s [template] scan out.ply <options>\n", name);
  print_info ("  Poses the template (a watertight mesh in its rest pose, Y up; default: the default template)\n"
              "  to the scan (.pcd .ply .obj .xyz, a cloud or a mesh) and writes the posed template to out.ply\n"
              "  (the template's vertex order and faces). Exit 1, nothing written, when the scan does not show\n"
              "  the five extremities (head, hands, feet), or four of them with the fifth clearly missing. When\n"
              "  the five are found but left and right cannot be told apart (e.g. the toes are not seen), every\n"
              "  left/right variant the evidence cannot exclude is posed and the best fit kept (least elastic\n"
              "  energy x scan->mesh distance).\n");
  print_info ("  where options are:\n");
  print_info ("     -k stiffness     = alignment stiffness, the shape-vs-fit knob (default: ");
  print_value ("1");
  print_info (")\n");
  print_info ("     -n count         = correspondences including the 5 extremities (default: ");
  print_value ("60");
  print_info (")\n");
  print_info ("     -samples count   = template surface samples for the correspondences (default: ");
  print_value ("20000");
  print_info (")\n");
  print_info ("     -max_points n    = larger scans are voxel-down-sampled to about n points (default: ");
  print_value ("20000");
  print_info (")\n");
  print_info ("     -gps             = also use the squeezed GPS embeddings for the extremities\n");
  print_info ("     -no_two_missing  = refuse a labelling of the head and both feet with both hands missing (accepted by\n"
              "                        default: ExtremaParameters::allow_two_missing, doc/correspondence.md steps 16-17)\n");
  print_info ("     -keep_unplaced   = write the pose even when a missing limb the scan shows could not be placed\n"
              "                        (refused by default: that limb's pose is a guess; doc/troubleshooting.md)\n");
  print_info ("     -rigid           = rigid instead of similarity pre-alignment (same-size person)\n");
  print_info ("     -scale s         = similarity with this scale (scan per template length; default: the extremity\n"
              "                        geodesics' ratio, pose-invariant)\n");
  print_info ("     -umeyama         = similarity with Umeyama's least-squares scale (biased low by wrong pairs)\n");
  print_info ("     -rounds n        = plastic rounds after the cloud stage, 0 = the paper's single stage (default: ");
  print_value ("3");
  print_info (")\n");
  print_info ("     -anchor_points k = each mesh->cloud spring pulls to the mean of the k nearest scan points; 8 helps on\n"
              "                        scans with 10 mm of noise or more, hurts on clean ones (default: ");
  print_value ("1");
  print_info (")\n");
  print_info ("     -detail n        = rounds of the final normal offset onto the scan, 0 = the cage's MVC image alone (default: ");
  print_value ("3");
  print_info (")\n");
  print_info ("     -unit m/cm/mm    = unit of the inputs for the mm figures (default: guessed from the height)\n");
  print_info ("     -truth mesh      = the scan's ground truth (vertex i = template vertex i): report vertex errors\n");
  print_info ("     -corr out.txt    = write the correspondences ('<template vertex> <scan point>')\n");
  print_info ("     -control out.ply = write the posed control mesh\n");
  print_info ("     -no_cache        = build the template bundle without reading or writing the cache\n");
  print_info ("     -vis             = show the control mesh evolving over the scan, then the result by distance\n");
  print_info ("     -screenshot f.png = render the result to f.png: coloured by distance to the scan, with the labelled\n"
              "                        extremities, and by vertex error beside it with -truth (needs a display: xvfb-run -a)\n");
  print_info ("     -h               = this help\n");
}



} // namespace

int
main (int argc, char** argv)
{
  if (find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help"))
  {
    printHelp (argv[0]);
    return 0;
  }
  static const autopose::CommandLineOptions command_line{
      {"-k", "-n", "-rounds", "-scale", "-detail", "-anchor_points", "-samples", "-max_points", "-unit", "-truth",
       "-corr", "-control", "-screenshot"},
      {"-gps", "-rigid", "-umeyama", "-no_cache", "-vis", "-two_missing", "-no_two_missing", "-keep_unplaced"}};
  const std::string bad_option = autopose::checkCommandLine (argc, argv, command_line);
  if (!bad_option.empty ())
  {
    print_error ("%s\n", bad_option.c_str ());
    return 1;
  }
  const std::vector<std::string> positional = autopose::positionalArguments (argc, argv, command_line);
  if (positional.size () < 2 || positional.size () > 3)
  {
    printHelp (argv[0]);
    print_error ("Expected [template] scan out.ply, got %zu file arguments.\n", positional.size ());
    return 1;
  }
  const std::string template_path = positional.size () == 3 ? positional[0] : "default";
  const std::string scan_path = positional[positional.size () - 2], out_path = positional.back ();
  double k = 1.0;
  int n = 60, samples = 20000, max_points = 20000, rounds = 3;
  std::string unit_name, truth_path, corr_path, control_path, screenshot;
  parse_argument (argc, argv, "-k", k);
  parse_argument (argc, argv, "-n", n);
  parse_argument (argc, argv, "-rounds", rounds);
  int detail_rounds = 3, anchor_points = 1;
  parse_argument (argc, argv, "-detail", detail_rounds);
  parse_argument (argc, argv, "-anchor_points", anchor_points);
  double fixed_scale = 0.0;
  if (parse_argument (argc, argv, "-scale", fixed_scale) >= 0 && !(fixed_scale > 0.0 && std::isfinite (fixed_scale)))
  {
    const int at = find_argument (argc, argv, "-scale") + 1;
    print_error ("-scale must be a positive number (scan length per template length, e.g. 1.05), got '%s'.\n",
                 at < argc ? argv[at] : "");
    return 1;
  }
  parse_argument (argc, argv, "-samples", samples);
  parse_argument (argc, argv, "-max_points", max_points);
  parse_argument (argc, argv, "-unit", unit_name);
  parse_argument (argc, argv, "-truth", truth_path);
  parse_argument (argc, argv, "-corr", corr_path);
  parse_argument (argc, argv, "-control", control_path);
  parse_argument (argc, argv, "-screenshot", screenshot);
  const bool gps = find_switch (argc, argv, "-gps"), vis = find_switch (argc, argv, "-vis");
  if (!autopose::tools::displayAvailable (vis || !screenshot.empty ()))
    return 1;
  if (!(k > 0.0) || n < 5 || samples < 1000 || max_points < 1000 || rounds < 0 || rounds > 20 || detail_rounds < 0 ||
      detail_rounds > 20 || anchor_points < 1 || anchor_points > 64)
  {
    print_error ("-k must be > 0 (got %g), -n >= 5 (got %d), -samples >= 1000 (got %d), -max_points >= 1000 (got %d), "
                 "-rounds in [0, 20] (got %d), -detail in [0, 20] (got %d), -anchor_points in [1, 64] (got %d).\n",
                 k, n, samples, max_points, rounds, detail_rounds, anchor_points);
    return 1;
  }
  if (out_path.size () < 4 || out_path.substr (out_path.size () - 4) != ".ply")
  {
    print_error ("The output %s must be a .ply file.\n", out_path.c_str ());
    return 1;
  }
  // Fail before the long work, not after it, when an output cannot be written.
  const std::pair<const char*, const std::string*> outputs[] = {
      {"out.ply", &out_path}, {"-corr", &corr_path}, {"-control", &control_path}, {"-screenshot", &screenshot}};
  for (const auto& [name, output] : outputs)
  {
    const std::string why = output->empty () ? std::string () : autopose::checkOutputPath (*output);
    if (!why.empty ())
    {
      print_error ("%s: %s\n", name, why.c_str ());
      return 1;
    }
  }

  try
  {
    struct Stage
    {
      std::string name;
      double ms;
    };
    std::vector<Stage> stages;
    TicToc total, tt;
    total.tic ();
    tt.tic ();
    print_highlight ("Loading ");
    print_value ("%s", template_path.c_str ());
    print_info (" and ");
    print_value ("%s\n", scan_path.c_str ());
    autopose::TriangleMesh mesh =
        template_path == "default" ? autopose::loadDefaultTemplate () : autopose::loadMesh (template_path);
    autopose::requireTemplateMesh (mesh, template_path);
    Cloud::Ptr scan = autopose::loadCloud (scan_path);
    if (scan->size () < 1000)
    {
      print_error ("The scan %s has %zu points; a whole body needs at least 1000.\n", scan_path.c_str (), scan->size ());
      return 1;
    }
    if (scan->size () > static_cast<std::size_t> (1.5 * max_points))
    {
      const std::size_t before = scan->size ();
      scan = autopose::voxelDownSample (*scan, static_cast<std::size_t> (max_points));
      print_info ("  the scan has %zu points: voxel-down-sampled to ", before);
      print_value ("%zu", scan->size ());
      print_info (" (-max_points %d)\n", max_points);
    }
    // The figures are distances in the scan's frame, so they are in the scan's unit: -unit, or
    // guessed after posing from the posed template's height in that frame (a template in metres
    // posed to a scan in millimetres reports millimetres, not metres x 1000).
    autopose::LengthUnit unit;
    if (!unit_name.empty ())
      unit = autopose::parseLengthUnit (unit_name);
    stages.push_back ({"load", tt.toc ()});

    tt.tic ();
    print_highlight ("Template bundle ");
    autopose::TemplateBundleOptions bundle_options;
    std::string status;
    const std::string cache =
        find_switch (argc, argv, "-no_cache") ? std::string () : autopose::defaultTemplateBundleCachePath (mesh, bundle_options);
    auto bundle = std::make_shared<const autopose::TemplateBundle> (
        autopose::loadOrBuildTemplateBundle (mesh, cache, bundle_options, nullptr, &status));
    print_info ("%s: %ld control vertices, %ld tets\n", status.c_str (), static_cast<long> (bundle->control_mesh.numVertices ()),
                static_cast<long> (bundle->volume.numTetrahedra ()));
    stages.push_back ({"template bundle", tt.toc ()});

    tt.tic ();
    print_highlight ("Correspondences ");
    print_info ("(%d template samples, %zu scan points) ...\n", samples, scan->size ());
    const autopose::MeshSamples sampled = autopose::sampleMeshUniform (mesh, static_cast<std::size_t> (samples), 42);
    Cloud::Ptr source = autopose::pointsToCloud (sampled.points);
    Estimation::Ptr est (new Estimation);
    autopose::registration::ExtremaParameters par = est->getParameters ();
    par.num_correspondences = n;
    if (find_switch (argc, argv, "-two_missing"))  // the default; kept for scripts
      par.allow_two_missing = true;
    if (find_switch (argc, argv, "-no_two_missing"))
      par.allow_two_missing = false;
    est->setParameters (par);
    est->setSourceLocations (sampled.locations);
    if (gps)
    {
      const Eigen::MatrixX3d scan_points = autopose::cloudToPoints (*scan);
      est->setSourceEmbedding (autopose::computeSpectralEmbedding (
                                   sampled.points, autopose::registration::noiseAdaptedEmbeddingParameters (sampled.points))
                                   .gps.leftCols (3));
      est->setTargetEmbedding (autopose::computeSpectralEmbedding (
                                   scan_points, autopose::registration::noiseAdaptedEmbeddingParameters (scan_points))
                                   .gps.leftCols (3));
    }
    est->setInputSource (source);
    est->setInputTarget (scan);
    pcl::CorrespondencesPtr corr (new pcl::Correspondences);
    est->determineCorrespondences (*corr);
    const double extremity_scale = autopose::registration::extremityScale (est->getMatcher ());
    // Left and right undecided on the scan (e.g. toes not visible): pose every variant the
    // evidence cannot exclude and keep the best fit (doc/posing.md) instead of refusing.
    const double side_confidence = est->getTargetExtremities ().side_confidence;
    std::vector<pcl::CorrespondencesConstPtr> hypotheses;
    std::vector<int> variants;
    est->determineSideHypotheses (hypotheses, variants);
    if (!hypotheses.empty ())
    {
      print_info ("  left and right are undecided (side confidence %.2f): posing %zu left/right variants, keeping the "
                  "best fit\n",
                  side_confidence, variants.size ());
      *corr = *hypotheses.front ();
    }
    stages.push_back ({"correspondences", tt.toc ()});
    const auto& template_tips = est->getSourceExtremities ().index;
    if (std::find (template_tips.begin (), template_tips.end (), -1) != template_tips.end ())
    {
      // The template, not the scan, is the problem: say so.
      print_error ("The template %s is not usable: %s\n", template_path.c_str (), est->getMessage ().c_str ());
      print_error ("Nothing written. A template must be a whole body in a rest pose (limbs apart, Y up): doc/troubleshooting.md#the-template-is-refused\n");
      return 1;
    }
    if ((!est->getTargetExtremities ().accepted && hypotheses.empty ()) || corr->size () < 4)
    {
      print_error ("Refused: the scan %s does not show a whole body: %s\n", scan_path.c_str (), est->getMessage ().c_str ());
      print_error ("Nothing written. A scan must show the head and both feet, and the hands unless they rest\n"
                   "against the body or are hidden: doc/troubleshooting.md#the-scan-is-refused\n");
      return 1;
    }
    print_info ("  %zu correspondences (confidence %.2f)\n", corr->size (), est->getConfidence ());

    tt.tic ();
    print_highlight ("Gradient flow ");
    print_info ("...\n");
    Registration reg;
    reg.setTemplateBundle (bundle);
    reg.setInputSource (source);
    reg.setInputTarget (scan);
    reg.setCorrespondences (corr);
    if (!hypotheses.empty ())
      reg.setCorrespondenceHypotheses (hypotheses, variants);
    autopose::registration::GradientFlowParameters gp;
    gp.alignment_stiffness = k;
    gp.estimate_scale = !find_switch (argc, argv, "-rigid");
    // The similarity's scale: the extremity geodesics' (pose-invariant) unless told otherwise.
    gp.pre_alignment_scale = fixed_scale > 0.0 ? fixed_scale
                             : find_switch (argc, argv, "-umeyama") ? 0.0
                                                                    : extremity_scale;
    gp.plastic_rounds = rounds;
    gp.cloud_neighbours = anchor_points;
    reg.setParameters (gp);
    autopose::registration::SurfaceDetailParameters detail = reg.getSurfaceDetail ();
    detail.rounds = detail_rounds;
    reg.setSurfaceDetail (detail);

    pcl::visualization::PCLVisualizer::Ptr viewer;
    if (vis)
    {
      autopose::tools::quietVtkWarnings ();
      viewer.reset (new pcl::visualization::PCLVisualizer ("autopose_pose"));
      viewer->setBackgroundColor (1, 1, 1);
      pcl::visualization::PointCloudColorHandlerCustom<pcl::PointXYZ> grey (scan, 90, 90, 90);
      viewer->addPointCloud<pcl::PointXYZ> (scan, grey, "scan");
      viewer->resetCamera ();
    }
    int last_stage_print = 0;
    std::function<Registration::UpdateVisualizerCallbackSignature> callback =
        [&] (const Cloud& control, const pcl::Indices&, const Cloud&, const pcl::Indices&) {
          static int calls = 0;
          ++calls;
          if (calls - last_stage_print >= 100)
          {
            last_stage_print = calls;
            print_info ("  iteration %d\r", calls);
            std::fflush (stdout);
          }
          if (viewer && calls % 10 == 0)
          {
            autopose::TriangleMesh c;
            c.vertices = autopose::cloudToPoints (control);
            c.faces = bundle->control_mesh.faces;
            pcl::PolygonMesh pm;
            autopose::toPolygonMesh (c, pm);
            if (!viewer->updatePolygonMesh (pm, "control"))
              viewer->addPolygonMesh (pm, "control");
            viewer->spinOnce (1);
          }
        };
    reg.registerVisualizationCallback (callback);
    pcl::PolygonMesh posed;
    reg.align (posed);
    stages.push_back ({"gradient flow + MVC", tt.toc ()});
    if (posed.polygons.empty ())
    {
      print_error ("Posing failed: %s. Nothing written.\n", reg.getErrorMessage ().c_str ());
      return 1;
    }
    const double posed_height = autopose::boundingBoxExtent (reg.getPosedTemplate ().vertices).maxCoeff ();
    if (unit_name.empty ())
      unit = autopose::guessLengthUnit (posed_height);
    const bool known_unit = unit.name != "units";
    // Lengths for the report: millimetres, or the scan's own units when they are unknown.
    const auto length = [&] (double x) { return autopose::formatLength (x, unit); };
    // "within 10 mm"; in unknown units 10 mm of a 1.7 m body: 0.6 % of the height.
    const double within = known_unit ? 10.0 / unit.to_millimetres : 0.0059 * posed_height;
    const std::string within_label = known_unit ? "within 10 mm" : "within 0.6 % of the height";
    if (!known_unit)
      print_info ("  the scan's unit is unknown (posed height %g): lengths in its units (-unit m/cm/mm to say)\n",
                  posed_height);
    if (reg.getHypothesisFits ().size () > 1)
    {
      const auto& fits = reg.getHypothesisFits ();
      for (std::size_t h = 0; h < fits.size (); ++h)
      {
        const char* name = fits[h].swap_mask == 0   ? "as labelled"
                           : fits[h].swap_mask == 1 ? "hands swapped"
                           : fits[h].swap_mask == 2 ? "feet swapped"
                                                    : "hands and feet swapped";
        if (!fits[h].posed)
          print_info ("  variant %d (%s): not posed: %s\n", fits[h].swap_mask, name, fits[h].error.c_str ());
        else
          print_info ("  variant %d (%s): elastic energy %.4g x scan -> mesh %s = score %.4g%s\n", fits[h].swap_mask, name,
                      fits[h].elastic_energy, length (fits[h].scan_to_mesh).c_str (), fits[h].score,
                      static_cast<int> (h) == reg.getChosenHypothesis () ? "  <- kept" : "");
      }
      // The kept variant's correspondences, for -corr and the picture. The registration may pose
      // more than one way per correspondence set, so never index past the sets given to it.
      const int chosen = reg.getChosenHypothesis ();
      if (chosen >= 0 && static_cast<std::size_t> (chosen) < hypotheses.size ())
        *corr = *hypotheses[static_cast<std::size_t> (chosen)];
    }
    const auto& result = reg.getResult ();
    print_info ("  %d + %d iterations (step %.3g), %s, scale %.3f, %d correspondences rejected after the initial "
                "alignment, %d by the re-check after the first cloud stage%s, %d plastic rounds\n",
                result.iterations[0], result.iterations[1], result.time_step,
                reg.hasConverged () ? "converged" : "NOT converged", result.scale, result.rejected_correspondences,
                result.rechecked_correspondences, result.recheck_reverted ? " (re-checked flow fitted worse: reverted)" : "",
                result.plastic_rounds);
    if (!result.roll_searches.empty ()) {
      // The roll search (doc/posing.md): a hand or foot turned about its limb's axis fits the
      // surface as well as the right one; say which regions it turned, by how much.
      print_info ("  roll search of %zu labelled region(s): %d turned", result.roll_searches.size (),
                  result.turned_regions);
      for (const auto& roll : result.roll_searches)
        if (roll.turned)
          print_info (" (%.0f deg, score %.2f of the current)", roll.angle,
                      roll.score_current > 0.0 ? roll.score_best / roll.score_current : 0.0);
      print_info ("\n");
    }
    {
      // The missing-limb search (doc/posing.md): a partial labelling's missing limbs swung onto
      // the scan points no other part explains, one line per limb searched (in search order).
      std::vector<autopose::registration::LimbSearchResult> limbs = result.limb_searches;
      if (limbs.empty () && result.limb_search.starts > 0)
        limbs.push_back (result.limb_search);
      for (std::size_t i = 0; i < limbs.size (); ++i)
        print_info ("  missing-limb search%s on %d unexplained scan points: %s (score %.3g, the current placement %.3g)\n",
                    limbs.size () > 1 ? (" " + std::to_string (i + 1) + " of " + std::to_string (limbs.size ())).c_str () : "",
                    limbs[i].unexplained_points, limbs[i].placed ? "limb placed" : "limb left where the flow put it",
                    limbs[i].score_best, limbs[i].score_current);
      // Which of the partial labelling's alternative poses was kept (doc/posing.md).
      const auto& fits = reg.getHypothesisFits ();
      const int chosen = reg.getChosenHypothesis ();
      if (chosen >= 0 && static_cast<std::size_t> (chosen) < fits.size ())
      {
        const auto& kept = fits[static_cast<std::size_t> (chosen)];
        if (kept.mirror_label_dropped)
          print_info ("  kept the pose without the other hand's label (both arms searched): it fits better\n");
        if (kept.extension_pairs_dropped)
          print_info ("  kept the pose with only the three labelled extremities' correspondences: it fits better\n");
        else if (kept.limb_pairs_dropped)
          print_info ("  kept the pose without the missing limbs' correspondences: it fits better\n");
      }
    }

    if (const Eigen::MatrixX3d& unplaced = reg.getUnplacedLimbTips (); unplaced.rows () > 0)
    {
      // Two limbs missing, and the scan has data for one that no search could place: the flow
      // put that limb somewhere (often on the other arm's points), so the pose is a guess there
      // even where it lies on the scan (doc/posing.md). Name the limb by the template's nearest tip.
      std::string names;
      const auto& tips = est->getSourceExtremities ();
      for (Eigen::Index r = 0; r < unplaced.rows (); ++r)
      {
        int best = 0;
        for (int e = 1; e < autopose::registration::kNumExtremities; ++e)
          if ((tips.position[static_cast<std::size_t> (e)] - unplaced.row (r).transpose ()).norm () <
              (tips.position[static_cast<std::size_t> (best)] - unplaced.row (r).transpose ()).norm ())
            best = e;
        names += std::string (names.empty () ? "" : ", ") + autopose::registration::extremityName (best);
      }
      if (!find_switch (argc, argv, "-keep_unplaced"))
      {
        print_error ("\nRefused: the scan %s shows points of the missing limb(s) %s, but no search could place them; "
                     "their pose would be a guess. Nothing written. Less noise or a view with the hands apart from "
                     "the body would help; -keep_unplaced writes the pose anyway (doc/troubleshooting.md#both-hands-missing-and-an-arm-that-could-not-be-placed).\n",
                     scan_path.c_str (), names.c_str ());
        return 1;
      }
      print_warn ("  the missing limb(s) %s could not be placed although the scan shows them: their pose is a guess "
                  "(-keep_unplaced)\n", names.c_str ());
    }

    const autopose::TriangleMesh& posed_mesh = reg.getPosedTemplate ();
    const Eigen::MatrixX3d scan_points = autopose::cloudToPoints (*scan);
    const Eigen::VectorXd scan_to_mesh = autopose::registration::pointToMeshDistances (posed_mesh, scan_points);
    {
      // Never a silent garbage result: a posed template that does not lie on the scan is not
      // written. The median (robust to some clutter and outliers) against 2 % of the body height:
      // Gaussian noise of 25 mm RMS (the largest of the benchmark) alone puts it at ~10 mm, 0.6 %
      // of a 1.7 m body; a scan of several people or a diverged flow is far above.
      Eigen::VectorXd sorted = scan_to_mesh;
      std::nth_element (sorted.data (), sorted.data () + sorted.size () / 2, sorted.data () + sorted.size ());
      const double median = sorted[sorted.size () / 2];
      if (!(median <= 0.02 * posed_height))
      {
        print_error ("\nThe fit failed: the median scan point is %s from the posed template, more than 2 %% of its "
                     "height (%s). Nothing written. Is the scan one person, cropped from the room? (doc/troubleshooting.md#the-fit-failed-nothing-written)\n",
                     length (median).c_str (), length (0.02 * posed_height).c_str ());
        return 1;
      }
    }
    tt.tic ();
    autopose::saveMeshPLY (out_path, posed_mesh);
    if (!control_path.empty ())
      autopose::saveMeshPLY (control_path, reg.getPosedControlMesh ());
    if (!corr_path.empty ())
    {
      std::ostringstream out;
      out << "# autopose_pose correspondences: <template vertex> <scan point>\n";
      for (const auto& c : *corr)
        out << sampled.nearestVertex (mesh, static_cast<std::size_t> (c.index_query)) << " " << c.index_match << "\n";
      autopose::saveTextFile (corr_path, out.str ());  // whole or not at all; FileError names the file
    }
    stages.push_back ({"write", tt.toc ()});
    const double total_ms = total.toc ();

    // Figures.
    const double mm = unit.to_millimetres;
    const auto fit = autopose::registration::summarizeDistances (scan_to_mesh, within);
    print_highlight ("Stage times\n");
    for (const auto& s : stages)
    {
      print_info ("  %-22s ", s.name.c_str ());
      print_value ("%8.0f", s.ms);
      print_info (" ms\n");
    }
    print_info ("  %-22s ", "total");
    print_value ("%8.0f", total_ms);
    print_info (" ms\n");
    print_highlight ("Fit ");
    print_info ("(scan -> posed template, %zu points)\n", scan->size ());
    print_info ("  mean ");
    print_value ("%s", length (fit.mean).c_str ());
    print_info (", 95th percentile ");
    print_value ("%s", length (fit.p95).c_str ());
    print_info (", %s ", within_label.c_str ());
    print_value ("%.1f %%", 100.0 * fit.fraction_within);
    print_info (", inverted tets ");
    print_value ("%d\n", reg.getNumberOfInvertedTetrahedra ());
    Eigen::VectorXd truth_error;
    std::string truth_text;
    if (!truth_path.empty ())
    {
      const autopose::TriangleMesh truth = autopose::loadMesh (truth_path);
      if (truth.numVertices () != posed_mesh.numVertices ())
        print_warn ("  -truth %s has %ld vertices, the template %ld: no vertex error\n", truth_path.c_str (),
                    static_cast<long> (truth.numVertices ()), static_cast<long> (posed_mesh.numVertices ()));
      else
      {
        truth_error = (posed_mesh.vertices - truth.vertices).rowwise ().norm ();
        const Eigen::VectorXd& e = truth_error;
        const auto v = autopose::registration::summarizeDistances (e, within);
        truth_text = "vertex error mean " + length (v.mean) + ", RMS " + length (v.rms) + ", 95th percentile " + length (v.p95);
        print_highlight ("Vertex error ");
        print_info ("against %s: mean ", truth_path.c_str ());
        print_value ("%s", length (v.mean).c_str ());
        print_info (", RMS ");
        print_value ("%s", length (v.rms).c_str ());
        print_info (", 95th percentile ");
        print_value ("%s\n", length (v.p95).c_str ());
      }
    }
    print_highlight ("Wrote ");
    print_value ("%s\n", out_path.c_str ());

    if (vis || !screenshot.empty ())
    {
      const Eigen::VectorXd to_scan = autopose::tools::vertexToScanDistance (posed_mesh.vertices, scan_points);
      autopose::tools::PoseResultView view;
      view.posed = &posed_mesh;
      view.to_scan = to_scan;
      view.truth_error = truth_error;
      view.truth_text = truth_text;
      view.mm = known_unit ? mm : 1700.0 / posed_height;  // unknown unit: mm of a 1.7 m body
      char within_text[48];
      std::snprintf (within_text, sizeof (within_text), "%.1f %% ", 100.0 * fit.fraction_within);
      view.fit_text = "scan -> mesh mean " + length (fit.mean) + ", 95th percentile " + length (fit.p95) + ", " +
                      within_text + within_label;
      // The scan's labelled extremities, with the left/right variant the registration kept.
      const auto& fits = reg.getHypothesisFits ();
      const int chosen = reg.getChosenHypothesis ();
      const int swap = fits.size () > 1 && chosen >= 0 && static_cast<std::size_t> (chosen) < fits.size ()
                           ? fits[static_cast<std::size_t> (chosen)].swap_mask
                           : 0;
      autopose::tools::setLabelledExtremities (view, est->getTargetExtremities (), swap);
      // Seen from the posed body's front: the template's up (Y) and front (Z) turned by the
      // pre-alignment, so a scan taken from any side is shown facing the viewer.
      const Eigen::Matrix3d turn = reg.getFinalTransformation ().topLeftCorner<3, 3> ().cast<double> ();
      if (turn.allFinite () && turn.col (1).norm () > 0.0 && turn.col (2).norm () > 0.0)
      {
        view.up = turn.col (1).normalized ();
        view.front = turn.col (2).normalized ();
      }
      if (!viewer)
      {
        autopose::tools::quietVtkWarnings ();
        viewer.reset (new pcl::visualization::PCLVisualizer ("autopose_pose"));
      }
      viewer->removeAllPointClouds ();
      viewer->removeAllShapes ();
      viewer->removePolygonMesh ("control");
      autopose::tools::showPoseResult (*viewer, view);
      if (!screenshot.empty ())
      {
        viewer->spinOnce (1);
        viewer->saveScreenshot (screenshot);
        print_highlight ("Wrote ");
        print_value ("%s\n", screenshot.c_str ());
      }
      if (vis)
        viewer->spin ();
      autopose::tools::releaseVisualizer (*viewer);
    }
  }
  catch (const pcl::PCLException& e)
  {
    print_error ("%s\n", e.what ());
    return 1;
  }
  catch (const std::exception& e)
  {
    print_error ("Error: %s\n", e.what ());
    return 1;
  }
  return 0;
}

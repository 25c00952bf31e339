// autopose_correspond: the five labelled extremities and ~60 correspondences between a template
// mesh and a scan (paper §2.2-2.3), written as "<template vertex> <scan point> <label>" lines.

#include <autopose/common/body_components.h>
#include <autopose/common/command_line.h>
#include <autopose/common/tool_main.h>
#include <autopose/common/triangle_mesh.h>
#include <autopose/common/cloud_io.h>
#include <autopose/common/default_template.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/text_io.h>
#include <autopose/common/units.h>
#include <autopose/features/spectral_embedding.h>
#include <autopose/registration/extrema_correspondence_estimation.h>
#include <autopose/registration/extrema_noise.h>
#include <autopose/surface/mesh_sampling.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>
#include <pcl/visualization/pcl_visualizer.h>

#include "display_check.h"
#include "view_camera.h"
#include "visualizer_teardown.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

using namespace pcl::console;
using autopose::registration::Extremity;
using autopose::registration::extremityName;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Estimation = autopose::registration::ExtremaCorrespondenceEstimation<pcl::PointXYZ, pcl::PointXYZ>;

namespace {

void
printHelp (const char* name)
{
  print_error ("Syntax is: %s template scan out.txt <options>\n", name);
  print_info ("  template = a watertight mesh in its rest pose, upright (Y up), or 'default' for the default\n"
              "             template; scan = a point cloud or mesh (.pcd .ply .obj .xyz; NaNs are dropped and not\n"
              "             counted). Writes one line per correspondence, '<template vertex> <scan point> <label>',\n"
              "             label = head, left_hand, right_hand, left_foot, right_foot or ext; '#' comment lines\n"
              "             give the confidence and any missing extremity. When exactly one extremity is missing and\n"
              "             the other four are labelled with strict evidence (a partial labelling, e.g. a hand\n"
              "             against the body), the four are written with a '# missing: <name>' line and the exit\n"
              "             code is 0. Likewise the head and both feet when both hands rest against the body\n"
              "             ('# missing: left_hand right_hand'). Exit 1 when refused.\n");
  print_info ("  where options are:\n");
  print_info ("     -n count        = correspondences including the 5 extremities, 5..1000 (default: ");
  print_value ("60");
  print_info (")\n");
  print_info ("     -samples count  = template surface samples, 1000..200000 (default: ");
  print_value ("20000");
  print_info (")\n");
  print_info ("     -extremities h,lh,rh,lf,rf = the template's head, left/right hand, left/right foot vertices\n"
              "                       (default: derived from the rest pose, toes forward)\n");
  print_info ("     -up x,y,z       = the template's up axis (default: ");
  print_value ("0,1,0");
  print_info (")\n");
  print_info ("     -gps            = also compute the squeezed GPS embeddings (the kernel widened for the estimated\n"
              "                       noise): the paper's 4! embedding fit checks the labelling, and their norm maxima\n"
              "                       fill in when fewer than five strong geodesic peaks exist\n");
  print_info ("     -vis            = show both bodies and both aligned embeddings with the matches\n");
  print_info ("     -screenshot f.png = save that view to f.png (needs a display; use xvfb-run -a)\n");
  print_info ("     -v              = also print the scan's extremity candidates and the per-extremity fit\n");
  print_info ("     -h              = this help\n");
}



Eigen::MatrixXd
embed (const Eigen::MatrixX3d& points, const char* what)
{
  autopose::SpectralEmbeddingParameters p = autopose::registration::noiseAdaptedEmbeddingParameters (points);
  print_info ("  GPS embedding of the %s (radius scale ", what);
  print_value ("%.2f", p.radius_scale);
  print_info (") ...\n");
  autopose::SpectralEmbedding e = autopose::computeSpectralEmbedding (points, p);
  return e.gps.leftCols (3);
}

// Scan embedding rows mapped onto the template's by the best similarity with reflection
// (embedding eigenvectors have arbitrary signs) fitted on the five extremity pairs.
Eigen::MatrixX3d
alignEmbedding (const Eigen::MatrixXd& scan, const Eigen::Matrix<double, 5, 3>& from, const Eigen::Matrix<double, 5, 3>& to)
{
  const Eigen::RowVector3d mf = from.colwise ().mean (), mt = to.colwise ().mean ();
  const Eigen::Matrix<double, 5, 3> a = from.rowwise () - mf, b = to.rowwise () - mt;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd (a.transpose () * b, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d r = svd.matrixU () * svd.matrixV ().transpose ();  // reflections allowed
  const double s = svd.singularValues ().sum () / std::max (1e-300, a.squaredNorm ());
  Eigen::MatrixX3d out = ((scan.leftCols (3).rowwise () - mf) * r * s).rowwise () + mt;
  return out;
}

/** The rigid motion that turns the scan into the template's frame for the picture: the best
  * rotation (no reflection, no scale) of the extremities labelled on both, when three or more
  * are; otherwise the identity. Display only: the matching never sees it. */
Eigen::Isometry3d
displayTurn (const Eigen::MatrixX3d& scan, const std::array<int, 5>& scan_index, const Eigen::MatrixX3d& templ,
             const std::array<int, 5>& template_index)
{
  std::vector<Eigen::Vector3d> from, to;
  for (std::size_t e = 0; e < 5; ++e)
    if (scan_index[e] >= 0 && scan_index[e] < scan.rows () && template_index[e] >= 0 && template_index[e] < templ.rows ()) {
      from.push_back (scan.row (scan_index[e]).transpose ());
      to.push_back (templ.row (template_index[e]).transpose ());
    }
  Eigen::Isometry3d turn = Eigen::Isometry3d::Identity ();
  if (from.size () < 3)
    return turn;
  Eigen::Vector3d mf = Eigen::Vector3d::Zero (), mt = Eigen::Vector3d::Zero ();
  for (std::size_t i = 0; i < from.size (); ++i) {
    mf += from[i] / static_cast<double> (from.size ());
    mt += to[i] / static_cast<double> (from.size ());
  }
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero ();
  for (std::size_t i = 0; i < from.size (); ++i)
    cov += (to[i] - mt) * (from[i] - mf).transpose ();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd (cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d fix = Eigen::Matrix3d::Identity ();
  fix (2, 2) = (svd.matrixU () * svd.matrixV ().transpose ()).determinant () < 0.0 ? -1.0 : 1.0;
  turn.linear () = svd.matrixU () * fix * svd.matrixV ().transpose ();
  turn.translation () = mt - turn.linear () * mf;
  return turn;
}

const double kLabelColour[5][3] = {{1, 1, 1}, {1, 0.2, 0.2}, {0.2, 1, 0.2}, {1, 0.3, 1}, {0.2, 0.9, 1}};

void
addBody (pcl::visualization::PCLVisualizer& v, const Cloud::Ptr& cloud, const std::string& id, double r, double g,
         double b, int viewport)
{
  pcl::visualization::PointCloudColorHandlerCustom<pcl::PointXYZ> colour (cloud, r * 255, g * 255, b * 255);
  v.addPointCloud<pcl::PointXYZ> (cloud, colour, id, viewport);
}

void
addExtremities (pcl::visualization::PCLVisualizer& v, const Cloud& cloud, const std::array<int, 5>& index,
                double radius, const std::string& id, int viewport)
{
  for (int e = 0; e < 5; ++e) {
    if (index[static_cast<std::size_t> (e)] < 0)
      continue;
    const pcl::PointXYZ& p = cloud[static_cast<std::size_t> (index[static_cast<std::size_t> (e)])];
    v.addSphere (p, radius, kLabelColour[e][0], kLabelColour[e][1], kLabelColour[e][2], id + extremityName (e), viewport);
    v.addText3D (extremityName (e), p, radius * 1.5, kLabelColour[e][0], kLabelColour[e][1], kLabelColour[e][2],
                 id + "t" + extremityName (e), viewport);
  }
}

/** A refused or partial labelling: every extremity candidate of the scan's analysis, so that a
  * person sees why (a hand merged into the body has a weak peak or none). Yellow: strong enough to
  * be labelled; grey: weaker. The strength is written beside it. */
void
addCandidates (pcl::visualization::PCLVisualizer& v, const autopose::registration::BodyAnalysis& body,
               const Eigen::Isometry3d& shown, double min_strength, double radius, int viewport)
{
  for (std::size_t c = 0; c < body.candidates.size (); ++c) {
    const Eigen::Vector3d q = shown * body.graph.nodes.row (body.candidates[c]).transpose ();
    const pcl::PointXYZ p (static_cast<float> (q.x ()), static_cast<float> (q.y ()), static_cast<float> (q.z ()));
    const bool strong = body.strength[c] >= min_strength;
    const double r = strong ? 1.0 : 0.6, g = strong ? 0.9 : 0.6, b = strong ? 0.2 : 0.6;
    const std::string id = "candidate" + std::to_string (c);
    v.addSphere (p, 0.7 * radius, r, g, b, id, viewport);
    char text[32];
    std::snprintf (text, sizeof (text), "%.2f", body.strength[c]);
    v.addText3D (text, pcl::PointXYZ (p.x + static_cast<float> (radius), p.y, p.z), radius * 1.2, r, g, b, id + "t", viewport);
  }
}

/** A message over several lines at the bottom of a half-window viewport (long refusals ran over
  * into the other viewport). */
void
addWrappedText (pcl::visualization::PCLVisualizer& v, const std::string& text, const std::string& id, int viewport)
{
  const std::size_t width = 105;  // characters per line at font size 14 in an 800-pixel viewport
  std::vector<std::string> lines;
  std::istringstream words (text);
  std::string word, line;
  while (words >> word) {
    if (!line.empty () && line.size () + 1 + word.size () > width) {
      lines.push_back (line);
      line.clear ();
    }
    line += (line.empty () ? "" : " ") + word;
  }
  if (!line.empty ())
    lines.push_back (line);
  for (std::size_t i = 0; i < lines.size (); ++i)
    v.addText (lines[i], 10, static_cast<int> (10 + 18 * (lines.size () - 1 - i)), 14, 1, 1, 1, id + std::to_string (i),
               viewport);
}

/** The tool; main wraps it in autopose::runToolMain (every exception becomes a sentence, exit 1). */
int
runTool (int argc, char** argv)
{
  if (find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help")) {
    printHelp (argv[0]);
    return 0;
  }
  static const autopose::CommandLineOptions command_line{{"-n", "-samples", "-screenshot", "-extremities", "-up"},
                                                                 {"-gps", "-v", "-vis"}};
  if (const std::string bad = autopose::checkCommandLine (argc, argv, command_line); !bad.empty ()) {
    pcl::console::print_error ("%s\n", bad.c_str ());
    return 1;
  }
  // Options may come before, between or after the three files.
  const std::vector<std::string> files = autopose::positionalArguments (argc, argv, command_line);
  if (const std::string missing = autopose::missingArgumentsMessage (files, {"template", "scan", "out.txt"});
      !missing.empty ()) {
    print_error ("%s\n", missing.c_str ());
    return 1;
  }
  if (files.size () > 3) {
    print_error ("Too many file arguments ('%s' after out.txt); see -h.\n", files[3].c_str ());
    return 1;
  }
  const std::string template_path = files[0], scan_path = files[1], out_path = files[2];
  int n = 60, samples = 20000;
  autopose::parseOption (argc, argv, "-n", n, 5, 1000);
  autopose::parseOption (argc, argv, "-samples", samples, 1000, 200000);
  std::vector<int> labels;
  const bool given_labels = parse_x_arguments (argc, argv, "-extremities", labels) > 0;
  if (given_labels && labels.size () != 5) {
    print_error ("-extremities needs five vertex indices h,lh,rh,lf,rf (got %zu).\n", labels.size ());
    return 1;
  }
  std::vector<double> up;
  if (parse_x_arguments (argc, argv, "-up", up) > 0 && up.size () != 3) {
    print_error ("-up needs three numbers x,y,z (got %zu).\n", up.size ());
    return 1;
  }
  const bool gps = find_switch (argc, argv, "-gps");
  const bool vis = find_switch (argc, argv, "-vis");
  const bool verbose = find_switch (argc, argv, "-v");
  std::string screenshot;
  parse_argument (argc, argv, "-screenshot", screenshot);
  // Before the long work: a missing display or an unwritable output would only show after it.
  if (!autopose::tools::displayAvailable (vis || !screenshot.empty ()))
    return 1;
  if (template_path != "default")
    if (const std::string why = autopose::checkInputFile (template_path, "The template"); !why.empty ()) {
      print_error ("%s\n", why.c_str ());
      return 1;
    }
  if (const std::string why = autopose::checkInputFile (scan_path, "The scan"); !why.empty ()) {
    print_error ("%s\n", why.c_str ());
    return 1;
  }
  if (const std::string why = autopose::checkOutputPaths ({out_path, screenshot}, {template_path, scan_path}); !why.empty ()) {
    print_error ("%s\n", why.c_str ());
    return 1;
  }

  try {
    TicToc tt;
    tt.tic ();
    print_highlight ("Loading ");
    print_value ("%s", template_path.c_str ());
    print_info (" and ");
    print_value ("%s\n", scan_path.c_str ());
    const autopose::TriangleMesh mesh =
        template_path == "default" ? autopose::loadDefaultTemplate () : autopose::loadMesh (template_path);
    Cloud::Ptr scan = autopose::loadCloud (scan_path);
    // One template cannot label two people: its extremities would be spread over both.
    if (const autopose::SeparateBodies bodies = autopose::findSeparateBodies (*scan); bodies.num_bodies > 1) {
      print_error ("%s: %s; nothing written.\n", scan_path.c_str (), bodies.message.c_str ());
      return 1;
    }
    const autopose::MeshSamples sampled = autopose::sampleMeshUniform (mesh, static_cast<std::size_t> (samples), 42);
    Cloud::Ptr source = autopose::pointsToCloud (sampled.points);

    Estimation est;
    autopose::registration::ExtremaParameters par;
    par.num_correspondences = n;
    if (up.size () == 3)
      par.template_up = Eigen::Vector3d (up[0], up[1], up[2]);
    est.setParameters (par);
    est.setInputSource (source);
    est.setInputTarget (scan);
    est.setSourceLocations (sampled.locations);
    if (given_labels) {
      // The sample nearest each given vertex.
      std::array<int, 5> idx;
      for (int e = 0; e < 5; ++e) {
        if (labels[static_cast<std::size_t> (e)] < 0 || labels[static_cast<std::size_t> (e)] >= mesh.numVertices ()) {
          print_error ("-extremities: %s vertex %d is not a vertex of %s (0..%ld).\n", extremityName (e),
                       labels[static_cast<std::size_t> (e)], template_path.c_str (), static_cast<long> (mesh.numVertices () - 1));
          return 1;
        }
        Eigen::Index best;
        (sampled.points.rowwise () - mesh.vertices.row (labels[static_cast<std::size_t> (e)])).rowwise ().squaredNorm ().minCoeff (&best);
        idx[static_cast<std::size_t> (e)] = static_cast<int> (best);
      }
      est.setSourceExtremities (idx);
    }
    Eigen::MatrixXd source_embedding, scan_embedding;
    if (gps || vis || !screenshot.empty ()) {
      source_embedding = embed (sampled.points, "template samples");
      scan_embedding = embed (autopose::cloudToPoints (*scan), "scan");
      if (gps) {
        est.setSourceEmbedding (source_embedding);
        est.setTargetEmbedding (scan_embedding);
      }
    }
    print_info ("  template: %d samples, scan: %zu points; matching ...\n", samples, scan->size ());
    TicToc stage;
    stage.tic ();
    pcl::Correspondences corr;
    est.determineCorrespondences (corr);
    const double stage_ms = stage.toc ();

    const auto& result = est.getTargetExtremities ();
    if (verbose) {
      const auto& scan_body = est.getMatcher ().getScanAnalysis ();
      print_info ("  scan graph: %d nodes, voxel %.4f, %d piece(s), %d point(s) dropped; eccentricity %.4f\n",
                  scan_body.graph.size (), scan_body.graph.voxel_size, scan_body.graph.pieces,
                  scan_body.graph.dropped_points, scan_body.eccentricity);
      for (std::size_t c = 0; c < scan_body.candidates.size (); ++c) {
        const Eigen::RowVector3d p = scan_body.graph.nodes.row (scan_body.candidates[c]);
        print_info ("    candidate %zu: strength %.3f%s at %.3f %.3f %.3f\n", c, scan_body.strength[c],
                    scan_body.from_embedding[c] ? " (embedding)" : "", p.x (), p.y (), p.z ());
      }
      for (int e = 0; e < 5; ++e)
        if (result.index[static_cast<std::size_t> (e)] >= 0)
          print_info ("    %-10s point %d, fit residual %.3f\n", extremityName (e), result.index[static_cast<std::size_t> (e)],
                      result.extremity_error[static_cast<std::size_t> (e)]);
      print_info ("    geodesic mismatch %.3f, scale %.3f, side confidence %.2f, confidence %.2f\n",
                  result.geodesic_error, result.scale, result.side_confidence, result.confidence);
    }
    std::ostringstream out;
    out << "# autopose_correspond " << template_path << " " << scan_path << "\n";
    out << "# format: <template vertex> <scan point> <label>\n";
    out << "# confidence " << result.confidence << " side_confidence " << result.side_confidence
        << " geodesic_error " << result.geodesic_error << " scale " << result.scale << "\n";
    if (!result.complete) {
      out << (result.accepted ? "# partial: " : "# refused: ") << est.getMessage () << "\n";
      out << "# missing:";
      for (Extremity e : est.getMissingExtremities ())
        out << " " << extremityName (e);
      out << "\n";
    }
    for (std::size_t i = 0; i < corr.size (); ++i) {
      const int label = est.getCorrespondenceLabels ()[i];
      out << sampled.nearestVertex (mesh, static_cast<std::size_t> (corr[i].index_query)) << " " << corr[i].index_match
          << " " << (label >= 0 ? extremityName (label) : "ext") << "\n";
    }
    autopose::saveTextFile (out_path, out.str ());  // whole or not at all; FileError names the file
    if (!result.accepted) {
      print_error ("No correspondences: %s (doc/troubleshooting.md#the-scan-is-refused)\n", est.getMessage ().c_str ());
    }
    else {
      if (!result.complete) {
        // The estimator's message already starts with "partial labelling: ".
        const std::string prefix = "partial labelling: ";
        const std::string& why = est.getMessage ();
        print_warn ("Partial labelling: %s\n", why.compare (0, prefix.size (), prefix) == 0 ? why.c_str () + prefix.size () : why.c_str ());
      }
      print_highlight ("Wrote ");
      print_value ("%zu", corr.size ());
      print_info (" correspondences to ");
      print_value ("%s", out_path.c_str ());
      print_info (" (confidence ");
      print_value ("%.2f", result.confidence);
      print_info ("; stage ");
      print_value ("%.0f", stage_ms);
      print_info (" ms, total ");
      print_value ("%.0f", tt.toc ());
      print_info (" ms)\n");
    }

    if (vis || !screenshot.empty ()) {
      autopose::tools::quietVtkWarnings ();
      pcl::visualization::PCLVisualizer v ("autopose_correspond");
      const autopose::tools::VisualizerTeardown teardown (v);
      int model = 0, spectral = 0;
      v.createViewPort (0.0, 0.0, 0.5, 1.0, model);
      v.createViewPort (0.5, 0.0, 1.0, 1.0, spectral);
      autopose::tools::ownCamera (v, model);
      autopose::tools::ownCamera (v, spectral);
      v.setBackgroundColor (0.1, 0.1, 0.15, model);
      v.setBackgroundColor (0.15, 0.1, 0.1, spectral);
      // Model space: template on the left of the scan. The scan is turned into the template's
      // frame by the rigid fit of the extremities found on it (three or more, refused labellings
      // too), so that a person compares like with like; shown as it is otherwise.
      const Eigen::Vector3d lo = sampled.points.colwise ().minCoeff ().transpose ();
      const Eigen::Vector3d hi = sampled.points.colwise ().maxCoeff ().transpose ();
      const Eigen::MatrixX3d scan_m = autopose::cloudToPoints (*scan);
      const Eigen::Isometry3d turn = displayTurn (scan_m, result.index, autopose::cloudToPoints (*source),
                                                  est.getSourceExtremities ().index);
      Eigen::MatrixX3d moved = (scan_m * turn.linear ().transpose ()).rowwise () + turn.translation ().transpose ();
      const Eigen::Vector3d slo = moved.colwise ().minCoeff ().transpose ();
      const Eigen::RowVector3d offset (hi.x () + 0.3 * (hi - lo).norm () - slo.x (), lo.y () - slo.y (), 0.0);
      moved.rowwise () += offset;
      Eigen::Isometry3d shown = turn;
      shown.pretranslate (offset.transpose ());
      Cloud::Ptr scan_shown = autopose::pointsToCloud (moved);
      const double radius = 0.02 * (hi - lo).norm ();
      addBody (v, source, "template", 0.7, 0.7, 0.7, model);
      addBody (v, scan_shown, "scan", 0.9, 0.7, 0.4, model);
      addExtremities (v, *source, est.getSourceExtremities ().index, radius, "tm", model);
      addExtremities (v, *scan_shown, result.index, radius, "sm", model);
      if (!corr.empty ())
        v.addCorrespondences<pcl::PointXYZ> (source, scan_shown, corr, "cm", model);
      if (!result.complete)
        addCandidates (v, est.getMatcher ().getScanAnalysis (), shown, par.min_labelled_strength, radius, model);
      addWrappedText (v,
                      result.complete   ? "model space: labelled extremities and correspondences"
                      : result.accepted ? est.getMessage () + " (yellow: candidates strong enough to label, grey: weaker)"
                                        : "refused: " + est.getMessage () + " (yellow: candidates strong enough to "
                                                                           "label, grey: weaker)",
                      "tm_text", model);
      // Embedding space (paper Figure 4): scan embedding aligned on the five extremities.
      Eigen::MatrixX3d spectral_points;  // everything shown in the embedding half, to frame it
      if (source_embedding.rows () > 0) {
        spectral_points = source_embedding.leftCols (3);
        const double escale = (source_embedding.leftCols (3).colwise ().maxCoeff () - source_embedding.leftCols (3).colwise ().minCoeff ()).norm ();
        const Eigen::MatrixX3d te = source_embedding.leftCols (3);
        Cloud::Ptr tcloud = autopose::pointsToCloud (te);
        addBody (v, tcloud, "template_gps", 0.7, 0.7, 0.7, spectral);
        if (result.complete) {
          Eigen::Matrix<double, 5, 3> from, to;
          for (int e = 0; e < 5; ++e) {
            from.row (e) = scan_embedding.row (result.index[static_cast<std::size_t> (e)]).leftCols (3);
            to.row (e) = source_embedding.row (est.getSourceExtremities ().index[static_cast<std::size_t> (e)]).leftCols (3);
          }
          if (from.allFinite () && to.allFinite ()) {
            Eigen::MatrixX3d aligned = alignEmbedding (scan_embedding, from, to);
            for (Eigen::Index i = 0; i < aligned.rows (); ++i)
              if (!aligned.row (i).allFinite ())
                aligned.row (i).setConstant (0.0);
            Cloud::Ptr scloud = autopose::pointsToCloud (aligned);
            Eigen::MatrixX3d both (spectral_points.rows () + aligned.rows (), 3);
            both << spectral_points, aligned;
            spectral_points = both;
            addBody (v, scloud, "scan_gps", 0.9, 0.7, 0.4, spectral);
            v.addCorrespondences<pcl::PointXYZ> (tcloud, scloud, corr, "cs", spectral);
            addExtremities (v, *scloud, result.index, 0.006 * escale, "ss", spectral);
          }
        }
        addExtremities (v, *tcloud, est.getSourceExtremities ().index, 0.006 * escale, "ts", spectral);
        v.addText (result.complete ? "squeezed GPS embeddings, scan aligned on the extremities"
                                   : "squeezed GPS embedding of the template (the scan's is aligned when all five are labelled)",
                   10, 10, 14, 1, 1, 1, "ts_text", spectral);
      }
      // Each half framed on its own (PCLVisualizer's viewports share one camera).
      Eigen::MatrixX3d framed (sampled.points.rows () + moved.rows (), 3);
      framed << sampled.points, moved;
      const Eigen::Vector3d up_axis = up.size () == 3 ? Eigen::Vector3d (up[0], up[1], up[2]) : Eigen::Vector3d::UnitY ();
      autopose::tools::frameViewport (v, model, framed, up_axis, Eigen::Vector3d::UnitZ (), 800.0 / 900.0, 1.2);
      if (spectral_points.rows () > 0)
        autopose::tools::frameViewport (v, spectral, spectral_points, Eigen::Vector3d::UnitY (),
                                        Eigen::Vector3d::UnitZ (), 800.0 / 900.0);
      v.setSize (1600, 900);
      if (!screenshot.empty ()) {
        v.spinOnce (100);
        v.saveScreenshot (screenshot);
        print_highlight ("Saved ");
        print_value ("%s\n", screenshot.c_str ());
      }
      if (vis)
        v.spin ();
    }
    return (result.accepted ? 0 : 1);
  }
  catch (const pcl::PCLException& e) {
    print_error ("%s\n", e.what ());
    return 1;
  }
}

} // namespace

int
main (int argc, char** argv)
{
  return autopose::runToolMain (argc, argv, runTool);
}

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

#include "correspond_view.h"
#include "display_check.h"
#include "tool_run.h"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

using namespace pcl::console;
using autopose::registration::Extremity;
using autopose::registration::extremityName;
using Cloud = autopose::tools::CorrespondCloud;
using Estimation = autopose::tools::CorrespondEstimation;
using autopose::tools::kGoOn;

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

/** The command line once parsed. */
struct Arguments
{
  std::string template_path, scan_path, out_path, screenshot;
  int n = 60, samples = 20000;
  std::vector<int> labels;  ///< -extremities: the template's head, hands and feet vertices
  bool given_labels = false;
  std::vector<double> up;   ///< -up: empty, or the template's up axis
  bool gps = false, vis = false, verbose = false;
};

/** Reads and checks the command line, and, before the long work, the display, the inputs and the
  * output (a missing display or an unwritable output would only show after it).
  * \return kGoOn, or the exit code (help, or a message printed) */
int
parseArguments (int argc, char** argv, Arguments& a)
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
  a.template_path = files[0];
  a.scan_path = files[1];
  a.out_path = files[2];
  autopose::parseOption (argc, argv, "-n", a.n, 5, 1000);
  autopose::parseOption (argc, argv, "-samples", a.samples, 1000, 200000);
  std::vector<long long> labels;
  a.given_labels = autopose::parseIntegerListOption (argc, argv, "-extremities", labels, 5, 0, 2147483647);
  a.labels.assign (labels.begin (), labels.end ());
  if (autopose::parseRealListOption (argc, argv, "-up", a.up, 3, -1e6, 1e6) &&
      !(Eigen::Vector3d (a.up[0], a.up[1], a.up[2]).norm () > 1e-9)) {
    print_error ("The option -up is a zero vector: give the template's up axis, e.g. -up 0,1,0.\n");
    return 1;
  }
  a.gps = find_switch (argc, argv, "-gps");
  a.vis = find_switch (argc, argv, "-vis");
  a.verbose = find_switch (argc, argv, "-v");
  parse_argument (argc, argv, "-screenshot", a.screenshot);
  if (!autopose::tools::displayAvailable (a.vis || !a.screenshot.empty ()))
    return 1;
  if (a.template_path != "default")
    if (const std::string why = autopose::checkInputFile (a.template_path, "The template"); !why.empty ()) {
      print_error ("%s\n", why.c_str ());
      return 1;
    }
  if (const std::string why = autopose::checkInputFile (a.scan_path, "The scan"); !why.empty ()) {
    print_error ("%s\n", why.c_str ());
    return 1;
  }
  if (const std::string why = autopose::checkOutputPaths ({a.out_path, a.screenshot}, {a.template_path, a.scan_path});
      !why.empty ()) {
    print_error ("%s\n", why.c_str ());
    return 1;
  }
  return kGoOn;
}

/** The template sample nearest each vertex of -extremities, set on est.
  * \return kGoOn, or 1 with a message naming a vertex that is not the template's */
int
setGivenExtremities (const Arguments& a, const autopose::TriangleMesh& mesh, const autopose::MeshSamples& sampled,
                     Estimation& est)
{
  std::array<int, 5> idx;
  for (int e = 0; e < 5; ++e) {
    const int vertex = a.labels[static_cast<std::size_t> (e)];
    if (vertex < 0 || vertex >= mesh.numVertices ()) {
      print_error ("-extremities: %s vertex %d is not a vertex of %s (0..%ld).\n", extremityName (e), vertex,
                   a.template_path.c_str (), static_cast<long> (mesh.numVertices () - 1));
      return 1;
    }
    Eigen::Index best;
    (sampled.points.rowwise () - mesh.vertices.row (vertex)).rowwise ().squaredNorm ().minCoeff (&best);
    idx[static_cast<std::size_t> (e)] = static_cast<int> (best);
  }
  est.setSourceExtremities (idx);
  return kGoOn;
}

/** -v: the scan's graph, its extremity candidates and the per-extremity fit. */
void
printScanAnalysis (const Estimation& est)
{
  const auto& result = est.getTargetExtremities ();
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

/** The output file: '#' lines (tool, format, confidence, what is missing), then
  * "<template vertex> <scan point> <label>" per correspondence. */
std::string
correspondenceText (const Arguments& a, const Estimation& est, const pcl::Correspondences& corr,
                    const autopose::MeshSamples& sampled, const autopose::TriangleMesh& mesh)
{
  const auto& result = est.getTargetExtremities ();
  std::ostringstream out;
  out << "# autopose_correspond " << a.template_path << " " << a.scan_path << "\n";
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
  return out.str ();
}

/** The refusal, or what was written with the confidence and times (ms). */
void
printOutcome (const Arguments& a, const Estimation& est, std::size_t written, double stage_ms, double total_ms)
{
  const auto& result = est.getTargetExtremities ();
  if (!result.accepted) {
    print_error ("No correspondences: %s (doc/troubleshooting.md#the-scan-is-refused)\n", est.getMessage ().c_str ());
    return;
  }
  if (!result.complete) {
    // The estimator's message already starts with "partial labelling: ".
    const std::string prefix = "partial labelling: ";
    const std::string& why = est.getMessage ();
    print_warn ("Partial labelling: %s\n", why.compare (0, prefix.size (), prefix) == 0 ? why.c_str () + prefix.size () : why.c_str ());
  }
  print_highlight ("Wrote ");
  print_value ("%zu", written);
  print_info (" correspondences to ");
  print_value ("%s", a.out_path.c_str ());
  print_info (" (confidence ");
  print_value ("%.2f", result.confidence);
  print_info ("; stage ");
  print_value ("%.0f", stage_ms);
  print_info (" ms, total ");
  print_value ("%.0f", total_ms);
  print_info (" ms)\n");
}

/** The tool once its arguments are checked: load, match, write, report, show. */
int
correspond (const Arguments& a)
{
  TicToc tt;
  tt.tic ();
  print_highlight ("Loading ");
  print_value ("%s", a.template_path.c_str ());
  print_info (" and ");
  print_value ("%s\n", a.scan_path.c_str ());
  const autopose::TriangleMesh mesh =
      a.template_path == "default" ? autopose::loadDefaultTemplate () : autopose::loadMesh (a.template_path);
  Cloud::Ptr scan = autopose::loadCloud (a.scan_path);
  // One template cannot label two people: its extremities would be spread over both.
  if (const autopose::SeparateBodies bodies = autopose::findSeparateBodies (*scan); bodies.num_bodies > 1) {
    print_error ("%s: %s; nothing written.\n", a.scan_path.c_str (), bodies.message.c_str ());
    return 1;
  }
  const autopose::MeshSamples sampled = autopose::sampleMeshUniform (mesh, static_cast<std::size_t> (a.samples), 42);
  Cloud::Ptr source = autopose::pointsToCloud (sampled.points);

  Estimation est;
  autopose::registration::ExtremaParameters par;
  par.num_correspondences = a.n;
  if (a.up.size () == 3)
    par.template_up = Eigen::Vector3d (a.up[0], a.up[1], a.up[2]);
  est.setParameters (par);
  est.setInputSource (source);
  est.setInputTarget (scan);
  est.setSourceLocations (sampled.locations);
  if (a.given_labels)
    if (const int stop = setGivenExtremities (a, mesh, sampled, est); stop != kGoOn)
      return stop;
  const bool view = a.vis || !a.screenshot.empty ();
  Eigen::MatrixXd source_embedding, scan_embedding;
  if (a.gps || view) {
    source_embedding = embed (sampled.points, "template samples");
    scan_embedding = embed (autopose::cloudToPoints (*scan), "scan");
    if (a.gps) {
      est.setSourceEmbedding (source_embedding);
      est.setTargetEmbedding (scan_embedding);
    }
  }
  print_info ("  template: %d samples, scan: %zu points; matching ...\n", a.samples, scan->size ());
  TicToc stage;
  stage.tic ();
  pcl::Correspondences corr;
  est.determineCorrespondences (corr);
  const double stage_ms = stage.toc ();

  if (a.verbose)
    printScanAnalysis (est);
  autopose::saveTextFile (a.out_path, correspondenceText (a, est, corr, sampled, mesh));  // whole or not at all; FileError names the file
  printOutcome (a, est, corr.size (), stage_ms, tt.toc ());
  if (view) {
    const Eigen::Vector3d up_axis = a.up.size () == 3 ? Eigen::Vector3d (a.up[0], a.up[1], a.up[2]) : Eigen::Vector3d::UnitY ();
    autopose::tools::showCorrespondences (sampled, source, *scan, est, corr, par.min_labelled_strength, source_embedding,
                                          scan_embedding, up_axis, a.screenshot, a.vis);
  }
  return (est.getTargetExtremities ().accepted ? 0 : 1);
}

} // namespace

int
main (int argc, char** argv)
{
  // Every exception the tool lets out becomes a sentence, exit 1.
  return autopose::runToolMain (argc, argv, [] (int argc, char** argv) {
    return autopose::tools::parseThenRun<Arguments> (argc, argv, parseArguments, correspond);
  });
}

// autopose_control_mesh: builds the control mesh, its TetGen volume and the mean value
// coordinates of a template (paper §3.1) and writes them: <prefix>_control.ply,
// <prefix>_tets.vtk (VTK unstructured grid), <prefix>_bundle.bin (the cacheable bundle).
// The template must look like a person to the posing's extremity detection (five extremities),
// else nothing is built. -vis / -screenshot show the template, the control mesh as wire-frame and a cut-away of the tets.

#include <autopose/common/text_io.h>
#include <autopose/common/tool_main.h>
#include <autopose/common/command_line.h>
#include <autopose/common/default_template.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/mesh_validation.h>
#include <autopose/common/progress.h>
#include <autopose/common/units.h>
#include <autopose/registration/template_check.h>
#include <autopose/surface/control_mesh.h>
#include <autopose/surface/template_bundle.h>
#include <autopose/surface/template_bundle_observer.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>

#include "control_mesh_view.h"
#include "display_check.h"
#include "tool_run.h"

#include <vtkCellArray.h>
#include <vtkCellType.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridWriter.h>

#include <cstdio>
#include <string>

using namespace pcl::console;
using autopose::tools::kGoOn;

namespace {

void
printHelp (const char* name)
{
  print_error ("Syntax is: %s template out_prefix <options>\n", name);
  print_info ("  template: a closed mesh file (.ply .obj .off .stl .vtk .dae .zae .gltf .glb), or ");
  print_value ("default");
  print_info (" for the default template\n");
  print_info ("  Writes out_prefix_control.ply, out_prefix_tets.vtk (VTK unstructured grid) and "
              "out_prefix_bundle.bin.\n");
  print_info ("  where options are:\n");
  print_info ("     -faces n          = control mesh triangles (default: ");
  print_value ("1000");
  print_info (")\n");
  print_info ("     -radius_edge r    = TetGen quality bound, radius-edge ratio (default: ");
  print_value ("1.5");
  print_info (")\n");
  print_info ("     -unit m/cm/mm     = length unit of the template for the report (default: guessed)\n");
  print_info ("     -up x|y|z|auto    = the template's up axis, reported (auto: head minus feet from the extremities;\n"
              "                         default: ");
  print_value ("auto");
  print_info (")\n");
  print_info ("     -vis              = show template, control wire-frame and a cut-away of the tets\n");
  print_info ("     -screenshot f.png = render that view into f.png (needs a display, e.g. xvfb-run)\n");
  print_info ("     -h                = this help\n");
}

void
writeTets (const std::string& path, const autopose::TetrahedralMesh& tets)
{
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble ();
  points->SetNumberOfPoints (tets.numVertices ());
  for (Eigen::Index i = 0; i < tets.numVertices (); ++i)
    points->SetPoint (i, tets.vertices (i, 0), tets.vertices (i, 1), tets.vertices (i, 2));
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints (points);
  grid->Allocate (tets.numTetrahedra ());
  for (Eigen::Index t = 0; t < tets.numTetrahedra (); ++t) {
    const vtkIdType ids[4] = {tets.tetrahedra (t, 0), tets.tetrahedra (t, 1), tets.tetrahedra (t, 2),
                              tets.tetrahedra (t, 3)};
    grid->InsertNextCell (VTK_TETRA, 4, ids);
  }
  vtkNew<vtkUnstructuredGridWriter> writer;
  writer->SetFileName (path.c_str ());
  writer->SetInputData (grid);
  writer->SetFileTypeToBinary ();
  if (writer->Write () != 1)
    throw autopose::FileError ("cannot write '" + path + "'");
}

/** The command line once parsed. */
struct Arguments
{
  std::string input, prefix;
  autopose::TemplateBundleOptions options;
  std::string unit_name, screenshot, up_name = "auto";
  bool vis = false;
  std::vector<std::string> outputs;  ///< _control.ply, _tets.vtk, _bundle.bin
};

/** Reads and checks the command line, the display, the input and every output before the build
  * (its folder there, none an input). \return kGoOn, or the exit code (help, or a message printed) */
int
parseArguments (int argc, char** argv, Arguments& a)
{
  if (argc < 3 || find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help")) {
    printHelp (argv[0]);
    return (argc < 3 && !(argc == 2 && (find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help"))))
               ? 1
               : 0;
  }
  static const autopose::CommandLineOptions command_line{{"-faces", "-radius_edge", "-screenshot", "-unit", "-up"}, {"-vis"}};
  if (const std::string bad = autopose::checkCommandLine (argc, argv, command_line); !bad.empty ()) {
    pcl::console::print_error ("%s\n", bad.c_str ());
    return 1;
  }
  const std::vector<std::string> files = autopose::positionalArguments (argc, argv, command_line);
  if (const std::string missing = autopose::missingArgumentsMessage (files, {"template", "prefix"}); !missing.empty ()) {
    print_error ("%s\n", missing.c_str ());
    return 1;
  }
  a.input = files[0];
  a.prefix = files[1];
  autopose::parseOption (argc, argv, "-faces", a.options.control_faces, 8, 50000);
  autopose::parseOption (argc, argv, "-radius_edge", a.options.volume.max_radius_edge_ratio, 1.1, 10.0);
  if (a.options.control_faces < 8) {
    print_error ("-faces must be at least 8 (got %d); the paper uses 1000.\n", a.options.control_faces);
    return 1;
  }
  parse_argument (argc, argv, "-unit", a.unit_name);
  parse_argument (argc, argv, "-up", a.up_name);
  parse_argument (argc, argv, "-screenshot", a.screenshot);
  a.vis = find_switch (argc, argv, "-vis");
  if (!autopose::tools::displayAvailable (a.vis || !a.screenshot.empty ()))
    return 1;
  a.outputs = {a.prefix + "_control.ply", a.prefix + "_tets.vtk", a.prefix + "_bundle.bin"};
  if (a.input != "default")
    if (const std::string why = autopose::checkInputFile (a.input, "The template"); !why.empty ()) {
      print_error ("%s\n", why.c_str ());
      return 1;
    }
  if (const std::string why = autopose::checkOutputPaths ({a.outputs[0], a.outputs[1], a.outputs[2], a.screenshot}, {a.input});
      !why.empty ()) {
    print_error ("%s\n", why.c_str ());
    return 1;
  }
  return kGoOn;
}

/** The default template, or the given mesh checked to be a usable template. */
autopose::TriangleMesh
loadTemplate (const std::string& input)
{
  print_highlight ("Loading ");
  print_value ("%s\n", input == "default" ? autopose::defaultTemplatePath ().c_str () : input.c_str ());
  if (input == "default")
    return autopose::loadDefaultTemplate ();
  autopose::TriangleMesh mesh = autopose::loadMesh (input);
  autopose::requireTemplateMesh (mesh, input);
  return mesh;
}

/** Whether the posing's extremity detection sees a person (five extremities), and the up axis
  * it reports. \return false (with a message) when the template is refused */
bool
checkLooksHuman (const Arguments& a, const autopose::TriangleMesh& mesh)
{
  print_highlight ("Checking that it looks like a person ");
  print_info ("(the posing's extremity detection) ...\n");
  TicToc check_time;
  check_time.tic ();
  const autopose::registration::TemplateShapeCheck shape = autopose::registration::checkTemplateShape (mesh);
  if (!shape.looks_human) {
    print_error ("The template %s is refused: %s. Nothing written.\n", a.input.c_str (), shape.message.c_str ());
    return false;
  }
  const Eigen::Vector3d up = autopose::registration::resolveTemplateUp (a.up_name, shape);
  print_info ("  5 extremities, up axis ");
  print_value ("%s", autopose::registration::axisName (up).c_str ());
  print_info (" (%s; head-to-feet direction %s): ", a.up_name == "auto" ? "detected" : "given",
              autopose::registration::axisName (shape.up).c_str ());
  print_value ("%.2f", check_time.toc () / 1000.0);
  print_info (" s\n");
  return true;
}

/** Counts, genus, tet quality, the distances between template and control mesh, and the times. */
void
printBundleReport (const autopose::TriangleMesh& mesh, const autopose::TemplateBundle& bundle,
                   const autopose::TemplateBundleTimings& timings, const autopose::LengthUnit& unit)
{
  autopose::ControlMeshReport report;
  autopose::measureControlMesh (mesh, bundle.control_mesh, report);
  const autopose::TetrahedralQuality q = autopose::computeTetrahedralQuality (bundle.volume);
  print_info ("  template:          ");
  print_value ("%ld", static_cast<long> (mesh.numVertices ()));
  print_info (" vertices, ");
  print_value ("%ld", static_cast<long> (mesh.numFaces ()));
  print_info (" triangles, genus ");
  print_value ("%d\n", report.template_genus);
  print_info ("  control mesh:      ");
  print_value ("%ld", static_cast<long> (bundle.control_mesh.numVertices ()));
  print_info (" vertices, ");
  print_value ("%ld", static_cast<long> (bundle.control_mesh.numFaces ()));
  print_info (" triangles, genus ");
  print_value ("%d", report.control_genus);
  print_info (", self-intersections ");
  print_value ("%ld\n", static_cast<long> (report.self_intersections));
  print_info ("  tets:              ");
  print_value ("%ld", static_cast<long> (bundle.volume.numTetrahedra ()));
  print_info (" (");
  print_value ("%ld", static_cast<long> (bundle.volume.numVertices () - bundle.volume.num_surface_vertices));
  print_info (" interior vertices), min dihedral ");
  print_value ("%.2f", q.min_dihedral_angle);
  print_info (" deg, worst radius-edge ");
  print_value ("%.2f\n", q.max_radius_edge_ratio);
  print_info ("  template->control: max ");
  print_value ("%s", autopose::formatLength (report.max_template_to_control, unit).c_str ());
  print_info (", mean ");
  print_value ("%s", autopose::formatLength (report.mean_template_to_control, unit, 2).c_str ());
  print_info ("; control->template max ");
  print_value ("%s\n", autopose::formatLength (report.max_control_to_template, unit).c_str ());
  print_info ("  template vertices outside the control mesh: ");
  print_value ("%.1f %%\n", 100.0 * report.fraction_outside);
  print_info ("  time: control mesh ");
  print_value ("%.3f", timings.control_mesh);
  print_info (" s, TetGen ");
  print_value ("%.3f", timings.volume);
  print_info (" s, weights ");
  print_value ("%.3f", timings.weights);
  print_info (" s\n");
}

/** The control mesh, the tets and the bundle: all three, or none. */
void
writeOutputs (const Arguments& a, const autopose::TriangleMesh& mesh, const autopose::TemplateBundle& bundle)
{
  autopose::writeFilesAtomically (
      {{a.outputs[0], [&] (const std::string& temp) { autopose::saveMeshPLY (temp, bundle.control_mesh); return true; }},
       {a.outputs[1], [&] (const std::string& temp) { writeTets (temp, bundle.volume); return true; }},
       {a.outputs[2], [&] (const std::string& temp) {
          autopose::saveTemplateBundle (temp, bundle, autopose::templateBundleKey (mesh, a.options));
          return true;
        }}});
}

/** The tool once its arguments are checked: load, check, build, report, write, show. */
int
buildControlMesh (const Arguments& a)
{
  TicToc tt;
  tt.tic ();
  const autopose::TriangleMesh mesh = loadTemplate (a.input);
  const double height = autopose::boundingBoxExtent (mesh.vertices).maxCoeff ();
  const autopose::LengthUnit unit =
      a.unit_name.empty () ? autopose::guessLengthUnit (height) : autopose::parseLengthUnit (a.unit_name, "-unit");
  if (!checkLooksHuman (a, mesh))
    return 1;
  print_highlight ("Building the control mesh (%d triangles), TetGen volume and weights ...\n", a.options.control_faces);
  autopose::TemplateBundleTimings timings;
  autopose::Progress progress ("bundle build");
  const autopose::ScopedTemplateBundleObserver observe (
      [&progress] (const std::string& step, int i, int n) { progress.stage (step, i, n); });
  const autopose::TemplateBundle bundle = autopose::buildTemplateBundle (mesh, a.options, &timings);
  progress.finish ("bundle built");
  printBundleReport (mesh, bundle, timings, unit);
  writeOutputs (a, mesh, bundle);
  print_highlight ("Wrote ");
  print_value ("%s_control.ply %s_tets.vtk %s_bundle.bin", a.prefix.c_str (), a.prefix.c_str (), a.prefix.c_str ());
  print_info (" in ");
  print_value ("%g", tt.toc () / 1000.0);
  print_info (" s\n");
  if (a.vis || !a.screenshot.empty ())
    autopose::tools::showBundle (mesh, bundle, a.screenshot, a.vis);
  return 0;
}

} // namespace

int
main (int argc, char** argv)
{
  // Every exception the tool lets out becomes a sentence, exit 1.
  return autopose::runToolMain (argc, argv, [] (int argc, char** argv) {
    return autopose::tools::parseThenRun<Arguments> (argc, argv, parseArguments, buildControlMesh);
  });
}

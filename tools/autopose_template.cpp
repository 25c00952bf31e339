// autopose_template: writes the default template (the MakeHuman base mesh of Debian's
// assimp-testmodels, welded and validated) as PLY, and prints its validation report.
// With -i, does the same for any mesh: loads, welds, validates it as a template (exit 1 with
// every failed check when it is not one), and runs the posing's extremity detection on it: a mesh
// without the five extremities of a person (a cube, a torus) is refused, and the up axis is
// detected (-up auto) or checked against the one given.

#include <autopose/common/tool_main.h>
#include <autopose/common/command_line.h>
#include <autopose/common/default_template.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/mesh_validation.h>
#include <autopose/common/units.h>
#include <autopose/registration/template_check.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>

#include "tool_run.h"

#include <string>
#include <vector>

using namespace pcl::console;
using autopose::tools::kGoOn;

namespace {

void
printHelp (const char* name)
{
  print_error ("Syntax is: %s output.ply <options>\n", name);
  print_info ("  Writes the default template (");
  print_value ("%s", autopose::defaultTemplatePath ().c_str ());
  print_info (", mesh ");
  print_value ("%s", autopose::defaultTemplateMeshName ());
  print_info (")\n  welded by position and validated, as a PLY file, and prints its validation report.\n");
  print_info ("  where options are:\n");
  print_info ("     -i in_mesh  = a template of your own instead (.ply .obj .off .stl .vtk .dae .zae .gltf .glb)\n");
  print_info ("     -mesh name  = with -i: load only the sub-mesh of this name (Collada, glTF)\n");
  print_info ("     -weld d     = with -i: weld vertices closer than d (input units; default: ");
  print_value ("0");
  print_info (", equal positions only)\n");
  print_info ("     -ascii 0/1 = write ASCII PLY instead of binary (default: ");
  print_value ("0");
  print_info (")\n");
  print_info ("     -unit m/cm/mm = length unit of the template for the report (default: guessed from its height, ");
  print_value ("m");
  print_info (")\n");
  print_info ("     -up a      = the template's up axis: x, y, z, or auto = from the extremities:\n"
              "                  the head minus the feet, snapped to the nearest axis (default: ");
  print_value ("auto");
  print_info (")\n");
  print_info ("     -h         = this help\n");
}

/** The command line once parsed. */
struct Arguments
{
  std::string output;                 ///< the PLY written
  int ascii = 0;                      ///< -ascii 1: ASCII PLY
  std::string unit_name;              ///< -unit, or empty: guessed from the height
  std::string input, up_name = "auto";  ///< -i (empty: the default template), -up
  autopose::MeshLoadOptions options;  ///< -mesh, -weld
};

/** Reads and checks the command line. \return kGoOn, or the exit code (help, or a message printed) */
int
parseArguments (int argc, char** argv, Arguments& a)
{
  if (argc < 2 || find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help")) {
    printHelp (argv[0]);
    return (argc < 2 ? 1 : 0);
  }
  static const autopose::CommandLineOptions command_line{{"-ascii", "-i", "-mesh", "-unit", "-up", "-weld"}, {}};
  if (const std::string bad = autopose::checkCommandLine (argc, argv, command_line); !bad.empty ()) {
    pcl::console::print_error ("%s\n", bad.c_str ());
    return 1;
  }
  std::vector<int> ply_files;
  for (int idx : parse_file_extension_argument (argc, argv, ".ply"))
    if (idx < 2 || std::string (argv[idx - 1]) != "-i")  // -i in.ply is the input, not the output
      ply_files.push_back (idx);
  if (ply_files.size () != 1) {
    print_error ("Need exactly one output file ending in .ply (got %zu).\n", ply_files.size ());
    printHelp (argv[0]);
    return 1;
  }
  a.output = argv[ply_files[0]];
  if (const std::string why = autopose::checkOutputPath (a.output); !why.empty ()) {
    print_error ("%s\n", why.c_str ());
    return 1;
  }
  autopose::parseOption (argc, argv, "-ascii", a.ascii, 0, 1);
  parse_argument (argc, argv, "-unit", a.unit_name);
  parse_argument (argc, argv, "-i", a.input);
  parse_argument (argc, argv, "-up", a.up_name);
  parse_argument (argc, argv, "-mesh", a.options.mesh_name);
  autopose::parseOption (argc, argv, "-weld", a.options.weld_tolerance, 0.0, 1000.0);
  if (a.options.weld_tolerance < 0.0) {
    print_error ("-weld must be >= 0 (got %g).\n", a.options.weld_tolerance);
    return 1;
  }
  return kGoOn;
}

/** The tool once its arguments are checked: load, validate, check the shape and the up axis,
  * write. */
int
writeTemplate (const Arguments& a)
{
  TicToc tt;
  tt.tic ();
  print_highlight ("Loading %s ", a.input.empty () ? "the default template" : "the template");
  print_value ("%s", a.input.empty () ? autopose::defaultTemplatePath ().c_str () : a.input.c_str ());
  print_info (" ...\n");
  autopose::TriangleMesh mesh;
  if (a.input.empty ())
    mesh = autopose::loadDefaultTemplate ();
  else {
    mesh = autopose::loadMesh (a.input, a.options);
    autopose::requireTemplateMesh (mesh, a.input);  // throws with every failed check
  }
  const autopose::MeshValidationReport report = autopose::validateMesh (mesh);
  const double height = autopose::boundingBoxExtent (mesh.vertices).maxCoeff ();
  const autopose::LengthUnit unit =
      a.unit_name.empty () ? autopose::guessLengthUnit (height) : autopose::parseLengthUnit (a.unit_name, "-unit");

  print_info ("  vertices:    ");
  print_value ("%ld\n", static_cast<long> (report.num_vertices));
  print_info ("  triangles:   ");
  print_value ("%ld\n", static_cast<long> (report.num_faces));
  print_info ("  components:  ");
  print_value ("%d\n", report.components);
  print_info ("  watertight:  ");
  print_value ("%s\n", report.boundary_edges == 0 ? "yes" : "no");
  print_info ("  genus:       ");
  print_value ("%d\n", report.genus);
  print_info ("  height:      ");
  print_value ("%s", autopose::formatLength (height, unit).c_str ());
  print_info (" (largest bounding-box extent; unit assumed: %s%s)\n", unit.name.c_str (),
              a.unit_name.empty () ? ", guessed from the height; -unit to say otherwise" : "");
  print_info ("  closed manifold: ");
  print_value ("%s\n", report.isValidTemplate () ? "yes" : "no");
  print_info ("  extremities: ");
  const autopose::registration::TemplateShapeCheck shape = autopose::registration::checkTemplateShape (mesh);
  print_value ("%d", shape.extremities);
  print_info (" (the posing's detection on 20000 samples; a person has 5)\n");
  if (!shape.looks_human) {
    print_error ("The template %s is refused: %s.\n", a.input.empty () ? "(default)" : a.input.c_str (), shape.message.c_str ());
    return 1;
  }
  const Eigen::Vector3d up = autopose::registration::resolveTemplateUp (a.up_name, shape);
  print_info ("  up axis:     ");
  print_value ("%s", autopose::registration::axisName (up).c_str ());
  print_info (" (%s; head-to-feet direction %s, cos %.2f to %s)\n", a.up_name == "auto" ? "detected, -up auto" : "given",
              autopose::registration::axisName (shape.up).c_str (), shape.up_alignment,
              autopose::registration::axisName (shape.up_sign * Eigen::Vector3d::Unit (shape.up_axis)).c_str ());
  if (a.up_name != "auto" && up.dot (shape.up) < 0.8)
    print_warn ("  -up %s disagrees with the detected head-to-feet direction %s: check the axis\n", a.up_name.c_str (),
                autopose::registration::axisName (shape.up).c_str ());
  print_info ("  valid:       ");
  print_value ("yes\n");

  autopose::saveMeshPLY (a.output, mesh, a.ascii == 0);
  print_highlight ("Wrote ");
  print_value ("%s", a.output.c_str ());
  print_info (" in ");
  print_value ("%g", tt.toc ());
  print_info (" ms\n");
  return 0;
}

} // namespace

int
main (int argc, char** argv)
{
  // Every exception the tool lets out becomes a sentence, exit 1.
  return autopose::runToolMain (argc, argv, [] (int argc, char** argv) {
    return autopose::tools::parseThenRun<Arguments> (argc, argv, parseArguments, writeTemplate);
  });
}

// autopose_template: writes the default template (the MakeHuman base mesh of Debian's
// assimp-testmodels, welded and validated) as PLY, and prints its validation report.
// With -i, does the same for any mesh: loads, welds, validates it as a template (exit 1 with
// every failed check when it is not one).

#include <autopose/common/tool_main.h>
#include <autopose/common/command_line.h>
#include <autopose/common/default_template.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/mesh_validation.h>
#include <autopose/common/units.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>

#include <string>
#include <vector>

using namespace pcl::console;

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
  print_info ("     -h         = this help\n");
}

} // namespace

/** The tool; main runs it through autopose::runToolMain (any exception: a sentence, exit 1). */
static int
runTool (int argc, char** argv)
{
  if (argc < 2 || find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help")) {
    printHelp (argv[0]);
    return (argc < 2 ? 1 : 0);
  }
  static const autopose::CommandLineOptions command_line{{"-ascii", "-i", "-mesh", "-unit", "-weld"}, {}};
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
  const std::string output = argv[ply_files[0]];
  if (const std::string why = autopose::checkOutputPath (output); !why.empty ()) {
    print_error ("%s\n", why.c_str ());
    return 1;
  }
  int ascii = 0;
  autopose::parseOption (argc, argv, "-ascii", ascii, 0, 1);
  std::string unit_name;
  parse_argument (argc, argv, "-unit", unit_name);
  std::string input;
  parse_argument (argc, argv, "-i", input);
  autopose::MeshLoadOptions options;
  parse_argument (argc, argv, "-mesh", options.mesh_name);
  autopose::parseOption (argc, argv, "-weld", options.weld_tolerance, 0.0, 1000.0);
  if (options.weld_tolerance < 0.0) {
    print_error ("-weld must be >= 0 (got %g).\n", options.weld_tolerance);
    return 1;
  }

  try {
    TicToc tt;
    tt.tic ();
    print_highlight ("Loading %s ", input.empty () ? "the default template" : "the template");
    print_value ("%s", input.empty () ? autopose::defaultTemplatePath ().c_str () : input.c_str ());
    print_info (" ...\n");
    autopose::TriangleMesh mesh;
    if (input.empty ())
      mesh = autopose::loadDefaultTemplate ();
    else {
      mesh = autopose::loadMesh (input, options);
      autopose::requireTemplateMesh (mesh, input);  // throws with every failed check
    }
    const autopose::MeshValidationReport report = autopose::validateMesh (mesh);
    const double height = autopose::boundingBoxExtent (mesh.vertices).maxCoeff ();
    const autopose::LengthUnit unit =
        unit_name.empty () ? autopose::guessLengthUnit (height) : autopose::parseLengthUnit (unit_name, "-unit");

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
                unit_name.empty () ? ", guessed from the height; -unit to say otherwise" : "");
    print_info ("  valid:       ");
    print_value ("%s\n", report.isValidTemplate () ? "yes" : "no");

    autopose::saveMeshPLY (output, mesh, ascii == 0);
    print_highlight ("Wrote ");
    print_value ("%s", output.c_str ());
    print_info (" in ");
    print_value ("%g", tt.toc ());
    print_info (" ms\n");
  }
  catch (const pcl::PCLException& e) {
    print_error ("%s\n", e.what ());
    return 1;
  }
  return 0;
}

int
main (int argc, char** argv)
{
  return autopose::runToolMain (argc, argv, runTool);
}

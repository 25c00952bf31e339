// autopose_template: writes the default template (the MakeHuman base mesh of Debian's
// assimp-testmodels, welded and validated) as PLY, and prints its validation report.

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
  print_info ("     -ascii 0/1 = write ASCII PLY instead of binary (default: ");
  print_value ("0");
  print_info (")\n");
  print_info ("     -unit m/cm/mm = length unit of the template for the report (default: guessed from its height, ");
  print_value ("m");
  print_info (")\n");
  print_info ("     -h         = this help\n");
}

} // namespace

int
main (int argc, char** argv)
{
  if (argc < 2 || find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help")) {
    printHelp (argv[0]);
    return (argc < 2 ? 1 : 0);
  }
  const std::vector<int> ply_files = parse_file_extension_argument (argc, argv, ".ply");
  if (ply_files.size () != 1) {
    print_error ("Need exactly one output file ending in .ply (got %zu).\n", ply_files.size ());
    printHelp (argv[0]);
    return 1;
  }
  const std::string output = argv[ply_files[0]];
  int ascii = 0;
  parse_argument (argc, argv, "-ascii", ascii);
  std::string unit_name;
  parse_argument (argc, argv, "-unit", unit_name);

  try {
    TicToc tt;
    tt.tic ();
    print_highlight ("Loading the default template ");
    print_value ("%s", autopose::defaultTemplatePath ().c_str ());
    print_info (" ...\n");
    const autopose::TriangleMesh mesh = autopose::loadDefaultTemplate ();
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

// autopose_control_mesh: builds the control mesh, its TetGen volume and the mean value
// coordinates of a template (paper §3.1) and writes them: <prefix>_control.ply,
// <prefix>_tets.vtk (VTK unstructured grid), <prefix>_bundle.bin (the cacheable bundle).
// -vis / -screenshot show the template, the control mesh as wire-frame and a cut-away of the tets.

#include <autopose/common/text_io.h>
#include <autopose/common/tool_main.h>
#include <autopose/common/command_line.h>
#include <autopose/common/default_template.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/mesh_validation.h>
#include <autopose/common/progress.h>
#include <autopose/common/units.h>
#include <autopose/surface/control_mesh.h>
#include <autopose/surface/template_bundle.h>
#include <autopose/surface/template_bundle_observer.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>
#include <pcl/visualization/pcl_visualizer.h>

#include "display_check.h"
#include "visualizer_teardown.h"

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

// Tets whose centroid lies behind the plane through the centre (normal +z, the viewing
// direction), each shrunk towards its centroid so that the cells show.
autopose::TriangleMesh
cutAway (const autopose::TetrahedralMesh& tets)
{
  const Eigen::RowVector3d centre = tets.vertices.colwise ().mean ();
  std::vector<Eigen::Index> kept;
  for (Eigen::Index t = 0; t < tets.numTetrahedra (); ++t) {
    Eigen::RowVector3d c = Eigen::RowVector3d::Zero ();
    for (int k = 0; k < 4; ++k)
      c += tets.vertices.row (tets.tetrahedra (t, k)) / 4.0;
    if (c.z () < centre.z ())
      kept.push_back (t);
  }
  autopose::TriangleMesh m;
  m.vertices.resize (4 * static_cast<Eigen::Index> (kept.size ()), 3);
  m.faces.resize (4 * static_cast<Eigen::Index> (kept.size ()), 3);
  for (std::size_t i = 0; i < kept.size (); ++i) {
    Eigen::RowVector3d c = Eigen::RowVector3d::Zero ();
    for (int k = 0; k < 4; ++k)
      c += tets.vertices.row (tets.tetrahedra (kept[i], k)) / 4.0;
    const Eigen::Index base = 4 * static_cast<Eigen::Index> (i);
    for (int k = 0; k < 4; ++k)
      m.vertices.row (base + k) = c + 0.8 * (tets.vertices.row (tets.tetrahedra (kept[i], k)) - c);
    m.faces.row (base + 0) << base + 1, base + 2, base + 3;
    m.faces.row (base + 1) << base + 0, base + 3, base + 2;
    m.faces.row (base + 2) << base + 0, base + 1, base + 3;
    m.faces.row (base + 3) << base + 0, base + 2, base + 1;
  }
  return m;
}

} // namespace

/** The tool; main runs it through autopose::runToolMain (any exception: a sentence, exit 1). */
static int
runTool (int argc, char** argv)
{
  if (argc < 3 || find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help")) {
    printHelp (argv[0]);
    return (argc < 3 && !(argc == 2 && (find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help"))))
               ? 1
               : 0;
  }
  static const autopose::CommandLineOptions command_line{{"-faces", "-radius_edge", "-screenshot", "-unit"}, {"-vis"}};
  if (const std::string bad = autopose::checkCommandLine (argc, argv, command_line); !bad.empty ()) {
    pcl::console::print_error ("%s\n", bad.c_str ());
    return 1;
  }
  const std::vector<std::string> files = autopose::positionalArguments (argc, argv, command_line);
  if (const std::string missing = autopose::missingArgumentsMessage (files, {"template", "prefix"}); !missing.empty ()) {
    print_error ("%s\n", missing.c_str ());
    return 1;
  }
  const std::string input = files[0];
  const std::string prefix = files[1];
  autopose::TemplateBundleOptions options;
  autopose::parseOption (argc, argv, "-faces", options.control_faces, 8, 50000);
  autopose::parseOption (argc, argv, "-radius_edge", options.volume.max_radius_edge_ratio, 1.1, 10.0);
  if (options.control_faces < 8) {
    print_error ("-faces must be at least 8 (got %d); the paper uses 1000.\n", options.control_faces);
    return 1;
  }
  std::string unit_name, screenshot;
  parse_argument (argc, argv, "-unit", unit_name);
  parse_argument (argc, argv, "-screenshot", screenshot);
  const bool vis = find_switch (argc, argv, "-vis");
  if (!autopose::tools::displayAvailable (vis || !screenshot.empty ()))
    return 1;
  // Every output before the build (its folder there, none an input), then written as a set.
  const std::vector<std::string> outputs = {prefix + "_control.ply", prefix + "_tets.vtk", prefix + "_bundle.bin"};
  if (input != "default")
    if (const std::string why = autopose::checkInputFile (input, "The template"); !why.empty ()) {
      print_error ("%s\n", why.c_str ());
      return 1;
    }
  if (const std::string why = autopose::checkOutputPaths ({outputs[0], outputs[1], outputs[2], screenshot}, {input}); !why.empty ()) {
    print_error ("%s\n", why.c_str ());
    return 1;
  }

  try {
    TicToc tt;
    tt.tic ();
    print_highlight ("Loading ");
    print_value ("%s\n", input == "default" ? autopose::defaultTemplatePath ().c_str () : input.c_str ());
    autopose::TriangleMesh mesh;
    if (input == "default")
      mesh = autopose::loadDefaultTemplate ();
    else {
      mesh = autopose::loadMesh (input);
      autopose::requireTemplateMesh (mesh, input);
    }
    const double height = autopose::boundingBoxExtent (mesh.vertices).maxCoeff ();
    const autopose::LengthUnit unit =
        unit_name.empty () ? autopose::guessLengthUnit (height) : autopose::parseLengthUnit (unit_name, "-unit");

    print_highlight ("Building the control mesh (%d triangles), TetGen volume and weights ...\n",
                     options.control_faces);
    autopose::TemplateBundleTimings timings;
    autopose::Progress progress ("bundle build");
    const autopose::ScopedTemplateBundleObserver observe (
        [&progress] (const std::string& step, int i, int n) { progress.stage (step, i, n); });
    const autopose::TemplateBundle bundle = autopose::buildTemplateBundle (mesh, options, &timings);
    progress.finish ("bundle built");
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

    autopose::writeFilesAtomically (  // all three, or none
        {{outputs[0], [&] (const std::string& temp) { autopose::saveMeshPLY (temp, bundle.control_mesh); return true; }},
         {outputs[1], [&] (const std::string& temp) { writeTets (temp, bundle.volume); return true; }},
         {outputs[2], [&] (const std::string& temp) {
            autopose::saveTemplateBundle (temp, bundle, autopose::templateBundleKey (mesh, options));
            return true;
          }}});
    print_highlight ("Wrote ");
    print_value ("%s_control.ply %s_tets.vtk %s_bundle.bin", prefix.c_str (), prefix.c_str (), prefix.c_str ());
    print_info (" in ");
    print_value ("%g", tt.toc () / 1000.0);
    print_info (" s\n");

    if (vis || !screenshot.empty ()) {
      autopose::tools::quietVtkWarnings ();
      pcl::visualization::PCLVisualizer viewer ("autopose_control_mesh");
      const autopose::tools::VisualizerTeardown teardown (viewer);
      viewer.setBackgroundColor (1.0, 1.0, 1.0);
      pcl::PolygonMesh templ, control, cut;
      autopose::toPolygonMesh (mesh, templ);
      autopose::toPolygonMesh (bundle.control_mesh, control);
      autopose::toPolygonMesh (cutAway (bundle.volume), cut);
      viewer.addPolygonMesh (templ, "template");
      viewer.setPointCloudRenderingProperties (pcl::visualization::PCL_VISUALIZER_COLOR, 0.8, 0.7, 0.6, "template");
      viewer.setPointCloudRenderingProperties (pcl::visualization::PCL_VISUALIZER_OPACITY, 0.35, "template");
      // Wire-frame as lines (the representation property does not reach PCL's mesh actors).
      viewer.addPolylineFromPolygonMesh (control, "control");
      viewer.setShapeRenderingProperties (pcl::visualization::PCL_VISUALIZER_COLOR, 0.1, 0.2, 0.8, "control");
      viewer.addPolygonMesh (cut, "tets");
      viewer.setPointCloudRenderingProperties (pcl::visualization::PCL_VISUALIZER_COLOR, 0.85, 0.2, 0.15, "tets");
      viewer.resetCamera ();
      if (!screenshot.empty ()) {
        viewer.setSize (800, 900);
        viewer.spinOnce (100);
        viewer.saveScreenshot (screenshot);
        print_highlight ("Wrote ");
        print_value ("%s\n", screenshot.c_str ());
      }
      if (vis)
        viewer.spin ();
    }
  }
  catch (const pcl::PCLException& e) {
    print_error ("%s\n", e.what ());
    return 1;
  }
  // Anything else (std::bad_alloc...): autopose::runToolMain says it in a sentence.
  return 0;
}

int
main (int argc, char** argv)
{
  return autopose::runToolMain (argc, argv, runTool);
}

#pragma once
// autopose_control_mesh's picture: the template, its control mesh as wire-frame and a cut-away of
// the tetrahedra. Tools only (pcl_visualization).

#include <autopose/common/mesh_io.h>
#include <autopose/common/triangle_mesh.h>
#include <autopose/surface/template_bundle.h>

#include <pcl/console/print.h>
#include <pcl/visualization/pcl_visualizer.h>

#include "visualizer_teardown.h"

#include <string>
#include <vector>

namespace autopose {
namespace tools {

// Tets whose centroid lies behind the plane through the centre (normal +z, the viewing
// direction), each shrunk towards its centroid so that the cells show.
inline TriangleMesh
cutAway (const TetrahedralMesh& tets)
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
  TriangleMesh m;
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

/** The template (translucent), the control mesh as blue lines and the cut-away tets in red;
  * saved to screenshot when given, turned by a person when vis. */
inline void
showBundle (const TriangleMesh& mesh, const TemplateBundle& bundle, const std::string& screenshot, bool vis)
{
  quietVtkWarnings ();
  pcl::visualization::PCLVisualizer viewer ("autopose_control_mesh");
  const VisualizerTeardown teardown (viewer);
  viewer.setBackgroundColor (1.0, 1.0, 1.0);
  pcl::PolygonMesh templ, control, cut;
  toPolygonMesh (mesh, templ);
  toPolygonMesh (bundle.control_mesh, control);
  toPolygonMesh (cutAway (bundle.volume), cut);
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
    pcl::console::print_highlight ("Wrote ");
    pcl::console::print_value ("%s\n", screenshot.c_str ());
  }
  if (vis)
    viewer.spin ();
}

} // namespace tools
} // namespace autopose

#pragma once
// autopose_simulate's pictures: the gallery of posed bodies side by side, and one scan with the
// mesh it was taken of and the cameras' frusta. Tools only (pcl_visualization).

#include <autopose/common/mesh_io.h>
#include <autopose/common/triangle_mesh.h>
#include <autopose/simulation/scan_simulation.h>

#include <pcl/console/print.h>
#include <pcl/visualization/pcl_visualizer.h>

#include "visualizer_teardown.h"

#include <string>
#include <vector>

namespace autopose {
namespace tools {

/** One camera frustum as 4 lines from the centre to the image corners at depth d, and the rim. */
inline void
addFrustum (pcl::visualization::PCLVisualizer& v, const DepthCamera& cam, const Eigen::Isometry3d& motion, double depth,
            const std::string& id)
{
  const double us[4] = {0, static_cast<double> (cam.width), static_cast<double> (cam.width), 0};
  const double vs[4] = {0, 0, static_cast<double> (cam.height), static_cast<double> (cam.height)};
  pcl::PointXYZ corner[4];
  const Eigen::Vector3d c = motion * cam.centre ();
  const pcl::PointXYZ apex (static_cast<float> (c.x ()), static_cast<float> (c.y ()), static_cast<float> (c.z ()));
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d pc ((us[k] - cam.cx) / cam.fx * depth, (vs[k] - cam.cy) / cam.fy * depth, depth);
    const Eigen::Vector3d p = motion * (cam.camera_to_world * pc);
    corner[k] = pcl::PointXYZ (static_cast<float> (p.x ()), static_cast<float> (p.y ()), static_cast<float> (p.z ()));
  }
  for (int k = 0; k < 4; ++k) {
    v.addLine (apex, corner[k], 0.1, 0.3, 0.9, id + "_ray" + std::to_string (k));
    v.addLine (corner[k], corner[(k + 1) % 4], 0.1, 0.3, 0.9, id + "_rim" + std::to_string (k));
  }
}

/** A mesh in skin colour with the given opacity. */
inline void
addSkinMesh (pcl::visualization::PCLVisualizer& v, const TriangleMesh& mesh, const std::string& id, double opacity)
{
  pcl::PolygonMesh pm;
  toPolygonMesh (mesh, pm);
  v.addPolygonMesh (pm, id);
  v.setPointCloudRenderingProperties (pcl::visualization::PCL_VISUALIZER_COLOR, 0.85, 0.75, 0.65, id);
  v.setPointCloudRenderingProperties (pcl::visualization::PCL_VISUALIZER_OPACITY, opacity, id);
}

/** Renders the view into screenshot (and says so) when one is asked for; otherwise lets a person
  * turn it until the window is closed. */
inline void
saveOrSpin (pcl::visualization::PCLVisualizer& viewer, const std::string& screenshot)
{
  if (!screenshot.empty ()) {
    viewer.spinOnce (100);
    viewer.saveScreenshot (screenshot);
    pcl::console::print_info ("Wrote ");
    pcl::console::print_value ("%s\n", screenshot.c_str ());
  }
  else
    viewer.spin ();
}

/** The posed bodies side by side, 1.3 m apart, each with its name below it. */
inline void
showGallery (const std::vector<TriangleMesh>& gallery, const std::vector<std::string>& names, const std::string& screenshot)
{
  quietVtkWarnings ();
  pcl::visualization::PCLVisualizer viewer ("autopose_simulate: pose presets");
  const VisualizerTeardown teardown (viewer);
  viewer.setBackgroundColor (1, 1, 1);
  for (std::size_t k = 0; k < gallery.size (); ++k) {
    TriangleMesh m = gallery[k];
    // Each body's box centred on its slot (a clip's frames wander about).
    const Eigen::RowVector3d centre = 0.5 * (m.vertices.colwise ().minCoeff () + m.vertices.colwise ().maxCoeff ());
    m.vertices.col (0).array () += 1.3 * static_cast<double> (k) - centre.x ();
    m.vertices.col (2).array () -= centre.z ();
    addSkinMesh (viewer, m, "pose_" + names[k], 1.0);
    viewer.addText3D (names[k], pcl::PointXYZ (static_cast<float> (1.3 * k - 0.35), -0.15f, 0.0f), 0.08, 0.1, 0.1, 0.1,
                      "label_" + names[k]);
  }
  const double cx = 1.3 * (static_cast<double> (gallery.size ()) - 1) / 2.0;
  viewer.setSize (1800, 560);
  viewer.setCameraPosition (cx, 0.9, 7.2, cx, 0.9, 0.0, 0.0, 1.0, 0.0);
  saveOrSpin (viewer, screenshot);
}

/** The scan (red points) over the mesh it was taken of, moved like the scan, and every camera's
  * frustum. \param[in] mm one millimetre in mesh units */
inline void
showScan (const TriangleMesh& mesh, const SimulatedScan& scan, const std::vector<DepthCamera>& cameras, double mm,
          const std::string& screenshot)
{
  quietVtkWarnings ();
  pcl::visualization::PCLVisualizer viewer ("autopose_simulate");
  const VisualizerTeardown teardown (viewer);
  viewer.setBackgroundColor (1, 1, 1);
  TriangleMesh moved = mesh;
  for (Eigen::Index i = 0; i < moved.numVertices (); ++i)
    moved.vertices.row (i) = (scan.motion * mesh.vertices.row (i).transpose ()).transpose ();
  addSkinMesh (viewer, moved, "mesh", 0.35);
  const auto cloud = scanToCloud (scan);
  viewer.addPointCloud<pcl::PointXYZ> (cloud, pcl::visualization::PointCloudColorHandlerCustom<pcl::PointXYZ> (cloud, 220, 30, 30), "scan");
  viewer.setPointCloudRenderingProperties (pcl::visualization::PCL_VISUALIZER_POINT_SIZE, 2, "scan");
  for (std::size_t c = 0; c < cameras.size (); ++c)
    addFrustum (viewer, cameras[c], scan.motion, 0.6 * 1000.0 * mm, "camera" + std::to_string (c));
  // From the front and above, far enough to see the cameras; one camera: from the side, so that
  // the unseen back shows as bare mesh.
  const Eigen::Vector3d centre = scan.motion * (0.5 * (mesh.vertices.colwise ().minCoeff () + mesh.vertices.colwise ().maxCoeff ()).transpose ());
  const Eigen::Vector3d front = scan.motion.linear () * (cameras.size () == 1 ? Eigen::Vector3d (1.0, 0.0, 0.6)
                                                                             : Eigen::Vector3d (0.35, 0.0, 1.0)).normalized ();
  const double back = cameras.size () > 1 ? 7.0 : 5.0;
  const Eigen::Vector3d eye = centre + back * 1000.0 * mm * front + scan.motion.linear () * Eigen::Vector3d (0, 2.5 * 1000.0 * mm, 0);
  const Eigen::Vector3d up = scan.motion.linear () * Eigen::Vector3d::UnitY ();
  viewer.setSize (1280, 960);
  viewer.setCameraPosition (eye.x (), eye.y (), eye.z (), centre.x (), centre.y (), centre.z (), up.x (), up.y (), up.z ());
  saveOrSpin (viewer, screenshot);
}

} // namespace tools
} // namespace autopose

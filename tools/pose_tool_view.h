#pragma once
// autopose_pose's windows (tools only): the control mesh evolving over the scan during the flow,
// and the posing result (pose_result_view.h) shown and/or saved as a screenshot.

#include <autopose/registration/posing_pipeline.h>
#include <autopose/surface/template_bundle.h>

#include <pcl/console/print.h>
#include <pcl/visualization/pcl_visualizer.h>

#include "pose_result_view.h"
#include "visualizer_teardown.h"

#include <cstdio>
#include <memory>
#include <string>

namespace autopose {
namespace tools {

/** The result view: coloured by distance to the scan, with the labelled extremities (in the kept
  * left/right variant) and the vertex error beside it when known; saved to screenshot when not
  * empty, shown until closed when spin. mm: millimetres per scan unit. */
inline void
showPosingResult (const registration::PoseResult& r, double mm, const Eigen::VectorXd& truth_error, const std::string& truth_text,
                  const std::string& fit_text, const std::string& screenshot, bool spin,
                  pcl::visualization::PCLVisualizer::Ptr& viewer)
{
  PoseResultView view;
  view.posed = &r.posed;
  view.to_scan = vertexToScanDistance (r.posed.vertices, r.scan);
  view.truth_error = truth_error;
  view.truth_text = truth_text;
  view.mm = mm;
  view.fit_text = fit_text;
  // What the scan supports (doc/verification.md): unsupported vertices drawn grey.
  view.supported = r.vertex_supported;
  char support_text[96];
  std::snprintf (support_text, sizeof (support_text), "supported: %.0f %% of the surface, pose confidence %.2f",
                 100.0 * r.supported_fraction, r.pose_confidence);
  view.support_text = support_text;
  setLabelledExtremities (view, r.scan_extremities, r.chosenSwapMask ());
  // Seen from the posed body's front: the template's up (Y) and front (Z) turned by the pre-alignment.
  const Eigen::Matrix3d turn = r.flow.pre_alignment.topLeftCorner<3, 3> ();
  if (turn.allFinite () && turn.col (1).norm () > 0.0 && turn.col (2).norm () > 0.0)
  {
    view.up = turn.col (1).normalized ();
    view.front = turn.col (2).normalized ();
  }
  if (!viewer)
  {
    quietVtkWarnings ();
    viewer.reset (new pcl::visualization::PCLVisualizer ("autopose_pose"));
  }
  viewer->removeAllPointClouds ();
  viewer->removeAllShapes ();
  viewer->removePolygonMesh ("control");
  showPoseResult (*viewer, view);
  if (!screenshot.empty ())
  {
    viewer->spinOnce (1);
    viewer->saveScreenshot (screenshot);
    pcl::console::print_highlight ("Wrote ");
    pcl::console::print_value ("%s\n", screenshot.c_str ());
  }
  if (spin)
    viewer->spin ();
  releaseVisualizer (*viewer);
}

/** Progress of the flow on the terminal (every 100 iterations) and, with a viewer, the control
  * mesh over the scan (every 10). The viewer and bundle must outlive the posing. */
inline registration::PoseIterationObserver
flowProgress (pcl::visualization::PCLVisualizer::Ptr& viewer, const pcl::PointCloud<pcl::PointXYZ>::Ptr& scan,
              const TemplateBundle& bundle)
{
  if (viewer)
  {
    viewer->setBackgroundColor (1, 1, 1);
    pcl::visualization::PointCloudColorHandlerCustom<pcl::PointXYZ> grey (scan, 90, 90, 90);
    viewer->addPointCloud<pcl::PointXYZ> (scan, grey, "scan");
    viewer->resetCamera ();
  }
  auto calls = std::make_shared<int> (0);
  return [&viewer, &bundle, calls] (const registration::GradientFlowIterationInfo&, const Eigen::MatrixX3d& x) {
    if (++*calls % 100 == 0)
    {
      pcl::console::print_info ("  iteration %d\r", *calls);
      std::fflush (stdout);
    }
    if (!viewer || *calls % 10 != 0)
      return;
    TriangleMesh c;
    c.vertices = x.topRows (bundle.volume.num_surface_vertices);
    c.faces = bundle.control_mesh.faces;
    pcl::PolygonMesh pm;
    toPolygonMesh (c, pm);
    if (!viewer->updatePolygonMesh (pm, "control"))
      viewer->addPolygonMesh (pm, "control");
    viewer->spinOnce (1);
  };
}

} // namespace tools
} // namespace autopose

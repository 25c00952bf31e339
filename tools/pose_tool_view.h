#pragma once
// autopose_pose's report helpers and windows (tools only): lengths for people, the vertex error
// against a truth, the control mesh evolving over the scan, and the posing result (pose_result_view.h).

#include <autopose/common/mesh_io.h>
#include <autopose/common/progress.h>
#include <autopose/common/units.h>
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

/** Lengths for people: millimetres, or the scan's own units when they are unknown. */
struct ReportLengths
{
  LengthUnit unit;
  bool known = false;
  double within = 0.0;       ///< the "within 10 mm" threshold in scan units
  std::string within_label;

  ReportLengths (const std::string& unit_name, double posed_height)
  {
    // The figures are distances in the scan's frame: -unit, or guessed from the posed template's
    // height in that frame (a template in metres posed to a scan in millimetres reports millimetres).
    unit = unit_name.empty () ? guessLengthUnit (posed_height) : parseLengthUnit (unit_name);
    known = unit.name != "units";
    // In unknown units 10 mm of a 1.7 m body: 0.6 % of the height.
    within = known ? 10.0 / unit.to_millimetres : 0.0059 * posed_height;
    within_label = known ? "within 10 mm" : "within 0.6 % of the height";
  }
  std::string
  operator() (double x) const { return formatLength (x, unit); }
};

/** -unit names a unit (m, cm, mm); false (message printed) when it does not. Empty: guessed later. */
inline bool
knownUnitName (const std::string& unit_name)
{
  try
  {
    if (!unit_name.empty ())
      parseLengthUnit (unit_name);
    return true;
  }
  catch (const std::exception& e)
  {
    pcl::console::print_error ("-unit: %s\n", e.what ());
    return false;
  }
}

/** The vertex error against -truth (empty when not given or of another vertex count). */
inline Eigen::VectorXd
vertexError (const std::string& truth_path, const TriangleMesh& posed)
{
  if (truth_path.empty ())
    return Eigen::VectorXd ();
  const TriangleMesh truth = loadMesh (truth_path);
  if (truth.numVertices () == posed.numVertices ())
    return (posed.vertices - truth.vertices).rowwise ().norm ();
  pcl::console::print_warn ("  -truth %s has %ld vertices, the template %ld: no vertex error\n", truth_path.c_str (),
              static_cast<long> (truth.numVertices ()), static_cast<long> (posed.numVertices ()));
  return Eigen::VectorXd ();
}

/** A fresh visualizer with VTK's deprecation warnings kept off the terminal. */
inline pcl::visualization::PCLVisualizer::Ptr
newViewer ()
{
  quietVtkWarnings ();
  return pcl::visualization::PCLVisualizer::Ptr (new pcl::visualization::PCLVisualizer ("autopose_pose"));
}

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

/** Progress of the flow (one updating line on a terminal, plain lines in a log: stage, iteration,
  * convergence measure) and, with a viewer, the control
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
  auto progress = std::make_shared<Progress> ("flow");
  auto stage = std::make_shared<int> (0);
  return [&viewer, &bundle, calls, progress, stage] (const registration::GradientFlowIterationInfo& info,
                                                     const Eigen::MatrixX3d& x) {
    ++*calls;
    if (info.stage != *stage)
    {
      *stage = info.stage;
      progress->stage (info.stage == 1 ? "correspondence stage"
                                       : info.stage == 2 ? "cloud stage" : "plastic round " + std::to_string (info.stage - 2));
    }
    progress->iteration (info.iteration, 0, "rms speed", info.rms_speed);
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

#pragma once
// Tools only (pcl_visualization is never linked into a library).

#include <pcl/visualization/pcl_visualizer.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace autopose {
namespace tools {

/** \brief Gives a viewport its own camera. PCLVisualizer's viewports share one, so resetCamera
  * fits every viewport to whichever was reset last (bodies beside an embedding of another size
  * came out a quarter of the window high). Call it right after createViewPort: text added with
  * addText3D follows the camera the viewport had when it was added. */
inline void
ownCamera (pcl::visualization::PCLVisualizer& v, int viewport)
{
  if (viewport > 0)
    v.createViewPortCamera (viewport);
}

/** \brief Frames the points of a viewport (see ownCamera): looks at the box
  * of the points along -toward_viewer with up as the screen's up, and sets the distance so the box
  * fills the viewport with the given margin (vtkRenderer::ResetCamera fits the bounding sphere,
  * which leaves a tall body small).
  * \param[in] points rows x y z of everything to be seen
  * \param[in] aspect the viewport's width / height in pixels
  * \param[in] margin the box's share of the viewport is 1 / margin (labels beside points need room) */
inline void
frameViewport (pcl::visualization::PCLVisualizer& v, int viewport, const Eigen::MatrixX3d& points,
               const Eigen::Vector3d& up_axis, const Eigen::Vector3d& toward_viewer, double aspect,
               double margin = 1.1)
{
  if (points.rows () == 0 || !points.allFinite ())
  {
    v.resetCamera ();
    return;
  }
  const Eigen::Vector3d up = up_axis.normalized ();
  // The viewing direction made perpendicular to up (any direction when they are parallel).
  Eigen::Vector3d toward = toward_viewer - toward_viewer.dot (up) * up;
  if (toward.norm () < 1e-9)
    toward = up.unitOrthogonal ();
  toward.normalize ();
  const Eigen::Vector3d right = up.cross (toward);
  const Eigen::Vector3d lo = points.colwise ().minCoeff ().transpose ();
  const Eigen::Vector3d hi = points.colwise ().maxCoeff ().transpose ();
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  double half_w = 0.0, half_h = 0.0, half_d = 0.0;
  for (Eigen::Index i = 0; i < points.rows (); ++i)
  {
    const Eigen::Vector3d d = points.row (i).transpose () - centre;
    half_w = std::max (half_w, std::abs (d.dot (right)));
    half_h = std::max (half_h, std::abs (d.dot (up)));
    half_d = std::max (half_d, std::abs (d.dot (toward)));
  }
  const double view_angle = 30.0 * M_PI / 180.0;  // vtkCamera's default vertical view angle
  const double half_extent = margin * std::max ({half_h, half_w / std::max (1e-3, aspect), 1e-6});
  const double distance = half_d + half_extent / std::tan (0.5 * view_angle);
  const Eigen::Vector3d eye = centre + distance * toward;
  v.setCameraPosition (eye.x (), eye.y (), eye.z (), centre.x (), centre.y (), centre.z (), up.x (), up.y (), up.z (),
                       viewport);
}

} // namespace tools
} // namespace autopose

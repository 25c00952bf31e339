#pragma once
// autopose_pose's result view (tools only: pcl_visualization is never linked into a library): the
// posed template coloured by its distance to the scan, the scan's labelled extremities and, when
// the truth is known, the same mesh coloured by its vertex error, side by side, with colour scales.

#include <autopose/common/triangle_mesh.h>
#include <autopose/registration/extrema_types.h>

#include <pcl/PolygonMesh.h>
#include <pcl/conversions.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <pcl/visualization/pcl_visualizer.h>

#include "view_camera.h"

#include <vtkRenderWindow.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <vector>
#include <string>

namespace autopose {
namespace tools {

/** Blue (0) -> green -> red (>= 1) for t in [0, 1]. */
inline Eigen::Vector3d
heatColour (double t)
{
  t = std::min (1.0, std::max (0.0, t));
  return {t, 1.0 - std::abs (2.0 * t - 1.0), 1.0 - t};
}

/** Per vertex: its distance to the scan's surface, read off the scan as a cloud: to the plane of
  * its k nearest scan points when it lies over them, else to the nearest point. The plain distance
  * to the nearest point would colour a perfect fit by the scan's point spacing (about 10 mm on a
  * 10,000-point body). */
inline Eigen::VectorXd
vertexToScanDistance (const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3d& scan, int k = 8)
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud (new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize (static_cast<std::size_t> (scan.rows ()));
  for (Eigen::Index i = 0; i < scan.rows (); ++i)
    (*cloud)[static_cast<std::size_t> (i)].getVector3fMap () = scan.row (i).transpose ().cast<float> ();
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (cloud);
  k = static_cast<int> (std::min<Eigen::Index> (k, scan.rows ()));
  Eigen::VectorXd out (vertices.rows ());
  pcl::Indices nn;
  std::vector<float> d2;
  for (Eigen::Index v = 0; v < vertices.rows (); ++v)
  {
    const Eigen::Vector3d x = vertices.row (v).transpose ();
    pcl::PointXYZ q (static_cast<float> (x[0]), static_cast<float> (x[1]), static_cast<float> (x[2]));
    if (k <= 0 || tree.nearestKSearch (q, k, nn, d2) <= 0)
    {
      out[v] = std::numeric_limits<double>::infinity ();
      continue;
    }
    Eigen::Vector3d c = Eigen::Vector3d::Zero ();
    for (const auto i : nn)
      c += scan.row (i).transpose ();
    c /= static_cast<double> (nn.size ());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero ();
    double spread = 0.0;
    for (const auto i : nn)
    {
      const Eigen::Vector3d d = scan.row (i).transpose () - c;
      cov += d * d.transpose ();
      spread = std::max (spread, d.norm ());
    }
    const double nearest = std::sqrt (static_cast<double> (d2[0]));
    if (nn.size () < 3 || nearest > 2.0 * spread)
    {
      out[v] = nearest;  // off the patch: the point distance is the honest one
      continue;
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca (cov);
    out[v] = std::abs (pca.eigenvectors ().col (0).dot (x - c));
  }
  return out;
}

/** The mesh with its vertices coloured by value (0 blue -> max_value red); where grey is given
  * and 0 (a vertex no scan point supports: the template's guess), light grey instead. */
inline pcl::PolygonMesh
heatMesh (const TriangleMesh& mesh, const Eigen::VectorXd& value, double max_value,
          const std::vector<std::uint8_t>* grey = nullptr)
{
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  cloud.reserve (static_cast<std::size_t> (mesh.numVertices ()));
  for (Eigen::Index i = 0; i < mesh.numVertices (); ++i)
  {
    pcl::PointXYZRGB p;
    p.getVector3fMap () = mesh.vertices.row (i).transpose ().cast<float> ();
    const bool guessed = grey && grey->size () == static_cast<std::size_t> (mesh.numVertices ()) &&
                         !(*grey)[static_cast<std::size_t> (i)];
    const Eigen::Vector3d c = guessed ? Eigen::Vector3d (190.0, 190.0, 190.0) : Eigen::Vector3d (255.0 * heatColour (value[i] / max_value));
    p.r = static_cast<std::uint8_t> (c[0]);
    p.g = static_cast<std::uint8_t> (c[1]);
    p.b = static_cast<std::uint8_t> (c[2]);
    cloud.push_back (p);
  }
  pcl::PolygonMesh out;
  pcl::toPCLPointCloud2 (cloud, out.cloud);
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f)
  {
    pcl::Vertices v;
    v.vertices = {static_cast<pcl::index_t> (mesh.faces (f, 0)), static_cast<pcl::index_t> (mesh.faces (f, 1)),
                  static_cast<pcl::index_t> (mesh.faces (f, 2))};
    out.polygons.push_back (v);
  }
  return out;
}

/** A colour scale as coloured text: "<title>  0  5  10 ... max mm" at (x, y) of the viewport. */
inline void
addColourScale (pcl::visualization::PCLVisualizer& v, const std::string& title, double max_mm, int x, int y,
                const std::string& id, int viewport)
{
  v.addText (title, x, y, 14, 0, 0, 0, id + "_title", viewport);
  const int steps = 4;
  for (int s = 0; s <= steps; ++s)
  {
    const double t = static_cast<double> (s) / steps;
    const Eigen::Vector3d c = heatColour (t);
    char label[32];
    std::snprintf (label, sizeof (label), s == steps ? ">= %.0f mm" : "%.0f", t * max_mm);
    v.addText (label, x + 14 * static_cast<int> (title.size ()) / 2 + 12 + 48 * s, y, 14, c[0] * 0.85, c[1] * 0.85,
               c[2] * 0.85, id + "_" + std::to_string (s), viewport);
  }
}

/** What the result view shows. Distances in the mesh's unit; mm = that unit in millimetres. */
struct PoseResultView
{
  const TriangleMesh* posed = nullptr;
  Eigen::VectorXd to_scan;             ///< per posed vertex: distance to the nearest scan point
  Eigen::VectorXd truth_error;         ///< per posed vertex: distance to its truth (empty = no truth)
  std::array<Eigen::Vector3d, 5> extremity{};  ///< the scan's labelled extremities
  std::array<bool, 5> labelled{{false, false, false, false, false}};
  std::string fit_text;                ///< e.g. "scan -> mesh mean 4.1 mm, ..."
  std::string truth_text;              ///< e.g. "vertex error mean 15.2 mm, ..."
  double mm = 1000.0;
  Eigen::Vector3d up = Eigen::Vector3d::UnitY ();     ///< the posed body's up (screen up)
  Eigen::Vector3d front = Eigen::Vector3d::UnitZ ();  ///< the side of the body the camera looks at
  /** Per posed vertex: 1 when a scan point supports it (registration::vertexSupport); empty = not
    * shown. Unsupported vertices are drawn grey in the fit view: the template's guess, not measured. */
  std::vector<std::uint8_t> supported;
  std::string support_text;            ///< e.g. "supported by the scan: 62 % of the surface"
};

/** The scan's labelled extremities as the view shows them, in the left/right variant the
  * registration kept (swap_mask: bit 0 hands swapped, bit 1 feet swapped). */
inline void
setLabelledExtremities (PoseResultView& view, const registration::LabelledExtremities& tips, int swap_mask)
{
  for (int e = 0; e < 5; ++e)
  {
    int from = e;
    if ((swap_mask & 1) && (e == 1 || e == 2))
      from = 3 - e;  // hands swapped
    if ((swap_mask & 2) && (e == 3 || e == 4))
      from = 7 - e;  // feet swapped
    view.labelled[static_cast<std::size_t> (e)] = tips.index[static_cast<std::size_t> (from)] >= 0;
    view.extremity[static_cast<std::size_t> (e)] = tips.position[static_cast<std::size_t> (from)];
  }
}

/** Renders the visualizer and writes its screenshot to path whole or not at all (a temporary file,
  * then renamed). No spinOnce: a second visualizer's interactor crashed in ProcessEvents. */
inline bool
saveScreenshotWhole (pcl::visualization::PCLVisualizer& viewer, const std::string& path)
{
  viewer.getRenderWindow ()->Render ();
  const std::string temp = path + ".tmp.png";
  viewer.saveScreenshot (temp);
  return std::rename (temp.c_str (), path.c_str ()) == 0;
}

/** Where a label of `characters` letters starts (its baseline's left end) so that it stands beside
  * its sphere (centre x, radius), on the side away from the body's middle as the camera sees it:
  * right of a sphere right of the middle, left of one left of it (vtkVectorText letters are about
  * 0.8 x their height wide), vertically centred on the sphere. far_end: the other end of the text. */
inline Eigen::Vector3d
labelOrigin (const PoseResultView& r, const Eigen::Vector3d& x, double radius, double text_height,
             std::size_t characters, Eigen::Vector3d& far_end)
{
  const Eigen::Vector3d up = r.up.normalized ();
  Eigen::Vector3d toward = r.front - r.front.dot (up) * up;  // as frameViewport: screen right = up x toward
  if (toward.norm () < 1e-9)
    toward = up.unitOrthogonal ();
  const Eigen::Vector3d right = up.cross (toward.normalized ());
  const Eigen::Vector3d middle = r.posed->vertices.colwise ().mean ().transpose ();
  const double width = 0.8 * text_height * static_cast<double> (characters);
  const double gap = 1.4 * radius;
  const Eigen::Vector3d centre_line = x - 0.5 * text_height * up;
  const bool right_side = (x - middle).dot (right) >= 0.0;
  if (right_side)
  {
    const Eigen::Vector3d origin = centre_line + gap * right;
    far_end = origin + width * right;
    return origin;
  }
  far_end = centre_line - (gap + width) * right;  // the left end is the far one
  return far_end;
}

/** Fills the (fresh) visualizer with the result: one viewport, or two when the truth is known. */
inline void
showPoseResult (pcl::visualization::PCLVisualizer& v, const PoseResultView& r)
{
  const bool truth = r.truth_error.size () == r.posed->numVertices () && r.truth_error.size () > 0;
  int fit_port = 0, truth_port = 0;
  if (truth)
  {
    v.createViewPort (0.0, 0.0, 0.5, 1.0, fit_port);
    v.createViewPort (0.5, 0.0, 1.0, 1.0, truth_port);
    v.setBackgroundColor (1, 1, 1, truth_port);
  }
  v.setBackgroundColor (1, 1, 1, fit_port);
  const double fit_max = 20.0 / r.mm;   // 20 mm: twice the 10 mm "within" figure
  const double truth_max = 30.0 / r.mm; // 30 mm: the failure limit for the vertex error
  v.addPolygonMesh (heatMesh (*r.posed, r.to_scan, fit_max, r.supported.empty () ? nullptr : &r.supported), "posed",
                    fit_port);
  if (!r.supported.empty ())
    v.addText ("grey: no scan point near (the template's guess)" + (r.support_text.empty () ? "" : "; " + r.support_text),
               10, 70, 14, 0, 0, 0, "support_legend", fit_port);
  const Eigen::Vector3d lo = r.posed->vertices.colwise ().minCoeff ().transpose ();
  const Eigen::Vector3d hi = r.posed->vertices.colwise ().maxCoeff ().transpose ();
  const double radius = 0.015 * (hi - lo).norm ();
  static const double colour[5][3] = {{0.1, 0.1, 0.1}, {0.9, 0.1, 0.1}, {0.1, 0.6, 0.1}, {0.8, 0.2, 0.8}, {0.1, 0.5, 0.9}};
  const double text_height = radius * 1.6;
  std::array<Eigen::Vector3d, 5> label_end{};  // the far end of each label, to keep it in the frame
  for (int e = 0; e < 5; ++e)
  {
    if (!r.labelled[static_cast<std::size_t> (e)])
      continue;
    const Eigen::Vector3d& x = r.extremity[static_cast<std::size_t> (e)];
    const pcl::PointXYZ p (static_cast<float> (x[0]), static_cast<float> (x[1]), static_cast<float> (x[2]));
    const std::string name = registration::extremityName (e);
    v.addSphere (p, radius, colour[e][0], colour[e][1], colour[e][2], "x_" + name, fit_port);
    const Eigen::Vector3d origin = labelOrigin (r, x, radius, text_height, name.size (), label_end[static_cast<std::size_t> (e)]);
    const pcl::PointXYZ o (static_cast<float> (origin[0]), static_cast<float> (origin[1]), static_cast<float> (origin[2]));
    v.addText3D (name, o, text_height, colour[e][0], colour[e][1], colour[e][2], "xt_" + name, fit_port);
  }
  v.addText ("fit: distance to the scan; spheres = the scan's labelled extremities", 10, 50, 14, 0, 0, 0, "fit_legend",
             fit_port);
  v.addText (r.fit_text, 10, 30, 14, 0, 0, 0, "fit_figures", fit_port);
  addColourScale (v, "distance to the scan:", fit_max * r.mm, 10, 10, "fit_scale", fit_port);
  if (truth)
  {
    v.addPolygonMesh (heatMesh (*r.posed, r.truth_error, truth_max), "truth_error", truth_port);
    v.addText ("vertex error against the truth (-truth)", 10, 50, 14, 0, 0, 0, "truth_legend", truth_port);
    v.addText (r.truth_text, 10, 30, 14, 0, 0, 0, "truth_figures", truth_port);
    addColourScale (v, "vertex error:", truth_max * r.mm, 10, 10, "truth_scale", truth_port);
  }
  // Framed on the body, seen from its front (VTK's reset fits a bounding sphere: a small body).
  // Both halves share one camera, so they turn together.
  // One more point below the feet keeps the body clear of the legend at the bottom.
  Eigen::MatrixX3d framed (r.posed->vertices.rows () + 11, 3);
  framed.topRows (r.posed->vertices.rows ()) = r.posed->vertices;
  const Eigen::VectorXd height_along_up = r.posed->vertices * r.up;
  Eigen::Index lowest = 0;
  height_along_up.minCoeff (&lowest);
  framed.row (framed.rows () - 1) = r.posed->vertices.row (lowest) -
                                    0.12 * (height_along_up.maxCoeff () - height_along_up.minCoeff ()) * r.up.transpose ();
  for (int e = 0; e < 5; ++e)
  {
    const bool shown = r.labelled[static_cast<std::size_t> (e)];
    framed.row (r.posed->vertices.rows () + e) =
        shown ? Eigen::RowVector3d (r.extremity[static_cast<std::size_t> (e)].transpose ()) : r.posed->vertices.row (0);
    framed.row (r.posed->vertices.rows () + 5 + e) =
        shown ? Eigen::RowVector3d (label_end[static_cast<std::size_t> (e)].transpose ()) : r.posed->vertices.row (0);
  }
  frameViewport (v, 0, framed, r.up, r.front, truth ? 700.0 / 800.0 : 1.0, 1.25);
  v.setSize (truth ? 1400 : 800, 800);
}

} // namespace tools
} // namespace autopose

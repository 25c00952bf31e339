#pragma once
// autopose_correspond's picture: the template and the scan with their labelled extremities and
// correspondences (model space, left) beside the two GPS embeddings aligned on the extremities
// (embedding space, paper Figure 4, right). Tools only (pcl_visualization).

#include <autopose/common/cloud_io.h>
#include <autopose/registration/extrema_correspondence_estimation.h>
#include <autopose/surface/mesh_sampling.h>

#include <pcl/console/print.h>
#include <pcl/visualization/pcl_visualizer.h>

#include "view_camera.h"
#include "visualizer_teardown.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <array>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

namespace autopose {
namespace tools {

using CorrespondCloud = pcl::PointCloud<pcl::PointXYZ>;
using CorrespondEstimation = registration::ExtremaCorrespondenceEstimation<pcl::PointXYZ, pcl::PointXYZ>;

// Scan embedding rows mapped onto the template's by the best similarity with reflection
// (embedding eigenvectors have arbitrary signs) fitted on the five extremity pairs.
inline Eigen::MatrixX3d
alignEmbedding (const Eigen::MatrixXd& scan, const Eigen::Matrix<double, 5, 3>& from, const Eigen::Matrix<double, 5, 3>& to)
{
  const Eigen::RowVector3d mf = from.colwise ().mean (), mt = to.colwise ().mean ();
  const Eigen::Matrix<double, 5, 3> a = from.rowwise () - mf, b = to.rowwise () - mt;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd (a.transpose () * b, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d r = svd.matrixU () * svd.matrixV ().transpose ();  // reflections allowed
  const double s = svd.singularValues ().sum () / std::max (1e-300, a.squaredNorm ());
  Eigen::MatrixX3d out = ((scan.leftCols (3).rowwise () - mf) * r * s).rowwise () + mt;
  return out;
}

/** The rigid motion that turns the scan into the template's frame for the picture: the best
  * rotation (no reflection, no scale) of the extremities labelled on both, when three or more
  * are; otherwise the identity. Display only: the matching never sees it. */
inline Eigen::Isometry3d
displayTurn (const Eigen::MatrixX3d& scan, const std::array<int, 5>& scan_index, const Eigen::MatrixX3d& templ,
             const std::array<int, 5>& template_index)
{
  std::vector<Eigen::Vector3d> from, to;
  for (std::size_t e = 0; e < 5; ++e)
    if (scan_index[e] >= 0 && scan_index[e] < scan.rows () && template_index[e] >= 0 && template_index[e] < templ.rows ()) {
      from.push_back (scan.row (scan_index[e]).transpose ());
      to.push_back (templ.row (template_index[e]).transpose ());
    }
  Eigen::Isometry3d turn = Eigen::Isometry3d::Identity ();
  if (from.size () < 3)
    return turn;
  Eigen::Vector3d mf = Eigen::Vector3d::Zero (), mt = Eigen::Vector3d::Zero ();
  for (std::size_t i = 0; i < from.size (); ++i) {
    mf += from[i] / static_cast<double> (from.size ());
    mt += to[i] / static_cast<double> (from.size ());
  }
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero ();
  for (std::size_t i = 0; i < from.size (); ++i)
    cov += (to[i] - mt) * (from[i] - mf).transpose ();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd (cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d fix = Eigen::Matrix3d::Identity ();
  fix (2, 2) = (svd.matrixU () * svd.matrixV ().transpose ()).determinant () < 0.0 ? -1.0 : 1.0;
  turn.linear () = svd.matrixU () * fix * svd.matrixV ().transpose ();
  turn.translation () = mt - turn.linear () * mf;
  return turn;
}

constexpr double kLabelColour[5][3] = {{1, 1, 1}, {1, 0.2, 0.2}, {0.2, 1, 0.2}, {1, 0.3, 1}, {0.2, 0.9, 1}};

inline void
addBody (pcl::visualization::PCLVisualizer& v, const CorrespondCloud::Ptr& cloud, const std::string& id, double r, double g,
         double b, int viewport)
{
  pcl::visualization::PointCloudColorHandlerCustom<pcl::PointXYZ> colour (cloud, r * 255, g * 255, b * 255);
  v.addPointCloud<pcl::PointXYZ> (cloud, colour, id, viewport);
}

inline void
addExtremities (pcl::visualization::PCLVisualizer& v, const CorrespondCloud& cloud, const std::array<int, 5>& index,
                double radius, const std::string& id, int viewport)
{
  for (int e = 0; e < 5; ++e) {
    if (index[static_cast<std::size_t> (e)] < 0)
      continue;
    const pcl::PointXYZ& p = cloud[static_cast<std::size_t> (index[static_cast<std::size_t> (e)])];
    v.addSphere (p, radius, kLabelColour[e][0], kLabelColour[e][1], kLabelColour[e][2], id + registration::extremityName (e), viewport);
    v.addText3D (registration::extremityName (e), p, radius * 1.5, kLabelColour[e][0], kLabelColour[e][1], kLabelColour[e][2],
                 id + "t" + registration::extremityName (e), viewport);
  }
}

/** A refused or partial labelling: every extremity candidate of the scan's analysis, so that a
  * person sees why (a hand merged into the body has a weak peak or none). Yellow: strong enough to
  * be labelled; grey: weaker. The strength is written beside it. */
inline void
addCandidates (pcl::visualization::PCLVisualizer& v, const registration::BodyAnalysis& body,
               const Eigen::Isometry3d& shown, double min_strength, double radius, int viewport)
{
  for (std::size_t c = 0; c < body.candidates.size (); ++c) {
    const Eigen::Vector3d q = shown * body.graph.nodes.row (body.candidates[c]).transpose ();
    const pcl::PointXYZ p (static_cast<float> (q.x ()), static_cast<float> (q.y ()), static_cast<float> (q.z ()));
    const bool strong = body.strength[c] >= min_strength;
    const double r = strong ? 1.0 : 0.6, g = strong ? 0.9 : 0.6, b = strong ? 0.2 : 0.6;
    const std::string id = "candidate" + std::to_string (c);
    v.addSphere (p, 0.7 * radius, r, g, b, id, viewport);
    char text[32];
    std::snprintf (text, sizeof (text), "%.2f", body.strength[c]);
    v.addText3D (text, pcl::PointXYZ (p.x + static_cast<float> (radius), p.y, p.z), radius * 1.2, r, g, b, id + "t", viewport);
  }
}

/** A message over several lines at the bottom of a half-window viewport (long refusals ran over
  * into the other viewport). */
inline void
addWrappedText (pcl::visualization::PCLVisualizer& v, const std::string& text, const std::string& id, int viewport)
{
  const std::size_t width = 105;  // characters per line at font size 14 in an 800-pixel viewport
  std::vector<std::string> lines;
  std::istringstream words (text);
  std::string word, line;
  while (words >> word) {
    if (!line.empty () && line.size () + 1 + word.size () > width) {
      lines.push_back (line);
      line.clear ();
    }
    line += (line.empty () ? "" : " ") + word;
  }
  if (!line.empty ())
    lines.push_back (line);
  for (std::size_t i = 0; i < lines.size (); ++i)
    v.addText (lines[i], 10, static_cast<int> (10 + 18 * (lines.size () - 1 - i)), 14, 1, 1, 1, id + std::to_string (i),
               viewport);
}


/** The model-space half: the template samples, the scan turned into the template's frame by the
  * rigid fit of the extremities found on it (three or more, refused labellings too, so that a
  * person compares like with like) and set beside it, their extremities and correspondences;
  * a refused or partial labelling shows the scan's candidates.
  * \return the scan's points as shown (to frame the viewport) */
inline Eigen::MatrixX3d
showModelSpace (pcl::visualization::PCLVisualizer& v, int model, const MeshSamples& sampled,
                const CorrespondCloud::Ptr& source, const CorrespondCloud& scan, const CorrespondEstimation& est,
                const pcl::Correspondences& corr, double min_labelled_strength)
{
  const auto& result = est.getTargetExtremities ();
  const Eigen::Vector3d lo = sampled.points.colwise ().minCoeff ().transpose ();
  const Eigen::Vector3d hi = sampled.points.colwise ().maxCoeff ().transpose ();
  const Eigen::MatrixX3d scan_m = cloudToPoints (scan);
  const Eigen::Isometry3d turn = displayTurn (scan_m, result.index, cloudToPoints (*source), est.getSourceExtremities ().index);
  Eigen::MatrixX3d moved = (scan_m * turn.linear ().transpose ()).rowwise () + turn.translation ().transpose ();
  const Eigen::Vector3d slo = moved.colwise ().minCoeff ().transpose ();
  const Eigen::RowVector3d offset (hi.x () + 0.3 * (hi - lo).norm () - slo.x (), lo.y () - slo.y (), 0.0);
  moved.rowwise () += offset;
  Eigen::Isometry3d shown = turn;
  shown.pretranslate (offset.transpose ());
  CorrespondCloud::Ptr scan_shown = pointsToCloud (moved);
  const double radius = 0.02 * (hi - lo).norm ();
  addBody (v, source, "template", 0.7, 0.7, 0.7, model);
  addBody (v, scan_shown, "scan", 0.9, 0.7, 0.4, model);
  addExtremities (v, *source, est.getSourceExtremities ().index, radius, "tm", model);
  addExtremities (v, *scan_shown, result.index, radius, "sm", model);
  if (!corr.empty ())
    v.addCorrespondences<pcl::PointXYZ> (source, scan_shown, corr, "cm", model);
  if (!result.complete)
    addCandidates (v, est.getMatcher ().getScanAnalysis (), shown, min_labelled_strength, radius, model);
  addWrappedText (v,
                  result.complete   ? "model space: labelled extremities and correspondences"
                  : result.accepted ? est.getMessage () + " (yellow: candidates strong enough to label, grey: weaker)"
                                    : "refused: " + est.getMessage () + " (yellow: candidates strong enough to "
                                                                       "label, grey: weaker)",
                  "tm_text", model);
  return moved;
}

/** The embedding-space half (paper Figure 4): the template's embedding, and the scan's aligned on
  * the five extremities when all five are labelled. \return everything shown, to frame it */
inline Eigen::MatrixX3d
showEmbeddingSpace (pcl::visualization::PCLVisualizer& v, int spectral, const Eigen::MatrixXd& source_embedding,
                    const Eigen::MatrixXd& scan_embedding, const CorrespondEstimation& est, const pcl::Correspondences& corr)
{
  const auto& result = est.getTargetExtremities ();
  Eigen::MatrixX3d spectral_points = source_embedding.leftCols (3);
  const double escale = (source_embedding.leftCols (3).colwise ().maxCoeff () - source_embedding.leftCols (3).colwise ().minCoeff ()).norm ();
  const Eigen::MatrixX3d te = source_embedding.leftCols (3);
  CorrespondCloud::Ptr tcloud = pointsToCloud (te);
  addBody (v, tcloud, "template_gps", 0.7, 0.7, 0.7, spectral);
  if (result.complete) {
    Eigen::Matrix<double, 5, 3> from, to;
    for (int e = 0; e < 5; ++e) {
      from.row (e) = scan_embedding.row (result.index[static_cast<std::size_t> (e)]).leftCols (3);
      to.row (e) = source_embedding.row (est.getSourceExtremities ().index[static_cast<std::size_t> (e)]).leftCols (3);
    }
    if (from.allFinite () && to.allFinite ()) {
      Eigen::MatrixX3d aligned = alignEmbedding (scan_embedding, from, to);
      for (Eigen::Index i = 0; i < aligned.rows (); ++i)
        if (!aligned.row (i).allFinite ())
          aligned.row (i).setConstant (0.0);
      CorrespondCloud::Ptr scloud = pointsToCloud (aligned);
      Eigen::MatrixX3d both (spectral_points.rows () + aligned.rows (), 3);
      both << spectral_points, aligned;
      spectral_points = both;
      addBody (v, scloud, "scan_gps", 0.9, 0.7, 0.4, spectral);
      v.addCorrespondences<pcl::PointXYZ> (tcloud, scloud, corr, "cs", spectral);
      addExtremities (v, *scloud, result.index, 0.006 * escale, "ss", spectral);
    }
  }
  addExtremities (v, *tcloud, est.getSourceExtremities ().index, 0.006 * escale, "ts", spectral);
  v.addText (result.complete ? "squeezed GPS embeddings, scan aligned on the extremities"
                             : "squeezed GPS embedding of the template (the scan's is aligned when all five are labelled)",
             10, 10, 14, 1, 1, 1, "ts_text", spectral);
  return spectral_points;
}

/** Both halves, each framed on its own (PCLVisualizer's viewports share one camera); saved to
  * screenshot when given, turned by a person when vis. source_embedding may be empty (no
  * embedding half then). */
inline void
showCorrespondences (const MeshSamples& sampled, const CorrespondCloud::Ptr& source, const CorrespondCloud& scan,
                     const CorrespondEstimation& est, const pcl::Correspondences& corr, double min_labelled_strength,
                     const Eigen::MatrixXd& source_embedding, const Eigen::MatrixXd& scan_embedding,
                     const Eigen::Vector3d& up_axis, const std::string& screenshot, bool vis)
{
  quietVtkWarnings ();
  pcl::visualization::PCLVisualizer v ("autopose_correspond");
  const VisualizerTeardown teardown (v);
  int model = 0, spectral = 0;
  v.createViewPort (0.0, 0.0, 0.5, 1.0, model);
  v.createViewPort (0.5, 0.0, 1.0, 1.0, spectral);
  ownCamera (v, model);
  ownCamera (v, spectral);
  v.setBackgroundColor (0.1, 0.1, 0.15, model);
  v.setBackgroundColor (0.15, 0.1, 0.1, spectral);
  const Eigen::MatrixX3d moved = showModelSpace (v, model, sampled, source, scan, est, corr, min_labelled_strength);
  Eigen::MatrixX3d spectral_points;
  if (source_embedding.rows () > 0)
    spectral_points = showEmbeddingSpace (v, spectral, source_embedding, scan_embedding, est, corr);
  Eigen::MatrixX3d framed (sampled.points.rows () + moved.rows (), 3);
  framed << sampled.points, moved;
  frameViewport (v, model, framed, up_axis, Eigen::Vector3d::UnitZ (), 800.0 / 900.0, 1.2);
  if (spectral_points.rows () > 0)
    frameViewport (v, spectral, spectral_points, Eigen::Vector3d::UnitY (), Eigen::Vector3d::UnitZ (), 800.0 / 900.0);
  v.setSize (1600, 900);
  if (!screenshot.empty ()) {
    v.spinOnce (100);
    v.saveScreenshot (screenshot);
    pcl::console::print_highlight ("Saved ");
    pcl::console::print_value ("%s\n", screenshot.c_str ());
  }
  if (vis)
    v.spin ();
}

} // namespace tools
} // namespace autopose

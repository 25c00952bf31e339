#pragma once
// autopose_pose_sequence's evidence between two poses of one frame: where a tracked frame starts
// (the previous pose or its constant-velocity prediction), and at a check which of the tracked
// and the pipeline's pose the scan supports (doc/sequence.md).
#include <autopose/registration/posing_pipeline.h>

#include <pcl/kdtree/kdtree_flann.h>

#include <limits>

namespace autopose {
namespace tools {

/** \brief The template posed by a control volume (its mean value image; scan units). */
Eigen::MatrixX3d
posedTemplateVertices (const TemplateBundle& bundle, const Eigen::MatrixX3d& control_volume);

/** \brief About 1500 of the template's vertices (every k-th) posed by a control volume. */
Eigen::MatrixX3d
sampledTemplateVertices (const TemplateBundle& bundle, const Eigen::MatrixX3d& control_volume);

/** \brief How well a start lies on the scan: the mean over the vertices of the distance to the
  * nearest scan point (scan_tree), each truncated at truncation (scan units), so that what lies
  * on no data in either start (a side no camera sees) weighs alike in both. Smaller is better. */
double
startFit (const Eigen::MatrixX3d& vertices, const pcl::KdTreeFLANN<pcl::PointXYZ>& scan_tree, double truncation);

/** \brief The start of a tracked frame and the evidence it was chosen by. */
struct TrackingStart
{
  registration::WarmStart warm;
  bool predicted = false;  ///< the constant-velocity prediction, not the previous pose
  double fit_previous = std::numeric_limits<double>::quiet_NaN ();   ///< startFit of the previous pose
  double fit_predicted = std::numeric_limits<double>::quiet_NaN ();  ///< of the prediction (NaN: no motion known)
};

/** \brief The previous pose (previous), or its constant-velocity prediction previous + motion (the
  * control volume's displacement over the last tracked frame, scan units; empty: none) when that
  * lies on the new scan better (startFit of about 1500 template vertices against every k-th of about
  * 10000 scan points, truncated at the support distance: 1.2 % of the height).
  * A motion that stopped or turned is then not carried on: the evidence prefers the previous pose. */
TrackingStart
chooseTrackingStart (const TemplateBundle& bundle, const pcl::PointCloud<pcl::PointXYZ>& scan, const registration::WarmStart& previous,
                     const Eigen::MatrixX3d& motion);

/** \brief The verification of one posed result's mean value image (before the detail step, which
  * would hide a misfit), comparable between the tracked and the pipeline's pose of one scan. */
struct PoseEvidence
{
  double scan_to_mesh = 0.0;        ///< mean scan point -> posed surface distance (scan units)
  double unexplained = 0.0;         ///< PoseVerification::unexplained: scan not covered + surface near its data but off it
  double unexplained_region = 0.0;  ///< PoseVerification::unexplained_region_fraction
  /** scan_to_mesh x (unexplained + 0.01): verifyPose's score without its elastic factor, as the
    * tracked and the pipeline's rest shapes differ and their elastic energies do not compare. */
  double score = 0.0;
};

/** \brief verifyPose on the result's posed control volume (flow.positions) mapped to the template
  * (on result.posed when it has no flow) against scan (N x 3, the same points for both poses). */
PoseEvidence
poseEvidence (const TemplateBundle& bundle, const registration::PoseResult& result, const Eigen::MatrixX3d& scan);

} // namespace tools
} // namespace autopose

// Evidence between two poses of one frame for autopose_pose_sequence: the start and the check.
#include "autopose_pose_sequence_evidence.h"

#include <autopose/registration/pose_verification.h>

#include <pcl/common/point_tests.h>
#include <pcl/kdtree/kdtree_flann.h>

#include <algorithm>
#include <cmath>

namespace autopose {
namespace tools {

namespace {

constexpr Eigen::Index kStartFitVertices = 1500;  // template vertices startFit uses: ~4 cm apart on a body, a limb of many
constexpr std::size_t kStartFitScanPoints = 10000; // scan points it measures against: ~1.5 cm apart on 20K-point scans

} // namespace

Eigen::MatrixX3d
posedTemplateVertices (const TemplateBundle& bundle, const Eigen::MatrixX3d& control_volume)
{
  Eigen::MatrixX3d vertices;
  bundle.weights.apply (control_volume, vertices);
  return vertices;
}

Eigen::MatrixX3d
sampledTemplateVertices (const TemplateBundle& bundle, const Eigen::MatrixX3d& control_volume)
{
  const Eigen::MatrixXf& w = bundle.weights.weights;
  const Eigen::Index stride = std::max<Eigen::Index> (1, w.rows () / kStartFitVertices);
  const Eigen::MatrixX3f control = control_volume.topRows (w.cols ()).cast<float> ();
  Eigen::MatrixX3f out = Eigen::MatrixX3f::Zero ((w.rows () + stride - 1) / stride, 3);
  for (Eigen::Index c = 0; c < w.cols (); ++c)  // column by column: the weights are stored so
  {
    const float* column = w.col (c).data ();
    for (Eigen::Index i = 0; i < out.rows (); ++i)
      out.row (i) += column[i * stride] * control.row (c);
  }
  return out.cast<double> ();
}

double
startFit (const Eigen::MatrixX3d& vertices, const pcl::KdTreeFLANN<pcl::PointXYZ>& scan_tree, double truncation)
{
  pcl::Indices index (1);
  std::vector<float> squared (1);
  double sum = 0.0;
  for (Eigen::Index v = 0; v < vertices.rows (); ++v)
  {
    pcl::PointXYZ p;
    p.getVector3fMap () = vertices.row (v).transpose ().cast<float> ();
    const double d = scan_tree.nearestKSearch (p, 1, index, squared) > 0 ? std::sqrt (static_cast<double> (squared[0])) : truncation;
    sum += std::min (d, truncation);
  }
  return vertices.rows () > 0 ? sum / static_cast<double> (vertices.rows ()) : truncation;
}

TrackingStart
chooseTrackingStart (const TemplateBundle& bundle, const pcl::PointCloud<pcl::PointXYZ>& scan, const registration::WarmStart& previous,
                     const Eigen::MatrixX3d& motion)
{
  TrackingStart start;
  start.warm = previous;
  if (motion.rows () != previous.control_volume.rows () || motion.cols () != 3 || !motion.allFinite () || scan.empty ())
    return start;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud (new pcl::PointCloud<pcl::PointXYZ>);
  const std::size_t stride = std::max<std::size_t> (1, scan.size () / kStartFitScanPoints);
  for (std::size_t i = 0; i < scan.size (); i += stride)
    if (pcl::isFinite (scan[i]))
      cloud->push_back (scan[i]);
  if (cloud->empty ())
    return start;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (cloud);
  const Eigen::MatrixX3d at_previous = sampledTemplateVertices (bundle, previous.control_volume);
  const double height = (at_previous.colwise ().maxCoeff () - at_previous.colwise ().minCoeff ()).maxCoeff ();
  const double truncation = registration::PoseVerificationParameters ().support_fraction * height;
  registration::WarmStart predicted = previous;
  predicted.control_volume += motion;
  start.fit_previous = startFit (at_previous, tree, truncation);
  start.fit_predicted = startFit (sampledTemplateVertices (bundle, predicted.control_volume), tree, truncation);
  if (start.fit_predicted < start.fit_previous)
  {
    start.warm = std::move (predicted);
    start.predicted = true;
  }
  return start;
}

PoseEvidence
poseEvidence (const TemplateBundle& bundle, const registration::PoseResult& result, const Eigen::MatrixX3d& scan)
{
  TriangleMesh posed;  // a result without a flow (given by a caller) is verified as posed
  posed.vertices = result.flow.positions.rows () > 0 ? posedTemplateVertices (bundle, result.flow.positions) : result.posed.vertices;
  posed.faces = bundle.template_mesh.faces;
  const registration::PoseVerification v = registration::verifyPose (posed, scan, 1.0);
  PoseEvidence e;
  e.scan_to_mesh = v.scan_to_mesh;
  e.unexplained = v.unexplained;
  e.unexplained_region = v.unexplained_region_fraction;
  e.score = v.score;
  return e;
}

} // namespace tools
} // namespace autopose

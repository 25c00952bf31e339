// A wrong first frame is not tracked confidently (autopose_pose_sequence's poseFrame), against the
// simulator's truth: the "first frame" is the template's rest pose (T-pose) flowed onto a scan of
// 01_01 frame 60, whose arms hang down, so its pose is wrong by construction; frame 64 is tracked
// from it. Its tracked frames are uncertain when that start was, and a check whose pipeline pose
// (here the truth) disagrees never leaves a wrong pose unflagged. The constant-velocity start is
// kept only when the scan prefers it to the previous pose.
#include <autopose/common/default_template.h>
#include <autopose/registration/mesh_distance.h>
#include <autopose/registration/posing_pipeline.h>
#include <autopose/simulation/depth_camera.h>
#include <autopose/simulation/motion_retargeting.h>
#include <autopose/simulation/scan_simulation.h>
#include <autopose/surface/template_bundle.h>

#include <gtest/gtest.h>

#include "autopose_pose_sequence_evidence.h"
#include "autopose_pose_sequence_tracking.h"

#include <cmath>
#include <memory>
#include <string>

using namespace autopose;
namespace reg = autopose::registration;

namespace {

const double kWrongMetres = 0.030;  // the failure line: mean vertex error over 30 mm

struct Frame
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr scan;
  TriangleMesh truth;
};

struct Fixture
{
  std::shared_ptr<const TemplateBundle> bundle;
  Frame frames[2];          ///< 01_01 frames 60 and 64 (30 fps), three cameras, sigma 5 mm
  tools::TrackingState wrong_start;  ///< the state the wrong first frame leaves
};

double
meanVertexError (const TriangleMesh& posed, const TriangleMesh& truth)
{
  return (posed.vertices - truth.vertices).rowwise ().norm ().mean ();
}

const Fixture&
fixture ()
{
  static const Fixture f = [] {
    Fixture q;
    const TriangleMesh tpl = loadDefaultTemplate ();
    q.bundle = std::make_shared<const TemplateBundle> (
        loadOrBuildTemplateBundle (tpl, std::string (AUTOPOSE_BINARY_DIR) + "/test_pose_sequence_wrong_start_bundle.bin"));
    const PoseableTemplate poseable = PoseableTemplate::fromDefaultTemplate ();
    const MotionClip clip = loadMotionClip ("/usr/share/assimp/models/BVH/01_01.bvh");
    const MotionRetargeter motion (poseable, clip);
    std::vector<DepthCamera> cameras;
    for (int k = 0; k < 2; ++k)
    {
      const int frame = 60 + 4 * k;
      q.frames[k].truth = poseable.posed (motion.pose (frame));
      if (cameras.empty ())
        cameras = cameraPreset ("three", q.frames[k].truth);
      ScanOptions opt;
      opt.noise.sigma = 0.005;
      opt.seed = static_cast<std::uint64_t> (frame);
      q.frames[k].scan = scanToCloud (simulateScan (q.frames[k].truth, cameras, opt));
    }
    // The wrong first frame: the rest pose, moved onto frame 60's scan, flowed onto it.
    reg::WarmStart rest;
      const Eigen::RowVector3d shift =
        cloudToPoints (*q.frames[0].scan).colwise ().mean () - q.bundle->volume.vertices.colwise ().mean ();
    rest.control_volume = q.bundle->volume.vertices.rowwise () + shift;
    rest.pre_alignment.block<3, 1> (0, 3) = shift.transpose ();
    tools::FrameOutcome first;
    first.result = reg::poseTemplate (*q.bundle, *q.frames[0].scan, reg::trackingOptions (reg::PoseOptions (), rest));
    first.by_pipeline = first.pipeline_ran = true;  // as if the pipeline had posed it
    q.wrong_start = tools::nextTrackingState (first, std::nullopt);
    return q;
  }();
  return f;
}

/** The pipeline's pose of frame 64 stood in for by the truth (a right pose), with the figures the
  * checks read. */
reg::PoseResult
truthAsPipelinePose (const Frame& frame)
{
  reg::PoseResult r;
  r.status = reg::PoseStatus::posed;
  r.posed = frame.truth;
  r.posed_height = (frame.truth.vertices.colwise ().maxCoeff () - frame.truth.vertices.colwise ().minCoeff ()).maxCoeff ();
  r.scan_to_mesh = reg::pointToMeshDistances (frame.truth, cloudToPoints (*frame.scan));
  r.support_distance = 0.012 * r.posed_height;
  return r;
}

} // namespace

TEST (WrongFirstFrame, ItsTrackedFramesAreUncertainWhenItWas)
{
  const Fixture& f = fixture ();
  tools::TrackingState start = f.wrong_start;
  start.reference.uncertain = true;  // the pipeline called the first frame uncertain
  const tools::FrameOutcome out = tools::poseFrame (*f.bundle, *f.frames[1].scan, reg::PoseOptions (), 0, start, "first frame");
  ASSERT_EQ (out.result.status, reg::PoseStatus::posed) << out.result.reason;
  ASSERT_FALSE (out.pipeline_ran);
  const double error = meanVertexError (out.result.posed, f.frames[1].truth);
  ASSERT_GT (error, kWrongMetres) << "the premise: tracking from the rest pose is wrong";
  EXPECT_TRUE (out.result.uncertain) << "a wrong pose tracked from an uncertain start, " << 1000 * error << " mm off, is not flagged";
  bool inherited = false;
  for (const std::string& w : out.result.warnings)
    inherited = inherited || w.find ("tracked from an uncertain pose") != std::string::npos;
  EXPECT_TRUE (inherited) << "the warning does not say that the start was uncertain";
  EXPECT_TRUE (tools::nextTrackingState (out, start).reference.uncertain);
  EXPECT_TRUE (f.wrong_start.reference.uncertain) << "the wrong start's own acceptance does not doubt it";
  EXPECT_EQ (tools::checkInterval (start.reference, 30), 1) << "an uncertain tracking is checked at the next frame";
}

TEST (WrongFirstFrame, ACheckAgainstARightPipelinePoseNeverLeavesItConfident)
{
  const Fixture& f = fixture ();
  tools::TrackingState start = f.wrong_start;
  start.reference.uncertain = false;  // the wrong start taken for certain (its own acceptance doubts it)
  const reg::PoseResult right = truthAsPipelinePose (f.frames[1]);
  const tools::FrameOutcome out = tools::poseFrame (*f.bundle, *f.frames[1].scan, reg::PoseOptions (), 1, start, "first frame",
                                                    [&right] (const reg::PoseOptions&) { return right; });
  ASSERT_TRUE (out.pipeline_ran) << "-reinit_every 1: every frame is checked";
  ASSERT_EQ (out.result.status, reg::PoseStatus::posed) << out.result.reason;
  const double error = meanVertexError (out.result.posed, f.frames[1].truth);
  EXPECT_TRUE (error <= kWrongMetres || out.result.uncertain)
      << "kept a pose " << 1000 * error << " mm off the truth, not flagged, against a right pipeline pose (" << out.why << ")";
  bool disagreement = false;
  for (const std::string& w : out.result.warnings)
    disagreement = disagreement || w.find ("disagrees with the tracked one") != std::string::npos;
  EXPECT_TRUE (out.by_pipeline || disagreement) << "the tracked pose, " << 1000 * error << " mm off, was kept without the disagreement flagged";
}

/** A scan moved by offset (metres), so that a start moved alike lies on it. */
pcl::PointCloud<pcl::PointXYZ>
movedScan (const pcl::PointCloud<pcl::PointXYZ>& scan, const Eigen::Vector3f& offset)
{
  pcl::PointCloud<pcl::PointXYZ> moved = scan;
  for (auto& p : moved)
    p.getVector3fMap () += offset;
  return moved;
}

TEST (ConstantVelocityStart, IsKeptOnlyWhenTheScanPrefersItToThePreviousPose)
{
  // The previous pose lies on frame 60's scan (flowed onto it); the motion carries it 8 cm along x,
  // about a frame's motion of a fast limb at 30 fps, and more than the 2 cm support distance.
  const Fixture& f = fixture ();
  const reg::WarmStart& previous = f.wrong_start.warm;
  const Eigen::MatrixX3d motion = Eigen::RowVector3d (0.08, 0.0, 0.0).replicate (previous.control_volume.rows (), 1);
  const tools::TrackingStart stayed = tools::chooseTrackingStart (*f.bundle, *f.frames[0].scan, previous, motion);
  EXPECT_FALSE (stayed.predicted) << "the person stopped (the scan did not move) but the prediction was kept: fit "
                                  << stayed.fit_predicted << " against the previous pose's " << stayed.fit_previous;
  EXPECT_EQ (stayed.warm.control_volume, previous.control_volume);
  const tools::TrackingStart moved =
      tools::chooseTrackingStart (*f.bundle, movedScan (*f.frames[0].scan, Eigen::Vector3f (0.08f, 0.0f, 0.0f)), previous, motion);
  EXPECT_TRUE (moved.predicted) << "the person moved as predicted but the previous pose was kept: fit " << moved.fit_predicted
                                << " against " << moved.fit_previous;
  EXPECT_TRUE (moved.warm.control_volume.isApprox (previous.control_volume + motion));
  EXPECT_EQ (moved.warm.pre_alignment, previous.pre_alignment) << "the prediction moves the pose, not the similarity";
  // Without a known motion (the frame after a pipeline frame) the previous pose is the start and no prediction is scored.
  const tools::TrackingStart none = tools::chooseTrackingStart (*f.bundle, *f.frames[0].scan, previous, Eigen::MatrixX3d ());
  EXPECT_FALSE (none.predicted);
  EXPECT_TRUE (std::isnan (none.fit_predicted));
}

TEST (ConstantVelocityStart, NoMotionIsCarriedFromAPipelineFrame)
{
  // A pipeline frame's change from the tracked pose is a correction, not motion.
  const Fixture& f = fixture ();
  EXPECT_EQ (f.wrong_start.motion.rows (), 0);
  tools::FrameOutcome tracked;
  tracked.result.flow.positions = f.wrong_start.warm.control_volume.array () + 0.01;
  const tools::TrackingState next = tools::nextTrackingState (tracked, f.wrong_start);
  ASSERT_EQ (next.motion.rows (), f.wrong_start.warm.control_volume.rows ());
  EXPECT_NEAR (next.motion.mean (), 0.01, 1e-12) << "a tracked frame's motion is its displacement from the previous pose";
  tracked.by_pipeline = true;
  EXPECT_EQ (tools::nextTrackingState (tracked, f.wrong_start).motion.rows (), 0);
}

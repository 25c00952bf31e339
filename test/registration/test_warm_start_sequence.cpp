// Warm start (tracking): frame t+1 of a simulated motion posed from frame t's result, against the
// simulator's truth: within the failure line, closer than frame t's pose, without the initial alignment.
#include <autopose/common/default_template.h>
#include <autopose/registration/posing_pipeline.h>
#include <autopose/simulation/depth_camera.h>
#include <autopose/simulation/motion_retargeting.h>
#include <autopose/simulation/scan_simulation.h>
#include <autopose/surface/template_bundle.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>

using namespace autopose;
namespace reg = autopose::registration;

namespace {

const std::string kClip = "/usr/share/assimp/models/BVH/01_01.bvh";

struct Frame
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr scan;
  Eigen::MatrixX3d truth;
};

/** Frames of 01_01.bvh scanned by three cameras fixed for the whole sequence (aimed at the first
  * frame), sigma 5 mm, each frame its own sampling and noise seed. */
struct Sequence
{
  std::shared_ptr<const TemplateBundle> bundle;
  std::vector<Frame> frames;
};

const Sequence&
sequence ()
{
  static const Sequence s = [] {
    Sequence q;
    const TriangleMesh tpl = loadDefaultTemplate ();
    q.bundle = std::make_shared<const TemplateBundle> (
        loadOrBuildTemplateBundle (tpl, std::string (AUTOPOSE_BINARY_DIR) + "/test_warm_start_sequence_bundle.bin"));
    const PoseableTemplate poseable = PoseableTemplate::fromDefaultTemplate ();
    const MotionClip clip = loadMotionClip (kClip);
    const MotionRetargeter motion (poseable, clip);
    std::vector<DepthCamera> cameras;
    for (const int f : {60, 68})  // 1/15 s apart at 120 fps: two frames at 30 fps
    {
      const TriangleMesh person = poseable.posed (motion.pose (f));
      if (cameras.empty ())
        cameras = cameraPreset ("three", person);
      ScanOptions opt;
      opt.noise.sigma = 0.005;
      opt.seed = static_cast<std::uint64_t> (f);
      const SimulatedScan sim = simulateScan (person, cameras, opt);
      q.frames.push_back ({scanToCloud (sim), person.vertices});
    }
    return q;
  }();
  return s;
}

double
meanVertexError (const Eigen::MatrixX3d& posed, const Eigen::MatrixX3d& truth)
{
  return (posed - truth).rowwise ().norm ().mean ();
}

} // namespace

TEST (WarmStart, TracksTheNextFrameWithinTheFailureLineAndCloserThanThePreviousPose)
{
  const Sequence& s = sequence ();
  const reg::PoseResult first = reg::poseTemplate (*s.bundle, *s.frames[0].scan);
  ASSERT_EQ (first.status, reg::PoseStatus::posed) << first.reason;
  const reg::WarmStart seed = first.warmStart ();
  ASSERT_EQ (seed.control_volume.rows (), s.bundle->volume.numVertices ());

  const reg::PoseOptions options = reg::trackingOptions (reg::PoseOptions (), first);
  const reg::PoseResult next = reg::poseTemplate (*s.bundle, *s.frames[1].scan, options);
  ASSERT_EQ (next.status, reg::PoseStatus::posed) << next.reason;
  EXPECT_TRUE (next.tracked);
  const double start_error = meanVertexError (first.posed.vertices, s.frames[1].truth);
  const double tracked_error = meanVertexError (next.posed.vertices, s.frames[1].truth);
  const double first_error = meanVertexError (first.posed.vertices, s.frames[0].truth);
  std::printf ("frame t: %.1f mm; frame t+1 from frame t's pose: %.1f mm before, %.1f mm tracked; iterations %d + %d "
               "(independent frame t: %d + %d), flow %.0f ms\n",
               1000 * first_error, 1000 * start_error, 1000 * tracked_error, next.flow.iterations[0], next.flow.iterations[1],
               first.flow.iterations[0], first.flow.iterations[1], next.stage_times.front ().ms);
  // The failure line: a mean vertex error over 30 mm is a failed posing.
  EXPECT_LT (tracked_error, 0.030);
  // Tracking followed the motion: closer to frame t+1's truth than the pose it started from.
  EXPECT_LT (tracked_error, start_error);
  // No labelling and no initial alignment: the flow starts in the cloud stage, and needs fewer
  // iterations than the independent flow from the template.
  EXPECT_EQ (next.flow.iterations[0], 0);
  EXPECT_LT (next.flow.iterations[1], first.flow.iterations[0] + first.flow.iterations[1]);
  EXPECT_TRUE (next.choice.hypotheses.empty ());
  // The similarity is the seed's (the person's size and the rest state do not drift).
  EXPECT_TRUE (next.flow.pre_alignment.isApprox (seed.pre_alignment));
  EXPECT_EQ (next.flow.plastic_rounds, 1);  // the warm start's own round from frame t's pose
}

TEST (WarmStart, ASeedOfAnotherControlVolumeIsAnInputError)
{
  const Sequence& s = sequence ();
  reg::PoseOptions options;
  options.warm_start.control_volume = Eigen::MatrixX3d::Zero (10, 3);
  EXPECT_THROW (reg::poseTemplate (*s.bundle, *s.frames[1].scan, options), InputError);
}

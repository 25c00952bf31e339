// Tracking a captured motion in your own loop: the first frame is posed by the whole pipeline,
// every later one starts from the previous frame's posed control volume (PoseResult::warmStart,
// trackingOptions); a frame the tracking cannot pose is posed by the whole pipeline again.
// autopose_pose_sequence does the same with a lost-tracking test, reports and resumable outputs
// (doc/sequence.md). Built by ctest's build (target track_example).
//
//   track_example template.obj frame_0.pcd frame_1.pcd ...   (writes posed_0.ply, posed_1.ply, ...)
#include <autopose/common/cloud_io.h>
#include <autopose/common/mesh_io.h>
#include <autopose/registration/posing_pipeline.h>
#include <autopose/surface/template_bundle.h>

#include <iostream>
#include <string>

namespace reg = autopose::registration;

int
main (int argc, char** argv)
{
  if (argc < 3)
  {
    std::cerr << "usage: " << argv[0] << " template.obj frame_0.pcd [frame_1.pcd ...]\n";
    return 1;
  }
  try
  {
    const autopose::TriangleMesh mesh = autopose::loadMesh (argv[1]);
    const autopose::TemplateBundle bundle = autopose::loadOrBuildTemplateBundle (
        mesh, autopose::defaultTemplateBundleCachePath (mesh, autopose::TemplateBundleOptions ()));
    const reg::PoseOptions options;  // the whole pipeline's options
    reg::PoseResult previous;        // no flow yet: the first frame is posed from the extremities
    for (int f = 2; f < argc; ++f)
    {
      const auto scan = autopose::loadCloud (argv[f]);
      const bool tracking = previous.status == reg::PoseStatus::posed;
      reg::PoseResult result = reg::poseTemplate (bundle, *scan, tracking ? reg::trackingOptions (options, previous) : options);
      if (tracking && result.status != reg::PoseStatus::posed)  // tracking lost: the whole pipeline
        result = reg::poseTemplate (bundle, *scan, options);
      std::cout << argv[f] << ": " << (result.status == reg::PoseStatus::posed ? "" : "REFUSED ")
                << (result.tracked ? "tracked" : "posed from the extremities") << ", median scan -> mesh "
                << 1000.0 * result.median_scan_to_mesh << " mm\n";
      if (result.status == reg::PoseStatus::posed)
        autopose::saveMeshPLY ("posed_" + std::to_string (f - 2) + ".ply", result.posed);
      previous = std::move (result);
    }
    return 0;
  }
  catch (const std::exception& e)
  {
    std::cerr << e.what () << "\n";
    return 1;
  }
}

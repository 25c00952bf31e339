// Issue 21: near-contacts must not fuse parts of the control mesh. The default template reposed by
// the simulator with its hands 1-2 cm from the thighs (the surface benchmark's a_pose_hands
// template) gets a control mesh that is valid and leaves the air between hand and thigh outside.
#include <gtest/gtest.h>

#include <autopose/common/mesh_validation.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/surface/control_mesh.h>

#include "../../tools/benchmark_surface_templates.h"

#include <limits>
#include <vector>

using autopose::TriangleMesh;

TEST (ControlMeshNearContact, HandsFifteenMillimetresFromTheThighsStayApart)
{
  const autopose::PoseableTemplate poseable = autopose::PoseableTemplate::fromDefaultTemplate ();
  double gap = 0.0;
  const autopose::Pose pose = autopose::tools::detail::handsNearThighs (poseable, 0.015, gap);
  const TriangleMesh mesh = poseable.posed (pose);
  // The case: hands 1-2 cm from the thighs.
  EXPECT_GE (gap, 0.010);
  EXPECT_LE (gap, 0.020);

  autopose::ControlMeshOptions options;
  options.target_faces = 1000;
  const TriangleMesh control = autopose::buildControlMesh (mesh, options);
  const autopose::MeshValidationReport v = autopose::validateMesh (control);
  EXPECT_TRUE (v.isValidTemplate ());
  EXPECT_EQ (v.genus, 0);  // a hand fused to its thigh would make a handle
  EXPECT_EQ (autopose::countSelfIntersections (control), 0);

  // The air between each hand and its thigh: the midpoint of the closest hand-leg vertex pair. It
  // is outside the template; it must be outside the control mesh too.
  const std::vector<int> dominant = poseable.dominantJoint ();
  for (const auto& [wrist, hip, knee] : {std::array<int, 3>{autopose::left_wrist, autopose::left_hip, autopose::left_knee},
                                         std::array<int, 3>{autopose::right_wrist, autopose::right_hip, autopose::right_knee}}) {
    double best = std::numeric_limits<double>::infinity ();
    Eigen::Vector3d middle = Eigen::Vector3d::Zero ();
    for (Eigen::Index h = 0; h < mesh.numVertices (); ++h) {
      if (dominant[static_cast<std::size_t> (h)] != wrist)
        continue;
      for (Eigen::Index l = 0; l < mesh.numVertices (); ++l) {
        const int j = dominant[static_cast<std::size_t> (l)];
        if (j != hip && j != knee)
          continue;
        const double d = (mesh.vertices.row (h) - mesh.vertices.row (l)).norm ();
        if (d < best) {
          best = d;
          middle = 0.5 * (mesh.vertices.row (h) + mesh.vertices.row (l)).transpose ();
        }
      }
    }
    ASSERT_LT (best, 0.03) << autopose::jointName (wrist);
    EXPECT_LT (autopose::windingNumber (mesh, middle), 0.5) << autopose::jointName (wrist) << ": the gap point is not air";
    EXPECT_LT (autopose::windingNumber (control, middle), 0.5)
        << autopose::jointName (wrist) << ": the control mesh fills the " << 1000.0 * best << " mm gap";
  }
}

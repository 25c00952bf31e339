#pragma once
// The posing tests whose target is the template itself in another pose (vertex i lands on target
// vertex i): their ground-truth correspondences, the vertex error they judge by, and the checks
// they share (energy decreasing per stage, identical output for identical input).

#include <autopose/common/triangle_mesh.h>
#include <autopose/registration/gradient_flow_solver.h>
#include <autopose/registration/mesh_distance.h>
#include <autopose/registration/non_rigid_gradient_flow_registration.h>
#include <autopose/surface/template_bundle.h>

#include <gtest/gtest.h>

#include <pcl/correspondence.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cmath>
#include <memory>
#include <random>

namespace autopose {
namespace test {

/** count seeded vertex pairs i <-> i (the paper's extended correspondences are about 60), as
  * labelled extremities (distance 0). */
inline pcl::CorrespondencesPtr
groundTruthCorrespondences (Eigen::Index num_vertices, int count = 60)
{
  std::mt19937 rng (3);
  std::uniform_int_distribution<int> u (0, static_cast<int> (num_vertices) - 1);
  pcl::CorrespondencesPtr c (new pcl::Correspondences);
  for (int j = 0; j < count; ++j)
  {
    const int i = u (rng);
    c->emplace_back (i, i, 0.0f);
  }
  return c;
}

/** Root mean square distance between the rows of a and b (the input's unit). */
inline double
vertexRms (const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b)
{
  return std::sqrt ((a - b).rowwise ().squaredNorm ().mean ());
}

/** The RMS distance to the target of the template moved by the pre-alignment T alone: the pose
  * change that posing must remove. */
inline double
preAlignedRms (const Eigen::MatrixX3d& rest, const Eigen::Matrix4d& T, const Eigen::MatrixX3d& target)
{
  const Eigen::MatrixX3d rigid = (rest * T.block<3, 3> (0, 0).transpose ()).rowwise () + T.block<3, 1> (0, 3).transpose ();
  return vertexRms (rigid, target);
}

/** A posed template against its target: the scan->mesh mean under the paper's 10 mm ("in most
  * cases"; a whole, clean target with exact correspondences is the easiest case), and at least three
  * quarters of the pose change that the pre-alignment T alone leaves removed (vertex RMS). */
inline void
expectPosedOntoTheTarget (const Eigen::MatrixX3d& rest, const TriangleMesh& posed, const Eigen::Matrix4d& T,
                          const Eigen::MatrixX3d& target)
{
  const auto scan_to_mesh = registration::summarizeDistances (registration::pointToMeshDistances (posed, target), 0.01);
  EXPECT_LT (scan_to_mesh.mean, 0.010);
  const double rigid_rms = preAlignedRms (rest, T, target), posed_rms = vertexRms (posed.vertices, target);
  EXPECT_LT (posed_rms, 0.25 * rigid_rms) << "rigid " << rigid_rms << " posed " << posed_rms;
}

/** The energy decreases over each stage (the springs of stage 2 are re-queried, so its ends are
  * compared). */
inline void
expectEnergyDecreasesOverEachStage (const registration::GradientFlowResult& result)
{
  const auto& e = result.energy_history;
  const int n1 = result.iterations[0];
  ASSERT_GT (n1, 1);
  EXPECT_LT (e[n1 - 1], e[0]);
  EXPECT_LT (e.back (), e[n1]);
}

/** Poses target (template vertex i lands on target row i) with its ground-truth pairs through the
  * PCL shell; reg keeps the result. Output: a pcl::PolygonMesh or a pcl::PointCloud. */
template <typename Output>
void
alignWithGroundTruthPairs (registration::NonRigidGradientFlowRegistration<pcl::PointXYZ, pcl::PointXYZ>& reg,
                           const std::shared_ptr<const TemplateBundle>& bundle, const Eigen::MatrixX3d& target, Output& out)
{
  reg.setTemplateBundle (bundle);
  reg.setInputTarget (pointsToCloud (target));
  reg.setCorrespondences (groundTruthCorrespondences (target.rows ()));
  reg.align (out);
}

/** The target posed twice with the ground-truth pairs gives the same output to the bit. */
inline void
expectIdenticalOutputForIdenticalInput (const std::shared_ptr<const TemplateBundle>& bundle, const Eigen::MatrixX3d& target)
{
  pcl::PointCloud<pcl::PointXYZ> out1, out2;
  for (auto* out : {&out1, &out2})
  {
    registration::NonRigidGradientFlowRegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
    alignWithGroundTruthPairs (reg, bundle, target, *out);
  }
  ASSERT_EQ (out1.size (), out2.size ());
  ASSERT_FALSE (out1.empty ());
  for (std::size_t i = 0; i < out1.size (); ++i)
    ASSERT_EQ (out1[i].getVector3fMap (), out2[i].getVector3fMap ()) << "vertex " << i;
}

} // namespace test
} // namespace autopose

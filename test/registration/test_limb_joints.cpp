// Stiff bones, soft joints (limb_joints.h, InvertibleFEM::setStiffnessScale): the per-tet factor
// weights the energy, its gradient and its Hessian alike; the limbs' joints found from the
// template's surface alone lie where another person's rig has them; posed arms raised overhead
// keep their length and bend at their elbows.
#include <autopose/common/default_template.h>
#include <autopose/common/exceptions.h>
#include <autopose/registration/invertible_fem.h>
#include <autopose/registration/limb_joints.h>
#include <autopose/registration/posing_pipeline.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/skeleton.h>
#include <autopose/surface/template_bundle.h>

#include <gtest/gtest.h>

#include "simulated_preset_scan.h"
#include "tet_bar.h"

#include <Eigen/Geometry>

#include <cmath>
#include <random>
#include <string>
#include <vector>

using namespace autopose;
namespace reg = autopose::registration;

namespace {

/** The bar bent and stretched: a deformation with stress in every tet. */
Eigen::MatrixX3d
deformed (const Eigen::MatrixX3d& rest)
{
  Eigen::MatrixX3d x = rest;
  std::mt19937 rng (7);
  std::uniform_real_distribution<double> u (-0.1, 0.1);
  for (Eigen::Index i = 0; i < x.rows (); ++i) {
    const double z = rest (i, 2);
    x (i, 0) += 0.05 * z * z + u (rng);
    x (i, 1) += u (rng);
    x (i, 2) *= 1.1;
  }
  return x;
}

/** The centroid of the rest-mesh vertices of a limb's dominant joints within 12 mm of the plane across
  * the bone at joint j. */
Eigen::Vector3d
ringCentroid (const Eigen::MatrixX3d& x, const TriangleMesh& rest, const Skeleton& s, const std::vector<int>& dom, int joint,
              const std::vector<int>& parts)
{
  const Eigen::Vector3d axis = (s[jointBoneChild (joint)] - s[joint]).normalized ();
  Eigen::Vector3d c = Eigen::Vector3d::Zero ();
  int n = 0;
  for (Eigen::Index i = 0; i < rest.numVertices (); ++i) {
    const Eigen::Vector3d r = rest.vertices.row (i).transpose () - s[joint];
    if (std::find (parts.begin (), parts.end (), dom[static_cast<std::size_t> (i)]) != parts.end () && std::abs (r.dot (axis)) < 0.012 &&
        r.norm () < 0.15) {
      c += x.row (i).transpose ();
      ++n;
    }
  }
  return c / std::max (n, 1);
}

} // namespace

TEST (StiffnessScale, WeightsEnergyForcesAndHessiansPerTet)
{
  Eigen::MatrixX3d rest;
  Eigen::MatrixX4i tets;
  test::makeTetBar (4, rest, tets);
  reg::InvertibleFEM plain, weighted;
  plain.setRestShape (rest, tets);
  weighted.setRestShape (rest, tets);
  const Eigen::MatrixX3d x = deformed (rest);
  // A uniform factor s scales everything by s.
  weighted.setStiffnessScale (Eigen::VectorXd::Constant (tets.rows (), 3.0));
  Eigen::MatrixX3d f_plain, f_weighted;
  const double e_plain = plain.computeForces (x, f_plain), e_weighted = weighted.computeForces (x, f_weighted);
  ASSERT_GT (e_plain, 0.0);
  EXPECT_NEAR (e_weighted, 3.0 * e_plain, 1e-12 * e_plain);
  EXPECT_NEAR (weighted.computeEnergy (x), 3.0 * e_plain, 1e-12 * e_plain);
  EXPECT_LT ((f_weighted - 3.0 * f_plain).cwiseAbs ().maxCoeff (), 1e-12 * f_plain.cwiseAbs ().maxCoeff ());
  EXPECT_NEAR (weighted.getStiffnessOverMass ().maxCoeff (), 3.0 * plain.getStiffnessOverMass ().maxCoeff (),
               1e-12 * plain.getStiffnessOverMass ().maxCoeff ());
  std::vector<Eigen::Matrix<double, 12, 12>, Eigen::aligned_allocator<Eigen::Matrix<double, 12, 12>>> h_plain, h_weighted;
  plain.computeProjectedHessians (x, h_plain);
  weighted.computeProjectedHessians (x, h_weighted);
  for (std::size_t t = 0; t < h_plain.size (); ++t)
    EXPECT_LT ((h_weighted[t] - 3.0 * h_plain[t]).cwiseAbs ().maxCoeff (), 1e-12 + 1e-12 * h_plain[t].cwiseAbs ().maxCoeff ());
  // A varying factor: the forces stay the energy's exact gradient (central differences).
  Eigen::VectorXd scale (tets.rows ());
  for (Eigen::Index t = 0; t < scale.size (); ++t)
    scale[t] = 1.0 + 4.0 * ((t * 7) % 11) / 10.0;
  weighted.setStiffnessScale (scale);
  weighted.computeForces (x, f_weighted);
  const double h = 1e-6;
  for (Eigen::Index v = 0; v < x.rows (); v += 3)
    for (int c = 0; c < 3; ++c) {
      Eigen::MatrixX3d a = x, b = x;
      a (v, c) += h;
      b (v, c) -= h;
      const double numeric = -(weighted.computeEnergy (a) - weighted.computeEnergy (b)) / (2.0 * h);
      EXPECT_NEAR (f_weighted (v, c), numeric, 1e-6 * (1.0 + std::abs (numeric)));
    }
  // Kept by the plastic update: the energy at the new rest state is zero, and the factor stays.
  weighted.updateRestShape (x, 0.5, 2.0);
  EXPECT_EQ (weighted.getStiffnessScale (), scale);
  EXPECT_THROW (weighted.setStiffnessScale (Eigen::VectorXd::Ones (3)), InputError);
  EXPECT_THROW (weighted.setStiffnessScale (Eigen::VectorXd::Zero (tets.rows ())), InputError);
}

TEST (TemplateLimbs, JointsFromTheSurfaceLieInAnotherPersonsJointBands)
{
  // Another person (limb lengths and girths changed): the joints at the template's geodesic
  // fractions must lie within the soft band (joint_half_width) of the rig's joints, or the field
  // would stiffen a joint.
  const PoseableTemplate poseable = PoseableTemplate::fromDefaultTemplate ();
  const ShapeVariation shape = ShapeVariation::anotherPerson ();
  const TriangleMesh person = poseable.shaped (shape);
  const Skeleton rig = poseable.posedSkeleton (Pose (), shape);
  const reg::TemplateLimbs limbs = reg::findTemplateLimbs (person);
  ASSERT_TRUE (limbs.valid ());
  const double height = (person.vertices.colwise ().maxCoeff () - person.vertices.colwise ().minCoeff ()).maxCoeff ();
  // The head tip found from the surface is the rig's (5 % of the height: the labelling's tolerance).
  EXPECT_LT ((person.vertices.row (limbs.head).transpose () - rig[head_top]).norm (), 0.05 * height);
  const reg::LimbJointParameters parameters;
  const int ends[4] = {left_hand_tip, right_hand_tip, left_toe, right_toe};
  const int chains[4][3] = {{left_wrist, left_elbow, left_shoulder}, {right_wrist, right_elbow, right_shoulder},
                            {left_ankle, left_knee, left_hip}, {right_ankle, right_knee, right_hip}};
  for (int l = 0; l < 4; ++l) {
    // The rig limb of this tip: the nearest end site of its kind (hands for 0, 1; feet for 2, 3).
    const Eigen::Vector3d tip = person.vertices.row (limbs.tips[l]).transpose ();
    int rig_limb = l < 2 ? 0 : 2;
    if ((tip - rig[ends[rig_limb + 1]]).norm () < (tip - rig[ends[rig_limb]]).norm ())
      ++rig_limb;
    EXPECT_LT ((tip - rig[ends[rig_limb]]).norm (), 0.05 * height) << "limb " << l;
    const double band = parameters.joint_half_width * limbs.length[l];
    for (int j = 0; j < 2; ++j) {
      // The template vertices at the joint's geodesic distance (a ring round the limb) and their centroid.
      const double g = reg::limbJointDistance (limbs, l, j, parameters);
      Eigen::Vector3d c = Eigen::Vector3d::Zero ();
      int n = 0;
      for (Eigen::Index i = 0; i < person.numVertices (); ++i)
        if (std::abs (limbs.geodesic[l][static_cast<std::size_t> (i)] - g) < 0.1 * band) {
          c += person.vertices.row (i).transpose ();
          ++n;
        }
      ASSERT_GT (n, 0);
      EXPECT_LT ((c / n - rig[chains[rig_limb][j]]).norm (), band) << "limb " << l << " joint " << j;
    }
  }
}

TEST (StiffBones, RaisedArmsKeepTheirLengthAndBendAtTheirElbows)
{
  // Both arms straight up (issue 19 class 2), complete clean scan. With a homogeneous material the
  // posed arms come out a quarter to a third shorter than the truth's, the forearms slid 100-150 mm
  // down the scan's arms towards the shoulders (doc/posing.md "Stiff bones, soft joints"). A bone
  // does not change length with the pose: the shoulder-elbow-wrist chain must be within 10 % of the
  // truth's, and each elbow nearer the truth's elbow than the middle of the truth's forearm (half
  // the rig's elbow-wrist spacing), or the posed arm bends on its forearm.
  const PoseableTemplate poseable = PoseableTemplate::fromDefaultTemplate ();
  const test::PresetScan s = test::simulatedScanOf (poseable.posed (poseable.presetPose ("arms_up")), "complete", 19);
  const TriangleMesh tpl = loadDefaultTemplate ();
  const TemplateBundle bundle = loadOrBuildTemplateBundle (tpl, std::string (AUTOPOSE_BINARY_DIR) + "/test_limb_joints_bundle.bin");
  reg::PoseOptions options;
  options.flow.pre_alignment.estimate_scale = false;  // the template's own body
  options.turned_reading = false;
  options.detail.rounds = 0;                          // the cage's image: the pose alone
  options.flow.material.limb_joints.bone_stiffness = 16.0;
  const reg::PoseResult r = reg::poseTemplate (bundle, *s.scan, options);
  ASSERT_EQ (r.status, reg::PoseStatus::posed) << r.reason;
  const Skeleton& rig = poseable.skeleton ();
  const std::vector<int> dom = poseable.dominantJoint ();
  const int arms[2][3] = {{left_shoulder, left_elbow, left_wrist}, {right_shoulder, right_elbow, right_wrist}};
  for (const auto& arm : arms) {
    const std::vector<int> parts{arm[0], arm[1], arm[2]};
    Eigen::Vector3d posed[3], truth[3];
    for (int j = 0; j < 3; ++j) {
      posed[j] = ringCentroid (r.posed.vertices, tpl, rig, dom, arm[j], parts);
      truth[j] = ringCentroid (s.truth, tpl, rig, dom, arm[j], parts);
    }
    const double posed_length = (posed[1] - posed[0]).norm () + (posed[2] - posed[1]).norm ();
    const double truth_length = (truth[1] - truth[0]).norm () + (truth[2] - truth[1]).norm ();
    EXPECT_NEAR (posed_length / truth_length, 1.0, 0.10) << jointName (arm[1]);
    const double half_forearm = 0.5 * (rig[arm[2]] - rig[arm[1]]).norm ();
    EXPECT_LT ((posed[1] - truth[1]).norm (), half_forearm)
        << jointName (arm[1]) << ": " << 1000.0 * (posed[1] - truth[1]).norm () << " mm";
  }
}

// Regression test of the posing on the largest pose change of the simulator's presets
// (arms_raised: both hands move ~1.5 m from the rest pose), with the whole pipeline (extrema
// correspondences, rigid pre-alignment, gradient flow). doc/posing.md "Large pose changes":
// the residual rejection used to drop the two hand pairs (right, but the farthest from home
// after the rough initial alignment) and the creeping stop ended the initial alignment while
// the arms were still rising, which left the hands ~400 mm off.
#include <autopose/common/default_template.h>
#include <autopose/registration/extrema_correspondence_estimation.h>
#include <autopose/registration/extrema_extension.h>
#include <autopose/registration/non_rigid_gradient_flow_registration.h>
#include <autopose/simulation/depth_camera.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/scan_simulation.h>
#include <autopose/simulation/skeleton.h>
#include <autopose/surface/mesh_sampling.h>
#include <autopose/surface/template_bundle.h>

#include <gtest/gtest.h>

#include "simulated_preset_scan.h"

#include <pcl/point_types.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

using namespace autopose;

namespace {

/** The benchmark's arms_raised case (complete, clean, 20,000 points, seeded rigid motion) and
  * its extrema correspondences, built once for both tests. */
struct ArmsRaised
{
  TriangleMesh tpl;
  std::shared_ptr<const TemplateBundle> bundle;
  pcl::PointCloud<pcl::PointXYZ>::Ptr source, scan;
  Eigen::MatrixX3d truth;
  pcl::CorrespondencesPtr corr;
  std::vector<int> labels;  // Extremity per correspondence, -1 = extension
  std::string message;
  double height = 0.0;  // the template's height (m), the scale of the hand bounds
  TemplateExtremities named;  // the simulator's named extremity vertices of the template
};

const ArmsRaised&
armsRaised ()
{
  static const ArmsRaised c = [] {
    ArmsRaised a;
    const test::PresetScan s = test::simulatedPresetScan ("arms_raised", "complete", 103);
    a.scan = s.scan;
    a.truth = s.truth;
    a.tpl = loadDefaultTemplate ();
    a.height = a.tpl.vertices.col (1).maxCoeff () - a.tpl.vertices.col (1).minCoeff ();
    a.named = findExtremities (a.tpl, defaultTemplateSkeleton ());
    a.bundle = test::defaultTemplateBundle ("test_pose_large_motion_bundle.bin");
    const MeshSamples samples = sampleMeshUniform (a.tpl, 20000, 42);
    a.source.reset (new pcl::PointCloud<pcl::PointXYZ>);
    for (Eigen::Index i = 0; i < samples.points.rows (); ++i)
      a.source->push_back (pcl::PointXYZ (samples.points (i, 0), samples.points (i, 1), samples.points (i, 2)));
    registration::ExtremaCorrespondenceEstimation<pcl::PointXYZ, pcl::PointXYZ> est;
    est.setSourceLocations (samples.locations);
    est.setInputSource (a.source);
    est.setInputTarget (a.scan);
    a.corr.reset (new pcl::Correspondences);
    est.determineCorrespondences (*a.corr);
    a.labels = est.getCorrespondenceLabels ();
    a.message = est.getMessage ();
    return a;
  }();
  return c;
}

/** Poses the template to scan with these correspondences: rigid pre-alignment, the template's own
  * body (doc/posing.md "Scale of the pre-alignment"), as the benchmark's simulated sets. */
void
poseTemplate (const pcl::PointCloud<pcl::PointXYZ>::Ptr& scan, const pcl::CorrespondencesPtr& corr,
              registration::NonRigidGradientFlowRegistration<pcl::PointXYZ, pcl::PointXYZ>& reg)
{
  const ArmsRaised& a = armsRaised ();
  registration::GradientFlowParameters p = reg.getParameters ();
  p.pre_alignment.estimate_scale = false;
  reg.setParameters (p);
  reg.setTemplateBundle (a.bundle);
  reg.setInputSource (a.source);
  reg.setInputTarget (scan);
  reg.setCorrespondences (corr);
  pcl::PolygonMesh out;
  reg.align (out);
}

/** The benchmark's `arms_crossed, complete, sigma 5 mm` case (seed 121) and its extrema
  * correspondences against the template samples of armsRaised, built once for the tests below. */
struct CrossedArms
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr scan;
  Eigen::MatrixX3d truth;
  std::shared_ptr<registration::ExtremaCorrespondenceEstimation<pcl::PointXYZ, pcl::PointXYZ>> est;
  pcl::Correspondences all;
  std::vector<int> labels;  // Extremity per correspondence, -1 = extension
};

const CrossedArms&
crossedArms ()
{
  static const CrossedArms c = [] {
    CrossedArms x;
    const test::PresetScan s = test::simulatedPresetScan ("arms_crossed", "complete", 121, 0.005);
    x.scan = s.scan;
    x.truth = s.truth;
    const ArmsRaised& a = armsRaised ();  // the template, its bundle and samples
    x.est = std::make_shared<registration::ExtremaCorrespondenceEstimation<pcl::PointXYZ, pcl::PointXYZ>> ();
    const MeshSamples samples = sampleMeshUniform (a.tpl, 20000, 42);
    x.est->setSourceLocations (samples.locations);
    x.est->setInputSource (a.source);
    x.est->setInputTarget (x.scan);
    x.est->determineCorrespondences (x.all);
    x.labels = x.est->getCorrespondenceLabels ();
    return x;
  }();
  return c;
}

/** Poses the template with these correspondences (rigid pre-alignment, the template's own
  * body: doc/posing.md "Scale of the pre-alignment") and checks the labelled pairs kept, both
  * hand tips and the vertex error. */
void
poseAndCheckHands (const pcl::CorrespondencesPtr& corr, int expected_labelled)
{
  const ArmsRaised& a = armsRaised ();
  registration::NonRigidGradientFlowRegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
  poseTemplate (a.scan, corr, reg);
  ASSERT_TRUE (reg.hasConverged ()) << reg.getErrorMessage ();
  const Eigen::MatrixX3d& posed = reg.getPosedTemplate ().vertices;

  // The labelled extremities carry distance 0 and must survive the residual rejection.
  int kept_extremities = 0;
  for (const auto& c : reg.getCorrespondences ())
    kept_extremities += c.distance == 0.0f;
  EXPECT_EQ (kept_extremities, expected_labelled);

  // Each hand tip (the simulator's named vertex) within 10 % of the height (17 cm) of its truth:
  // the correspondence stage puts the hand pairs within 5 % of the height (its own test), and a
  // hand left behind is a forearm (25+ cm) away.
  for (int v : {a.named.left_hand, a.named.right_hand})
    std::printf ("hand vertex %d: %.1f mm from its truth\n", v, 1000.0 * (posed.row (v) - a.truth.row (v)).norm ());
  for (int v : {a.named.left_hand, a.named.right_hand})
    EXPECT_LT ((posed.row (v) - a.truth.row (v)).norm (), 0.1 * a.height) << "hand vertex " << v;

  // Roll search (doc/posing.md "Roll search"): without it one hand of this case ends turned 67
  // degrees about its forearm (rigid fit of its vertices to the truth; the surface fit cannot see
  // it), which the search must find: at least one region turned, and at most the two hands (the
  // feet and the head are not turned in this pose).
  const auto& searches = reg.getResult ().roll_searches;
  EXPECT_EQ (searches.size (), static_cast<std::size_t> (expected_labelled));
  EXPECT_GE (reg.getResult ().turned_regions, 1);
  EXPECT_LE (reg.getResult ().turned_regions, 2);
  const auto& limb = reg.getResult ().limb_search;
  std::printf ("limb search: %d unexplained points, %d starts, score %.4f -> %.4f, placed %d\n", limb.unexplained_points,
               limb.starts, limb.score_current, limb.score_best, static_cast<int> (limb.placed));
  // Missing-limb search (doc/posing.md "Missing limb search"): none with five labelled (it costs
  // nothing then); with the right foot's label removed it searches the right leg, which its
  // extension pairs and the cloud have posed right here, so it must keep it.
  if (expected_labelled == 5)
    EXPECT_EQ (limb.starts, 0);
  else
    EXPECT_FALSE (limb.placed);

  // Vertex error: the rigid pre-alignment alone leaves the whole pose change; posing must remove
  // at least three quarters of it (as on ama_bouncing in test_gradient_flow).
  const Eigen::Matrix4d T = reg.getFinalTransformation ().cast<double> ();
  const Eigen::MatrixX3d rigid =
      (a.tpl.vertices * T.block<3, 3> (0, 0).transpose ()).rowwise () + T.block<3, 1> (0, 3).transpose ();
  const double rigid_rms = std::sqrt ((rigid - a.truth).rowwise ().squaredNorm ().mean ());
  const double posed_rms = std::sqrt ((posed - a.truth).rowwise ().squaredNorm ().mean ());
  std::printf ("vertex RMS: rigid pre-alignment %.1f mm, posed %.1f mm\n", 1000.0 * rigid_rms, 1000.0 * posed_rms);
  EXPECT_LT (posed_rms, 0.25 * rigid_rms) << "rigid " << rigid_rms << " posed " << posed_rms;
}

/** Poses the template to the crossed-arms scan with corr after checking that exactly
  * expected_labelled of its pairs are labelled (distance 0); fatal failures end the caller's test
  * when called in ASSERT_NO_FATAL_FAILURE. */
void
poseCrossedArms (const pcl::CorrespondencesPtr& corr, int expected_labelled,
                 registration::NonRigidGradientFlowRegistration<pcl::PointXYZ, pcl::PointXYZ>& reg)
{
  int labelled = 0;
  for (const auto& c : *corr)
    labelled += c.distance == 0.0f;
  ASSERT_EQ (labelled, expected_labelled);
  poseTemplate (crossedArms ().scan, corr, reg);
  ASSERT_TRUE (reg.hasConverged ()) << reg.getErrorMessage ();
}

} // namespace

TEST (NonRigidGradientFlowRegistration, RaisesBothArmsOfTheDefaultTemplate)
{
  const ArmsRaised& a = armsRaised ();
  ASSERT_GE (a.corr->size (), 5u) << a.message;
  poseAndCheckHands (a.corr, 5);
}

TEST (NonRigidGradientFlowRegistration, RaisesBothArmsWithFourLabelledExtremities)
{
  // A partial labelling (ExtremaParameters::allow_one_missing): the right foot's labelled pair is
  // gone, four pairs keep distance 0. The rejection must keep exactly those four, and the
  // creeping stop must wait for those four only ("once every labelled extremity is within the
  // rejection threshold"): the hands are what matters here and are both still labelled.
  const ArmsRaised& a = armsRaised ();
  ASSERT_GE (a.corr->size (), 5u) << a.message;
  ASSERT_EQ (a.labels.size (), a.corr->size ());
  pcl::CorrespondencesPtr four (new pcl::Correspondences);
  for (std::size_t j = 0; j < a.corr->size (); ++j)
    if (a.labels[j] != static_cast<int> (registration::Extremity::kRightFoot))
      four->push_back ((*a.corr)[j]);
  ASSERT_EQ (four->size (), a.corr->size () - 1);
  poseAndCheckHands (four, 4);
}

TEST (NonRigidGradientFlowRegistration, PlacesTheMissingHandOfCrossedArms)
{
  // The benchmark's `arms_crossed, complete, sigma 5 mm` case (seed 121): the right hand is tucked
  // under the left arm, touching the body, so it is no geodesic extremity and the labelling is
  // partial (its label withheld here if the correspondence stage ever finds it). Without the
  // missing-limb search (doc/posing.md "Missing limb search") the wrong extension pairs pulled the
  // right arm up beside the head: the hand tip 635 mm from its truth, vertex mean 87.5 mm.
  const CrossedArms& x = crossedArms ();
  const ArmsRaised& a = armsRaised ();  // the template's height and named vertices
  ASSERT_GE (x.all.size (), 4u) << x.est->getMessage ();
  pcl::CorrespondencesPtr corr (new pcl::Correspondences);
  for (std::size_t j = 0; j < x.all.size (); ++j)
    if (x.labels[j] != static_cast<int> (registration::Extremity::kRightHand))
      corr->push_back (x.all[j]);
  registration::NonRigidGradientFlowRegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
  ASSERT_NO_FATAL_FAILURE (poseCrossedArms (corr, 4, reg));
  const auto& search = reg.getResult ().limb_search;
  std::printf ("limb search: %d unexplained points, %d starts, score %.4f -> %.4f, placed %d\n", search.unexplained_points,
               search.starts, search.score_current, search.score_best, static_cast<int> (search.placed));
  EXPECT_TRUE (search.placed);
  const Eigen::MatrixX3d& posed = reg.getPosedTemplate ().vertices;
  const double hand_error = (posed.row (a.named.right_hand) - x.truth.row (a.named.right_hand)).norm ();
  const double vertex_mean = (posed - x.truth).rowwise ().norm ().mean ();
  std::printf ("right hand tip %.1f mm from its truth, vertex mean %.1f mm\n", 1000.0 * hand_error, 1000.0 * vertex_mean);
  // The hand within 10 % of the height of its truth (the bound of the raised hands above; without
  // the search it ends about 38 % off), and the pose under the failure line of 30 mm vertex
  // mean.
  EXPECT_LT (hand_error, 0.1 * a.height);
  EXPECT_LT (vertex_mean, 0.030);
}

TEST (NonRigidGradientFlowRegistration, PlacesBothMissingHandsOfCrossedArms)
{
  // Two extremities missing (doc/posing.md "Two missing limbs"): the benchmark's crossed arms at
  // sigma 5 mm (seed 121) with both hands' labels withheld, and the extension redone from the three
  // left (head, feet), as the correspondence stage extends a three-labelling. Without the two-limb
  // search (and with the arms' pairs kept) both hands end a third of a metre or more off.
  const CrossedArms& x = crossedArms ();
  const ArmsRaised& a = armsRaised ();  // the template's height and named vertices
  ASSERT_GE (x.all.size (), 4u) << x.est->getMessage ();
  // The three-labelled extension: each extended template node matched again by its distances to
  // the head and the feet only.
  const registration::ExtremaMatcher& matcher = x.est->getMatcher ();
  registration::LabelledBody three = matcher.getScanBody ();
  three.node[static_cast<std::size_t> (registration::Extremity::kLeftHand)] = -1;
  three.node[static_cast<std::size_t> (registration::Extremity::kRightHand)] = -1;
  std::vector<int> template_nodes, scan_nodes;
  std::vector<double> residual;
  for (std::size_t j = 0; j < x.all.size (); ++j)
    if (x.labels[j] < 0)
      template_nodes.push_back (matcher.getTemplateAnalysis ().graph.node_of_point[static_cast<std::size_t> (x.all[j].index_query)]);
  registration::matchByDescriptor (matcher.getTemplateBody (), three, matcher.getScanExtremities ().scale, template_nodes, scan_nodes,
                                   residual);
  pcl::CorrespondencesPtr corr (new pcl::Correspondences);
  for (std::size_t j = 0, k = 0; j < x.all.size (); ++j)
    if (x.labels[j] < 0)
    {
      pcl::Correspondence c = x.all[j];
      c.index_match = matcher.getScanAnalysis ().graph.representative[static_cast<std::size_t> (scan_nodes[k])];
      c.distance = static_cast<float> (residual[k++]);
      corr->push_back (c);
    }
    else if (x.labels[j] != static_cast<int> (registration::Extremity::kLeftHand) &&
             x.labels[j] != static_cast<int> (registration::Extremity::kRightHand))
      corr->push_back (x.all[j]);
  registration::NonRigidGradientFlowRegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
  ASSERT_NO_FATAL_FAILURE (poseCrossedArms (corr, 3, reg));
  // Posed with the arms' pairs kept and dropped (HypothesisPolicy::limb_pairs_dropped);
  // this extension puts pairs on the arms (three distances: left and right confused), so the
  // better fit must be the pose without them (with them the arms end 166-391 mm off, 64.0 mm).
  const auto& fits = reg.getHypothesisFits ();
  ASSERT_EQ (fits.size (), 1u);  // one set: both poses are of the same hypothesis (tools index them)
  EXPECT_TRUE (fits.front ().limb_pairs_dropped);
  const auto& searches = reg.getResult ().limb_searches;
  int placed = 0;
  for (const auto& s : searches)
  {
    std::printf ("limb search: %d unexplained points, score %.4f -> %.4f, placed %d\n", s.unexplained_points, s.score_current,
                 s.score_best, static_cast<int> (s.placed));
    placed += s.placed;
  }
  // Both arms placed by the search (the second one after the first has been fitted).
  EXPECT_EQ (placed, 2);
  const Eigen::MatrixX3d& posed = reg.getPosedTemplate ().vertices;
  for (int v : {a.named.left_hand, a.named.right_hand})
  {
    const double e = (posed.row (v) - x.truth.row (v)).norm ();
    std::printf ("hand vertex %d: %.1f mm from its truth\n", v, 1000.0 * e);
    // Within 10 % of the height of its truth, the bound of the one missing hand above (a hand left
    // on the wrong arm or beside the head is 35-40 % off).
    EXPECT_LT (e, 0.1 * a.height) << "hand vertex " << v;
  }
  const double vertex_mean = (posed - x.truth).rowwise ().norm ().mean ();
  std::printf ("vertex mean %.1f mm\n", 1000.0 * vertex_mean);
  EXPECT_LT (vertex_mean, 0.030);  // the failure line
}

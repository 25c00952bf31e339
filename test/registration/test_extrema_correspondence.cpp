// ExtremaCorrespondenceEstimation on real bodies with exact ground truth (MIT AMA "bouncing":
// vertex i of source.obj lands on vertex i of whole_target.obj) and on the Kinect frame that
// shows only head to chest (must be refused).
#include <gtest/gtest.h>

#include "shared_data.h"

#include <autopose/common/cloud_io.h>
#include <autopose/common/mesh_io.h>
#include <autopose/registration/correspondence_rejection_extrema.h>
#include <autopose/registration/extrema_correspondence_estimation.h>
#include <autopose/registration/extrema_noise.h>
#include <autopose/features/spectral_embedding.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <string>

using autopose::registration::Extremity;
using autopose::registration::extremityName;
using Estimation = autopose::registration::ExtremaCorrespondenceEstimation<pcl::PointXYZ, pcl::PointXYZ>;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

const std::string kData = AUTOPOSE_DATA_DIR;

struct Bodies
{
  Cloud::Ptr source;
  Cloud::Ptr target;
  double height = 0.0;  // of the target, along Y (both bodies are upright, Y up)
};

const Bodies&
bouncing ()
{
  static Bodies b = [] {
    Bodies out;
    out.source = autopose::verticesToCloud (autopose::loadMesh (kData + "/ama_bouncing/source.obj"));
    out.target = autopose::verticesToCloud (autopose::loadMesh (kData + "/ama_bouncing/whole_target.obj"));
    float lo = 1e9f, hi = -1e9f;
    for (const auto& p : *out.target) {
      lo = std::min (lo, p.y);
      hi = std::max (hi, p.y);
    }
    out.height = hi - lo;
    return out;
  }();
  return b;
}

Cloud::Ptr
transformed (const Cloud& in, const Eigen::Matrix3f& linear, const Eigen::Vector3f& t)
{
  Cloud::Ptr out (new Cloud (in));
  for (auto& p : *out)
    p.getVector3fMap () = linear * p.getVector3fMap () + t;
  return out;
}

// Distance (fraction of height) between the scan point labelled e and where the template's
// extremity truth_of_e lands (vertex i -> i).
double
labelError (Estimation& est, const Cloud& target_truth, Extremity e, Extremity truth_of_e, double height)
{
  const int s = est.getSourceExtremities ().index[static_cast<int> (truth_of_e)];
  const int t = est.getTargetExtremities ().index[static_cast<int> (e)];
  if (s < 0 || t < 0)
    return 1e9;
  return ((*est.getInputTarget ())[t].getVector3fMap () - target_truth[s].getVector3fMap ()).norm () / height;
}

} // namespace

TEST (ExtremaCorrespondence, BouncingAllFiveLabelledWithinFivePercent)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const Bodies& b = bouncing ();
  Estimation est;
  est.setInputSource (b.source);
  est.setInputTarget (b.target);
  pcl::Correspondences corr;
  est.determineCorrespondences (corr);
  ASSERT_TRUE (est.getTargetExtremities ().complete) << est.getMessage ();
  EXPECT_TRUE (est.getMissingExtremities ().empty ());
  // The criterion: 5 % of body height (about 9 cm: smaller than a hand or foot, so a
  // wrong limb or a wrong side is always caught).
  for (int e = 0; e < 5; ++e)
    EXPECT_LT (labelError (est, *b.target, static_cast<Extremity> (e), static_cast<Extremity> (e), b.height), 0.05)
        << extremityName (e);
  // About 60 correspondences, the first five the labelled extremities.
  ASSERT_EQ (corr.size (), 60u);
  ASSERT_EQ (est.getCorrespondenceLabels ().size (), corr.size ());
  for (int e = 0; e < 5; ++e)
    EXPECT_EQ (est.getCorrespondenceLabels ()[e], e);
  EXPECT_GT (est.getConfidence (), 0.0);
  EXPECT_LE (est.getConfidence (), 1.0);
  // Extended pairs: the median must stay on the right body part. Limb segments are 15-25 % of
  // height long, so a median error of 10 % means most pairs are on their own segment.
  std::vector<double> err;
  for (const auto& c : corr)
    err.push_back (((*b.target)[c.index_match].getVector3fMap () - (*b.target)[c.index_query].getVector3fMap ()).norm () /
                   b.height);
  std::nth_element (err.begin (), err.begin () + err.size () / 2, err.end ());
  EXPECT_LT (err[err.size () / 2], 0.10);
}

TEST (ExtremaCorrespondence, PaperEmbeddingFitAgreesOnBouncing)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const Bodies& b = bouncing ();
  auto embed = [] (const Cloud& c) {
    const Eigen::MatrixX3d p = autopose::cloudToPoints (c);
    return autopose::computeSpectralEmbedding (p, autopose::registration::noiseAdaptedEmbeddingParameters (p)).gps;
  };
  Estimation est;
  est.setInputSource (b.source);
  est.setInputTarget (b.target);
  est.setSourceEmbedding (embed (*b.source));
  est.setTargetEmbedding (embed (*b.target));
  pcl::Correspondences corr;
  est.determineCorrespondences (corr);
  ASSERT_TRUE (est.getTargetExtremities ().complete) << est.getMessage ();
  // The labelling is right (ground truth, first test); the paper's rule, the best of the 4! limb
  // assignments with the best orthogonal map, must then keep its hands and feet: the best of the
  // 20 assignments that take a hand for a foot fits worse than the best of the 4 that do not.
  const auto& t = est.getTargetExtremities ();
  ASSERT_TRUE (std::isfinite (t.embedding_error)) << "embedding rows missing at an extremity";
  EXPECT_LT (t.embedding_error, t.embedding_other_error);
  for (int e = 0; e < 5; ++e)
    EXPECT_LT (labelError (est, *b.target, static_cast<Extremity> (e), static_cast<Extremity> (e), b.height), 0.05)
        << extremityName (e);
}

TEST (ExtremaCorrespondence, MirroredTargetLabelledByItsOwnLeft)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const Bodies& b = bouncing ();
  Eigen::Matrix3f mirror = Eigen::Matrix3f::Identity ();
  mirror (0, 0) = -1.0f;
  Cloud::Ptr mirrored = transformed (*b.target, mirror, Eigen::Vector3f::Zero ());
  Estimation est;
  est.setInputSource (b.source);
  est.setInputTarget (mirrored);
  pcl::Correspondences corr;
  est.determineCorrespondences (corr);
  ASSERT_TRUE (est.getTargetExtremities ().complete) << est.getMessage ();
  // In the mirror image the person's own left hand is the mirror of the original right hand:
  // a purely intrinsic method would keep the original labels and fail this.
  const Extremity swapped[5] = {Extremity::kHead, Extremity::kRightHand, Extremity::kLeftHand, Extremity::kRightFoot,
                                Extremity::kLeftFoot};
  for (int e = 0; e < 5; ++e)
    EXPECT_LT (labelError (est, *mirrored, static_cast<Extremity> (e), swapped[e], b.height), 0.05) << extremityName (e);
}

TEST (ExtremaCorrespondence, RigidMotionOfTargetChangesNothing)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const Bodies& b = bouncing ();
  const Eigen::Matrix3f r =
      (Eigen::AngleAxisf (2.1f, Eigen::Vector3f (0.3f, 1.0f, -0.2f).normalized ())).toRotationMatrix ();
  Cloud::Ptr moved = transformed (*b.target, r, Eigen::Vector3f (0.7f, -1.5f, 2.5f));
  Estimation a, m;
  a.setInputSource (b.source);
  a.setInputTarget (b.target);
  m.setInputSource (b.source);
  m.setInputTarget (moved);
  pcl::Correspondences ca, cm;
  a.determineCorrespondences (ca);
  m.determineCorrespondences (cm);
  ASSERT_TRUE (m.getTargetExtremities ().complete) << m.getMessage ();
  ASSERT_EQ (ca.size (), cm.size ());
  // Same labels at the same body places (points compared in the unmoved frame). Not bitwise: the
  // graph's voxel grid is axis-aligned, so nodes shift by up to one voxel (~2.5 cm, 1.5 % of
  // height); 3 % allows that on both ends.
  for (int e = 0; e < 5; ++e) {
    const int ia = a.getTargetExtremities ().index[e];
    const int im = m.getTargetExtremities ().index[e];
    EXPECT_LT (((*b.target)[ia].getVector3fMap () - (*b.target)[im].getVector3fMap ()).norm () / b.height, 0.03)
        << extremityName (e);
  }
}

TEST (ExtremaCorrespondence, Deterministic)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const Bodies& b = bouncing ();
  pcl::Correspondences c1, c2;
  for (pcl::Correspondences* c : {&c1, &c2}) {
    Estimation est;
    est.setInputSource (b.source);
    est.setInputTarget (b.target);
    est.determineCorrespondences (*c);
  }
  ASSERT_EQ (c1.size (), c2.size ());
  for (std::size_t i = 0; i < c1.size (); ++i) {
    EXPECT_EQ (c1[i].index_query, c2[i].index_query);
    EXPECT_EQ (c1[i].index_match, c2[i].index_match);
    EXPECT_EQ (c1[i].distance, c2[i].distance);
  }
}

TEST (ExtremaCorrespondence, KinectHeadToChestIsRefused)
{
  const std::string path = kData + "/kinect_person/person.pcd";
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj", "kinect_person/person.pcd");
  Estimation est;
  est.setInputSource (bouncing ().source);
  est.setInputTarget (autopose::loadCloud (path));
  pcl::Correspondences corr;
  est.determineCorrespondences (corr);
  EXPECT_TRUE (corr.empty ());
  EXPECT_FALSE (est.getTargetExtremities ().complete);
  // The frame shows no leg: both feet must be reported missing.
  const auto& missing = est.getMissingExtremities ();
  EXPECT_NE (std::find (missing.begin (), missing.end (), Extremity::kLeftFoot), missing.end ());
  EXPECT_NE (std::find (missing.begin (), missing.end (), Extremity::kRightFoot), missing.end ());
  EXPECT_FALSE (est.getMessage ().empty ());
}

TEST (ExtremaCorrespondence, EmptyAndTinyInputsGiveNothing)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  Estimation est;
  est.setInputSource (bouncing ().source);
  Cloud::Ptr tiny (new Cloud);
  tiny->push_back (pcl::PointXYZ (0, 0, 0));
  tiny->push_back (pcl::PointXYZ (1, 0, 0));
  est.setInputTarget (tiny);
  pcl::Correspondences corr;
  est.determineCorrespondences (corr);
  EXPECT_TRUE (corr.empty ());
  EXPECT_EQ (est.getMissingExtremities ().size (), 5u);
  // A source embedding of the wrong size is refused with a message, not a crash.
  est.setInputTarget (bouncing ().target);
  est.setSourceEmbedding (Eigen::MatrixXd::Zero (7, 3));
  est.determineCorrespondences (corr);
  EXPECT_TRUE (corr.empty ());
  EXPECT_NE (est.getMessage ().find ("embedding"), std::string::npos);
}

TEST (ExtremaCorrespondence, RejectorKeepsExtremitiesDropsOutliers)
{
  pcl::Correspondences in;
  for (int i = 0; i < 5; ++i)
    in.emplace_back (i, i, 0.0f);  // extremities
  for (int i = 5; i < 50; ++i)
    in.emplace_back (i, 100 + i, 0.02f * 0.02f);
  in.emplace_back (50, 300, 0.5f * 0.5f);   // far above 3 x median and the 0.05 floor
  in.emplace_back (51, 105, 0.03f * 0.03f); // duplicate scan point of pair 5 with a worse residual
  pcl::CorrespondencesPtr input (new pcl::Correspondences (in));
  autopose::registration::CorrespondenceRejectorExtremaResidual rej;
  rej.setInputCorrespondences (input);
  pcl::Correspondences out;
  rej.getCorrespondences (out);
  EXPECT_EQ (out.size (), 50u);
  for (const auto& c : out) {
    EXPECT_NE (c.index_query, 50);
    EXPECT_NE (c.index_query, 51);
  }
}

TEST (ExtremaCorrespondence, ReciprocalIsASubsetKeepingTheFive)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  const Bodies& b = bouncing ();
  Estimation est;
  est.setInputSource (b.source);
  est.setInputTarget (b.target);
  pcl::Correspondences all, reciprocal;
  est.determineCorrespondences (all);
  est.determineReciprocalCorrespondences (reciprocal);
  ASSERT_GE (reciprocal.size (), 5u);
  EXPECT_LE (reciprocal.size (), all.size ());
  for (int e = 0; e < 5; ++e) {
    EXPECT_EQ (reciprocal[e].index_query, all[e].index_query);
    EXPECT_EQ (reciprocal[e].index_match, all[e].index_match);
  }
  for (const auto& r : reciprocal)
    EXPECT_NE (std::find_if (all.begin (), all.end (),
                             [&r] (const pcl::Correspondence& c) {
                               return c.index_query == r.index_query && c.index_match == r.index_match;
                             }),
               all.end ());
}

TEST (ExtremaCorrespondence, NoiseEstimateOnANoisyPlane)
{
  // A 1 m square sampled on a 5 mm grid with Gaussian noise of sigma along the normal: the plane
  // residual of 20-neighbourhoods is sigma up to the fit's loss of 3 of ~21 degrees of freedom
  // (sqrt (18/21) = 0.93) and the median's sampling spread; 25 % covers both.
  for (double sigma : {0.002, 0.008}) {
    std::mt19937_64 rng (3);
    std::normal_distribution<double> n (0.0, sigma);
    Eigen::MatrixX3d p (200 * 200, 3);
    for (int i = 0; i < 200; ++i)
      for (int j = 0; j < 200; ++j)
        p.row (i * 200 + j) << i * 0.005, j * 0.005, n (rng);
    const auto est = autopose::registration::estimateNoise (p);
    EXPECT_NEAR (est.sigma, sigma, 0.25 * sigma);
    // The 20th neighbour on a 5 mm grid lies ~12.6 mm away in the plane (20 points in a disc of
    // 25 mm^2 each); the noise of both points adds sqrt (2) sigma across it.
    const double planar = 0.0126;
    EXPECT_GT (est.spacing, 0.9 * planar);
    EXPECT_LT (est.spacing, 1.1 * std::sqrt (planar * planar + 2.0 * sigma * sigma));
    // The guarantee of the adaptation: the widened radius spans three estimated sigmas.
    const auto par = autopose::registration::noiseAdaptedEmbeddingParameters (p);
    EXPECT_GE (par.radius_scale, 1.0);
    EXPECT_GE (par.radius_scale * est.spacing, 0.99 * 3.0 * est.sigma);
  }
}

TEST (ExtremaCorrespondence, NeighbourhoodRejectorDropsAPairOnTheWrongSide)
{
  // Template: a 5 x 5 grid of samples 0.2 apart on the front of a box (z = +0.1) and the same grid
  // on its back (z = -0.1); the scan is the template moved rigidly and scaled by 1.1. All pairs map
  // each sample to its own image except one front sample matched to its mirror on the back: it is
  // 0.2 x 1.1 off, the depth of the box. Its nearest template neighbours lie 0.2 away (four on the
  // front, one behind it); on the scan the wrong point is sqrt (2) x 0.2 x 1.1 from the front ones
  // (41 % disagreement) and 0 from the one behind (100 %): every one is above the 30 % default.
  Cloud::Ptr source (new Cloud), target (new Cloud);
  const Eigen::Matrix3f r = Eigen::AngleAxisf (0.8f, Eigen::Vector3f (0.2f, 1.0f, 0.1f).normalized ()).toRotationMatrix ();
  for (float z : {0.1f, -0.1f})
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j) {
        const Eigen::Vector3f p (0.2f * i, 0.2f * j, z);
        pcl::PointXYZ a, b;
        a.getVector3fMap () = p;
        b.getVector3fMap () = 1.1f * (r * p) + Eigen::Vector3f (1.0f, 2.0f, 3.0f);
        source->push_back (a);
        target->push_back (b);
      }
  pcl::CorrespondencesPtr in (new pcl::Correspondences);
  for (int i = 0; i < 50; ++i)
    in->emplace_back (i, i, i < 2 ? 0.0f : 0.001f);  // the first two stand for labelled extremities
  const int wrong = 12;                            // centre of the front grid
  (*in)[wrong].index_match = wrong + 25;           // its mirror on the back
  autopose::registration::CorrespondenceRejectorExtremaNeighbourhood rej;
  rej.setInputSource<pcl::PointXYZ> (source);
  rej.setInputTarget<pcl::PointXYZ> (target);
  rej.setInputCorrespondences (in);
  pcl::Correspondences out;
  rej.getCorrespondences (out);
  // The wrong pair is rejected; the exact ones (disagreement 0 up to float rounding) are kept,
  // except at most the wrong pair's neighbours, for which one of four distances is wrong (the
  // median of four ignores one outlier).
  for (const auto& c : out)
    EXPECT_NE (c.index_query, wrong);
  EXPECT_EQ (out.size (), 49u);
  EXPECT_EQ (out[0].index_query, 0);
  EXPECT_EQ (out[1].index_query, 1);
}

TEST (ExtremaCorrespondence, TargetInAnotherUnitIsLabelledAtItsScale)
{
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj");
  // The target shrunk 10x (like bodies_apose/13.obj, 0.17 units tall): more than 5x off the
  // template's size, so it is taken to be in another unit. The scale is exactly 0.1 and the labels
  // must be the same body places as on the unscaled target (ground truth, first test).
  const Bodies& b = bouncing ();
  Cloud::Ptr small = transformed (*b.target, 0.1f * Eigen::Matrix3f::Identity (), Eigen::Vector3f (0.5f, 0.0f, 0.0f));
  Estimation est;
  est.setInputSource (b.source);
  est.setInputTarget (small);
  pcl::Correspondences corr;
  est.determineCorrespondences (corr);
  ASSERT_TRUE (est.getTargetExtremities ().complete) << est.getMessage ();
  // The fitted scale of a 10x smaller copy: 0.1 up to the pose's geodesic mismatch (a few %).
  EXPECT_NEAR (est.getTargetExtremities ().scale, 0.1, 0.01);
  // Point indices are those of the unscaled target: compare there.
  for (int e = 0; e < 5; ++e) {
    const int s = est.getSourceExtremities ().index[e];
    const int t = est.getTargetExtremities ().index[e];
    ASSERT_GE (t, 0);
    EXPECT_LT (((*b.target)[t].getVector3fMap () - (*b.target)[s].getVector3fMap ()).norm () / b.height, 0.05)
        << extremityName (e);
  }
}

// ama_bouncing_partial/color_mesh_0040 (a side view of the same person as the template, upright, Y up,
// standing on the floor): four strong candidates, both feet, the head and the near hand resting on the
// hip; the far hand is hidden. With allow_two_missing it is the head and both feet (doc/correspondence.md
// step 17). Ground truth from the scan's own geometry: the head is the top of the body and the feet
// its bottom, so each must lie within 5 % of the body's height (the criterion) of the scan's
// highest or lowest point. The hand on the hip, 0.85 m below the top, was taken for the head of a body
// 0.6 x the template's (fit 0.009) until the unlabelled candidates had to be within a hand's reach.
// The feet's two variants are the only ones (getSideHypotheses: masks 0 and 2 at most), and the
// feet-swapped variant is the same three points with the feet's labels exchanged.
TEST (ExtremaCorrespondence, SideViewWithAHandOnTheHipIsTheHeadAndFeet)
{
  const std::string path = kData + "/ama_bouncing_partial/color_mesh_0040.ply";
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/source.obj", "ama_bouncing/whole_target.obj", "ama_bouncing_partial/color_mesh_0040.ply");
  const Bodies& b = bouncing ();
  Cloud::Ptr scan = autopose::loadCloud (path);
  float lo = 1e9f, hi = -1e9f;
  for (const auto& p : *scan) {
    lo = std::min (lo, p.y);
    hi = std::max (hi, p.y);
  }
  const float height = hi - lo;
  ASSERT_GT (height, 1.0f);  // a standing person in metres
  Estimation est;
  autopose::registration::ExtremaParameters parameters = est.getParameters ();
  parameters.allow_two_missing = true;
  est.setParameters (parameters);
  est.setInputSource (b.source);
  est.setInputTarget (scan);
  pcl::Correspondences corr;
  est.determineCorrespondences (corr);
  const auto& r = est.getTargetExtremities ();
  ASSERT_TRUE (r.accepted || r.side_undecided) << est.getMessage ();
  ASSERT_EQ (r.missing.size (), 2u) << est.getMessage ();
  EXPECT_EQ (r.missing[0], Extremity::kLeftHand);
  EXPECT_EQ (r.missing[1], Extremity::kRightHand);
  ASSERT_GE (r.index[0], 0);
  EXPECT_LT (hi - (*scan)[r.index[0]].y, 0.05f * height) << "the head is not the top of the body";
  for (int e : {3, 4}) {
    ASSERT_GE (r.index[e], 0) << extremityName (e);
    EXPECT_LT ((*scan)[r.index[e]].y - lo, 0.05f * height) << extremityName (e) << " is not at the bottom";
  }
  EXPECT_NE (r.index[3], r.index[4]);
  // The feet's variants: both below the partial side gate, else the labelling alone; with every finite
  // margin admitted, exactly the feet's two (swapping two missing hands is no variant).
  const std::vector<int> masks = est.getSideHypotheses ();
  ASSERT_FALSE (masks.empty ());
  EXPECT_EQ (masks[0], 0);
  EXPECT_EQ (masks.size (), r.side_confidence < est.getParameters ().min_partial_side_confidence ? 2u : 1u);
  const std::vector<int> all = est.getSideHypotheses (std::numeric_limits<double>::max ());
  ASSERT_EQ (all.size (), 2u);
  EXPECT_EQ (all[0], 0);
  EXPECT_EQ (all[1], 2);
  const int head = r.index[0], left = r.index[3], right = r.index[4];
  pcl::Correspondences swapped;
  est.determineSideVariantCorrespondences (2, swapped);
  const auto& v = est.getTargetExtremities ();
  EXPECT_TRUE (v.accepted);
  EXPECT_EQ (v.index[0], head);
  EXPECT_EQ (v.index[3], right);
  EXPECT_EQ (v.index[4], left);
  ASSERT_GE (swapped.size (), 3u + 4u);  // the three, and the extension on the lower legs (two per leg at least)
  const std::vector<int>& labels = est.getCorrespondenceLabels ();
  EXPECT_EQ (std::count_if (labels.begin (), labels.end (), [] (int l) { return l >= 0; }), 3);

  // Off: refused, the same three named found.
  Estimation off;
  autopose::registration::ExtremaParameters no_three = off.getParameters ();
  no_three.allow_two_missing = false;
  off.setParameters (no_three);
  off.setInputSource (b.source);
  off.setInputTarget (scan);
  off.determineCorrespondences (corr);
  EXPECT_TRUE (corr.empty ());
  EXPECT_NE (off.getMessage ().find ("found: head left_foot right_foot"), std::string::npos) << off.getMessage ();
}

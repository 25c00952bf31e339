// GPSEstimation as a pcl::Feature: output layout, indices, search surface, errors, PCD round trip.
#include <gtest/gtest.h>

#include "embedding_test_utils.h"

#include <autopose/features/gps_estimation.h>

#include <pcl/io/pcd_io.h>
#include <pcl/kdtree/kdtree_flann.h>

#include <cstdio>
#include <string>

using autopose::GPSEstimation;
using autopose::GPSSignature16;
using autopose::GPSSignature3;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
namespace t = autopose::test;

namespace {

Cloud::Ptr
toCloud (const Eigen::MatrixX3d& p)
{
  Cloud::Ptr c (new Cloud);
  for (Eigen::Index i = 0; i < p.rows (); ++i)
    c->push_back (pcl::PointXYZ (static_cast<float> (p (i, 0)), static_cast<float> (p (i, 1)),
                                 static_cast<float> (p (i, 2))));
  return c;
}

// Cylinder of length 6: three simple, well separated eigenvalues (see test_spectral_embedding).
const Eigen::MatrixX3d&
shape ()
{
  static const Eigen::MatrixX3d p = t::sampleCylinder (2000, 6.0, 0.5, 4);
  return p;
}

} // namespace

TEST (GPSEstimation, MatchesTheCoreRowForRow)
{
  const Cloud::Ptr cloud = toCloud (shape ());
  GPSEstimation<pcl::PointXYZ, GPSSignature3> gps;
  gps.setInputCloud (cloud);
  pcl::PointCloud<GPSSignature3> out;
  gps.compute (out);
  ASSERT_EQ (out.size (), cloud->size ());
  EXPECT_TRUE (out.is_dense);
  // The core on the same (float-rounded) coordinates.
  const autopose::SpectralEmbedding e = autopose::computeSpectralEmbedding (
      cloud->getMatrixXfMap (3, 4, 0).transpose ().cast<double> ());
  for (std::size_t i = 0; i < out.size (); ++i)
    for (int c = 0; c < 3; ++c)
      ASSERT_NEAR (out[i].gps[c], e.gps (i, c), 1e-6 * std::abs (e.gps (i, c)) + 1e-7);
  ASSERT_EQ (gps.getEigenvalues ().size (), 3);
  EXPECT_TRUE ((gps.getEigengaps ().array () > 0.0).all ());
  EXPECT_TRUE (gps.getNearDegeneratePairs ().empty ());  // cylinder gaps 4x and 2.25x
  EXPECT_EQ (gps.getEmbedding ().used_indices.size (), cloud->size ());
}

TEST (GPSEstimation, SixteenEigenpairsAndTrailingNaN)
{
  const Cloud::Ptr cloud = toCloud (shape ());
  GPSEstimation<pcl::PointXYZ, GPSSignature16> gps;
  EXPECT_EQ (gps.getNumberOfEigenpairs (), 16);
  gps.setInputCloud (cloud);
  pcl::PointCloud<GPSSignature16> out;
  gps.compute (out);
  ASSERT_EQ (out.size (), cloud->size ());
  for (int c = 0; c < 16; ++c)
    EXPECT_TRUE (std::isfinite (out[7].gps[c]));
  gps.setNumberOfEigenpairs (5);
  gps.compute (out);
  ASSERT_EQ (out.size (), cloud->size ());
  EXPECT_TRUE (std::isfinite (out[7].gps[4]));
  EXPECT_TRUE (std::isnan (out[7].gps[5]));
  EXPECT_EQ (gps.getEigenvalues ().size (), 5);
}

TEST (GPSEstimation, IndicesAndSearchSurface)
{
  const Cloud::Ptr cloud = toCloud (shape ());
  GPSEstimation<pcl::PointXYZ, GPSSignature3> gps;
  gps.setInputCloud (cloud);
  pcl::PointCloud<GPSSignature3> full;
  gps.compute (full);

  // Rows for a subset of indices are the same rows (the Laplacian is still on all points).
  pcl::IndicesPtr some (new pcl::Indices{5, 99, 1500});
  gps.setIndices (some);
  pcl::PointCloud<GPSSignature3> part;
  gps.compute (part);
  ASSERT_EQ (part.size (), 3u);
  for (int j = 0; j < 3; ++j)
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ (part[j].gps[c], full[(*some)[j]].gps[c]);

  // A separate input on the surface takes the rows of its nearest surface points.
  Cloud::Ptr queries (new Cloud);
  queries->push_back ((*cloud)[42]);
  queries->push_back ((*cloud)[1234]);
  GPSEstimation<pcl::PointXYZ, GPSSignature3> g2;
  g2.setInputCloud (queries);
  g2.setSearchSurface (cloud);
  pcl::PointCloud<GPSSignature3> q;
  g2.compute (q);
  ASSERT_EQ (q.size (), 2u);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ (q[0].gps[c], full[42].gps[c]);
    EXPECT_EQ (q[1].gps[c], full[1234].gps[c]);
  }
}

TEST (GPSEstimation, RadiusSearchFixesTheGraphRadius)
{
  const Cloud::Ptr cloud = toCloud (shape ());
  GPSEstimation<pcl::PointXYZ, GPSSignature3> gps;
  gps.setInputCloud (cloud);
  gps.setKSearch (0);
  gps.setRadiusSearch (0.3);
  pcl::PointCloud<GPSSignature3> out;
  gps.compute (out);
  ASSERT_EQ (out.size (), cloud->size ());
  EXPECT_DOUBLE_EQ (gps.getEmbedding ().radius, 0.3);
  EXPECT_DOUBLE_EQ (gps.getEmbedding ().kernel_width, 0.09 / 36.0);
}

TEST (GPSEstimation, ErrorsGiveEmptyOutputNotExceptions)
{
  GPSEstimation<pcl::PointXYZ, GPSSignature3> gps;
  pcl::PointCloud<GPSSignature3> out;
  gps.setInputCloud (toCloud (t::sampleSphere (10)));  // fewer points than neighbours
  out.resize (3);
  EXPECT_NO_THROW (gps.compute (out));
  EXPECT_TRUE (out.empty ());
  EXPECT_EQ (gps.getEigenvalues ().size (), 0);

  gps.setInputCloud (toCloud (shape ()));
  gps.setNumberOfEigenpairs (4);  // more than GPSSignature3 holds
  gps.compute (out);
  EXPECT_TRUE (out.empty ());
}

TEST (GPSEstimation, NonFinitePointsGetNaN)
{
  Cloud::Ptr cloud = toCloud (shape ());
  (*cloud)[10].x = std::numeric_limits<float>::quiet_NaN ();
  cloud->is_dense = false;
  GPSEstimation<pcl::PointXYZ, GPSSignature3> gps;
  gps.setInputCloud (cloud);
  pcl::PointCloud<GPSSignature3> out;
  gps.compute (out);
  ASSERT_EQ (out.size (), cloud->size ());
  EXPECT_FALSE (out.is_dense);
  EXPECT_TRUE (std::isnan (out[10].gps[0]));
  EXPECT_TRUE (std::isfinite (out[11].gps[0]));
}

TEST (GPSEstimation, SavesToPCDAndSupportsSignatureSearch)
{
  GPSEstimation<pcl::PointXYZ, GPSSignature3> gps;
  gps.setInputCloud (toCloud (shape ()));
  pcl::PointCloud<GPSSignature3>::Ptr out (new pcl::PointCloud<GPSSignature3>);
  gps.compute (*out);
  const std::string path = std::string (AUTOPOSE_BINARY_DIR) + "/test_gps_estimation.pcd";
  ASSERT_EQ (pcl::io::savePCDFileBinary (path, *out), 0);
  pcl::PointCloud<GPSSignature3> back;
  ASSERT_EQ (pcl::io::loadPCDFile (path, back), 0);
  ASSERT_EQ (back.size (), out->size ());
  for (int c = 0; c < 3; ++c)
    EXPECT_EQ (back[123].gps[c], (*out)[123].gps[c]);
  std::remove (path.c_str ());

  // KdTreeFLANN on the signature type (instantiated in autopose_features): a point is its own
  // nearest neighbour in signature space.
  pcl::KdTreeFLANN<GPSSignature3> tree;
  tree.setInputCloud (out);
  pcl::Indices idx;
  std::vector<float> d2;
  ASSERT_EQ (tree.nearestKSearch ((*out)[321], 1, idx, d2), 1);
  EXPECT_EQ (d2[0], 0.0f);
}

// loadCloud / saveCloudPCD: formats, NaN handling, bad files.

#include "test_helpers.h"

#include <autopose/common/cloud_downsampling.h>
#include <autopose/common/cloud_io.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/text_io.h>

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <limits>
#include <random>

using autopose::FileError;
using autopose::loadCloud;
namespace at = autopose::test;

namespace {

std::string
loadError (const std::string& path)
{
  try {
    loadCloud (path);
  }
  catch (const FileError& e) {
    return e.what ();
  }
  return "";
}

/** 4 x 3 organized cloud; the first column is NaN (3 of 12 points). */
pcl::PointCloud<pcl::PointXYZ>
organizedWithNaN ()
{
  pcl::PointCloud<pcl::PointXYZ> c (4, 3);
  const float nan = std::numeric_limits<float>::quiet_NaN ();
  for (std::uint32_t r = 0; r < 3; ++r)
    for (std::uint32_t col = 0; col < 4; ++col)
      c.at (col, r) = col == 0 ? pcl::PointXYZ (nan, nan, nan) : pcl::PointXYZ (col, r, 1.0f);
  c.is_dense = false;
  return c;
}

} // namespace

TEST (CloudIO, OrganizedPCDWithNaNsInEveryEncoding)
{
  const std::string dir = at::scratchDir ("cloud_io_pcd");
  const auto cloud = organizedWithNaN ();
  pcl::io::savePCDFileASCII (dir + "/a.pcd", cloud);
  pcl::io::savePCDFileBinary (dir + "/b.pcd", cloud);
  pcl::io::savePCDFileBinaryCompressed (dir + "/c.pcd", cloud);
  for (const char* name : {"/a.pcd", "/b.pcd", "/c.pcd"}) {
    const auto back = loadCloud (dir + name);
    EXPECT_EQ (back->size (), 9u) << name;  // 12 points, 3 NaN
    EXPECT_EQ (back->height, 1u) << name;
    EXPECT_TRUE (back->is_dense) << name;
    for (const auto& p : *back)
      EXPECT_GT (p.x, 0.0f) << name;
  }
}

TEST (CloudIO, OtherFormatsAndRoundTrip)
{
  const std::string dir = at::scratchDir ("cloud_io_formats");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (int i = 0; i < 5; ++i)
    cloud.push_back (pcl::PointXYZ (0.5f * i, 1.0f, -2.0f * i));
  pcl::io::savePLYFileBinary (dir + "/c.ply", cloud);
  pcl::io::savePLYFileASCII (dir + "/a.ply", cloud);
  autopose::saveCloudPCD (dir + "/r.pcd", cloud);
  for (const char* name : {"/c.ply", "/a.ply", "/r.pcd"}) {
    const auto back = loadCloud (dir + name);
    ASSERT_EQ (back->size (), 5u) << name;
    for (std::size_t i = 0; i < 5; ++i)
      EXPECT_EQ ((*back)[i].getVector3fMap (), cloud[i].getVector3fMap ()) << name << " point " << i;
  }
  // OBJ: vertices only, faces ignored; space- and tab-separated.
  at::writeText (dir + "/s.obj", "# cube corner\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  at::writeText (dir + "/t.obj", "v\t0\t0\t0\nv\t1\t0\t0\nv\t0\t1\t0\nf\t1\t2\t3\n");
  EXPECT_EQ (loadCloud (dir + "/s.obj")->size (), 3u);
  EXPECT_EQ (loadCloud (dir + "/t.obj")->size (), 3u);
  // XYZ text: comments, blank lines, commas and extra columns (normals, colour).
  at::writeText (dir + "/p.xyz", "# x y z nx ny nz\n\n1 2 3\n4,5,6\n7 8 9 0 0 1\n");
  const auto xyz = loadCloud (dir + "/p.xyz");
  ASSERT_EQ (xyz->size (), 3u);
  EXPECT_EQ ((*xyz)[2].getVector3fMap (), Eigen::Vector3f (7, 8, 9));
  at::writeText (dir + "/bad.xyz", "1 2 3\n1 2 oops\n");
  const std::string bad = loadError (dir + "/bad.xyz");
  EXPECT_NE (bad.find ("line 2"), std::string::npos) << bad;
  // A mesh format gives its (welded) vertices.
  autopose::saveMeshPLY (dir + "/cube.ply", at::cube ());
  EXPECT_EQ (loadCloud (dir + "/cube.ply")->size (), 8u);
  at::writeText (dir + "/cube.off", "OFF\n8 6 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
                                    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 1 2 6 5\n4 0 4 7 3\n");
  EXPECT_EQ (loadCloud (dir + "/cube.off")->size (), 8u);
  // A legacy VTK file of points only (no polygons) is a cloud, not an error.
  at::writeText (dir + "/points.vtk", "# vtk DataFile Version 3.0\npts\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n"
                                      "0 0 0 1 0 0 0 1 0\n");
  EXPECT_EQ (loadCloud (dir + "/points.vtk")->size (), 3u);
  // A cut OFF file gives an error or fewer points, never an abort (Assimp's post-processing
  // aborts on it; clouds read it without).
  at::writeText (dir + "/cut.off", "OFF\n8 6 0\n0 0 0\n1 0 0\n");
  try {
    EXPECT_LE (loadCloud (dir + "/cut.off")->size (), 2u);
  }
  catch (const FileError& e) {
    EXPECT_NE (std::string (e.what ()).find ("cut.off"), std::string::npos) << e.what ();
  }
}

TEST (CloudIO, NaNOnlyEmptyAndWrongExtension)
{
  const std::string dir = at::scratchDir ("cloud_io_bad");
  pcl::PointCloud<pcl::PointXYZ> nan_only (3, 2);
  for (auto& p : nan_only)
    p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN ();
  nan_only.is_dense = false;
  pcl::io::savePCDFileBinary (dir + "/nan.pcd", nan_only);
  const std::string nan = loadError (dir + "/nan.pcd");
  EXPECT_NE (nan.find ("NaN"), std::string::npos) << nan;
  EXPECT_NE (nan.find ("nan.pcd"), std::string::npos) << nan;

  at::writeText (dir + "/empty.pcd", "");
  EXPECT_NE (loadError (dir + "/empty.pcd").find ("empty"), std::string::npos);
  at::writeText (dir + "/empty.xyz", "# nothing\n\n");
  EXPECT_NE (loadError (dir + "/empty.xyz").find ("no points"), std::string::npos);
  at::writeText (dir + "/cloud.las", "1 2 3\n");
  const std::string ext = loadError (dir + "/cloud.las");
  EXPECT_NE (ext.find ("unknown point cloud extension '.las'"), std::string::npos) << ext;
  EXPECT_NE (ext.find (".pcd"), std::string::npos) << "should say what would be right: " << ext;
  EXPECT_NE (loadError (dir + "/missing.pcd").find ("no such file"), std::string::npos);
  at::writeText (dir + "/garbage.pcd", "hello\n");
  EXPECT_NE (loadError (dir + "/garbage.pcd"), "");
}

TEST (CloudIO, TruncatedBinaryPLYAndPCD)
{
  const std::string dir = at::scratchDir ("cloud_io_truncated");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (int i = 0; i < 1000; ++i)
    cloud.push_back (pcl::PointXYZ (0.001f * i, std::sin (0.01f * i), 1.0f));
  pcl::io::savePLYFileBinary (dir + "/full.ply", cloud);
  pcl::io::savePCDFileBinary (dir + "/full.pcd", cloud);
  pcl::io::savePCDFileBinaryCompressed (dir + "/fullc.pcd", cloud);
  autopose::saveMeshPLY (dir + "/mesh.ply", at::torus (40, 30));  // binary, with a face list
  for (const char* name : {"full.ply", "full.pcd", "fullc.pcd", "mesh.ply"}) {
    const std::string full = dir + "/" + name;
    const std::string ext = std::filesystem::path (full).extension ().string ();
    for (double fraction : {0.5, 0.99}) {
      const std::string cut = dir + "/cut" + ext;
      at::truncateCopy (full, cut, static_cast<std::uintmax_t> (fraction * std::filesystem::file_size (full)));
      const std::string error = loadError (cut);
      EXPECT_NE (error, "") << name << " cut at " << fraction << " was accepted";
      EXPECT_NE (error.find ("cut" + ext), std::string::npos) << error;
    }
  }
}

// voxelDownSample: the bisection keeps the finest tried leaf with at most target points, and the
// last two leaves differ by 2000^(1/4096) (0.2 %), so the count is within a few % below target
// (a 0.2 % leaf change moves a surface cloud's voxel count by ~0.4 %; 10 % leaves room for the
// grid's discreteness); the input is not modified and the result is the same on a second run.
TEST (CloudDownsampling, ReachesAboutTheTargetCount)
{
  pcl::PointCloud<pcl::PointXYZ> cloud;
  std::mt19937 rng (3);
  std::normal_distribution<float> gauss (0.0f, 1.0f);
  for (int i = 0; i < 120000; ++i)
  {
    // A unit sphere surface: a body-like 2-D point density.
    Eigen::Vector3f p (gauss (rng), gauss (rng), gauss (rng));
    p.normalize ();
    cloud.push_back (pcl::PointXYZ (p.x (), p.y (), p.z ()));
  }
  const pcl::PointXYZ first = cloud[0];
  const auto out = autopose::voxelDownSample (cloud, 20000);
  EXPECT_LE (out->size (), 20000u);
  EXPECT_GE (out->size (), 18000u);
  EXPECT_EQ (cloud.size (), 120000u);
  EXPECT_EQ (cloud[0].x, first.x);
  const auto again = autopose::voxelDownSample (cloud, 20000);
  ASSERT_EQ (again->size (), out->size ());
  EXPECT_EQ ((*again)[0].x, (*out)[0].x);
  EXPECT_TRUE (autopose::voxelDownSample (cloud, 0)->empty ());
}

TEST (TextIO, WrittenWholeOrNotAtAll)
{
  const std::string dir = at::scratchDir ("text_io");
  const std::string path = dir + "/corr.txt";
  const std::string text = "# header\n1 2 head\n3 4 ext\n";
  autopose::saveTextFile (path, text);
  std::ifstream in (path, std::ios::binary);
  std::stringstream back;
  back << in.rdbuf ();
  EXPECT_EQ (back.str (), text);
  // A folder that does not exist: FileError naming the file, and nothing left behind (no
  // temporary file either).
  const std::string missing = dir + "/no_such_folder/corr.txt";
  try {
    autopose::saveTextFile (missing, text);
    ADD_FAILURE () << "no error for " << missing;
  }
  catch (const autopose::FileError& e) {
    EXPECT_NE (std::string (e.what ()).find (missing), std::string::npos) << e.what ();
  }
  EXPECT_FALSE (std::filesystem::exists (dir + "/no_such_folder"));
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator (dir))
    files += entry.is_regular_file ();
  EXPECT_EQ (files, 1u) << "only corr.txt, no temporary file";
}

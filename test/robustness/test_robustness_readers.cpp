// Robustness of the readers and the shared input checks (issue 23): malformed headers and counts
// for every reader, truncation at many offsets, numeric field types, NaN/inf/huge/tiny
// coordinates, far outliers, several bodies. Every input is generated in the build folder.

#include "robustness_inputs.h"
#include "../common/shared_data.h"
#include "../common/test_helpers.h"

#include <autopose/common/body_components.h>
#include <autopose/common/cloud_io.h>
#include <autopose/common/coordinate_checks.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/mesh_validation.h>

#include <pcl/console/print.h>

#include <gtest/gtest.h>

#include <cstring>
#include <functional>

using namespace autopose;
using namespace autopose::test;

namespace {

/** The message of the autopose error f throws; fails the test when it throws nothing or another
  * kind (a std::bad_alloc or an out_of_range is a bug, not a refusal). */
std::string
refusal (const std::function<void ()>& f)
{
  try {
    f ();
  }
  catch (const FileError& e) {
    return e.what ();
  }
  catch (const InputError& e) {
    return e.what ();
  }
  catch (const std::exception& e) {
    ADD_FAILURE () << "not an autopose error: " << typeid (e).name () << ": " << e.what ();
    return "";
  }
  ADD_FAILURE () << "accepted";
  return "";
}

bool
selfDescribing (const std::string& path)
{
  const std::string ext = std::filesystem::path (path).extension ().string ();
  return ext == ".pcd" || ext == ".ply" || ext == ".off" || ext == ".vtk" || ext == ".stl";
}

bool
isMeshFile (const std::string& path)
{
  const std::string ext = std::filesystem::path (path).extension ().string ();
  return ext == ".ply" || ext == ".obj" || ext == ".off" || ext == ".vtk" || ext == ".stl";
}

class Quiet : public ::testing::Test
{
protected:
  void SetUp () override { pcl::console::setVerbosityLevel (pcl::console::L_ALWAYS); }
};

std::string
pcdHeader (const std::string& width, const std::string& height, const std::string& points, const std::string& data,
           const std::string& fields = "x y z", const std::string& size = "4 4 4", const std::string& type = "F F F")
{
  return "VERSION .7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " + type + "\nCOUNT 1 1 1\nWIDTH " + width +
         "\nHEIGHT " + height + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + points + "\nDATA " + data + "\n";
}

std::string
plyHeader (const std::string& format, const std::string& vertices, const std::string& faces)
{
  return "ply\nformat " + format + " 1.0\nelement vertex " + vertices +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " + faces +
         "\nproperty list uchar int vertex_indices\nend_header\n";
}

} // namespace

// Every reader, cut at 60 offsets (a dozen inside the header): a refusal naming the file, or for
// formats that cannot know their length (OBJ, XYZ) at most the points there are, all inside the
// body's box. A self-describing format (PCD, PLY, OFF, VTK, STL) is refused unless at most the
// last number is cut; a mesh with fewer triangles than the whole one is never a valid template.
TEST_F (Quiet, TruncationAtManyOffsetsIsRefusedOrReportedForEveryReader)
{
  const std::string dir = scratchDir ("robustness_truncation");
  const TriangleMesh body = bodyMesh ();
  const Eigen::Vector3d lo = body.vertices.colwise ().minCoeff ().transpose ().array () - 0.01;
  const Eigen::Vector3d hi = body.vertices.colwise ().maxCoeff ().transpose ().array () + 0.01;
  int trials = 0;
  for (const std::string& path : writeEveryFormat (dir)) {
    const std::string data = readAll (path);
    const std::size_t full = loadCloud (path)->size ();
    const std::string cut = path + ".cut" + std::filesystem::path (path).extension ().string ();
    std::vector<std::size_t> offsets;
    for (std::size_t o = 1; o < std::min<std::size_t> (data.size (), 240); o += 20)
      offsets.push_back (o);
    for (int k = 1; k < 48; ++k)
      offsets.push_back (data.size () * static_cast<std::size_t> (k) / 48);
    for (const std::size_t offset : offsets) {
      SCOPED_TRACE (path + " cut at " + std::to_string (offset) + " of " + std::to_string (data.size ()));
      ++trials;
      writeAll (cut, data.substr (0, offset));
      const bool near_end = offset + 16 >= data.size ();
      try {
        const auto cloud = loadCloud (cut);
        EXPECT_LE (cloud->size (), full);
        if (selfDescribing (path) && !near_end)
          ADD_FAILURE () << "a cut " << path << " was read (" << cloud->size () << " of " << full << " points)";
        for (const auto& p : *cloud)
          ASSERT_TRUE ((p.getVector3fMap ().cast<double> ().array () >= lo.array ()).all () &&
                       (p.getVector3fMap ().cast<double> ().array () <= hi.array ()).all ())
              << "garbage point " << p;
      }
      catch (const FileError& e) {
        EXPECT_NE (std::string (e.what ()).find (cut), std::string::npos) << e.what ();
      }
      catch (const InputError& e) {
        EXPECT_NE (std::string (e.what ()).find (cut), std::string::npos) << e.what ();
      }
      if (!isMeshFile (path))
        continue;
      try {
        const TriangleMesh mesh = loadMesh (cut);
        if (mesh.numFaces () < body.numFaces ()) {
          EXPECT_FALSE (validateMesh (mesh).isValidTemplate ()) << "a cut mesh passes for a template";
        }
      }
      catch (const FileError&) {
      }
      catch (const InputError&) {
      }
    }
  }
  EXPECT_GE (trials, 10 * 55);
}

// Counts a header promises that the file cannot hold: refused before anything is allocated.
TEST_F (Quiet, MalformedPCDHeadersAreRefusedNamingTheProblem)
{
  const std::string dir = scratchDir ("robustness_pcd_headers");
  const std::string body = "0.1 0.2 0.3\n0.2 0.3 0.4\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {pcdHeader ("4000000000", "1", "4000000000", "ascii") + body, "WIDTH is 4000000000"},
      {pcdHeader ("2", "1", "-5", "ascii") + body, "POINTS is '-5'"},
      {pcdHeader ("65536", "65536", "4294967296", "ascii") + body, "POINTS is 4294967296"},
      {pcdHeader ("65536", "32768", "2147483648", "binary") + body, "a reader can hold"},
      {pcdHeader ("1000", "1", "1000", "binary") + body, "truncated binary PCD"},
      {pcdHeader ("1000", "1", "1000", "ascii") + body, "cannot hold the 1000 points"},
      {pcdHeader ("2", "1", "3", "ascii") + body, "POINTS 3 but WIDTH x HEIGHT = 2"},
      {pcdHeader ("2", "1", "2", "text") + body, "DATA is 'text'"},
      {pcdHeader ("2", "1", "2", "ascii", "x y z", "4 4") + body, "as many entries"},
      {pcdHeader ("2", "1", "2", "ascii", "x y z", "4 4 3") + body, "SIZE 3"},
      {pcdHeader ("2", "1", "2", "ascii", "x y z", "4 4 4", "F F Q") + body, "TYPE Q"},
      {pcdHeader ("abc", "1", "2", "ascii") + body, "WIDTH is 'abc'"},
      {"VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ", "DATA line has no value"},
      {"VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEI", "no complete DATA line"},
      {"hello, world\n", "no complete DATA line"},
  };
  for (std::size_t i = 0; i < cases.size (); ++i) {
    const std::string path = dir + "/case" + std::to_string (i) + ".pcd";
    writeAll (path, cases[i].first);
    const std::string why = refusal ([&] { loadCloud (path); });
    EXPECT_NE (why.find (cases[i].second), std::string::npos) << "case " << i << ": " << why;
    EXPECT_NE (why.find (path), std::string::npos) << why;
  }
}

// A 4 GB claim from a small compressed file: refused from its size record, not by decompressing.
TEST_F (Quiet, CompressedPCDClaimingAHugeSizeIsRefusedFromItsSizeRecord)
{
  const std::string dir = scratchDir ("robustness_compressed");
  std::string text = pcdHeader ("100000000", "1", "100000000", "binary_compressed");
  const std::uint32_t sizes[2] = {4000, 1200000000u};
  text.append (reinterpret_cast<const char*> (sizes), sizeof (sizes));
  text.append (4000, 'x');
  writeAll (dir + "/huge.pcd", text);
  const std::string why = refusal ([&] { loadCloud (dir + "/huge.pcd"); });
  EXPECT_NE (why.find ("malformed compressed PCD"), std::string::npos) << why;
  // A consistent record whose data is not LZF: refused by PCL's decompression (no crash).
  text = pcdHeader ("10", "1", "10", "binary_compressed");
  const std::uint32_t small[2] = {40, 120};
  text.append (reinterpret_cast<const char*> (small), sizeof (small));
  text.append (40, '\xff');
  writeAll (dir + "/garbage.pcd", text);
  refusal ([&] { loadCloud (dir + "/garbage.pcd"); });
}

TEST_F (Quiet, MalformedPLYHeadersAreRefusedNamingTheProblem)
{
  const std::string dir = scratchDir ("robustness_ply_headers");
  const std::string data = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {plyHeader ("ascii", "4000000000", "1") + data, "element vertex is 4000000000"},
      {plyHeader ("ascii", "3", "-5") + data, "element face is '-5'"},
      {plyHeader ("binary_little_endian", "4000000000", "1") + data, "element vertex is 4000000000"},
      {plyHeader ("binary_little_endian", "100000", "1") + data, "truncated PLY"},
      {plyHeader ("ascii", "100000", "1") + data, "truncated PLY"},
      {plyHeader ("ascii", "x", "1") + data, "element vertex is 'x'"},
      {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n", "no end_header"},
  };
  for (std::size_t i = 0; i < cases.size (); ++i) {
    const std::string path = dir + "/case" + std::to_string (i) + ".ply";
    writeAll (path, cases[i].first);
    for (const bool as_mesh : {false, true}) {
      const std::string why = refusal ([&] { as_mesh ? static_cast<void> (loadMesh (path)) : static_cast<void> (loadCloud (path)); });
      EXPECT_NE (why.find (cases[i].second), std::string::npos) << "case " << i << (as_mesh ? " mesh: " : " cloud: ") << why;
    }
  }
}

// x, y, z stored as double, uint16 or int32 are read as numbers, not as zeros.
// A cell whose vertex count disagrees with the list (the fuzzer's bit flip "3" -> "1") made VTK 9.1
// read past its buffer: the cell list is walked before VTK sees it.
TEST_F (Quiet, VTKCellListsThatDisagreeWithTheirHeaderAreRefused)
{
  const std::string dir = scratchDir ("robustness_vtk_cells");
  const std::string good = vtkText (bodyMesh ());
  const std::size_t cells = good.find ("POLYGONS");
  const std::string flipped = dir + "/flipped.vtk", far = dir + "/far_index.vtk";
  std::string text = good;
  text[text.find ("\n3 ", cells + 600) + 1] = '1';
  writeAll (flipped, text);
  text = good;
  text.insert (text.find ("\n3 ", cells) + 3, "9999");  // before the first index of the first cell
  writeAll (far, text);
  EXPECT_NE (refusal ([&] { loadMesh (flipped); }).find ("a cell's vertex count is wrong"), std::string::npos);
  EXPECT_NE (refusal ([&] { loadCloud (flipped); }).find ("flipped.vtk"), std::string::npos);
  EXPECT_NE (refusal ([&] { loadMesh (far); }).find ("names point 9999"), std::string::npos) << refusal ([&] { loadMesh (far); });
}

TEST_F (Quiet, PCDAndPLYFieldsOfAnyNumericTypeAreRead)
{
  const std::string dir = scratchDir ("robustness_field_types");
  const std::vector<std::tuple<std::string, std::string, std::string>> types = {
      {"8 8 8", "F F F", "0.25 1.5 -0.125\n-0.25 0.5 0.125\n"},
      {"2 2 2", "U U U", "3 170 9\n1 12 2\n"},
      {"4 4 4", "I I I", "-30 170 9\n10 12 -2\n"}};
  for (const auto& [size, type, points] : types) {
    const std::string path = dir + "/typed_" + type.substr (0, 1) + ".pcd";
    writeAll (path, pcdHeader ("2", "1", "2", "ascii", "x y z", size, type) + points);
    const auto cloud = loadCloud (path);
    ASSERT_EQ (cloud->size (), 2u);
    std::istringstream expected (points);
    for (const auto& p : *cloud)
      for (int k = 0; k < 3; ++k) {
        double v;
        expected >> v;
        EXPECT_FLOAT_EQ (p.data[k], static_cast<float> (v)) << path;
      }
  }
  const std::string ply = dir + "/double.ply";
  writeAll (ply, "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\nproperty double z\n"
                 "end_header\n0.25 1.5 -0.125\n-0.25 0.5 0.125\n");
  const auto cloud = loadCloud (ply);
  ASSERT_EQ (cloud->size (), 2u);
  EXPECT_FLOAT_EQ ((*cloud)[0].y, 1.5f);
  EXPECT_FLOAT_EQ ((*cloud)[1].z, 0.125f);
}

// NaN is a sensor's "no return" and dropped; infinities, huge, tiny and collapsed bodies and a
// far outlier are refused by the one shared check, named, before any kd-tree sees them.
TEST_F (Quiet, ImplausibleCoordinatesAreRefusedByTheSharedCheck)
{
  const std::string dir = scratchDir ("robustness_coordinates");
  const pcl::PointCloud<pcl::PointXYZ> body = bodyCloud (3000);
  const auto variant = [&] (const std::string& name, const std::function<void (pcl::PointCloud<pcl::PointXYZ>&)>& change) {
    pcl::PointCloud<pcl::PointXYZ> c = body;
    change (c);
    const std::string path = dir + "/" + name + ".pcd";
    pcl::io::savePCDFileBinary (path, c);
    return path;
  };
  const std::string nan = variant ("nan", [] (auto& c) { c[7].x = std::numeric_limits<float>::quiet_NaN (); });
  EXPECT_EQ (loadCloud (nan)->size (), body.size () - 1);
  const std::vector<std::pair<std::string, std::string>> refused = {
      {variant ("inf", [] (auto& c) { c[11].y = std::numeric_limits<float>::infinity (); }), "point 11 has an infinite"},
      {variant ("times_1e30", [] (auto& c) { for (auto& p : c) p.getVector3fMap () *= 1e30f; }), "a coordinate reaches"},
      {variant ("float_max", [] (auto& c) { for (auto& p : c) p.getVector3fMap () *= 2e38f; }), "coordinate reaches"},
      {variant ("one_at_float_max", [] (auto& c) { c[5].x = 3.4e38f; }), "point 5 at (3.4e+38"},
      {variant ("times_1e-40", [] (auto& c) { for (auto& p : c) p.getVector3fMap () *= 1e-40f; }), "units across"},
      {variant ("one_spot", [] (auto& c) { for (auto& p : c) p = pcl::PointXYZ (1, 2, 3); }), "all its points are one point"},
      {variant ("outlier", [] (auto& c) { c[1234].x = 1e30f; }), "point 1234 at (1e+30"},
      {variant ("outlier_1km", [] (auto& c) { c[42].z = 1000.0f; }), "point 42 at"},
  };
  for (const auto& [path, expected] : refused) {
    const std::string why = refusal ([&] { loadCloud (path); });
    EXPECT_NE (why.find (expected), std::string::npos) << path << ": " << why;
    EXPECT_NE (why.find (path), std::string::npos) << why;
  }
  pcl::PointCloud<pcl::PointXYZ> single;
  single.push_back (pcl::PointXYZ (0, 0, 0));
  pcl::io::savePCDFileBinary (dir + "/single.pcd", single);
  EXPECT_NE (refusal ([&] { loadCloud (dir + "/single.pcd"); }).find ("units across"), std::string::npos);
  // Bodies in metres, centimetres and millimetres, a 0.17-unit body (bodies_apose/13.obj) pass.
  for (const float scale : {1.0f, 100.0f, 1000.0f, 0.1f}) {
    pcl::PointCloud<pcl::PointXYZ> c = body;
    for (auto& p : c)
      p.getVector3fMap () *= scale;
    EXPECT_NO_THROW (requirePlausibleCoordinates (c, "scaled body")) << scale;
  }
  // A mesh too: loadMesh runs the same check.
  TriangleMesh huge = bodyMesh ();
  huge.vertices *= 1e30;
  saveMeshPLY (dir + "/huge_mesh.ply", huge);
  EXPECT_NE (refusal ([&] { loadMesh (dir + "/huge_mesh.ply"); }).find ("coordinate reaches"), std::string::npos);
}

// Two people half a metre apart are two bodies; a hand cut off by a shadow or a stray cluster
// is not; a Gaussian blob is one piece (its shape is for the posing acceptance rule, not this).
TEST_F (Quiet, SeparateBodiesOfSimilarSizeAreCounted)
{
  pcl::PointCloud<pcl::PointXYZ> one = bodyCloud (6000, 1);
  EXPECT_EQ (findSeparateBodies (one).num_bodies, 1);
  EXPECT_TRUE (findSeparateBodies (one).message.empty ());

  pcl::PointCloud<pcl::PointXYZ> two = one;
  two += bodyCloud (6000, 2, Eigen::Vector3f (1.0f, 0.0f, 0.0f));  // 0.5 m gap between 0.5 m wide bodies
  const SeparateBodies found = findSeparateBodies (two);
  EXPECT_EQ (found.num_bodies, 2);
  EXPECT_NE (found.message.find ("the scan holds 2 separate bodies of similar size"), std::string::npos) << found.message;

  pcl::PointCloud<pcl::PointXYZ> with_piece = one;
  pcl::PointCloud<pcl::PointXYZ> hand = bodyCloud (400, 3, Eigen::Vector3f (0.8f, 0.0f, 0.0f));
  for (auto& p : hand)
    p.getVector3fMap () = Eigen::Vector3f (0.8f, 1.0f, 0.0f) + 0.1f * (p.getVector3fMap () - Eigen::Vector3f (0.8f, 0.85f, 0.0f));
  with_piece += hand;
  EXPECT_EQ (findSeparateBodies (with_piece).num_bodies, 1);

  std::mt19937 rng (4);
  std::normal_distribution<float> normal (0.0f, 0.3f);
  pcl::PointCloud<pcl::PointXYZ> blob;
  for (int i = 0; i < 8000; ++i)
    blob.push_back (pcl::PointXYZ (normal (rng), normal (rng), normal (rng)));
  EXPECT_EQ (findSeparateBodies (blob).num_bodies, 1);
}

// The real scans pass the shared coordinate check and are one body each: the checks refuse
// hostile input, not the data the method is for.
TEST_F (Quiet, RealScansArePlausibleAndOneBody)
{
  const std::vector<const char*> scans = {
      "ama_bouncing/target_pc.obj", "ama_bouncing_partial/color_mesh_0020.ply", "ama_bouncing_partial/color_mesh_0050.ply",
      "ama_bouncing_partial/color_mesh_0080.ply", "ama_jumping_noise/mesh_0011_target_densenoise03.obj",
      "ama_jumping_noise/mesh_0018_target_sparsenoise005.obj", "kinect_person/person.pcd", "single_view_capture/target.obj",
      "bodies_apose/13.obj", "bodies_apose/20.obj"};
  AUTOPOSE_SKIP_WITHOUT_DATA ("ama_bouncing/target_pc.obj", "kinect_person/person.pcd", "single_view_capture/target.obj");
  for (const char* scan : scans) {
    const std::string path = sharedDataPath (scan);
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud;
    ASSERT_NO_THROW (cloud = loadCloud (path)) << scan;
    const SeparateBodies bodies = findSeparateBodies (*cloud);
    EXPECT_EQ (bodies.num_bodies, 1) << scan << ": " << bodies.message;
  }
}

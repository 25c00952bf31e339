#pragma once
// Generated inputs for the robustness suite: a body-sized mesh and cloud, files of every format
// the readers take, and their hostile variants. Everything is written to the build folder.

#include "../common/synthetic_meshes.h"

#include <autopose/common/mesh_io.h>
#include <autopose/common/triangle_mesh.h>

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace autopose {
namespace test {

/** A closed body-sized mesh: an ellipsoid 0.5 x 1.7 x 0.3 m standing on y = 0 (icosphere, 1280
  * triangles). */
inline TriangleMesh
bodyMesh ()
{
  TriangleMesh mesh = icosphere (3);
  for (Eigen::Index i = 0; i < mesh.numVertices (); ++i)
    mesh.vertices.row (i) = Eigen::RowVector3d (0.25 * mesh.vertices (i, 0), 0.85 * mesh.vertices (i, 1) + 0.85,
                                                0.15 * mesh.vertices (i, 2));
  return mesh;
}

/** n points on that ellipsoid's surface, shifted by offset (seeded). */
inline pcl::PointCloud<pcl::PointXYZ>
bodyCloud (std::size_t n, unsigned seed = 1, const Eigen::Vector3f& offset = Eigen::Vector3f::Zero ())
{
  std::mt19937 rng (seed);
  std::normal_distribution<float> normal;
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3f d (normal (rng), normal (rng), normal (rng));
    d.normalize ();
    cloud.push_back (pcl::PointXYZ (0.25f * d.x () + offset.x (), 0.85f * d.y () + 0.85f + offset.y (),
                                    0.15f * d.z () + offset.z ()));
  }
  return cloud;
}

inline std::string
readAll (const std::string& path)
{
  std::ifstream in (path, std::ios::binary);
  return std::string ((std::istreambuf_iterator<char> (in)), std::istreambuf_iterator<char> ());
}

inline void
writeAll (const std::string& path, const std::string& text)
{
  std::ofstream out (path, std::ios::binary);
  out << text;
}

inline std::string
xyzText (const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::string& prefix = "")
{
  std::ostringstream s;
  s.precision (9);
  for (const auto& p : cloud)
    s << prefix << p.x << " " << p.y << " " << p.z << "\n";
  return s.str ();
}

inline std::string
offText (const TriangleMesh& m)
{
  std::ostringstream s;
  s.precision (9);
  s << "OFF\n" << m.numVertices () << " " << m.numFaces () << " 0\n";
  for (Eigen::Index i = 0; i < m.numVertices (); ++i)
    s << m.vertices (i, 0) << " " << m.vertices (i, 1) << " " << m.vertices (i, 2) << "\n";
  for (Eigen::Index f = 0; f < m.numFaces (); ++f)
    s << "3 " << m.faces (f, 0) << " " << m.faces (f, 1) << " " << m.faces (f, 2) << "\n";
  return s.str ();
}

inline std::string
objText (const TriangleMesh& m)
{
  std::ostringstream s;
  s.precision (9);
  for (Eigen::Index i = 0; i < m.numVertices (); ++i)
    s << "v " << m.vertices (i, 0) << " " << m.vertices (i, 1) << " " << m.vertices (i, 2) << "\n";
  for (Eigen::Index f = 0; f < m.numFaces (); ++f)
    s << "f " << m.faces (f, 0) + 1 << " " << m.faces (f, 1) + 1 << " " << m.faces (f, 2) + 1 << "\n";
  return s.str ();
}

inline std::string
vtkText (const TriangleMesh& m)
{
  std::ostringstream s;
  s.precision (9);
  s << "# vtk DataFile Version 3.0\nbody\nASCII\nDATASET POLYDATA\nPOINTS " << m.numVertices () << " double\n";
  for (Eigen::Index i = 0; i < m.numVertices (); ++i)
    s << m.vertices (i, 0) << " " << m.vertices (i, 1) << " " << m.vertices (i, 2) << "\n";
  s << "POLYGONS " << m.numFaces () << " " << 4 * m.numFaces () << "\n";
  for (Eigen::Index f = 0; f < m.numFaces (); ++f)
    s << "3 " << m.faces (f, 0) << " " << m.faces (f, 1) << " " << m.faces (f, 2) << "\n";
  return s.str ();
}

/** Binary STL (80-byte header, triangle count, 50 bytes per triangle). */
inline std::string
stlBinary (const TriangleMesh& m)
{
  std::string s (80, ' ');
  const std::uint32_t n = static_cast<std::uint32_t> (m.numFaces ());
  s.append (reinterpret_cast<const char*> (&n), 4);
  for (Eigen::Index f = 0; f < m.numFaces (); ++f) {
    float v[12] = {0, 0, 0};
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c)
        v[3 + 3 * k + c] = static_cast<float> (m.vertices (m.faces (f, k), c));
    s.append (reinterpret_cast<const char*> (v), sizeof (v));
    s.append (2, '\0');
  }
  return s;
}

/** A small BVH clip: a root with 6 channels, a two-joint chain per limb and an end site each,
  * frames frames of a seeded swing (what loadMotionClip reads through Assimp). */
inline std::string
bvhText (int frames = 12, unsigned seed = 1)
{
  std::ostringstream s;
  s << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n";
  const char* limbs[] = {"LeftLeg", "RightLeg", "LeftArm", "RightArm", "Head"};
  const double side[] = {1, -1, 1, -1, 0}, down[] = {-1, -1, 1, 1, 1};
  for (int l = 0; l < 5; ++l) {
    s << "  JOINT " << limbs[l] << "Upper\n  {\n    OFFSET " << 10 * side[l] << " " << 5 * down[l] << " 0\n"
      << "    CHANNELS 3 Zrotation Yrotation Xrotation\n    JOINT " << limbs[l] << "Lower\n    {\n      OFFSET 0 "
      << 40 * down[l] << " 0\n      CHANNELS 3 Zrotation Yrotation Xrotation\n      End Site\n      {\n        OFFSET 0 "
      << 40 * down[l] << " 0\n      }\n    }\n  }\n";
  }
  s << "}\nMOTION\nFrames: " << frames << "\nFrame Time: 0.033333\n";
  std::mt19937 rng (seed);
  std::uniform_real_distribution<double> angle (-30.0, 30.0);
  for (int f = 0; f < frames; ++f) {
    s << "0 90 " << f;
    for (int c = 0; c < 3 + 5 * 2 * 3; ++c)
      s << " " << angle (rng);
    s << "\n";
  }
  return s.str ();
}

/** Every reader's format, written from the body mesh (cloud formats from its vertices) into dir;
  * returns the paths. */
inline std::vector<std::string>
writeEveryFormat (const std::string& dir)
{
  const TriangleMesh mesh = bodyMesh ();
  const pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = verticesToCloud (mesh);
  std::vector<std::string> paths;
  const auto add = [&] (const std::string& name) { paths.push_back (dir + "/" + name); return paths.back (); };
  pcl::io::savePCDFileASCII (add ("body_ascii.pcd"), *cloud);
  pcl::io::savePCDFileBinary (add ("body_binary.pcd"), *cloud);
  pcl::io::savePCDFileBinaryCompressed (add ("body_compressed.pcd"), *cloud);
  saveMeshPLY (add ("body_binary.ply"), mesh, true);
  saveMeshPLY (add ("body_ascii.ply"), mesh, false);
  writeAll (add ("body.obj"), objText (mesh));
  writeAll (add ("body.xyz"), xyzText (*cloud));
  writeAll (add ("body.off"), offText (mesh));
  writeAll (add ("body.stl"), stlBinary (mesh));
  writeAll (add ("body.vtk"), vtkText (mesh));
  return paths;
}

} // namespace test
} // namespace autopose

// loadMesh / saveMeshPLY / weldVertices: round trips through every format, welding, bad files.

#include "test_helpers.h"

#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/mesh_validation.h>
#include <autopose/common/text_io.h>

#include <assimp/Exporter.hpp>
#include <assimp/scene.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

using autopose::FileError;
using autopose::loadMesh;
using autopose::TriangleMesh;
namespace at = autopose::test;

namespace {

/** The error message of loading path, "" when it loads. */
std::string
loadError (const std::string& path)
{
  try {
    loadMesh (path);
  }
  catch (const FileError& e) {
    return e.what ();
  }
  return "";
}

/** Exports mesh through Assimp (its writers are independent of our readers) in format id. */
void
exportWithAssimp (const TriangleMesh& mesh, const std::string& format, const std::string& path)
{
  aiScene scene;
  scene.mRootNode = new aiNode ();
  scene.mRootNode->mName = "root";
  scene.mMaterials = new aiMaterial*[1] {new aiMaterial ()};
  scene.mNumMaterials = 1;
  scene.mMeshes = new aiMesh*[1] {new aiMesh ()};
  scene.mNumMeshes = 1;
  scene.mRootNode->mMeshes = new unsigned[1] {0};
  scene.mRootNode->mNumMeshes = 1;
  aiMesh& m = *scene.mMeshes[0];
  m.mName = "body";
  m.mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  m.mNumVertices = static_cast<unsigned> (mesh.numVertices ());
  m.mVertices = new aiVector3D[m.mNumVertices];
  for (unsigned i = 0; i < m.mNumVertices; ++i)
    m.mVertices[i] = aiVector3D (static_cast<float> (mesh.vertices (i, 0)), static_cast<float> (mesh.vertices (i, 1)),
                                 static_cast<float> (mesh.vertices (i, 2)));
  m.mNumFaces = static_cast<unsigned> (mesh.numFaces ());
  m.mFaces = new aiFace[m.mNumFaces];
  for (unsigned f = 0; f < m.mNumFaces; ++f) {
    m.mFaces[f].mNumIndices = 3;
    m.mFaces[f].mIndices = new unsigned[3];
    for (int k = 0; k < 3; ++k)
      m.mFaces[f].mIndices[k] = static_cast<unsigned> (mesh.faces (f, k));
  }
  Assimp::Exporter exporter;
  ASSERT_EQ (exporter.Export (&scene, format, path), AI_SUCCESS) << format << ": " << exporter.GetErrorString ();
}

/** Same surface: same vertex count, face count and enclosed volume (float files: 1e-6 relative). */
void
expectSameCube (const TriangleMesh& m, const std::string& what)
{
  EXPECT_EQ (m.numVertices (), 8) << what;
  EXPECT_EQ (m.numFaces (), 12) << what;
  EXPECT_NEAR (std::abs (autopose::signedVolume (m)), 1.0, 1e-6) << what;
  EXPECT_TRUE (autopose::validateMesh (m).isValidTemplate ()) << what;
}

} // namespace

TEST (MeshIO, PLYRoundTripBinaryAndAscii)
{
  const std::string dir = at::scratchDir ("mesh_io_ply");
  const TriangleMesh cube = at::cube ();
  for (bool binary : {true, false}) {
    const std::string path = dir + (binary ? "/cube_bin.ply" : "/cube_ascii.ply");
    autopose::saveMeshPLY (path, cube, binary);
    const TriangleMesh back = loadMesh (path);
    expectSameCube (back, path);
    // Vertex order is kept (the writer and the welding preserve it): positions match exactly
    // (small integers are exact in float).
    EXPECT_TRUE (back.vertices.isApprox (cube.vertices)) << path;
  }
  // No temporary file is left beside the output.
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator (dir)) {
    (void) entry;
    ++files;
  }
  EXPECT_EQ (files, 2u);
}

TEST (MeshIO, EveryFormatLoads)
{
  const std::string dir = at::scratchDir ("mesh_io_formats");
  const TriangleMesh cube = at::cube ();
  // Formats Assimp writes: OBJ, STL (binary and ASCII), PLY, Collada, glTF 2 (text and binary).
  const std::vector<std::pair<std::string, std::string>> formats = {
      {"obj", "obj"}, {"stl", "stl"}, {"stlb", "stl"}, {"ply", "ply"}, {"collada", "dae"}, {"gltf2", "gltf"}, {"glb2", "glb"}};
  for (const auto& f : formats) {
    const std::string path = dir + "/cube_" + f.first + "." + f.second;
    exportWithAssimp (cube, f.first, path);
    // STL stores three corners per triangle: welding by position restores the 8 vertices.
    expectSameCube (loadMesh (path), path);
  }
  // OFF and legacy VTK written by hand (Assimp writes neither).
  at::writeText (dir + "/cube.off", "OFF\n8 6 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
                                    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 1 2 6 5\n4 0 4 7 3\n");
  expectSameCube (loadMesh (dir + "/cube.off"), "cube.off (quads, triangulated)");
  at::writeText (dir + "/cube.vtk", "# vtk DataFile Version 3.0\ncube\nASCII\nDATASET POLYDATA\nPOINTS 8 float\n"
                                    "0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\nPOLYGONS 6 30\n"
                                    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 1 2 6 5\n4 0 4 7 3\n");
  expectSameCube (loadMesh (dir + "/cube.vtk"), "cube.vtk (quads, triangulated)");
}

TEST (MeshIO, SubMeshSelectionByName)
{
  const std::string path = "/usr/share/assimp/models/Collada/human.zae";
  ASSERT_TRUE (std::filesystem::exists (path)) << path << " missing: install the Debian package assimp-testmodels";
  autopose::MeshLoadOptions body;
  body.mesh_name = "human-baseMesh";
  const TriangleMesh b = loadMesh (path, body);
  const TriangleMesh all = loadMesh (path);
  EXPECT_EQ (b.numVertices (), 13380);  // the README of ../shared/data and the issue give 13,380
  EXPECT_GT (all.numVertices (), b.numVertices ());  // the eyes add vertices
  body.mesh_name = "no-such-mesh";
  try {
    loadMesh (path, body);
    FAIL () << "an unknown mesh name was accepted";
  }
  catch (const FileError& e) {
    EXPECT_NE (std::string (e.what ()).find ("human-baseMesh"), std::string::npos) << "should list the names";
  }
}

TEST (MeshIO, WeldingExactAndWithTolerance)
{
  // A cube stored as 12 separate triangles (36 corners), as STL or a UV-split file would give it.
  const TriangleMesh cube = at::cube ();
  TriangleMesh soup;
  soup.vertices.resize (36, 3);
  soup.faces.resize (12, 3);
  for (int f = 0; f < 12; ++f)
    for (int k = 0; k < 3; ++k) {
      soup.vertices.row (3 * f + k) = cube.vertices.row (cube.faces (f, k));
      soup.faces (f, k) = 3 * f + k;
    }
  TriangleMesh exact = soup;
  EXPECT_EQ (autopose::weldVertices (exact), 28);
  expectSameCube (exact, "exact weld");

  // Jitter every corner by up to 1e-4: exact welding keeps them apart, tolerance 1e-3 joins them.
  TriangleMesh jittered = soup;
  for (Eigen::Index i = 0; i < 36; ++i)
    jittered.vertices (i, i % 3) += 1e-4 * ((i * 7919) % 11 - 5) / 5.0;
  TriangleMesh still = jittered;
  autopose::weldVertices (still, 0.0);
  EXPECT_GT (still.numVertices (), 8);
  autopose::weldVertices (jittered, 1e-3);
  EXPECT_EQ (jittered.numVertices (), 8);
  EXPECT_EQ (jittered.numFaces (), 12);

  // A face collapsed by welding is dropped, with its unreferenced vertex.
  TriangleMesh tiny = at::tetrahedron ();
  tiny.vertices.row (3) << 1e-9, 0, 0;  // vertex 3 onto vertex 0
  autopose::weldVertices (tiny, 1e-6);
  EXPECT_EQ (tiny.numVertices (), 3);
  EXPECT_EQ (tiny.numFaces (), 2);  // faces (0,1,3) and (0,3,2) collapse; (0,2,1) and (1,2,3 -> 1,2,0) remain
}

TEST (MeshIO, BadFilesGiveClearErrors)
{
  const std::string dir = at::scratchDir ("mesh_io_bad");
  EXPECT_NE (loadError (dir + "/missing.ply").find ("no such file"), std::string::npos);
  at::writeText (dir + "/empty.obj", "");
  EXPECT_NE (loadError (dir + "/empty.obj").find ("empty"), std::string::npos);
  at::writeText (dir + "/cube.xyz", "0 0 0\n");
  const std::string ext = loadError (dir + "/cube.xyz");
  EXPECT_NE (ext.find ("unknown mesh extension"), std::string::npos) << ext;
  EXPECT_NE (ext.find (".ply"), std::string::npos) << "should say what would be right: " << ext;
  at::writeText (dir + "/points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  EXPECT_NE (loadError (dir + "/points.obj").find ("no triangles"), std::string::npos);
  at::writeText (dir + "/garbage.ply", "this is not a ply file\n");
  EXPECT_NE (loadError (dir + "/garbage.ply"), "");

  // Truncated binary and ASCII PLY meshes (cut in the face list: Assimp alone would crash or
  // keep a partial mesh).
  const TriangleMesh mesh = at::torus (40, 30);
  for (bool binary : {true, false}) {
    const std::string full = dir + (binary ? "/full_bin.ply" : "/full_ascii.ply");
    autopose::saveMeshPLY (full, mesh, binary);
    for (double fraction : {0.3, 0.9}) {
      const std::string cut = dir + "/cut.ply";
      at::truncateCopy (full, cut, static_cast<std::uintmax_t> (fraction * std::filesystem::file_size (full)));
      const std::string error = loadError (cut);
      EXPECT_NE (error, "") << full << " cut at " << fraction << " was accepted";
      EXPECT_NE (error.find ("cut.ply"), std::string::npos) << error;
    }
  }
  // An unwritable output is an error naming the file, and leaves nothing behind.
  EXPECT_THROW (autopose::saveMeshPLY (dir + "/no/such/folder/out.ply", mesh), FileError);
}

TEST (MeshIO, TruncatedFilesOfEveryFormatNeverCrash)
{
  // A cut file must give a FileError or, for text formats whose cut is undetectable (OBJ, OFF,
  // ASCII STL, Collada ending in a complete element), a smaller mesh; never a crash or abort
  // (Assimp 5.2 aborts on a cut OFF without its ValidateDataStructure step, VTK 9.1 crashes on a
  // cut legacy file). Binary formats announce their size and must always be rejected.
  const std::string dir = at::scratchDir ("mesh_io_truncated");
  const TriangleMesh mesh = at::torus (24, 16);
  struct Case
  {
    std::string format, ext;
    bool binary;
  };
  const std::vector<Case> cases = {{"obj", "obj", false}, {"stl", "stl", false}, {"stlb", "stl", true},
                                   {"plyb", "ply", true}, {"ply", "ply", false}, {"collada", "dae", false},
                                   {"glb2", "glb", true}, {"off", "off", false}, {"vtk", "vtk", false}};
  for (const auto& c : cases) {
    const std::string full = dir + "/full_" + c.format + "." + c.ext;
    if (c.format == "off" || c.format == "vtk") {
      std::ostringstream text;
      if (c.format == "off")
        text << "OFF\n" << mesh.numVertices () << " " << mesh.numFaces () << " 0\n";
      else
        text << "# vtk DataFile Version 3.0\ntorus\nASCII\nDATASET POLYDATA\nPOINTS " << mesh.numVertices ()
             << " double\n";
      text.precision (17);
      for (Eigen::Index i = 0; i < mesh.numVertices (); ++i)
        text << mesh.vertices (i, 0) << " " << mesh.vertices (i, 1) << " " << mesh.vertices (i, 2) << "\n";
      if (c.format == "vtk")
        text << "POLYGONS " << mesh.numFaces () << " " << 4 * mesh.numFaces () << "\n";
      for (Eigen::Index f = 0; f < mesh.numFaces (); ++f)
        text << "3 " << mesh.faces (f, 0) << " " << mesh.faces (f, 1) << " " << mesh.faces (f, 2) << "\n";
      at::writeText (full, text.str ());
    }
    else
      exportWithAssimp (mesh, c.format, full);
    const TriangleMesh whole = loadMesh (full);
    ASSERT_EQ (whole.numVertices (), mesh.numVertices ()) << full;
    ASSERT_EQ (whole.numFaces (), mesh.numFaces ()) << full;
    for (double fraction : {0.2, 0.5, 0.8, 0.97}) {
      const std::string cut = dir + "/cut_" + c.format + "." + c.ext;
      at::truncateCopy (full, cut, static_cast<std::uintmax_t> (fraction * std::filesystem::file_size (full)));
      try {
        const TriangleMesh partial = loadMesh (cut);
        EXPECT_FALSE (c.binary) << cut << " (cut at " << fraction << ") was accepted";
        EXPECT_LT (partial.numFaces (), mesh.numFaces ()) << cut << " (cut at " << fraction << ")";
      }
      catch (const FileError& e) {
        EXPECT_NE (std::string (e.what ()).find ("cut_" + c.format), std::string::npos) << e.what ();
      }
    }
  }
}

// A set of outputs is written all or none; a symlink is not replaced; stale temporaries of dead
// processes beside an output are removed, a running process's are kept.
TEST (MeshIO, OutputSetsAreWrittenAllOrNone)
{
  namespace fs = std::filesystem;
  const std::string dir = autopose::test::scratchDir ("mesh_io_output_sets");
  const auto writes = [] (const std::string& text) {
    return [text] (const std::string& temp) {
      std::ofstream out (temp);
      out << text;
      return static_cast<bool> (out);
    };
  };
  const auto fails = [] (const std::string&) { return false; };
  const auto readText = [] (const std::string& path) {
    std::ifstream in (path);
    return std::string ((std::istreambuf_iterator<char> (in)), std::istreambuf_iterator<char> ());
  };
  autopose::test::writeText (dir + "/a.txt", "old a");
  EXPECT_THROW (autopose::writeFilesAtomically ({{dir + "/a.txt", writes ("new a")}, {dir + "/b.txt", fails}}),
                autopose::FileError);
  EXPECT_EQ (readText (dir + "/a.txt"), "old a");
  EXPECT_FALSE (fs::exists (dir + "/b.txt"));
  autopose::writeFilesAtomically ({{dir + "/a.txt", writes ("new a")}, {dir + "/b.txt", writes ("b")}});
  EXPECT_EQ (readText (dir + "/a.txt"), "new a");
  EXPECT_EQ (readText (dir + "/b.txt"), "b");

  fs::create_symlink ("a.txt", dir + "/link.txt");
  EXPECT_THROW (autopose::saveTextFile (dir + "/link.txt", "x"), autopose::FileError);
  EXPECT_TRUE (fs::is_symlink (dir + "/link.txt"));
  EXPECT_EQ (readText (dir + "/a.txt"), "new a");

  autopose::test::writeText (dir + "/a.txt.tmp.999999999", "stale");
  autopose::test::writeText (dir + "/a.txt.tmp.1", "pid 1 runs");
  autopose::saveTextFile (dir + "/a.txt", "newer a");
  EXPECT_FALSE (fs::exists (dir + "/a.txt.tmp.999999999"));
  EXPECT_TRUE (fs::exists (dir + "/a.txt.tmp.1"));
  for (const auto& entry : fs::directory_iterator (dir))
    EXPECT_TRUE (entry.path ().filename () == "a.txt.tmp.1" || entry.path ().filename ().string ().find (".tmp.") == std::string::npos)
        << entry.path ();
}

#include <autopose/common/coordinate_checks.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>

#include "file_checks.h"

#include <pcl/PolygonMesh.h>
#include <pcl/console/print.h>
#include <pcl/io/ply_io.h>

#include <vtkCellArray.h>
#include <vtkCommand.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkPolyDataReader.h>
#include <vtkTriangleFilter.h>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <set>
#include <unordered_map>
#include <vector>

namespace autopose {

namespace {

const std::set<std::string>&
assimpExtensions ()
{
  static const std::set<std::string> ext = {"obj", "ply", "off", "stl", "dae", "zae", "gltf", "glb", "blend"};
  return ext;
}

std::string
supportedMeshFormats ()
{
  return ".ply, .obj, .off, .stl, .vtk, .dae, .zae, .gltf, .glb, .blend";
}

/** Appends the triangles of every mesh instance under node (with its accumulated transform). */
void
collectMeshes (const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent,
               const std::string& mesh_name, std::vector<Eigen::Vector3d>& vertices,
               std::vector<Eigen::Vector3i>& faces, std::size_t& skipped_primitives,
               std::size_t& matched_meshes)
{
  const aiMatrix4x4 transform = parent * node.mTransformation;
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
    if (!mesh_name.empty () && mesh_name != mesh.mName.C_Str ())
      continue;
    ++matched_meshes;
    const int offset = static_cast<int> (vertices.size ());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D p = transform * mesh.mVertices[v];
      vertices.emplace_back (p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      // Triangulation leaves points and lines as they are: they are not surface.
      if (face.mNumIndices != 3) {
        ++skipped_primitives;
        continue;
      }
      faces.emplace_back (offset + static_cast<int> (face.mIndices[0]),
                          offset + static_cast<int> (face.mIndices[1]),
                          offset + static_cast<int> (face.mIndices[2]));
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c)
    collectMeshes (scene, *node.mChildren[c], transform, mesh_name, vertices, faces,
                   skipped_primitives, matched_meshes);
}

TriangleMesh
loadWithAssimp (const std::string& path, const std::string& mesh_name)
{
  Assimp::Importer importer;
  // JoinIdenticalVertices joins only vertices equal in every attribute (UV, normal): the
  // welding by position is ours (weldVertices).
  // ValidateDataStructure runs first and rejects the inconsistent scenes some importers build from
  // truncated files (a cut OFF file otherwise aborts in Assimp's triangulation).
  const aiScene* scene = importer.ReadFile (path, 0);
  if (!scene || !scene->mRootNode)
    throw FileError ("'" + path + "': cannot be read as a mesh, truncated or malformed (Assimp: " +
                     importer.GetErrorString () + ")");
  std::size_t raw_faces = 0, raw_vertices = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    raw_faces += scene->mMeshes[m]->mNumFaces;
    raw_vertices += scene->mMeshes[m]->mNumVertices;
  }
  if (raw_faces == 0)  // a point set (e.g. an OBJ of "v" lines only): validation would say less
    throw FileError ("'" + path + "': holds no triangles (" + std::to_string (raw_vertices) +
                     " vertices); a template must be a triangle or polygon mesh, a point set is a cloud (loadCloud)");
  scene = importer.ApplyPostProcessing (aiProcess_ValidateDataStructure | aiProcess_Triangulate |
                                        aiProcess_JoinIdenticalVertices);
  if (!scene || !scene->mRootNode)
    throw FileError ("'" + path + "': cannot be read as a mesh, truncated or malformed (Assimp: " +
                     importer.GetErrorString () + ")");

  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> faces;
  std::size_t skipped = 0, matched = 0;
  collectMeshes (*scene, *scene->mRootNode, aiMatrix4x4 (), mesh_name, vertices, faces, skipped, matched);
  if (!mesh_name.empty () && matched == 0) {
    std::string names;
    for (unsigned m = 0; m < scene->mNumMeshes; ++m)
      names += (m ? ", '" : "'") + std::string (scene->mMeshes[m]->mName.C_Str ()) + "'";
    throw FileError ("'" + path + "': holds no mesh named '" + mesh_name + "' (it holds " +
                     (names.empty () ? std::string ("no mesh") : names) + ")");
  }
  TriangleMesh mesh;
  mesh.vertices.resize (static_cast<Eigen::Index> (vertices.size ()), 3);
  for (std::size_t i = 0; i < vertices.size (); ++i)
    mesh.vertices.row (static_cast<Eigen::Index> (i)) = vertices[i].transpose ();
  mesh.faces.resize (static_cast<Eigen::Index> (faces.size ()), 3);
  for (std::size_t i = 0; i < faces.size (); ++i)
    mesh.faces.row (static_cast<Eigen::Index> (i)) = faces[i].transpose ();
  return mesh;
}

/** Collects VTK's error messages (VTK reports them through events, not return codes). */
class VTKErrorObserver : public vtkCommand
{
public:
  static VTKErrorObserver*
  New ()
  {
    return new VTKErrorObserver;
  }
  /** Thrown out of VTK on its first error: VTK 9.1's vtkPolyDataReader keeps reading from the
    * file it has just closed after a failed cell read (truncated ASCII file) and crashes. */
  struct Abort
  {
    std::string message;
  };
  void
  Execute (vtkObject*, unsigned long, void* data) override
  {
    throw Abort {data ? static_cast<const char*> (data) : ""};
  }
};

TriangleMesh
loadWithVTK (const std::string& path)
{
  detail::requireSaneVTKCounts (path);
  // vtkPolyDataReader directly, not pcl::io::loadPolygonFileVTK: PCL's conversion crashes on the
  // partial poly data VTK returns for a truncated file, and VTK's errors come only as events.
  // ReadMeshSimple is called directly, outside VTK's pipeline, so that the exception leaves no
  // pipeline reference behind (the reader and the observer are freed).
  vtkNew<VTKErrorObserver> errors;
  vtkNew<vtkPolyDataReader> reader;
  reader->AddObserver (vtkCommand::ErrorEvent, errors);
  // VTK only warns on a points section cut short ("Possible mismatch of datasize") and fills it with zeros.
  reader->AddObserver (vtkCommand::WarningEvent, errors);
  vtkNew<vtkPolyData> output;
  std::string why;
  bool failed = false;
  try {
    failed = reader->ReadMeshSimple (path, output) == 0;
  }
  catch (const VTKErrorObserver::Abort& abort) {
    failed = true;
    why = abort.message;
    // VTK holds an extra reference on an observer while it executes; the exception skipped its
    // release. Held now: ours (vtkNew) and the reader's two (error and warning); anything above is the stale one.
    if (errors->GetReferenceCount () > 3)
      errors->UnRegister (nullptr);
  }
  vtkPolyData* poly = failed ? nullptr : output.GetPointer ();
  if (failed || !poly || !poly->GetPoints ()) {
    // Keep VTK's sentence only: drop "ERROR: In <file>, line N\nvtkPolyDataReader (0x...): ".
    const std::size_t reader_name = why.find ("vtkPolyDataReader (");
    const std::size_t colon = why.find ("): ", reader_name == std::string::npos ? 0 : reader_name);
    if (reader_name != std::string::npos && colon != std::string::npos)
      why.erase (0, colon + 3);
    while (!why.empty () && (why.back () == '\n' || why.back () == ' '))
      why.pop_back ();
    throw FileError ("'" + path + "': cannot be read as a legacy VTK polygon file (truncated or malformed" +
                     (why.empty () ? std::string () : ": VTK says \"" + why + "\"") + ")");
  }
  // Polygons and strips to triangles (lines and vertices are dropped, as they are not surface).
  vtkNew<vtkTriangleFilter> triangles;
  triangles->SetInputData (poly);
  triangles->PassLinesOff ();
  triangles->PassVertsOff ();
  triangles->Update ();
  vtkPolyData* tri = triangles->GetOutput ();

  TriangleMesh mesh;
  const vtkIdType nv = poly->GetNumberOfPoints ();
  mesh.vertices.resize (nv, 3);
  for (vtkIdType i = 0; i < nv; ++i) {
    double p[3];
    poly->GetPoint (i, p);
    mesh.vertices.row (i) << p[0], p[1], p[2];
  }
  std::vector<Eigen::Vector3i> faces;
  vtkCellArray* cells = tri->GetPolys ();
  vtkNew<vtkIdList> ids;
  for (cells->InitTraversal (); cells->GetNextCell (ids);) {
    if (ids->GetNumberOfIds () != 3)
      continue;
    Eigen::Vector3i t;
    for (int k = 0; k < 3; ++k) {
      const vtkIdType id = ids->GetId (k);
      if (id < 0 || id >= nv)
        throw FileError ("'" + path + "': a polygon refers to point " + std::to_string (id) + " of " +
                         std::to_string (nv));
      t[k] = static_cast<int> (id);
    }
    faces.push_back (t);
  }
  mesh.faces.resize (static_cast<Eigen::Index> (faces.size ()), 3);
  for (std::size_t f = 0; f < faces.size (); ++f)
    mesh.faces.row (static_cast<Eigen::Index> (f)) = faces[f].transpose ();
  return mesh;
}

/** Bitwise key of a position; -0 and +0 are made equal first. */
struct PositionKey
{
  std::array<std::uint64_t, 3> bits;
  bool operator== (const PositionKey& o) const { return bits == o.bits; }
};

struct PositionKeyHash
{
  std::size_t
  operator() (const PositionKey& k) const
  {
    std::size_t h = 0;
    for (std::uint64_t b : k.bits)
      h ^= std::hash<std::uint64_t> () (b) + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
    return h;
  }
};

PositionKey
positionKey (const Eigen::Vector3d& p)
{
  PositionKey key;
  for (int k = 0; k < 3; ++k) {
    const double v = p[k] + 0.0;  // -0.0 + 0.0 == +0.0
    std::memcpy (&key.bits[static_cast<std::size_t> (k)], &v, sizeof (double));
  }
  return key;
}

struct CellHash
{
  std::size_t
  operator() (const std::array<std::int64_t, 3>& c) const
  {
    return static_cast<std::size_t> (c[0] * 73856093LL ^ c[1] * 19349663LL ^ c[2] * 83492791LL);
  }
};

} // namespace

namespace detail {

std::vector<Eigen::Vector3d>
loadVerticesWithAssimp (const std::string& path)
{
  // No post-processing: only vertices are read, and Assimp's steps are what abort on cut files.
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile (path, 0);
  if (!scene || !scene->mRootNode)
    throw FileError ("'" + path + "': cannot be read, truncated or malformed (Assimp: " +
                     importer.GetErrorString () + ")");
  std::vector<Eigen::Vector3d> points;
  std::unordered_map<PositionKey, int, PositionKeyHash> seen;
  // Every mesh instance with its node transform (scene formats place meshes by their nodes).
  std::vector<std::pair<const aiNode*, aiMatrix4x4>> stack = {{scene->mRootNode, aiMatrix4x4 ()}};
  while (!stack.empty ()) {
    const aiNode* node = stack.back ().first;
    const aiMatrix4x4 transform = stack.back ().second * node->mTransformation;
    stack.pop_back ();
    for (unsigned m = 0; m < node->mNumMeshes; ++m) {
      if (node->mMeshes[m] >= scene->mNumMeshes)
        continue;
      const aiMesh& mesh = *scene->mMeshes[node->mMeshes[m]];
      for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
        const aiVector3D q = transform * mesh.mVertices[v];
        const Eigen::Vector3d p (q.x, q.y, q.z);
        if (seen.emplace (positionKey (p), static_cast<int> (points.size ())).second)
          points.push_back (p);
      }
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c)
      stack.emplace_back (node->mChildren[c], transform);
  }
  return points;
}

std::vector<Eigen::Vector3d>
loadVerticesWithVTK (const std::string& path)
{
  const TriangleMesh mesh = loadWithVTK (path);
  std::vector<Eigen::Vector3d> points (static_cast<std::size_t> (mesh.numVertices ()));
  for (Eigen::Index i = 0; i < mesh.numVertices (); ++i)
    points[static_cast<std::size_t> (i)] = mesh.vertices.row (i).transpose ();
  return points;
}

void
requireCompletePLY (const std::string& path)
{
  const std::uintmax_t expected = minimumPLYSize (path);
  if (expected > 0 && fileSize (path) < expected)
    throw FileError ("'" + path + "': truncated PLY (" + std::to_string (fileSize (path)) +
                     " bytes, its header promises at least " + std::to_string (expected) + ")");
  // Assimp 5.2 crashes on a binary PLY cut inside its face list and silently keeps a partial
  // ASCII one; PCL's PLY parser reads the whole file and fails on both, so it checks first.
  // Its warnings about elements it does not use (faces, camera) are noise here.
  pcl::PolygonMesh probe;
  const pcl::console::VERBOSITY_LEVEL level = pcl::console::getVerbosityLevel ();
  pcl::console::setVerbosityLevel (pcl::console::L_ERROR);
  pcl::PLYReader reader;
  const int rc = reader.read (path, probe);
  pcl::console::setVerbosityLevel (level);
  if (rc < 0)
    throw FileError ("'" + path + "': cannot be read as PLY: truncated or malformed (the PLY parser stopped "
                     "before the end of the data its header announces)");
}

} // namespace detail

Eigen::Index
weldVertices (TriangleMesh& mesh, double tolerance)
{
  const Eigen::Index n = mesh.numVertices ();
  std::vector<int> representative (static_cast<std::size_t> (n), -1);
  if (tolerance <= 0.0) {
    std::unordered_map<PositionKey, int, PositionKeyHash> first;
    first.reserve (static_cast<std::size_t> (n));
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto it = first.emplace (positionKey (mesh.vertices.row (i).transpose ()), static_cast<int> (i));
      representative[static_cast<std::size_t> (i)] = it.first->second;
    }
  }
  else {
    // Uniform grid of cell size = tolerance: a vertex's partner is in its own or a neighbouring
    // cell. Greedy: each vertex joins the first earlier representative within tolerance.
    using Cell = std::array<std::int64_t, 3>;
    std::unordered_map<Cell, std::vector<int>, CellHash> grid;
    grid.reserve (static_cast<std::size_t> (n));
    const double tol2 = tolerance * tolerance;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d p = mesh.vertices.row (i).transpose ();
      Cell cell;
      for (int k = 0; k < 3; ++k)
        cell[static_cast<std::size_t> (k)] = static_cast<std::int64_t> (std::floor (p[k] / tolerance));
      int found = -1;
      for (int dx = -1; dx <= 1 && found < 0; ++dx)
        for (int dy = -1; dy <= 1 && found < 0; ++dy)
          for (int dz = -1; dz <= 1 && found < 0; ++dz) {
            const auto it = grid.find ({cell[0] + dx, cell[1] + dy, cell[2] + dz});
            if (it == grid.end ())
              continue;
            for (int r : it->second)
              if ((mesh.vertices.row (r).transpose () - p).squaredNorm () <= tol2) {
                found = r;
                break;
              }
          }
      if (found < 0) {
        found = static_cast<int> (i);
        grid[cell].push_back (found);
      }
      representative[static_cast<std::size_t> (i)] = found;
    }
  }

  // Remap faces, drop the ones welding made degenerate, then keep only referenced vertices.
  std::vector<Eigen::Vector3i> faces;
  faces.reserve (static_cast<std::size_t> (mesh.numFaces ()));
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f) {
    Eigen::Vector3i t;
    bool valid = true;
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.faces (f, k);
      if (v < 0 || v >= n) {
        valid = false;
        break;
      }
      t[k] = representative[static_cast<std::size_t> (v)];
    }
    if (valid && t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
      faces.push_back (t);
  }
  // Surviving vertices keep their original order.
  std::vector<int> new_index (static_cast<std::size_t> (n), -1);
  int next = 0;
  std::vector<char> used (static_cast<std::size_t> (n), 0);
  for (const auto& t : faces)
    for (int k = 0; k < 3; ++k)
      used[static_cast<std::size_t> (t[k])] = 1;
  for (Eigen::Index i = 0; i < n; ++i)
    new_index[static_cast<std::size_t> (i)] = used[static_cast<std::size_t> (i)] ? next++ : -1;

  Eigen::MatrixX3d vertices (next, 3);
  for (Eigen::Index i = 0; i < n; ++i)
    if (new_index[static_cast<std::size_t> (i)] >= 0)
      vertices.row (new_index[static_cast<std::size_t> (i)]) = mesh.vertices.row (i);
  mesh.faces.resize (static_cast<Eigen::Index> (faces.size ()), 3);
  for (std::size_t f = 0; f < faces.size (); ++f)
    for (int k = 0; k < 3; ++k)
      mesh.faces (static_cast<Eigen::Index> (f), k) = new_index[static_cast<std::size_t> (faces[f][k])];
  mesh.vertices.swap (vertices);
  return n - mesh.numVertices ();
}

TriangleMesh
loadMesh (const std::string& path, const MeshLoadOptions& options)
{
  const std::string ext = detail::fileExtension (path);
  if (ext != "vtk" && assimpExtensions ().count (ext) == 0)
    throw FileError ("'" + path + "': unknown mesh extension '" + (ext.empty () ? "" : "." + ext) +
                     "' (expected one of " + supportedMeshFormats () + ")");
  detail::requireReadableFile (path);
  if (ext == "ply")
    detail::requireCompletePLY (path);
  if (ext == "off")
    detail::requireCompleteOFF (path);

  TriangleMesh mesh = ext == "vtk" ? loadWithVTK (path) : loadWithAssimp (path, options.mesh_name);
  if (mesh.numFaces () == 0)
    throw FileError ("'" + path + "': holds no triangles (" + std::to_string (mesh.numVertices ()) +
                     " vertices); a template must be a triangle or polygon mesh, a point set is a cloud (loadCloud)");
  for (Eigen::Index i = 0; i < mesh.numVertices (); ++i)
    if (!mesh.vertices.row (i).allFinite ())
      throw FileError ("'" + path + "': vertex " + std::to_string (i) + " has a NaN or infinite coordinate");
  requirePlausibleCoordinates (mesh.vertices, path);
  weldVertices (mesh, options.weld_tolerance);
  if (mesh.numFaces () == 0)
    throw FileError ("'" + path + "': every triangle is degenerate (collapsed by welding)");
  return mesh;
}

void
saveMeshPLY (const std::string& path, const TriangleMesh& mesh, bool binary)
{
  pcl::PolygonMesh pmesh;
  toPolygonMesh (mesh, pmesh);
  detail::writeAtomically (path, [&] (const std::string& temp) {
    const int rc = binary ? pcl::io::savePLYFileBinary (temp, pmesh) : pcl::io::savePLYFile (temp, pmesh, 8);
    return rc == 0;
  });
}

void
saveMeshPLYWithVertexProperties (const std::string& path, const TriangleMesh& mesh,
                                 const std::vector<PlyVertexProperty>& properties)
{
  for (const PlyVertexProperty& p : properties)
  {
    const bool name_ok = !p.name.empty () && std::all_of (p.name.begin (), p.name.end (), [] (char c) {
      return std::isalnum (static_cast<unsigned char> (c)) || c == '_';
    });
    if (!name_ok || p.values.size () != mesh.numVertices ())
      throw InputError ("saveMeshPLYWithVertexProperties: property '" + p.name + "' needs a name of letters, digits and '_' "
                        "and one value per vertex (" + std::to_string (mesh.numVertices ()) + ", got " +
                        std::to_string (p.values.size ()) + ")");
  }
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment autopose\nelement vertex " +
                       std::to_string (mesh.numVertices ()) + "\nproperty float x\nproperty float y\nproperty float z\n";
  for (const PlyVertexProperty& p : properties)
    header += std::string ("property ") + (p.as_uchar ? "uchar " : "float ") + p.name + "\n";
  header += "element face " + std::to_string (mesh.numFaces ()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  // Binary little endian: the bytes of x86 and ARM hosts as they are; a big-endian host swaps.
  const std::uint16_t probe = 1;
  const bool swap = *reinterpret_cast<const unsigned char*> (&probe) == 0;
  std::string body;
  const auto put = [&] (const void* data, std::size_t n) {
    const char* c = static_cast<const char*> (data);
    for (std::size_t i = 0; i < n; ++i)
      body.push_back (swap ? c[n - 1 - i] : c[i]);
  };
  for (Eigen::Index v = 0; v < mesh.numVertices (); ++v)
  {
    for (int k = 0; k < 3; ++k)
    {
      const float x = static_cast<float> (mesh.vertices (v, k));
      put (&x, sizeof (x));
    }
    for (const PlyVertexProperty& p : properties)
    {
      if (p.as_uchar)
      {
        const unsigned char u = static_cast<unsigned char> (std::min (255.0, std::max (0.0, std::round (p.values[v]))));
        body.push_back (static_cast<char> (u));
      }
      else
      {
        const float x = static_cast<float> (p.values[v]);
        put (&x, sizeof (x));
      }
    }
  }
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f)
  {
    body.push_back (3);
    for (int k = 0; k < 3; ++k)
    {
      const std::int32_t i = mesh.faces (f, k);
      put (&i, sizeof (i));
    }
  }
  detail::writeAtomically (path, [&] (const std::string& temp) {
    std::FILE* file = std::fopen (temp.c_str (), "wb");
    if (!file)
      return false;
    const bool ok = std::fwrite (header.data (), 1, header.size (), file) == header.size () &&
                    std::fwrite (body.data (), 1, body.size (), file) == body.size ();
    return std::fclose (file) == 0 && ok;
  });
}

} // namespace autopose

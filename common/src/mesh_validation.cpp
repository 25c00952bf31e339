#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_validation.h>

#include <pcl/console/print.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <sstream>
#include <unordered_map>
#include <vector>

namespace autopose {

namespace {

/** Union-find with path halving. */
class DisjointSets
{
public:
  explicit DisjointSets (std::size_t n) : parent_ (n) { std::iota (parent_.begin (), parent_.end (), 0); }
  std::size_t
  find (std::size_t i)
  {
    while (parent_[i] != i)
      i = parent_[i] = parent_[parent_[i]];
    return i;
  }
  void
  unite (std::size_t a, std::size_t b)
  {
    a = find (a);
    b = find (b);
    if (a != b)
      parent_[std::max (a, b)] = std::min (a, b);
  }

private:
  std::vector<std::size_t> parent_;
};

struct EdgeUse
{
  int forward = 0;          ///< uses as (min, max)
  int backward = 0;         ///< uses as (max, min)
  std::vector<int> faces;   ///< faces containing the edge
};

std::uint64_t
edgeKey (int a, int b)
{
  const auto lo = static_cast<std::uint32_t> (std::min (a, b));
  const auto hi = static_cast<std::uint32_t> (std::max (a, b));
  return (static_cast<std::uint64_t> (lo) << 32) | hi;
}

std::string
edgeName (std::uint64_t key)
{
  return "(" + std::to_string (key >> 32) + ", " + std::to_string (key & 0xffffffffULL) + ")";
}

/** Twice the area relative to the squared longest edge (the sine of the largest angle, up to a
  * factor): scale-free. Below this the triangle is a needle or a point: 1e-10 is far under the
  * float round-off of any real file (~1e-7) yet catches exactly collinear or coincident corners. */
constexpr double kDegenerateRatio = 1e-10;

/** What the checks find besides the report's counts: which triangles and vertices are usable, the
  * edge uses, and the first example of each problem (deterministic: the smallest index or key). */
struct MeshFindings
{
  std::vector<char> usable;      ///< per triangle: indices in range and no repeated index
  std::vector<char> referenced;  ///< per vertex: in a usable triangle
  std::unordered_map<std::uint64_t, EdgeUse> edges;
  std::unordered_map<std::size_t, Eigen::Index> component_size;  ///< triangles per edge-connected component
  Eigen::Index bad_index = 0, first_bad_index = -1, first_degenerate = -1, first_nm_vertex = -1, first_unreferenced = -1;
  std::uint64_t first_boundary = 0, first_non_manifold = 0, first_inconsistent = 0;
};

/** Index range and degenerate triangles: which triangles are usable for the edge checks. */
void
checkTriangles (const TriangleMesh& mesh, MeshValidationReport& r, MeshFindings& m)
{
  const Eigen::Index nv = r.num_vertices, nf = r.num_faces;
  m.usable.assign (static_cast<std::size_t> (nf), 1);
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Vector3i t = mesh.faces.row (f).transpose ();
    if ((t.array () < 0).any () || (t.array () >= nv).any ()) {
      ++m.bad_index;
      if (m.first_bad_index < 0)
        m.first_bad_index = f;
      m.usable[static_cast<std::size_t> (f)] = 0;
      continue;
    }
    bool degenerate = t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
    if (!degenerate) {
      const Eigen::Vector3d a = mesh.vertices.row (t[0]), b = mesh.vertices.row (t[1]), c = mesh.vertices.row (t[2]);
      const double longest2 = std::max ({(b - a).squaredNorm (), (c - b).squaredNorm (), (a - c).squaredNorm ()});
      degenerate = (b - a).cross (c - a).norm () <= kDegenerateRatio * longest2;
    }
    if (degenerate) {
      ++r.degenerate_faces;
      if (m.first_degenerate < 0)
        m.first_degenerate = f;
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
        m.usable[static_cast<std::size_t> (f)] = 0;  // a repeated index has no proper edges
    }
  }
  if (m.bad_index > 0) {
    r.problems.push_back ("vertex indices: " + std::to_string (m.bad_index) + " triangles refer to vertices outside 0.." +
                          std::to_string (nv - 1) + ", e.g. triangle " + std::to_string (m.first_bad_index));
  }
}

/** Every edge of the usable triangles, with its uses in each direction and its triangles. */
void
collectEdges (const TriangleMesh& mesh, const MeshValidationReport& r, MeshFindings& m)
{
  m.edges.reserve (static_cast<std::size_t> (r.num_faces) * 2);
  m.referenced.assign (static_cast<std::size_t> (r.num_vertices), 0);
  for (Eigen::Index f = 0; f < r.num_faces; ++f) {
    if (!m.usable[static_cast<std::size_t> (f)])
      continue;
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.faces (f, k), b = mesh.faces (f, (k + 1) % 3);
      m.referenced[static_cast<std::size_t> (a)] = 1;
      EdgeUse& use = m.edges[edgeKey (a, b)];
      (a < b ? use.forward : use.backward) += 1;
      use.faces.push_back (static_cast<int> (f));
    }
  }
}

/** Boundary, non-manifold and inconsistently oriented edges; joins the triangles sharing an edge
  * into components, and the corners (face * 3 + k) around one vertex that share an edge into fans. */
void
classifyEdges (const TriangleMesh& mesh, MeshValidationReport& r, MeshFindings& m, DisjointSets& fans,
               DisjointSets& components)
{
  auto cornerOf = [&] (int face, int vertex) {
    for (int k = 0; k < 3; ++k)
      if (mesh.faces (face, k) == vertex)
        return static_cast<std::size_t> (face) * 3 + static_cast<std::size_t> (k);
    return static_cast<std::size_t> (face) * 3;  // not reached
  };
  for (const auto& entry : m.edges) {
    const EdgeUse& use = entry.second;
    const int count = use.forward + use.backward;
    if (count == 1) {
      if (r.boundary_edges++ == 0 || entry.first < m.first_boundary)
        m.first_boundary = entry.first;
    }
    else if (count >= 3) {
      if (r.non_manifold_edges++ == 0 || entry.first < m.first_non_manifold)
        m.first_non_manifold = entry.first;
    }
    else if (use.forward == 2 || use.backward == 2) {
      if (r.inconsistent_edges++ == 0 || entry.first < m.first_inconsistent)
        m.first_inconsistent = entry.first;
    }
    const int a = static_cast<int> (entry.first >> 32), b = static_cast<int> (entry.first & 0xffffffffULL);
    for (std::size_t i = 1; i < use.faces.size (); ++i) {
      components.unite (static_cast<std::size_t> (use.faces[0]), static_cast<std::size_t> (use.faces[i]));
      fans.unite (cornerOf (use.faces[0], a), cornerOf (use.faces[i], a));
      fans.unite (cornerOf (use.faces[0], b), cornerOf (use.faces[i], b));
    }
  }
}

/** Vertices whose corners form more than one fan (e.g. two cones touching at their tips). */
void
countNonManifoldVertices (const TriangleMesh& mesh, MeshValidationReport& r, MeshFindings& m, DisjointSets& fans)
{
  std::vector<std::int64_t> fan_of (static_cast<std::size_t> (r.num_vertices), -1);
  std::vector<char> counted (static_cast<std::size_t> (r.num_vertices), 0);
  for (Eigen::Index f = 0; f < r.num_faces; ++f) {
    if (!m.usable[static_cast<std::size_t> (f)])
      continue;
    for (int k = 0; k < 3; ++k) {
      const auto v = static_cast<std::size_t> (mesh.faces (f, k));
      const auto root = static_cast<std::int64_t> (fans.find (static_cast<std::size_t> (f) * 3 + static_cast<std::size_t> (k)));
      if (fan_of[v] < 0)
        fan_of[v] = root;
      else if (fan_of[v] != root && !counted[v]) {
        counted[v] = 1;
        ++r.non_manifold_vertices;
        if (m.first_nm_vertex < 0 || static_cast<Eigen::Index> (v) < m.first_nm_vertex)
          m.first_nm_vertex = static_cast<Eigen::Index> (v);
      }
    }
  }
}

/** Isolated vertices, components by shared edges (the size of each helps to read a "pieces"
  * message) and pieces as a viewer sees them (triangles touching at a vertex only are one piece). */
void
countPieces (const TriangleMesh& mesh, MeshValidationReport& r, MeshFindings& m, DisjointSets& components)
{
  const Eigen::Index nv = r.num_vertices, nf = r.num_faces;
  for (Eigen::Index v = 0; v < nv; ++v)
    if (!m.referenced[static_cast<std::size_t> (v)]) {
      if (r.unreferenced_vertices++ == 0)
        m.first_unreferenced = v;
    }
  for (Eigen::Index f = 0; f < nf; ++f)
    if (m.usable[static_cast<std::size_t> (f)])
      ++m.component_size[components.find (static_cast<std::size_t> (f))];
  r.components = static_cast<int> (m.component_size.size ());
  DisjointSets pieces (static_cast<std::size_t> (nv));
  for (Eigen::Index f = 0; f < nf; ++f)
    if (m.usable[static_cast<std::size_t> (f)]) {
      pieces.unite (static_cast<std::size_t> (mesh.faces (f, 0)), static_cast<std::size_t> (mesh.faces (f, 1)));
      pieces.unite (static_cast<std::size_t> (mesh.faces (f, 0)), static_cast<std::size_t> (mesh.faces (f, 2)));
    }
  for (Eigen::Index v = 0; v < nv; ++v)
    if (m.referenced[static_cast<std::size_t> (v)] && pieces.find (static_cast<std::size_t> (v)) == static_cast<std::size_t> (v))
      ++r.vertex_components;
}

/** One sentence per failed check, with its count and first example. */
void
describeProblems (MeshValidationReport& r, const MeshFindings& m)
{
  if (r.boundary_edges > 0)
    r.problems.push_back ("watertight: " + std::to_string (r.boundary_edges) +
                          " boundary edges (in one triangle only: the surface has holes), e.g. edge " +
                          edgeName (m.first_boundary));
  if (r.components > 1) {
    std::vector<Eigen::Index> sizes;
    for (const auto& c : m.component_size)
      sizes.push_back (c.second);
    std::sort (sizes.rbegin (), sizes.rend ());
    std::ostringstream s;
    s << "one component: " << r.components << " connected components (pieces), of ";
    for (std::size_t i = 0; i < sizes.size () && i < 5; ++i)
      s << (i ? ", " : "") << sizes[i];
    s << (sizes.size () > 5 ? ", ..." : "") << " triangles";
    r.problems.push_back (s.str ());
  }
  if (r.non_manifold_edges > 0)
    r.problems.push_back ("manifold edges: " + std::to_string (r.non_manifold_edges) +
                          " edges in three or more triangles, e.g. edge " + edgeName (m.first_non_manifold));
  if (r.non_manifold_vertices > 0)
    r.problems.push_back ("manifold vertices: " + std::to_string (r.non_manifold_vertices) +
                          " vertices where separate triangle fans touch, e.g. vertex " +
                          std::to_string (m.first_nm_vertex));
  if (r.inconsistent_edges > 0)
    r.problems.push_back ("consistent orientation: " + std::to_string (r.inconsistent_edges) +
                          " edges used twice in the same direction (a flipped triangle), e.g. edge " +
                          edgeName (m.first_inconsistent));
  if (r.degenerate_faces > 0)
    r.problems.push_back ("no degenerate triangles: " + std::to_string (r.degenerate_faces) +
                          " triangles with a repeated vertex or zero area, e.g. triangle " +
                          std::to_string (m.first_degenerate));
  if (r.unreferenced_vertices > 0)
    r.problems.push_back ("no isolated vertices: " + std::to_string (r.unreferenced_vertices) +
                          " vertices in no triangle, e.g. vertex " + std::to_string (m.first_unreferenced));
}

} // namespace

MeshValidationReport
validateMesh (const TriangleMesh& mesh)
{
  MeshValidationReport r;
  r.num_vertices = mesh.numVertices ();
  r.num_faces = mesh.numFaces ();
  const Eigen::Index nv = r.num_vertices, nf = r.num_faces;
  if (nv == 0 || nf == 0) {
    r.problems.push_back ("the mesh is empty (" + std::to_string (nv) + " vertices, " + std::to_string (nf) +
                          " triangles)");
    return r;
  }
  MeshFindings m;
  checkTriangles (mesh, r, m);
  collectEdges (mesh, r, m);
  DisjointSets fans (static_cast<std::size_t> (nf) * 3);
  DisjointSets components (static_cast<std::size_t> (nf));
  classifyEdges (mesh, r, m, fans, components);
  countNonManifoldVertices (mesh, r, m, fans);
  countPieces (mesh, r, m, components);
  describeProblems (r, m);
  if (r.problems.empty ()) {
    // Closed, orientable, connected: V - E + F = 2 - 2g.
    const Eigen::Index euler = nv - static_cast<Eigen::Index> (m.edges.size ()) + nf;
    r.genus = static_cast<int> ((2 - euler) / 2);
  }
  return r;
}

MeshValidationReport
requireTemplateMesh (TriangleMesh& mesh, const std::string& source)
{
  MeshValidationReport report = validateMesh (mesh);
  if (!report.isValidTemplate ()) {
    std::string message = "'" + source + "' is not usable as a template mesh (" + std::to_string (report.num_vertices) +
                          " vertices, " + std::to_string (report.num_faces) + " triangles); failed checks:";
    for (const auto& p : report.problems)
      message += "\n  - " + p;
    message += "\nA template must be one closed, manifold, consistently oriented surface (e.g. the default "
               "template, autopose_template; doc/troubleshooting.md#the-template-is-refused).";
    throw InputError (message);
  }
  if (signedVolume (mesh) < 0.0) {
    PCL_WARN ("[autopose::requireTemplateMesh] '%s': the triangles face inwards (negative volume); all "
              "faces flipped.\n", source.c_str ());
    mesh.faces.col (1).swap (mesh.faces.col (2));
  }
  if (report.genus > 0)
    PCL_WARN ("[autopose::requireTemplateMesh] '%s' is of genus %d (%d handle%s): usually touching body parts "
              "(an arm welded to the body) that the spectral stage cannot see through; results may suffer.\n",
              source.c_str (), report.genus, report.genus, report.genus > 1 ? "s" : "");
  return report;
}

} // namespace autopose

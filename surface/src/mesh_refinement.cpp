// Conforming midpoint refinement of chosen edges (red-green closure), for test templates.
#include <autopose/common/exceptions.h>
#include <autopose/surface/mesh_refinement.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <numeric>
#include <unordered_map>

namespace autopose {

namespace {

std::uint64_t
edgeKey (int a, int b)
{
  return (static_cast<std::uint64_t> (std::min (a, b)) << 32) | static_cast<std::uint32_t> (std::max (a, b));
}

} // namespace

RefinedMesh
splitEdges (const TriangleMesh& mesh, const std::function<bool (int a, int b)>& split_edge)
{
  const Eigen::Index nv = mesh.numVertices ();
  RefinedMesh out;
  std::unordered_map<std::uint64_t, int> midpoint;
  midpoint.reserve (static_cast<std::size_t> (3 * mesh.numFaces ()));
  // Decide every edge once, in face order (deterministic numbering of the midpoints).
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.faces (f, k), b = mesh.faces (f, (k + 1) % 3);
      const std::uint64_t key = edgeKey (a, b);
      if (midpoint.count (key))
        continue;
      if (split_edge (std::min (a, b), std::max (a, b))) {
        midpoint[key] = static_cast<int> (nv + static_cast<Eigen::Index> (out.parents.size ()));
        out.parents.emplace_back (std::min (a, b), std::max (a, b));
      }
      else
        midpoint[key] = -1;
    }
  out.mesh.vertices = replayRefinement (out, mesh.vertices);
  std::vector<std::array<int, 3>> faces;
  faces.reserve (static_cast<std::size_t> (4 * mesh.numFaces ()));
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f) {
    const std::array<int, 3> v{{mesh.faces (f, 0), mesh.faces (f, 1), mesh.faces (f, 2)}};
    std::array<int, 3> m;  // m[k]: midpoint of edge (v[k], v[k+1]) or -1
    int count = 0;
    for (int k = 0; k < 3; ++k) {
      m[k] = midpoint[edgeKey (v[k], v[(k + 1) % 3])];
      count += m[k] >= 0;
    }
    if (count == 0)
      faces.push_back (v);
    else if (count == 3) {
      faces.push_back ({v[0], m[0], m[2]});
      faces.push_back ({m[0], v[1], m[1]});
      faces.push_back ({m[2], m[1], v[2]});
      faces.push_back ({m[0], m[1], m[2]});
    }
    else if (count == 1) {
      const int s = m[0] >= 0 ? 0 : m[1] >= 0 ? 1 : 2;  // the split edge is (v[s], v[s+1])
      faces.push_back ({v[s], m[s], v[(s + 2) % 3]});
      faces.push_back ({m[s], v[(s + 1) % 3], v[(s + 2) % 3]});
    }
    else {
      const int j = m[0] < 0 ? 0 : m[1] < 0 ? 1 : 2;  // the edge left whole
      const int s = (j + 1) % 3;                       // edges s and s+1 are split
      const int a = v[s], b = v[(s + 1) % 3], c = v[(s + 2) % 3], ma = m[s], mb = m[(s + 1) % 3];
      faces.push_back ({ma, b, mb});
      // The quad a, ma, mb, c along its shorter diagonal.
      const double d1 = (out.mesh.vertices.row (a) - out.mesh.vertices.row (mb)).squaredNorm ();
      const double d2 = (out.mesh.vertices.row (ma) - out.mesh.vertices.row (c)).squaredNorm ();
      if (d1 <= d2) {
        faces.push_back ({a, ma, mb});
        faces.push_back ({a, mb, c});
      }
      else {
        faces.push_back ({a, ma, c});
        faces.push_back ({ma, mb, c});
      }
    }
  }
  out.mesh.faces.resize (static_cast<Eigen::Index> (faces.size ()), 3);
  for (std::size_t f = 0; f < faces.size (); ++f)
    out.mesh.faces.row (static_cast<Eigen::Index> (f)) << faces[f][0], faces[f][1], faces[f][2];
  return out;
}

RefinedMesh
refineRegion (const TriangleMesh& mesh, const std::function<bool (const Eigen::Vector3d& centroid)>& in_region)
{
  std::unordered_map<std::uint64_t, char> marked;
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f) {
    const Eigen::Vector3d c = (mesh.vertices.row (mesh.faces (f, 0)) + mesh.vertices.row (mesh.faces (f, 1)) +
                               mesh.vertices.row (mesh.faces (f, 2))).transpose () / 3.0;
    if (in_region (c))
      for (int k = 0; k < 3; ++k)
        marked[edgeKey (mesh.faces (f, k), mesh.faces (f, (k + 1) % 3))] = 1;
  }
  return splitEdges (mesh, [&marked] (int a, int b) { return marked.count (edgeKey (a, b)) > 0; });
}

RefinedMesh
splitLongestEdges (const TriangleMesh& mesh, Eigen::Index target_faces)
{
  const Eigen::Index wanted = std::max<Eigen::Index> (0, (target_faces - mesh.numFaces ()) / 2);
  if (wanted >= 3 * mesh.numFaces () / 2)  // every edge of a closed mesh
    return splitEdges (mesh, [] (int, int) { return true; });
  std::vector<std::pair<double, std::uint64_t>> edges;
  edges.reserve (static_cast<std::size_t> (3 * mesh.numFaces () / 2));
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.faces (f, k), b = mesh.faces (f, (k + 1) % 3);
      if (a < b)
        edges.emplace_back ((mesh.vertices.row (a) - mesh.vertices.row (b)).squaredNorm (), edgeKey (a, b));
    }
  const std::size_t n = std::min (edges.size (), static_cast<std::size_t> (wanted));
  std::nth_element (edges.begin (), edges.begin () + static_cast<std::ptrdiff_t> (n), edges.end (),
                    [] (const auto& x, const auto& y) { return x.first > y.first || (x.first == y.first && x.second < y.second); });
  std::unordered_map<std::uint64_t, char> marked;
  for (std::size_t i = 0; i < n; ++i)
    marked[edges[i].second] = 1;
  return splitEdges (mesh, [&marked] (int a, int b) { return marked.count (edgeKey (a, b)) > 0; });
}

Eigen::MatrixX3d
replayRefinement (const RefinedMesh& refinement, const Eigen::MatrixX3d& vertices)
{
  const Eigen::Index added = static_cast<Eigen::Index> (refinement.parents.size ());
  Eigen::MatrixX3d out (vertices.rows () + added, 3);
  out.topRows (vertices.rows ()) = vertices;
  for (Eigen::Index i = 0; i < added; ++i) {
    const auto& p = refinement.parents[static_cast<std::size_t> (i)];
    if (p.first >= vertices.rows () || p.second >= vertices.rows ())
      throw InputError ("[autopose::replayRefinement] the vertices are not those of the refined mesh's input");
    out.row (vertices.rows () + i) = 0.5 * (vertices.row (p.first) + vertices.row (p.second));
  }
  return out;
}

} // namespace autopose

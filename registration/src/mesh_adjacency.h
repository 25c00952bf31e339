#pragma once
// Private header of autopose_registration: vertex adjacency of a triangle mesh and the one
// Dijkstra along its edges.

#include <autopose/common/triangle_mesh.h>

#include <functional>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

namespace autopose {
namespace registration {
namespace detail {

/** Vertex adjacency (CSR: the neighbours of v are adj[start[v]] .. adj[start[v + 1] - 1]) from the
  * faces' edges; an edge shared by two faces is listed twice, which is harmless for Dijkstra. */
inline void
meshVertexAdjacency (const TriangleMesh& mesh, std::vector<int>& start, std::vector<int>& adj)
{
  const Eigen::Index nv = mesh.numVertices ();
  start.assign (static_cast<std::size_t> (nv + 1), 0);
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f)
    for (int k = 0; k < 3; ++k)
      start[mesh.faces (f, k) + 1] += 2;
  for (Eigen::Index v = 0; v < nv; ++v)
    start[v + 1] += start[v];
  adj.resize (start[nv]);
  std::vector<int> fill (start.begin (), start.end () - 1);
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f)
    for (int k = 0; k < 3; ++k)
    {
      const int a = mesh.faces (f, k), b = mesh.faces (f, (k + 1) % 3);
      adj[fill[a]++] = b;
      adj[fill[b]++] = a;
    }
}

/** Geodesic (edge-path) distance along the mesh from the nearest of the sources to every vertex
  * within reach (the others stay +inf), over the adjacency of meshVertexAdjacency. visit (v, d) is
  * called once for every vertex reached, in order of increasing distance d. */
template <typename Visit>
void
meshGeodesicFrom (const TriangleMesh& mesh, const std::vector<int>& start, const std::vector<int>& adj,
                  const std::vector<int>& sources, double reach, std::vector<double>& dist, Visit&& visit)
{
  using Item = std::pair<double, int>;
  dist.assign (static_cast<std::size_t> (mesh.numVertices ()), std::numeric_limits<double>::infinity ());
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (int s : sources)
  {
    dist[s] = 0.0;
    queue.emplace (0.0, s);
  }
  while (!queue.empty ())
  {
    const Item top = queue.top ();
    queue.pop ();
    const int v = top.second;
    if (top.first > dist[v])
      continue;
    visit (v, top.first);
    for (int k = start[v]; k < start[v + 1]; ++k)
    {
      const int w = adj[k];
      const double nd = top.first + (mesh.vertices.row (v) - mesh.vertices.row (w)).norm ();
      if (nd < dist[w] && nd <= reach)
      {
        dist[w] = nd;
        queue.emplace (nd, w);
      }
    }
  }
}

/** meshGeodesicFrom over the whole mesh, without a visitor. */
inline void
meshGeodesicFrom (const TriangleMesh& mesh, const std::vector<int>& start, const std::vector<int>& adj,
                  const std::vector<int>& sources, std::vector<double>& dist)
{
  meshGeodesicFrom (mesh, start, adj, sources, std::numeric_limits<double>::infinity (), dist, [] (int, double) {});
}

} // namespace detail
} // namespace registration
} // namespace autopose

#pragma once
// Private header of autopose_registration (posing): vertex adjacency of a triangle mesh.

#include <autopose/common/triangle_mesh.h>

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

} // namespace detail
} // namespace registration
} // namespace autopose

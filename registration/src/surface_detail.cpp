#include <autopose/registration/surface_detail.h>

#include "nearest_neighbour.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace autopose {
namespace registration {

double
fitSurfaceDetail (TriangleMesh& mesh, const Eigen::MatrixX3d& scan, const SurfaceDetailParameters& par)
{
  const Eigen::Index nv = mesh.numVertices (), nf = mesh.numFaces ();
  if (par.rounds <= 0 || nv == 0 || nf == 0 || scan.rows () < par.neighbours || par.neighbours < 1)
    return 0.0;
  const double L = (mesh.vertices.colwise ().maxCoeff () - mesh.vertices.colwise ().minCoeff ()).norm ();
  const double r2 = par.radius * L * par.radius * L, max_offset = par.max_offset * L, dead = par.dead_zone * L;
  // 1-ring adjacency (CSR) from the faces, built once.
  std::vector<int> start (nv + 1, 0), ring;
  {
    std::vector<std::vector<int>> adj (nv);
    for (Eigen::Index f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k)
      {
        const int a = mesh.faces (f, k), b = mesh.faces (f, (k + 1) % 3);
        adj[a].push_back (b);
        adj[b].push_back (a);
      }
    for (Eigen::Index i = 0; i < nv; ++i)
    {
      std::sort (adj[i].begin (), adj[i].end ());
      adj[i].erase (std::unique (adj[i].begin (), adj[i].end ()), adj[i].end ());
      start[i + 1] = start[i] + static_cast<int> (adj[i].size ());
      ring.insert (ring.end (), adj[i].begin (), adj[i].end ());
    }
  }
  detail::NearestNeighbour tree;
  tree.build (scan, scan.rows ());
  std::vector<int> index;
  std::vector<float> d2;
  Eigen::MatrixX3d normals (nv, 3);
  Eigen::VectorXd data (nv), weight (nv), offset (nv), next (nv);
  double moved = 0.0;
  for (int round = 0; round < par.rounds; ++round)
  {
    areaWeightedVertexNormals (mesh, normals);
    tree.queryK (mesh.vertices, nv, par.neighbours, index, d2);
    for (Eigen::Index i = 0; i < nv; ++i)
    {
      const double len = normals.row (i).norm ();
      data[i] = 0.0;
      weight[i] = 0.0;
      if (!(len > 0.0))
        continue;
      normals.row (i) /= len;
      double sum = 0.0;
      int count = 0;
      for (int k = 0; k < par.neighbours; ++k)
        if (d2[i * par.neighbours + k] <= r2)
        {
          const double along = (scan.row (index[i * par.neighbours + k]) - mesh.vertices.row (i)).dot (normals.row (i));
          if (std::abs (along) < par.min_normal_cosine * std::sqrt (static_cast<double> (d2[i * par.neighbours + k])))
            continue;
          sum += along;
          ++count;
        }
      if (count > 0)
      {
        const double o = sum / count;
        data[i] = o > dead ? o - dead : o < -dead ? o + dead : 0.0;
        weight[i] = static_cast<double> (count) / par.neighbours;
      }
    }
    // Smooth: each sweep blends a vertex's own data (by its weight) with its 1-ring's offsets, so
    // that single noisy or wrong neighbours are averaged and vertices without data follow theirs.
    offset = data;
    for (int s = 0; s < par.smoothing_iterations; ++s)
    {
      for (Eigen::Index i = 0; i < nv; ++i)
      {
        double sum = weight[i] * data[i];
        for (int k = start[i]; k < start[i + 1]; ++k)
          sum += offset[ring[k]];
        const double deg = static_cast<double> (start[i + 1] - start[i]);
        next[i] = sum / (weight[i] + std::max (deg, 1.0));
      }
      offset.swap (next);
    }
    for (Eigen::Index i = 0; i < nv; ++i)
    {
      const double o = std::max (-max_offset, std::min (max_offset, offset[i]));
      mesh.vertices.row (i) += o * normals.row (i);
      moved += std::abs (o);
    }
  }
  return moved / static_cast<double> (nv);
}

} // namespace registration
} // namespace autopose

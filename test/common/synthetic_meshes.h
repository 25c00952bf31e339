#pragma once
// Closed synthetic meshes with known geometry, shared by the surface and simulation tests.

#include <autopose/common/triangle_mesh.h>

#include <Eigen/Geometry>

#include <cmath>
#include <map>
#include <utility>
#include <vector>

namespace autopose {
namespace test {

/** Icosphere of the given radius and centre: 20 * 4^levels outward (counter-clockwise) triangles,
  * genus 0 (levels 4 = 5120 faces). */
inline TriangleMesh
icosphere (int levels, double radius = 1.0, const Eigen::Vector3d& centre = Eigen::Vector3d::Zero ())
{
  const double t = (1.0 + std::sqrt (5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                    {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<Eigen::Vector3i> f = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9}, {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8}, {3, 8, 9},
                                    {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (auto& p : v)
    p.normalize ();
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&] (int a, int b) {
      const auto key = std::make_pair (std::min (a, b), std::max (a, b));
      auto it = mid.find (key);
      if (it != mid.end ())
        return it->second;
      v.push_back ((v[a] + v[b]).normalized ());
      mid[key] = static_cast<int> (v.size ()) - 1;
      return static_cast<int> (v.size ()) - 1;
    };
    std::vector<Eigen::Vector3i> g;
    for (const auto& tri : f) {
      const int a = midpoint (tri[0], tri[1]), b = midpoint (tri[1], tri[2]), c = midpoint (tri[2], tri[0]);
      g.push_back ({tri[0], a, c});
      g.push_back ({tri[1], b, a});
      g.push_back ({tri[2], c, b});
      g.push_back ({a, b, c});
    }
    f = g;
  }
  TriangleMesh m;
  m.vertices.resize (static_cast<Eigen::Index> (v.size ()), 3);
  for (std::size_t i = 0; i < v.size (); ++i)
    m.vertices.row (static_cast<Eigen::Index> (i)) = (centre + radius * v[i]).transpose ();
  m.faces.resize (static_cast<Eigen::Index> (f.size ()), 3);
  for (std::size_t i = 0; i < f.size (); ++i)
    m.faces.row (static_cast<Eigen::Index> (i)) = f[i].transpose ();
  return m;
}

/** Torus around the z axis (genus 1), major radius R, minor r, n x m quads split in two. */
inline TriangleMesh
torus (int n, int m, double R = 1.0, double r = 0.35)
{
  TriangleMesh mesh;
  mesh.vertices.resize (n * m, 3);
  mesh.faces.resize (2 * n * m, 3);
  const double two_pi = 2.0 * 3.14159265358979323846;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double u = two_pi * i / n, w = two_pi * j / m;
      mesh.vertices.row (i * m + j) << (R + r * std::cos (w)) * std::cos (u),
          (R + r * std::cos (w)) * std::sin (u), r * std::sin (w);
    }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const int a = i * m + j, b = ((i + 1) % n) * m + j, c = ((i + 1) % n) * m + (j + 1) % m,
                d = i * m + (j + 1) % m;
      mesh.faces.row (2 * (i * m + j)) << a, b, c;
      mesh.faces.row (2 * (i * m + j) + 1) << a, c, d;
    }
  return mesh;
}

/** Axis-aligned box (12 outward CCW triangles). */
inline TriangleMesh
box (const Eigen::Vector3d& lo, const Eigen::Vector3d& hi)
{
  TriangleMesh m;
  m.vertices.resize (8, 3);
  for (int i = 0; i < 8; ++i)
    m.vertices.row (i) << ((i & 1) ? hi.x () : lo.x ()), ((i & 2) ? hi.y () : lo.y ()), ((i & 4) ? hi.z () : lo.z ());
  m.faces.resize (12, 3);
  m.faces << 0, 2, 1, 1, 2, 3,  // z = lo
      4, 5, 6, 5, 7, 6,         // z = hi
      0, 1, 4, 1, 5, 4,         // y = lo
      2, 6, 3, 3, 6, 7,         // y = hi
      0, 4, 2, 2, 4, 6,         // x = lo
      1, 3, 5, 3, 7, 5;         // x = hi
  return m;
}

/** Two meshes as one (faces of b shifted after a's). */
inline TriangleMesh
merge (const TriangleMesh& a, const TriangleMesh& b)
{
  TriangleMesh m;
  m.vertices.resize (a.numVertices () + b.numVertices (), 3);
  m.vertices << a.vertices, b.vertices;
  m.faces.resize (a.numFaces () + b.numFaces (), 3);
  m.faces << a.faces, (b.faces.array () + static_cast<int> (a.numVertices ())).matrix ();
  return m;
}

} // namespace test
} // namespace autopose

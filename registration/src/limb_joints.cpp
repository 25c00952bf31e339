// The template's limb joints from its surface alone and the control volume's stiffness field
// (doc/posing.md "Stiff bones, soft joints").
#include <autopose/registration/limb_joints.h>

#include "mesh_adjacency.h"
#include "nearest_neighbour.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <numeric>

namespace autopose {
namespace registration {

TemplateLimbs
findTemplateLimbs (const TriangleMesh& mesh)
{
  TemplateLimbs out;
  const Eigen::Index nv = mesh.numVertices ();
  if (nv < 5 || mesh.numFaces () < 5)
    return out;
  std::vector<int> start, adj;
  detail::meshVertexAdjacency (mesh, start, adj);
  // Five peaks of geodesic distance: the farthest from vertex 0 (a tip), then each the farthest
  // from the ones before.
  std::vector<int> peaks;
  std::vector<double> dist;
  detail::meshGeodesicFrom (mesh, start, adj, {0}, dist);
  for (int p = 0; p < 5; ++p) {
    int far = -1;
    for (Eigen::Index v = 0; v < nv; ++v)
      if (std::isfinite (dist[v]) && (far < 0 || dist[v] > dist[far]))
        far = static_cast<int> (v);
    if (far < 0 || !(dist[far] > 0.0))
      return out;
    peaks.push_back (far);
    detail::meshGeodesicFrom (mesh, start, adj, peaks, dist);
  }
  std::array<std::vector<double>, 5> from;
  for (int t = 0; t < 5; ++t)
    detail::meshGeodesicFrom (mesh, start, adj, {peaks[t]}, from[t]);
  // The head is nearest its two nearest tips (the hands); the feet are the two others.
  int head = -1;
  double best = INFINITY;
  for (int t = 0; t < 5; ++t) {
    std::vector<double> d;
    for (int o = 0; o < 5; ++o)
      if (o != t)
        d.push_back (from[t][peaks[o]]);
    std::sort (d.begin (), d.end ());
    if (d[0] + d[1] < best) {
      best = d[0] + d[1];
      head = t;
    }
  }
  std::vector<int> others;
  for (int t = 0; t < 5; ++t)
    if (t != head)
      others.push_back (t);
  std::sort (others.begin (), others.end (), [&] (int a, int b) { return from[head][peaks[a]] < from[head][peaks[b]]; });
  out.head = peaks[head];
  for (int l = 0; l < 4; ++l) {
    const int t = others[l];
    out.tips[l] = peaks[t];
    // An arm's length to the head tip, a leg's to the other foot's tip.
    const int partner = l < 2 ? head : others[l == 2 ? 3 : 2];
    out.length[l] = from[t][peaks[partner]];
    out.geodesic[l] = std::move (from[t]);
  }
  return out;
}

double
limbJointDistance (const TemplateLimbs& limbs, int limb, int joint, const LimbJointParameters& parameters)
{
  const std::array<double, 3>& f = limb < 2 ? parameters.arm_joints : parameters.leg_joints;
  return f[static_cast<std::size_t> (joint)] * limbs.length[static_cast<std::size_t> (limb)];
}

namespace {

/** FNV-1a over raw bytes, continued from h. */
std::uint64_t
fnv (const void* data, std::size_t bytes, std::uint64_t h = 1469598103934665603ull)
{
  const unsigned char* p = static_cast<const unsigned char*> (data);
  for (std::size_t i = 0; i < bytes; ++i)
    h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

} // namespace

Eigen::VectorXd
templateLimbStiffnessScale (const TriangleMesh& mesh, const TetrahedralMesh& volume, const LimbJointParameters& parameters)
{
  if (parameters.bone_stiffness == 1.0)
    return Eigen::VectorXd ();
  // One entry: a process poses one template, every hypothesis of every scan with the same field.
  std::uint64_t key = fnv (mesh.vertices.data (), sizeof (double) * mesh.vertices.size ());
  key = fnv (mesh.faces.data (), sizeof (int) * mesh.faces.size (), key);
  key = fnv (volume.vertices.data (), sizeof (double) * volume.vertices.size (), key);
  key = fnv (volume.tetrahedra.data (), sizeof (int) * volume.tetrahedra.size (), key);
  const double p[8] = {parameters.bone_stiffness, parameters.joint_half_width, parameters.arm_joints[0], parameters.arm_joints[1],
                       parameters.arm_joints[2], parameters.leg_joints[0], parameters.leg_joints[1], parameters.leg_joints[2]};
  key = fnv (p, sizeof (p), key);
  static std::mutex mutex;
  static std::uint64_t cached_key = 0;
  static Eigen::VectorXd cached;
  {
    std::lock_guard<std::mutex> lock (mutex);
    if (cached_key == key && cached_key != 0)
      return cached;
  }
  Eigen::VectorXd scale = limbStiffnessScale (mesh, findTemplateLimbs (mesh), volume, parameters);
  std::lock_guard<std::mutex> lock (mutex);
  cached_key = key;
  cached = scale;
  return scale;
}

Eigen::VectorXd
limbStiffnessScale (const TriangleMesh& mesh, const TemplateLimbs& limbs, const TetrahedralMesh& volume,
                    const LimbJointParameters& parameters)
{
  const Eigen::Index nt = volume.numTetrahedra ();
  if (!limbs.valid () || parameters.bone_stiffness == 1.0 || nt == 0 || mesh.numVertices () == 0)
    return Eigen::VectorXd ();
  // Each tet's nearest template vertex stands for it.
  Eigen::MatrixX3d centroids (nt, 3);
  for (Eigen::Index t = 0; t < nt; ++t)
    centroids.row (t) = 0.25 * (volume.vertices.row (volume.tetrahedra (t, 0)) + volume.vertices.row (volume.tetrahedra (t, 1)) +
                                volume.vertices.row (volume.tetrahedra (t, 2)) + volume.vertices.row (volume.tetrahedra (t, 3)));
  detail::NearestNeighbour tree;
  tree.build (mesh.vertices, mesh.numVertices ());
  std::vector<int> nearest;
  std::vector<float> d2;
  tree.query (centroids, nt, nearest, d2);
  Eigen::VectorXd scale = Eigen::VectorXd::Ones (nt);
  for (Eigen::Index t = 0; t < nt; ++t) {
    const int v = nearest[static_cast<std::size_t> (t)];
    // The limb whose tip is geodesically nearest, if v lies within its root joint.
    int limb = 0;
    for (int l = 1; l < 4; ++l)
      if (limbs.geodesic[l][v] < limbs.geodesic[limb][v])
        limb = l;
    const double g = limbs.geodesic[limb][v], half = parameters.joint_half_width * limbs.length[limb];
    if (!(g < limbJointDistance (limbs, limb, 2, parameters) - half))
      continue;
    bool in_joint = false;
    for (int j = 0; j < 2; ++j)
      in_joint = in_joint || std::abs (g - limbJointDistance (limbs, limb, j, parameters)) < half;
    if (!in_joint)
      scale[t] = parameters.bone_stiffness;
  }
  return scale;
}

} // namespace registration
} // namespace autopose

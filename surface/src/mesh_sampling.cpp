#include <autopose/common/exceptions.h>
#include <autopose/surface/mesh_sampling.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

namespace autopose {

namespace {
// std::uniform_real_distribution is implementation-defined; this keeps samples identical across
// standard libraries: 53 random bits -> [0, 1).
double
uniform01 (std::mt19937_64& rng)
{
  return static_cast<double> (rng () >> 11) * (1.0 / 9007199254740992.0);
}
} // namespace

namespace {
Eigen::Vector3d
locationToPoint (const TriangleMesh& mesh, const SurfaceLocation& loc)
{
  Eigen::Vector3d p = Eigen::Vector3d::Zero ();
  for (int k = 0; k < 3; ++k)
    p += loc.barycentric[k] * mesh.vertices.row (mesh.faces (loc.face, k)).transpose ();
  return p;
}
} // namespace

Eigen::Vector3d
MeshSamples::positionOn (const TriangleMesh& mesh, std::size_t i) const
{
  return locationToPoint (mesh, locations[i]);
}

int
MeshSamples::nearestVertex (const TriangleMesh& mesh, std::size_t i) const
{
  const SurfaceLocation& loc = locations[i];
  Eigen::Index k;
  loc.barycentric.maxCoeff (&k);
  return mesh.faces (loc.face, static_cast<int> (k));
}

MeshSamples
sampleMeshUniform (const TriangleMesh& mesh, std::size_t count, std::uint64_t seed)
{
  if (count == 0)
    throw InputError ("sampleMeshUniform: the sample count must be positive (got 0)");
  const Eigen::Index nf = mesh.numFaces ();
  std::vector<double> cumulative (static_cast<std::size_t> (nf));
  double total = 0.0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Vector3d a = mesh.vertices.row (mesh.faces (f, 0));
    const Eigen::Vector3d b = mesh.vertices.row (mesh.faces (f, 1));
    const Eigen::Vector3d c = mesh.vertices.row (mesh.faces (f, 2));
    total += 0.5 * (b - a).cross (c - a).norm ();
    cumulative[static_cast<std::size_t> (f)] = total;
  }
  if (!(total > 0.0)) {
    std::ostringstream msg;
    msg << "sampleMeshUniform: the mesh (" << mesh.numVertices () << " vertices, " << nf
        << " faces) has no surface area to sample; give a mesh with non-degenerate triangles";
    throw InputError (msg.str ());
  }

  std::mt19937_64 rng (seed);
  MeshSamples out;
  out.points.resize (static_cast<Eigen::Index> (count), 3);
  out.locations.resize (count);
  for (std::size_t i = 0; i < count; ++i) {
    const double target = uniform01 (rng) * total;
    auto it = std::upper_bound (cumulative.begin (), cumulative.end (), target);
    const int f = static_cast<int> (std::min<std::ptrdiff_t> (it - cumulative.begin (), nf - 1));
    // Uniform point in a triangle: (1 - sqrt(u), sqrt(u)(1 - v), sqrt(u) v).
    const double su = std::sqrt (uniform01 (rng));
    const double v = uniform01 (rng);
    const Eigen::Vector3d bary (1.0 - su, su * (1.0 - v), su * v);
    out.locations[i].face = f;
    out.locations[i].barycentric = bary;
    out.points.row (static_cast<Eigen::Index> (i)) = out.positionOn (mesh, i).transpose ();
  }
  return out;
}

Eigen::MatrixX3d
locationsToPoints (const TriangleMesh& mesh, const std::vector<SurfaceLocation>& locations)
{
  Eigen::MatrixX3d out (static_cast<Eigen::Index> (locations.size ()), 3);
  for (std::size_t i = 0; i < locations.size (); ++i)
    out.row (static_cast<Eigen::Index> (i)) = locationToPoint (mesh, locations[i]).transpose ();
  return out;
}

} // namespace autopose

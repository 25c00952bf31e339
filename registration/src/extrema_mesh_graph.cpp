// The template's body graph over its own mesh connectivity: voxel-sized pieces of the surface,
// linked where a mesh edge joins them, so that near contacts cannot bridge.
#include <autopose/registration/extrema_mesh_graph.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <utility>
#include <vector>

namespace autopose {
namespace registration {

namespace {

int
findRoot (std::vector<int>& parent, int v)
{
  while (parent[static_cast<std::size_t> (v)] != v) {
    parent[static_cast<std::size_t> (v)] = parent[static_cast<std::size_t> (parent[static_cast<std::size_t> (v)])];
    v = parent[static_cast<std::size_t> (v)];
  }
  return v;
}

/** Pairs of faces that share an edge (each interior edge once; edges of more than two faces give
  * every pair of consecutive faces). */
std::vector<std::pair<int, int>>
adjacentFaces (const TriangleMesh& mesh)
{
  const int faces = static_cast<int> (mesh.numFaces ());
  std::vector<std::pair<std::uint64_t, int>> edges;
  edges.reserve (static_cast<std::size_t> (faces) * 3);
  for (int f = 0; f < faces; ++f)
    for (int k = 0; k < 3; ++k) {
      const auto a = static_cast<std::uint64_t> (mesh.faces (f, k));
      const auto b = static_cast<std::uint64_t> (mesh.faces (f, (k + 1) % 3));
      edges.emplace_back (std::min (a, b) << 32 | std::max (a, b), f);
    }
  std::sort (edges.begin (), edges.end ());
  std::vector<std::pair<int, int>> pairs;
  pairs.reserve (edges.size () / 2);
  for (std::size_t i = 1; i < edges.size (); ++i)
    if (edges[i].first == edges[i - 1].first && edges[i].second != edges[i - 1].second)
      pairs.emplace_back (edges[i - 1].second, edges[i].second);
  return pairs;
}

/** Per face: the key of the cell (edge size, corner origin) holding its centroid. */
std::vector<std::uint64_t>
faceCells (const TriangleMesh& mesh, const Eigen::Vector3d& origin, double size)
{
  std::vector<std::uint64_t> cell (static_cast<std::size_t> (mesh.numFaces ()));
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f) {
    const Eigen::Vector3d c = (mesh.vertices.row (mesh.faces (f, 0)) + mesh.vertices.row (mesh.faces (f, 1)) +
                               mesh.vertices.row (mesh.faces (f, 2))).transpose () / 3.0;
    const Eigen::Vector3d q = ((c - origin) / size).array ().floor ().max (0.0);
    cell[static_cast<std::size_t> (f)] = static_cast<std::uint64_t> (q.x ()) << 42 |
                                         static_cast<std::uint64_t> (q.y ()) << 21 |
                                         static_cast<std::uint64_t> (q.z ());
  }
  return cell;
}

/** Merges every piece without a sample into a neighbouring piece that has samples (repeated until
  * none is left next to one). */
void
mergeEmptyPieces (const std::vector<std::pair<int, int>>& pairs, std::vector<int>& parent, std::vector<int>& count)
{
  for (bool changed = true; changed;) {
    changed = false;
    for (const auto& p : pairs) {
      const int a = findRoot (parent, p.first), b = findRoot (parent, p.second);
      if (a == b || (count[static_cast<std::size_t> (a)] > 0) == (count[static_cast<std::size_t> (b)] > 0))
        continue;
      const int empty = count[static_cast<std::size_t> (a)] > 0 ? b : a;
      parent[static_cast<std::size_t> (empty)] = empty == a ? b : a;
      changed = true;
    }
  }
}

/** Whether two cell keys are the same or one of the 26 adjacent cells. */
bool
adjacentCells (std::uint64_t a, std::uint64_t b)
{
  for (int shift : {0, 21, 42}) {
    const auto ca = static_cast<std::int64_t> ((a >> shift) & 0x1FFFFF), cb = static_cast<std::int64_t> ((b >> shift) & 0x1FFFFF);
    if (std::abs (ca - cb) > 1)
      return false;
  }
  return true;
}

/** Adds the links of the point graph's kind that run along the surface: a node to the nodes two
  * mesh links away whose cells are adjacent to its own. Links between face-sharing pieces alone are
  * those of a 4-connected grid and overestimate surface distances (by 8-10 % on a body); the point
  * graph links all 26 adjacent cells. Sorted, unique (a < b). */
void
addTwoStepLinks (int n, const std::vector<std::uint64_t>& node_cell, std::vector<std::pair<int, int>>& links)
{
  std::vector<int> offsets (static_cast<std::size_t> (n) + 1, 0), targets (2 * links.size ());
  for (const auto& l : links) {
    ++offsets[static_cast<std::size_t> (l.first) + 1];
    ++offsets[static_cast<std::size_t> (l.second) + 1];
  }
  for (int v = 0; v < n; ++v)
    offsets[static_cast<std::size_t> (v) + 1] += offsets[static_cast<std::size_t> (v)];
  std::vector<int> fill (offsets.begin (), offsets.end () - 1);
  for (const auto& l : links) {
    targets[static_cast<std::size_t> (fill[static_cast<std::size_t> (l.first)]++)] = l.second;
    targets[static_cast<std::size_t> (fill[static_cast<std::size_t> (l.second)]++)] = l.first;
  }
  const std::size_t direct = links.size ();
  for (int a = 0; a < n; ++a)
    for (int i = offsets[static_cast<std::size_t> (a)]; i < offsets[static_cast<std::size_t> (a) + 1]; ++i) {
      const int b = targets[static_cast<std::size_t> (i)];
      for (int j = offsets[static_cast<std::size_t> (b)]; j < offsets[static_cast<std::size_t> (b) + 1]; ++j) {
        const int c = targets[static_cast<std::size_t> (j)];
        if (c > a && adjacentCells (node_cell[static_cast<std::size_t> (a)], node_cell[static_cast<std::size_t> (c)]))
          links.emplace_back (a, c);
      }
    }
  if (links.size () == direct)
    return;
  std::sort (links.begin (), links.end ());
  links.erase (std::unique (links.begin (), links.end ()), links.end ());
}

/** Node of each node in the largest connected part of the edge list, -1 elsewhere. */
std::vector<int>
largestPart (int n, const std::vector<std::pair<int, int>>& edges)
{
  std::vector<int> parent (static_cast<std::size_t> (n));
  for (int v = 0; v < n; ++v)
    parent[static_cast<std::size_t> (v)] = v;
  for (const auto& e : edges)
    parent[static_cast<std::size_t> (findRoot (parent, e.first))] = findRoot (parent, e.second);
  std::vector<int> size (static_cast<std::size_t> (n), 0);
  for (int v = 0; v < n; ++v)
    ++size[static_cast<std::size_t> (findRoot (parent, v))];
  const int largest = static_cast<int> (std::max_element (size.begin (), size.end ()) - size.begin ());
  std::vector<int> index (static_cast<std::size_t> (n), -1);
  int m = 0;
  for (int v = 0; v < n; ++v)
    if (findRoot (parent, v) == largest)
      index[static_cast<std::size_t> (v)] = m++;
  return index;
}

} // namespace

void
buildMeshBodyGraph (const TriangleMesh& mesh, const MeshSamples& samples, const BodyGraphParameters& parameters,
                    BodyGraph& graph)
{
  // The voxel size the point graph of the same samples has, so that template and scan graphs
  // are alike in resolution.
  BodyGraph points_graph;
  buildBodyGraph (samples.points, parameters, points_graph);
  graph = BodyGraph ();
  const int count_points = static_cast<int> (samples.points.rows ());
  graph.node_of_point.assign (static_cast<std::size_t> (count_points), -1);
  const int faces = static_cast<int> (mesh.numFaces ());
  if (points_graph.size () == 0 || faces == 0 || samples.locations.size () != static_cast<std::size_t> (count_points))
    return;
  const double size = points_graph.voxel_size;
  const std::vector<std::uint64_t> cell = faceCells (mesh, mesh.vertices.colwise ().minCoeff ().transpose (), size);
  const std::vector<std::pair<int, int>> pairs = adjacentFaces (mesh);

  // Pieces: faces of one cell joined by their shared edges.
  std::vector<int> parent (static_cast<std::size_t> (faces));
  for (int f = 0; f < faces; ++f)
    parent[static_cast<std::size_t> (f)] = f;
  for (const auto& p : pairs)
    if (cell[static_cast<std::size_t> (p.first)] == cell[static_cast<std::size_t> (p.second)])
      parent[static_cast<std::size_t> (findRoot (parent, p.first))] = findRoot (parent, p.second);
  std::vector<int> face_of_point (static_cast<std::size_t> (count_points), -1);
  std::vector<int> count (static_cast<std::size_t> (faces), 0);
  for (int i = 0; i < count_points; ++i) {
    const int f = samples.locations[static_cast<std::size_t> (i)].face;
    if (f < 0 || f >= faces || !samples.points.row (i).allFinite ())
      continue;
    face_of_point[static_cast<std::size_t> (i)] = f;
    ++count[static_cast<std::size_t> (findRoot (parent, f))];
  }
  mergeEmptyPieces (pairs, parent, count);

  // Nodes in order of their first sample; links along mesh edges between different nodes.
  std::vector<int> node_of_root (static_cast<std::size_t> (faces), -1);
  int n = 0;
  for (int i = 0; i < count_points; ++i)
    if (face_of_point[static_cast<std::size_t> (i)] >= 0) {
      int& node = node_of_root[static_cast<std::size_t> (findRoot (parent, face_of_point[static_cast<std::size_t> (i)]))];
      if (node < 0)
        node = n++;
    }
  std::vector<std::pair<int, int>> links;
  for (const auto& p : pairs) {
    const int a = node_of_root[static_cast<std::size_t> (findRoot (parent, p.first))];
    const int b = node_of_root[static_cast<std::size_t> (findRoot (parent, p.second))];
    if (a >= 0 && b >= 0 && a != b)
      links.emplace_back (std::min (a, b), std::max (a, b));
  }
  std::sort (links.begin (), links.end ());
  links.erase (std::unique (links.begin (), links.end ()), links.end ());
  if (n <= std::max (2, parameters.k_neighbours) || links.empty ())
    return;
  std::vector<std::uint64_t> node_cell (static_cast<std::size_t> (n));
  for (int f = 0; f < faces; ++f)
    if (parent[static_cast<std::size_t> (f)] == f && node_of_root[static_cast<std::size_t> (f)] >= 0)
      node_cell[static_cast<std::size_t> (node_of_root[static_cast<std::size_t> (f)])] = cell[static_cast<std::size_t> (f)];
  addTwoStepLinks (n, node_cell, links);
  const std::vector<int> kept = largestPart (n, links);
  const int m = *std::max_element (kept.begin (), kept.end ()) + 1;

  graph.nodes = Eigen::MatrixX3d::Zero (m, 3);
  std::vector<int> members (static_cast<std::size_t> (m), 0);
  for (int i = 0; i < count_points; ++i) {
    const int f = face_of_point[static_cast<std::size_t> (i)];
    const int w = f < 0 ? -1 : kept[static_cast<std::size_t> (node_of_root[static_cast<std::size_t> (findRoot (parent, f))])];
    graph.node_of_point[static_cast<std::size_t> (i)] = w;
    if (w < 0) {
      ++graph.dropped_points;
      continue;
    }
    graph.nodes.row (w) += samples.points.row (i);
    ++members[static_cast<std::size_t> (w)];
  }
  for (int w = 0; w < m; ++w)
    graph.nodes.row (w) /= static_cast<double> (members[static_cast<std::size_t> (w)]);
  graph.representative.assign (static_cast<std::size_t> (m), -1);
  std::vector<double> best (static_cast<std::size_t> (m), std::numeric_limits<double>::max ());
  for (int i = 0; i < count_points; ++i) {
    const int w = graph.node_of_point[static_cast<std::size_t> (i)];
    if (w < 0)
      continue;
    const double d = (samples.points.row (i) - graph.nodes.row (w)).squaredNorm ();
    if (d < best[static_cast<std::size_t> (w)]) {
      best[static_cast<std::size_t> (w)] = d;
      graph.representative[static_cast<std::size_t> (w)] = i;
    }
  }
  // CSR, each node's neighbours in increasing order.
  std::vector<std::pair<int, int>> directed;
  directed.reserve (2 * links.size ());
  for (const auto& l : links) {
    const int a = kept[static_cast<std::size_t> (l.first)], b = kept[static_cast<std::size_t> (l.second)];
    if (a >= 0 && b >= 0) {
      directed.emplace_back (a, b);
      directed.emplace_back (b, a);
    }
  }
  std::sort (directed.begin (), directed.end ());
  graph.offsets.assign (static_cast<std::size_t> (m) + 1, 0);
  graph.targets.reserve (directed.size ());
  graph.lengths.reserve (directed.size ());
  for (const auto& d : directed) {
    ++graph.offsets[static_cast<std::size_t> (d.first) + 1];
    graph.targets.push_back (d.second);
    graph.lengths.push_back ((graph.nodes.row (d.first) - graph.nodes.row (d.second)).norm ());
  }
  for (int w = 0; w < m; ++w)
    graph.offsets[static_cast<std::size_t> (w) + 1] += graph.offsets[static_cast<std::size_t> (w)];
  graph.voxel_size = size;
  graph.diagonal = points_graph.diagonal;
  graph.pieces = 1;
}

} // namespace registration
} // namespace autopose

namespace autopose {
namespace registration {

bool
analyseTemplateBody (const Eigen::MatrixX3d& points, const Eigen::MatrixXd* embedding,
                     const ExtremaParameters& parameters, const BodyGraph* mesh_graph, BodyAnalysis& body)
{
  analyseBody (points, embedding, parameters, body);
  auto strong = [&] (const BodyAnalysis& b) {
    int count = 0;
    for (std::size_t c = 0; c < b.candidates.size (); ++c)
      count += !b.from_embedding[c] && b.strength[c] >= parameters.min_labelled_strength;
    return count;
  };
  if (!mesh_graph || mesh_graph->size () < 10 || strong (body) >= kNumExtremities)
    return false;
  AnalysisStop over_mesh;
  over_mesh.graph = mesh_graph;
  ExtremaParameters once = parameters;
  once.refine_factor = 1.0;  // nothing left to separate
  BodyAnalysis on_mesh;
  analyseBody (points, embedding, once, over_mesh, on_mesh);
  if (strong (on_mesh) <= strong (body))
    return false;
  body = std::move (on_mesh);
  return true;
}

} // namespace registration
} // namespace autopose

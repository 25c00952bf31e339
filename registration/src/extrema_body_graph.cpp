#include <autopose/registration/extrema_body_graph.h>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numeric>
#include <unordered_map>

namespace autopose {
namespace registration {

const char*
extremityName (Extremity e)
{
  switch (e) {
  case Extremity::kHead:
    return "head";
  case Extremity::kLeftHand:
    return "left_hand";
  case Extremity::kRightHand:
    return "right_hand";
  case Extremity::kLeftFoot:
    return "left_foot";
  case Extremity::kRightFoot:
    return "right_foot";
  }
  return "unknown";
}

namespace {

constexpr std::int64_t kKeyMask = 0x1FFFFF;  // 21 bits per axis in a hash key

std::uint64_t
cellKey (std::int64_t x, std::int64_t y, std::int64_t z)
{
  return (static_cast<std::uint64_t> (x & kKeyMask) << 42) | (static_cast<std::uint64_t> (y & kKeyMask) << 21) |
         static_cast<std::uint64_t> (z & kKeyMask);
}

/** Voxel ids of the cells of a grid: a dense array over the occupied box when it is small enough
  * (a body is about 100 x 40 x 30 cells: far cheaper than hashing), else a hash map of the cell keys. */
class CellLookup
{
public:
  /** Dense when every coordinate fits the hash key and the box has at most kMaxDenseCells cells. */
  void
  reset (const std::array<std::int64_t, 3>& max_cell)
  {
    dense_.clear ();
    sparse_.clear ();
    dims_ = {{max_cell[0] + 1, max_cell[1] + 1, max_cell[2] + 1}};
    use_dense_ = max_cell[0] < kKeyMask && max_cell[1] < kKeyMask && max_cell[2] < kKeyMask &&
                 dims_[0] * dims_[1] * dims_[2] <= kMaxDenseCells;
    if (use_dense_)
      dense_.assign (static_cast<std::size_t> (dims_[0] * dims_[1] * dims_[2]), -1);
  }
  /** The id of the cell, inserting next_id when the cell is new; second = inserted. */
  std::pair<int, bool>
  emplace (const std::array<std::int64_t, 3>& c, int next_id)
  {
    if (use_dense_) {
      int& slot = dense_[static_cast<std::size_t> ((c[0] * dims_[1] + c[1]) * dims_[2] + c[2])];
      if (slot >= 0)
        return {slot, false};
      slot = next_id;
      return {next_id, true};
    }
    auto it = sparse_.emplace (cellKey (c[0], c[1], c[2]), next_id);
    return {it.first->second, it.second};
  }
  /** The id of the cell, -1 when empty (negative coordinates are empty). */
  int
  find (std::int64_t x, std::int64_t y, std::int64_t z) const
  {
    if (use_dense_) {
      if (x < 0 || y < 0 || z < 0 || x >= dims_[0] || y >= dims_[1] || z >= dims_[2])
        return -1;
      return dense_[static_cast<std::size_t> ((x * dims_[1] + y) * dims_[2] + z)];
    }
    const auto it = sparse_.find (cellKey (x, y, z));
    return it == sparse_.end () ? -1 : it->second;
  }

private:
  static constexpr std::int64_t kMaxDenseCells = std::int64_t (1) << 24;
  std::array<std::int64_t, 3> dims_{{0, 0, 0}};
  bool use_dense_ = false;
  std::vector<int> dense_;
  std::unordered_map<std::uint64_t, int> sparse_;
};

/** Cell of a point of the principal frame on the grid with corner lo and cell size. */
std::array<std::int64_t, 3>
cellOf (const Eigen::MatrixX3d& frame, int i, const Eigen::Vector3d& lo, double size)
{
  const Eigen::Vector3d q = (frame.row (i).transpose () - lo) / size;
  return {{static_cast<std::int64_t> (std::max (0.0, std::floor (q.x ()))),
           static_cast<std::int64_t> (std::max (0.0, std::floor (q.y ()))),
           static_cast<std::int64_t> (std::max (0.0, std::floor (q.z ())))}};
}

struct VoxelResult
{
  std::vector<int> voxel_of_point;
  std::vector<std::array<std::int64_t, 3>> cell;  ///< per voxel
  CellLookup lookup;                              ///< cell -> voxel
  double size = 0.0;                              ///< the cell size used
  int count = 0;
};

/** Voxel ids in order of first appearance among the valid points (the graph's node order). */
void
voxelize (const Eigen::MatrixX3d& frame, const std::vector<int>& valid, const Eigen::Vector3d& lo, double size,
          std::vector<std::array<std::int64_t, 3>>& cells, VoxelResult& out)
{
  out.voxel_of_point.assign (static_cast<std::size_t> (frame.rows ()), -1);
  out.cell.clear ();
  out.size = size;
  out.count = 0;
  cells.resize (valid.size ());
  const int count = static_cast<int> (valid.size ());
  std::int64_t max_x = 0, max_y = 0, max_z = 0;
  for (int k = 0; k < count; ++k) {
    const auto c = cellOf (frame, valid[static_cast<std::size_t> (k)], lo, size);
    cells[static_cast<std::size_t> (k)] = c;
    max_x = std::max (max_x, c[0]);
    max_y = std::max (max_y, c[1]);
    max_z = std::max (max_z, c[2]);
  }
  const std::array<std::int64_t, 3> max_cell{{max_x, max_y, max_z}};
  out.lookup.reset (max_cell);
  for (std::size_t k = 0; k < valid.size (); ++k) {
    const auto id = out.lookup.emplace (cells[k], out.count);
    if (id.second) {
      ++out.count;
      out.cell.push_back (cells[k]);
    }
    out.voxel_of_point[static_cast<std::size_t> (valid[k])] = id.first;
  }
}

int
findRoot (std::vector<int>& parent, int v)
{
  while (parent[static_cast<std::size_t> (v)] != v) {
    parent[static_cast<std::size_t> (v)] = parent[static_cast<std::size_t> (parent[static_cast<std::size_t> (v)])];
    v = parent[static_cast<std::size_t> (v)];
  }
  return v;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr
toCloud (const Eigen::MatrixX3d& nodes, const std::vector<int>& subset)
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud (new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize (subset.size ());
  for (std::size_t i = 0; i < subset.size (); ++i)
    (*cloud)[i].getVector3fMap () = nodes.row (subset[i]).transpose ().cast<float> ();
  return cloud;
}

/** The valid points in their own principal frame (centred on their centroid, PCA axes), with its
  * bounding box. The voxel grid lives in this frame, with cell boundaries at multiples of the voxel
  * size from the centroid, so that the same body moved rigidly gives the same nodes and graph (axis
  * sign flips of the frame map this grid onto itself). */
struct PrincipalFrame
{
  Eigen::Vector3d mean = Eigen::Vector3d::Zero ();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity ();
  Eigen::MatrixX3d frame;  ///< per input point, NaN rows for invalid ones
  Eigen::Vector3d lo, hi;  ///< bounding box in the frame
  double diagonal = 0.0;   ///< of that box

  /** The cell corner at or below lo on the centroid-anchored lattice of this cell size. */
  Eigen::Vector3d
  gridOrigin (double cell) const
  {
    return (cell * (lo / cell).array ().floor ()).matrix ();
  }
};

PrincipalFrame
principalFrame (const Eigen::MatrixX3d& points, const std::vector<int>& valid)
{
  PrincipalFrame f;
  for (int i : valid)
    f.mean += points.row (i).transpose ();
  f.mean /= static_cast<double> (valid.size ());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero ();
  for (int i : valid) {
    const Eigen::Vector3d d = points.row (i).transpose () - f.mean;
    covariance += d * d.transpose ();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca (covariance);
  f.axes = pca.eigenvectors ();
  f.frame = Eigen::MatrixX3d::Constant (points.rows (), 3, std::numeric_limits<double>::quiet_NaN ());
  for (int i : valid)
    f.frame.row (i) = (points.row (i) - f.mean.transpose ()) * f.axes;
  f.lo = Eigen::Vector3d::Constant (std::numeric_limits<double>::max ());
  f.hi = -f.lo;
  for (int i : valid) {
    f.lo = f.lo.cwiseMin (f.frame.row (i).transpose ());
    f.hi = f.hi.cwiseMax (f.frame.row (i).transpose ());
  }
  f.diagonal = (f.hi - f.lo).norm ();
  return f;
}

/** The voxel nodes: centroid and representative (the input point nearest it) per voxel. */
struct VoxelNodes
{
  VoxelResult vox;
  double size = 0.0;           ///< the final voxel size
  Eigen::Vector3d lo;          ///< the final grid's origin
  Eigen::MatrixX3d centroid;
  std::vector<int> representative;
};

/** Voxel size for about target nodes: a body's surface area is about diagonal^2 / 2, refined on the
  * actual count (at most four tries, within 15 %). */
void
voxelNodes (const Eigen::MatrixX3d& points, const std::vector<int>& valid, const PrincipalFrame& f, int target,
            VoxelNodes& out)
{
  double size = std::sqrt (0.5 * f.diagonal * f.diagonal / target);
  std::vector<std::array<std::int64_t, 3>> cells;
  for (int iteration = 0; iteration < 4; ++iteration) {
    voxelize (f.frame, valid, f.gridOrigin (size), size, cells, out.vox);
    const double ratio = static_cast<double> (out.vox.count) / target;
    if (ratio > 0.85 && ratio < 1.15)
      break;
    size *= std::sqrt (ratio);
  }
  out.size = size;
  out.lo = f.gridOrigin (size);
  const int n = out.vox.count;
  out.centroid = Eigen::MatrixX3d::Zero (n, 3);
  std::vector<int> count (static_cast<std::size_t> (n), 0);
  for (int i : valid) {
    const int v = out.vox.voxel_of_point[static_cast<std::size_t> (i)];
    out.centroid.row (v) += points.row (i);
    ++count[static_cast<std::size_t> (v)];
  }
  for (int v = 0; v < n; ++v)
    out.centroid.row (v) /= static_cast<double> (count[static_cast<std::size_t> (v)]);
  out.representative.assign (static_cast<std::size_t> (n), -1);
  std::vector<double> best (static_cast<std::size_t> (n), std::numeric_limits<double>::max ());
  for (int i : valid) {
    const int v = out.vox.voxel_of_point[static_cast<std::size_t> (i)];
    const double d = (points.row (i) - out.centroid.row (v)).squaredNorm ();
    if (d < best[static_cast<std::size_t> (v)]) {
      best[static_cast<std::size_t> (v)] = d;
      out.representative[static_cast<std::size_t> (v)] = i;
    }
  }
}

/** Each node's cell on the final grid and the cell lookup. When the size search stopped without
  * converging, the voxels were made with the size before its last update: their cells on the final
  * grid are then those of each voxel's first point (a collision keeps the first voxel, the others
  * keep cell 0), in a hashed lookup (stale). */
const CellLookup&
finalCells (const PrincipalFrame& f, const std::vector<int>& valid, const VoxelNodes& nodes,
            std::vector<std::array<std::int64_t, 3>>& cell, CellLookup& stale)
{
  const int n = nodes.vox.count;
  if (nodes.vox.size == nodes.size) {
    cell = nodes.vox.cell;
    return nodes.vox.lookup;
  }
  cell.assign (static_cast<std::size_t> (n), std::array<std::int64_t, 3>{{0, 0, 0}});
  stale.reset ({{kKeyMask, kKeyMask, kKeyMask}});  // hashed
  int inserted = 0;
  for (int i : valid) {
    if (inserted == n)
      break;
    const int v = nodes.vox.voxel_of_point[static_cast<std::size_t> (i)];
    const auto c = cellOf (f.frame, i, nodes.lo, nodes.size);
    if (stale.emplace (c, v).second) {
      cell[static_cast<std::size_t> (v)] = c;
      ++inserted;
    }
  }
  return stale;
}

/** Node adjacency in CSR, each node's list sorted by neighbour index, as (neighbour, length). */
struct Adjacency
{
  std::vector<int> offsets;
  std::vector<std::pair<int, double>> edges;

  std::pair<std::vector<std::pair<int, double>>::const_iterator, std::vector<std::pair<int, double>>::const_iterator>
  of (int v) const
  {
    return std::make_pair (edges.begin () + offsets[static_cast<std::size_t> (v)],
                           edges.begin () + offsets[static_cast<std::size_t> (v) + 1]);
  }
};

/** Edges to the nodes of the 26 adjacent voxels (a radius graph of about 1.7 voxels, found by cell
  * lookup: a kd-tree query costs 10x more here), without those longer than max_edge_factor x the
  * median edge (outliers). \return false when there is no edge at all. */
bool
voxelAdjacency (const Eigen::MatrixX3d& centroid, const std::vector<std::array<std::int64_t, 3>>& cell,
                const CellLookup& node_of_cell, double max_edge_factor, Adjacency& adjacency)
{
  const int n = static_cast<int> (centroid.rows ());
  // Each node's larger neighbours, found once per edge and sorted by index, in its own slots.
  constexpr int kSlots = 26;
  std::vector<std::pair<int, double>> larger (static_cast<std::size_t> (n) * kSlots);
  std::vector<int> larger_count (static_cast<std::size_t> (n), 0);
  for (int v = 0; v < n; ++v) {
    const auto& c = cell[static_cast<std::size_t> (v)];
    const auto first = larger.begin () + static_cast<long> (v) * kSlots;
    int found = 0;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          if (c[0] + dx < 0 || c[1] + dy < 0 || c[2] + dz < 0)
            continue;
          const int u = node_of_cell.find (c[0] + dx, c[1] + dy, c[2] + dz);
          if (u <= v)
            continue;
          first[found++] = {u, (centroid.row (v) - centroid.row (u)).norm ()};
        }
    std::sort (first, first + found);
    larger_count[static_cast<std::size_t> (v)] = found;
  }
  auto edge = [&] (int v, int j) -> const std::pair<int, double>& {
    return larger[static_cast<std::size_t> (v) * kSlots + static_cast<std::size_t> (j)];
  };
  std::vector<double> edge_lengths;
  edge_lengths.reserve (static_cast<std::size_t> (n) * 13);
  for (int v = 0; v < n; ++v)
    for (int j = 0; j < larger_count[static_cast<std::size_t> (v)]; ++j)
      edge_lengths.push_back (edge (v, j).second);
  if (edge_lengths.empty ())
    return false;
  std::nth_element (edge_lengths.begin (), edge_lengths.begin () + static_cast<long> (edge_lengths.size () / 2),
                    edge_lengths.end ());
  const double max_edge = max_edge_factor * edge_lengths[edge_lengths.size () / 2];
  // A node's smaller neighbours (appended in increasing order while they are visited) come before
  // its larger ones.
  std::vector<int> degree (static_cast<std::size_t> (n), 0);
  for (int v = 0; v < n; ++v)
    for (int j = 0; j < larger_count[static_cast<std::size_t> (v)]; ++j)
      if (!(edge (v, j).second > max_edge)) {
        ++degree[static_cast<std::size_t> (v)];
        ++degree[static_cast<std::size_t> (edge (v, j).first)];
      }
  adjacency.offsets.assign (static_cast<std::size_t> (n) + 1, 0);
  for (int v = 0; v < n; ++v)
    adjacency.offsets[static_cast<std::size_t> (v) + 1] =
        adjacency.offsets[static_cast<std::size_t> (v)] + degree[static_cast<std::size_t> (v)];
  adjacency.edges.assign (static_cast<std::size_t> (adjacency.offsets.back ()), std::pair<int, double> ());
  std::vector<int> fill (adjacency.offsets.begin (), adjacency.offsets.end () - 1);
  for (int v = 0; v < n; ++v)
    for (int j = 0; j < larger_count[static_cast<std::size_t> (v)]; ++j) {
      const auto& e = edge (v, j);
      if (e.second > max_edge)
        continue;
      adjacency.edges[static_cast<std::size_t> (fill[static_cast<std::size_t> (v)]++)] = e;
      adjacency.edges[static_cast<std::size_t> (fill[static_cast<std::size_t> (e.first)]++)] = {v, e.second};
    }
  return true;
}

/** Connected pieces of the adjacency; kept: the largest and those of at least min_size nodes. */
struct Pieces
{
  std::vector<int> component;   ///< per node
  std::vector<int> size;        ///< per piece
  std::vector<char> kept;       ///< per piece
  int largest = -1;
  int kept_count = 0;
};

Pieces
findPieces (const Adjacency& adjacency, int n, double min_component_fraction)
{
  Pieces p;
  p.component.assign (static_cast<std::size_t> (n), -1);
  for (int s = 0; s < n; ++s) {
    if (p.component[static_cast<std::size_t> (s)] >= 0)
      continue;
    const int c = static_cast<int> (p.size.size ());
    p.size.push_back (0);
    std::vector<int> stack{s};
    p.component[static_cast<std::size_t> (s)] = c;
    while (!stack.empty ()) {
      const int v = stack.back ();
      stack.pop_back ();
      ++p.size[static_cast<std::size_t> (c)];
      const auto range = adjacency.of (v);
      for (auto e = range.first; e != range.second; ++e)
        if (p.component[static_cast<std::size_t> (e->first)] < 0) {
          p.component[static_cast<std::size_t> (e->first)] = c;
          stack.push_back (e->first);
        }
    }
  }
  p.largest = static_cast<int> (std::max_element (p.size.begin (), p.size.end ()) - p.size.begin ());
  const int min_size = std::max (1, static_cast<int> (min_component_fraction * n));
  p.kept.assign (p.size.size (), 0);
  for (std::size_t c = 0; c < p.size.size (); ++c)
    if (p.size[c] >= min_size || static_cast<int> (c) == p.largest) {
      p.kept[c] = 1;
      ++p.kept_count;
    }
  return p;
}

struct Bridge
{
  int a, b;
  double length;
};

/** Bridges the kept pieces to the main one, closest gap first, while the gap is at most max_gap
  * (occlusion splits limbs off). in_main: per node, in the main piece after bridging. */
void
bridgePieces (const Eigen::MatrixX3d& centroid, const Pieces& pieces, double max_gap, std::vector<char>& in_main,
              std::vector<Bridge>& bridges, std::vector<char>& has_bridge)
{
  const int n = static_cast<int> (centroid.rows ());
  in_main.assign (static_cast<std::size_t> (n), 0);
  for (int v = 0; v < n; ++v)
    in_main[static_cast<std::size_t> (v)] = pieces.component[static_cast<std::size_t> (v)] == pieces.largest;
  has_bridge.assign (static_cast<std::size_t> (n), 0);
  for (int merge = 1; merge < pieces.kept_count; ++merge) {
    std::vector<int> main_nodes;
    for (int v = 0; v < n; ++v)
      if (in_main[static_cast<std::size_t> (v)])
        main_nodes.push_back (v);
    pcl::KdTreeFLANN<pcl::PointXYZ> main_tree;
    main_tree.setInputCloud (toCloud (centroid, main_nodes));
    double best_gap = std::numeric_limits<double>::max ();
    int best_from = -1, best_to = -1;
    pcl::Indices nn (1);
    std::vector<float> d2 (1);
    pcl::PointXYZ q;
    for (int v = 0; v < n; ++v) {
      if (in_main[static_cast<std::size_t> (v)] ||
          !pieces.kept[static_cast<std::size_t> (pieces.component[static_cast<std::size_t> (v)])])
        continue;
      q.getVector3fMap () = centroid.row (v).transpose ().cast<float> ();
      if (main_tree.nearestKSearch (q, 1, nn, d2) == 1 && d2[0] < best_gap) {
        best_gap = d2[0];
        best_from = v;
        best_to = main_nodes[static_cast<std::size_t> (nn[0])];
      }
    }
    if (best_from < 0 || std::sqrt (best_gap) > max_gap)
      break;
    const double len = (centroid.row (best_from) - centroid.row (best_to)).norm ();
    bridges.push_back ({best_from, best_to, len});
    has_bridge[static_cast<std::size_t> (best_from)] = has_bridge[static_cast<std::size_t> (best_to)] = 1;
    const int c = pieces.component[static_cast<std::size_t> (best_from)];
    for (int v = 0; v < n; ++v)
      if (pieces.component[static_cast<std::size_t> (v)] == c)
        in_main[static_cast<std::size_t> (v)] = 1;
  }
}

/** The graph of the main piece: its nodes, edges (a node's own first, then its bridges) and the
  * node of every valid point (-1 when dropped). */
void
compactToMain (const VoxelNodes& nodes, const std::vector<int>& valid, const Adjacency& adjacency,
               const std::vector<char>& in_main, const std::vector<Bridge>& bridges, const std::vector<char>& has_bridge,
               BodyGraph& graph)
{
  const int n = nodes.vox.count;
  std::vector<int> new_index (static_cast<std::size_t> (n), -1);
  int m = 0;
  for (int v = 0; v < n; ++v)
    if (in_main[static_cast<std::size_t> (v)])
      new_index[static_cast<std::size_t> (v)] = m++;
  graph.nodes.resize (m, 3);
  graph.representative.resize (static_cast<std::size_t> (m));
  graph.offsets.assign (static_cast<std::size_t> (m) + 1, 0);
  graph.targets.reserve (adjacency.edges.size () + 2 * bridges.size ());
  graph.lengths.reserve (adjacency.edges.size () + 2 * bridges.size ());
  for (int v = 0; v < n; ++v) {
    const int w = new_index[static_cast<std::size_t> (v)];
    if (w < 0)
      continue;
    graph.nodes.row (w) = nodes.centroid.row (v);
    graph.representative[static_cast<std::size_t> (w)] = nodes.representative[static_cast<std::size_t> (v)];
    const auto range = adjacency.of (v);
    for (auto e = range.first; e != range.second; ++e)
      if (new_index[static_cast<std::size_t> (e->first)] >= 0) {
        graph.targets.push_back (new_index[static_cast<std::size_t> (e->first)]);
        graph.lengths.push_back (e->second);
      }
    if (has_bridge[static_cast<std::size_t> (v)])
      for (const Bridge& bridge : bridges)
        if (bridge.a == v || bridge.b == v) {
          const int other = bridge.a == v ? bridge.b : bridge.a;
          if (new_index[static_cast<std::size_t> (other)] >= 0) {
            graph.targets.push_back (new_index[static_cast<std::size_t> (other)]);
            graph.lengths.push_back (bridge.length);
          }
        }
    graph.offsets[static_cast<std::size_t> (w) + 1] = static_cast<int> (graph.targets.size ());
  }
  for (int i : valid) {
    const int w = new_index[static_cast<std::size_t> (nodes.vox.voxel_of_point[static_cast<std::size_t> (i)])];
    graph.node_of_point[static_cast<std::size_t> (i)] = w;
    if (w < 0)
      ++graph.dropped_points;
  }
}

} // namespace

void
buildBodyGraph (const Eigen::MatrixX3d& points, const BodyGraphParameters& parameters, BodyGraph& graph)
{
  graph = BodyGraph ();
  graph.node_of_point.assign (static_cast<std::size_t> (points.rows ()), -1);
  std::vector<int> valid;
  valid.reserve (static_cast<std::size_t> (points.rows ()));
  for (Eigen::Index i = 0; i < points.rows (); ++i)
    if (points.row (i).allFinite ())
      valid.push_back (static_cast<int> (i));
  const int k = std::max (2, parameters.k_neighbours);
  if (static_cast<int> (valid.size ()) <= k)
    return;
  const PrincipalFrame frame = principalFrame (points, valid);
  if (!(frame.diagonal > 0.0))
    return;
  // At least two points per node on average: finer voxels than the sampling leave holes in the
  // voxel adjacency (a sparse template sampling loses an arm that way).
  const int target = std::max (50, std::min (parameters.target_nodes, static_cast<int> (valid.size ()) / 2));
  VoxelNodes nodes;
  voxelNodes (points, valid, frame, target, nodes);
  graph.voxel_size = nodes.size;
  const int n = nodes.vox.count;
  if (n <= k)
    return;
  std::vector<std::array<std::int64_t, 3>> cell;
  CellLookup stale;
  const CellLookup& node_of_cell = finalCells (frame, valid, nodes, cell, stale);
  Adjacency adjacency;
  if (!voxelAdjacency (nodes.centroid, cell, node_of_cell, parameters.max_edge_factor, adjacency))
    return;
  const Pieces pieces = findPieces (adjacency, n, parameters.min_component_fraction);
  graph.pieces = pieces.kept_count;
  std::vector<char> in_main, has_bridge;
  std::vector<Bridge> bridges;
  bridgePieces (nodes.centroid, pieces, parameters.max_bridge_fraction * frame.diagonal, in_main, bridges, has_bridge);
  compactToMain (nodes, valid, adjacency, in_main, bridges, has_bridge, graph);
  // In the principal frame too (invariant to a rigid motion).
  const Eigen::MatrixX3d node_frame = (graph.nodes.rowwise () - frame.mean.transpose ()) * frame.axes;
  graph.diagonal = (node_frame.colwise ().maxCoeff () - node_frame.colwise ().minCoeff ()).norm ();
}

namespace {

/** Indexed binary min-heap of nodes by distance, with decrease-key: each node enters once (the
  * lazy-deletion priority queue pushed every improvement, 2-3 x the nodes), and the keys live in
  * the heap entries (no indirection while sifting). Any correct label-setting order gives the same
  * distances: a node's distance is the minimum of its settled neighbours' distance plus the edge,
  * each sum rounded once; only the order of equal keys may differ. */
class NodeHeap
{
public:
  void
  reset (int n)
  {
    heap_.clear ();
    heap_.reserve (static_cast<std::size_t> (n));
    position_.assign (static_cast<std::size_t> (n), -1);
  }
  bool
  empty () const
  {
    return heap_.empty ();
  }
  /** Inserts v with key k, or lowers its key to k. */
  void
  update (int v, double k)
  {
    int i = position_[static_cast<std::size_t> (v)];
    if (i < 0) {
      i = static_cast<int> (heap_.size ());
      heap_.push_back ({k, v});
    }
    siftUp (i, {k, v});
  }
  /** Removes the node of least key. */
  int
  pop ()
  {
    const int top = heap_.front ().node;
    position_[static_cast<std::size_t> (top)] = -1;
    const Entry last = heap_.back ();
    heap_.pop_back ();
    if (!heap_.empty ())
      siftDown (0, last);
    return top;
  }

private:
  struct Entry
  {
    double key;
    int node;
  };
  void
  place (int i, const Entry& e)
  {
    heap_[static_cast<std::size_t> (i)] = e;
    position_[static_cast<std::size_t> (e.node)] = i;
  }
  void
  siftUp (int i, const Entry& e)
  {
    while (i > 0) {
      const int parent = (i - 1) / 2;
      if (!(e.key < heap_[static_cast<std::size_t> (parent)].key))
        break;
      place (i, heap_[static_cast<std::size_t> (parent)]);
      i = parent;
    }
    place (i, e);
  }
  void
  siftDown (int i, const Entry& e)
  {
    const int size = static_cast<int> (heap_.size ());
    for (;;) {
      int child = 2 * i + 1;
      if (child >= size)
        break;
      if (child + 1 < size && heap_[static_cast<std::size_t> (child + 1)].key < heap_[static_cast<std::size_t> (child)].key)
        ++child;
      if (!(heap_[static_cast<std::size_t> (child)].key < e.key))
        break;
      place (i, heap_[static_cast<std::size_t> (child)]);
      i = child;
    }
    place (i, e);
  }

  std::vector<Entry> heap_;
  std::vector<int> position_;  ///< index in heap_, -1 when not in it
};

} // namespace

void
geodesicDistances (const BodyGraph& graph, int source, std::vector<double>& distance)
{
  const int n = graph.size ();
  distance.assign (static_cast<std::size_t> (n), std::numeric_limits<double>::infinity ());
  if (source < 0 || source >= n)
    return;
  // One heap per thread, reused: no allocation per run once it has grown (candidate fields may be
  // computed in parallel, ExtremaParameters::threads).
  thread_local NodeHeap heap;
  heap.reset (n);
  double* d = distance.data ();
  const int* offsets = graph.offsets.data ();
  const int* targets = graph.targets.data ();
  const double* lengths = graph.lengths.data ();
  d[source] = 0.0;
  heap.update (source, 0.0);
  while (!heap.empty ()) {
    const int v = heap.pop ();
    const double dv = d[v];
    for (int e = offsets[v]; e < offsets[v + 1]; ++e) {
      const int u = targets[e];
      const double du = dv + lengths[e];
      if (du < d[u]) {
        d[u] = du;
        heap.update (u, du);
      }
    }
  }
}

Eigen::MatrixXd
averageOverNodes (const BodyGraph& graph, const Eigen::MatrixXd& values)
{
  const int n = graph.size ();
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero (n, values.cols ());
  std::vector<int> count (static_cast<std::size_t> (n), 0);
  const Eigen::Index rows = std::min<Eigen::Index> (values.rows (), static_cast<Eigen::Index> (graph.node_of_point.size ()));
  for (Eigen::Index i = 0; i < rows; ++i) {
    const int v = graph.node_of_point[static_cast<std::size_t> (i)];
    if (v < 0 || !values.row (i).allFinite ())
      continue;
    sum.row (v) += values.row (i);
    ++count[static_cast<std::size_t> (v)];
  }
  for (int v = 0; v < n; ++v) {
    if (count[static_cast<std::size_t> (v)] > 0)
      sum.row (v) /= static_cast<double> (count[static_cast<std::size_t> (v)]);
    else
      sum.row (v).setConstant (std::numeric_limits<double>::quiet_NaN ());
  }
  return sum;
}

std::vector<std::pair<int, double>>
persistentPeaks (const BodyGraph& graph, const std::vector<double>& f, double min_persistence)
{
  const int n = graph.size ();
  std::vector<int> order;
  order.reserve (static_cast<std::size_t> (n));
  double f_min = std::numeric_limits<double>::infinity ();
  for (int v = 0; v < n; ++v)
    if (std::isfinite (f[static_cast<std::size_t> (v)])) {
      order.push_back (v);
      f_min = std::min (f_min, f[static_cast<std::size_t> (v)]);
    }
  // Ties broken by index: deterministic.
  std::sort (order.begin (), order.end (), [&f] (int a, int b) {
    return f[static_cast<std::size_t> (a)] > f[static_cast<std::size_t> (b)] ||
           (f[static_cast<std::size_t> (a)] == f[static_cast<std::size_t> (b)] && a < b);
  });
  std::vector<int> parent (static_cast<std::size_t> (n), -1);
  std::vector<int> peak (static_cast<std::size_t> (n), -1);
  std::vector<std::pair<int, double>> peaks;
  std::vector<int> roots;
  for (int v : order) {
    roots.clear ();
    for (int e = graph.offsets[static_cast<std::size_t> (v)]; e < graph.offsets[static_cast<std::size_t> (v) + 1]; ++e) {
      const int u = graph.targets[static_cast<std::size_t> (e)];
      if (parent[static_cast<std::size_t> (u)] < 0)
        continue;
      const int r = findRoot (parent, u);
      if (std::find (roots.begin (), roots.end (), r) == roots.end ())
        roots.push_back (r);
    }
    if (roots.empty ()) {
      parent[static_cast<std::size_t> (v)] = v;
      peak[static_cast<std::size_t> (v)] = v;
      continue;
    }
    int winner = roots[0];
    for (int r : roots)
      if (f[static_cast<std::size_t> (peak[static_cast<std::size_t> (r)])] >
          f[static_cast<std::size_t> (peak[static_cast<std::size_t> (winner)])])
        winner = r;
    parent[static_cast<std::size_t> (v)] = winner;
    for (int r : roots) {
      if (r == winner)
        continue;
      const int p = peak[static_cast<std::size_t> (r)];
      const double persistence = f[static_cast<std::size_t> (p)] - f[static_cast<std::size_t> (v)];
      if (persistence >= min_persistence)
        peaks.emplace_back (p, persistence);
      parent[static_cast<std::size_t> (r)] = winner;
    }
  }
  for (int v : order)
    if (parent[static_cast<std::size_t> (v)] == v) {
      const int p = peak[static_cast<std::size_t> (v)];
      peaks.emplace_back (p, f[static_cast<std::size_t> (p)] - f_min);
    }
  std::sort (peaks.begin (), peaks.end (), [] (const std::pair<int, double>& a, const std::pair<int, double>& b) {
    return a.second > b.second || (a.second == b.second && a.first < b.first);
  });
  return peaks;
}

} // namespace registration
} // namespace autopose

namespace autopose {
namespace registration {

namespace {

/** The input points binned on a dense grid of cells at least 2r wide (fewer cells to fill; a few
  * points per cell): every point within r of a
  * query lies in the 27 cells around the query's cell (an exact radius test, ~20 x cheaper than a
  * kd-tree query for the ~15,000 edge midpoints of a body). */
class PointBins
{
public:
  PointBins (const Eigen::MatrixX3d& points, double r) : points_ (points)
  {
    lo_ = Eigen::Vector3d::Constant (std::numeric_limits<double>::max ());
    Eigen::Vector3d hi = -lo_;
    for (Eigen::Index i = 0; i < points.rows (); ++i)
      if (points.row (i).allFinite ()) {
        lo_ = lo_.cwiseMin (points.row (i).transpose ());
        hi = hi.cwiseMax (points.row (i).transpose ());
      }
    if (!(hi.x () >= lo_.x ()))
      return;
    // Cells of at least r, at most 2^22 of them (a huge box gets wider cells: still exact).
    const Eigen::Vector3d extent = hi - lo_ + Eigen::Vector3d::Constant (r);
    cell_ = std::max (2.0 * r, std::cbrt (extent.prod () / static_cast<double> (1 << 22)));
    for (int a = 0; a < 3; ++a)
      dims_[a] = static_cast<std::int64_t> (std::floor (extent[a] / cell_)) + 1;
    start_.assign (static_cast<std::size_t> (dims_[0] * dims_[1] * dims_[2] + 1), 0);
    std::vector<std::int64_t> cell_of (static_cast<std::size_t> (points.rows ()), -1);
    for (Eigen::Index i = 0; i < points.rows (); ++i)
      if (points.row (i).allFinite ()) {
        cell_of[static_cast<std::size_t> (i)] = index (points.row (i).transpose ());
        ++start_[static_cast<std::size_t> (cell_of[static_cast<std::size_t> (i)]) + 1];
      }
    for (std::size_t c = 1; c < start_.size (); ++c)
      start_[c] += start_[c - 1];
    members_.resize (static_cast<std::size_t> (start_.back ()));
    std::vector<int> fill (start_.begin (), start_.end () - 1);
    for (Eigen::Index i = 0; i < points.rows (); ++i)
      if (cell_of[static_cast<std::size_t> (i)] >= 0)
        members_[static_cast<std::size_t> (fill[static_cast<std::size_t> (cell_of[static_cast<std::size_t> (i)])]++)] =
            static_cast<int> (i);
  }
  /** Whether any point lies within r of q (r at most the cell width). */
  bool
  anyWithin (const Eigen::Vector3d& q, double r) const
  {
    if (start_.empty ())
      return false;
    const double r2 = r * r;
    std::array<std::int64_t, 3> c;
    for (int a = 0; a < 3; ++a)
      c[a] = static_cast<std::int64_t> (std::floor ((q[a] - lo_[a]) / cell_));
    for (std::int64_t x = c[0] - 1; x <= c[0] + 1; ++x)
      for (std::int64_t y = c[1] - 1; y <= c[1] + 1; ++y)
        for (std::int64_t z = c[2] - 1; z <= c[2] + 1; ++z) {
          if (x < 0 || y < 0 || z < 0 || x >= dims_[0] || y >= dims_[1] || z >= dims_[2])
            continue;
          const std::size_t k = static_cast<std::size_t> ((x * dims_[1] + y) * dims_[2] + z);
          for (int m = start_[k]; m < start_[k + 1]; ++m)
            if ((points_.row (members_[static_cast<std::size_t> (m)]).transpose () - q).squaredNorm () <= r2)
              return true;
        }
    return false;
  }

private:
  std::int64_t
  index (const Eigen::Vector3d& p) const
  {
    std::array<std::int64_t, 3> c;
    for (int a = 0; a < 3; ++a)
      c[a] = std::min (dims_[a] - 1, std::max<std::int64_t> (0, static_cast<std::int64_t> (std::floor ((p[a] - lo_[a]) / cell_))));
    return (c[0] * dims_[1] + c[1]) * dims_[2] + c[2];
  }

  const Eigen::MatrixX3d& points_;
  Eigen::Vector3d lo_;
  double cell_ = 1.0;
  std::array<std::int64_t, 3> dims_{{0, 0, 0}};
  std::vector<int> start_;
  std::vector<int> members_;
};

} // namespace

int
cutContactEdges (const Eigen::MatrixX3d& points, BodyGraph& graph, double gap)
{
  const int n = graph.size ();
  if (n < 10 || !(graph.voxel_size > 0.0))
    return 0;
  const double empty = gap * graph.voxel_size;
  if (!(empty > 0.0))
    return 0;
  const PointBins bins (points, empty);
  // A contact edge spans the air between two sheets: the midpoint of its two surface points is far
  // from every input point, while on one sheet (even around a curved limb) it lies on or near it.
  // Edges shorter than 1.2 voxels join neighbouring voxels of one sheet.
  std::vector<char> cut (graph.targets.size (), 0);
  int cuts = 0;
  for (int v = 0; v < n; ++v) {
    const int pv = graph.representative[static_cast<std::size_t> (v)];
    for (int e = graph.offsets[static_cast<std::size_t> (v)]; e < graph.offsets[static_cast<std::size_t> (v) + 1]; ++e) {
      const int u = graph.targets[static_cast<std::size_t> (e)];
      if (u < v || graph.lengths[static_cast<std::size_t> (e)] < 1.2 * graph.voxel_size)
        continue;
      const int pu = graph.representative[static_cast<std::size_t> (u)];
      const Eigen::Vector3d mid = 0.5 * (points.row (pv) + points.row (pu)).transpose ();
      if (!bins.anyWithin (mid, empty)) {
        cut[static_cast<std::size_t> (e)] = 1;
        ++cuts;
      }
    }
  }
  if (cuts == 0)
    return 0;
  // Symmetric: an edge is cut when either direction is.
  for (int v = 0; v < n; ++v)
    for (int e = graph.offsets[static_cast<std::size_t> (v)]; e < graph.offsets[static_cast<std::size_t> (v) + 1]; ++e)
      if (cut[static_cast<std::size_t> (e)]) {
        const int u = graph.targets[static_cast<std::size_t> (e)];
        for (int f = graph.offsets[static_cast<std::size_t> (u)]; f < graph.offsets[static_cast<std::size_t> (u) + 1]; ++f)
          if (graph.targets[static_cast<std::size_t> (f)] == v)
            cut[static_cast<std::size_t> (f)] = 1;
      }
  // A contact is a second connection: a cut that splits a piece off was not one. Restore the cuts
  // at nodes off the main piece until it holds every node.
  std::vector<int> component (static_cast<std::size_t> (n));
  for (int round = 0; round < 8; ++round) {
    std::fill (component.begin (), component.end (), -1);
    std::vector<int> size;
    for (int s = 0; s < n; ++s) {
      if (component[static_cast<std::size_t> (s)] >= 0)
        continue;
      const int c = static_cast<int> (size.size ());
      size.push_back (0);
      std::vector<int> stack{s};
      component[static_cast<std::size_t> (s)] = c;
      while (!stack.empty ()) {
        const int v = stack.back ();
        stack.pop_back ();
        ++size.back ();
        for (int e = graph.offsets[static_cast<std::size_t> (v)]; e < graph.offsets[static_cast<std::size_t> (v) + 1]; ++e) {
          const int u = graph.targets[static_cast<std::size_t> (e)];
          if (!cut[static_cast<std::size_t> (e)] && component[static_cast<std::size_t> (u)] < 0) {
            component[static_cast<std::size_t> (u)] = c;
            stack.push_back (u);
          }
        }
      }
    }
    if (size.size () == 1)
      break;
    const int main = static_cast<int> (std::max_element (size.begin (), size.end ()) - size.begin ());
    for (int v = 0; v < n; ++v)
      if (component[static_cast<std::size_t> (v)] != main)
        for (int e = graph.offsets[static_cast<std::size_t> (v)]; e < graph.offsets[static_cast<std::size_t> (v) + 1]; ++e)
          if (cut[static_cast<std::size_t> (e)]) {
            cut[static_cast<std::size_t> (e)] = 0;
            const int u = graph.targets[static_cast<std::size_t> (e)];
            for (int f = graph.offsets[static_cast<std::size_t> (u)]; f < graph.offsets[static_cast<std::size_t> (u) + 1]; ++f)
              if (graph.targets[static_cast<std::size_t> (f)] == v)
                cut[static_cast<std::size_t> (f)] = 0;
          }
  }
  std::vector<int> offsets (static_cast<std::size_t> (n) + 1, 0);
  std::vector<int> targets;
  std::vector<double> lengths;
  targets.reserve (graph.targets.size ());
  lengths.reserve (graph.targets.size ());
  int kept_cuts = 0;
  for (int v = 0; v < n; ++v) {
    for (int e = graph.offsets[static_cast<std::size_t> (v)]; e < graph.offsets[static_cast<std::size_t> (v) + 1]; ++e)
      if (!cut[static_cast<std::size_t> (e)]) {
        targets.push_back (graph.targets[static_cast<std::size_t> (e)]);
        lengths.push_back (graph.lengths[static_cast<std::size_t> (e)]);
      }
      else
        ++kept_cuts;
    offsets[static_cast<std::size_t> (v) + 1] = static_cast<int> (targets.size ());
  }
  graph.offsets = std::move (offsets);
  graph.targets = std::move (targets);
  graph.lengths = std::move (lengths);
  return kept_cuts / 2;
}

} // namespace registration
} // namespace autopose

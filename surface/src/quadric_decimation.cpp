// Quadric edge-collapse decimation that keeps a closed manifold closed, manifold, of the same
// genus and free of self-intersections (VTK's vtkQuadricDecimation and PCL's wrapper of it
// check none of these, see doc/surface.md).
#include <autopose/common/exceptions.h>
#include <autopose/surface/control_mesh.h>

#include "mesh_geometry.h"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <queue>
#include <string>
#include <unordered_map>
#include <vector>

namespace autopose {

namespace {

struct Candidate
{
  double cost;
  int a, b;
  std::uint32_t version_a, version_b;
  Eigen::Vector3d position;
  bool operator< (const Candidate& o) const
  {
    // std::priority_queue is a max-heap: invert, and break ties by indices (deterministic).
    if (cost != o.cost)
      return cost > o.cost;
    if (a != o.a)
      return a > o.a;
    return b > o.b;
  }
};

// Uniform hash grid of face bounding boxes; stale entries are filtered at query time.
class FaceGrid
{
public:
  FaceGrid (double cell, const Eigen::Vector3d& origin) : cell_ (cell), origin_ (origin) {}

  void
  insert (int face, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi)
  {
    const Eigen::Vector3i l = cellOf (lo), h = cellOf (hi);
    for (int x = l.x (); x <= h.x (); ++x)
      for (int y = l.y (); y <= h.y (); ++y)
        for (int z = l.z (); z <= h.z (); ++z)
          cells_[key (x, y, z)].push_back (face);
  }

  template <typename Visit>
  void
  query (const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, Visit visit) const
  {
    const Eigen::Vector3i l = cellOf (lo), h = cellOf (hi);
    for (int x = l.x (); x <= h.x (); ++x)
      for (int y = l.y (); y <= h.y (); ++y)
        for (int z = l.z (); z <= h.z (); ++z) {
          auto it = cells_.find (key (x, y, z));
          if (it != cells_.end ())
            for (int f : it->second)
              visit (f);
        }
  }

private:
  Eigen::Vector3i
  cellOf (const Eigen::Vector3d& p) const
  {
    return ((p - origin_) / cell_).array ().floor ().cast<int> ();
  }
  static std::uint64_t
  key (int x, int y, int z)
  {
    return (static_cast<std::uint64_t> (static_cast<std::uint32_t> (x) & 0x1FFFFF) << 42) |
           (static_cast<std::uint64_t> (static_cast<std::uint32_t> (y) & 0x1FFFFF) << 21) |
           (static_cast<std::uint64_t> (static_cast<std::uint32_t> (z) & 0x1FFFFF));
  }
  double cell_;
  Eigen::Vector3d origin_;
  std::unordered_map<std::uint64_t, std::vector<int>> cells_;
};

class Decimator
{
public:
  Decimator (const TriangleMesh& mesh, const ControlMeshOptions& options)
    : options_ (options)
    , grid_ (1.0, Eigen::Vector3d::Zero ())
  {
    const Eigen::Index nv = mesh.numVertices ();
    pos_.resize (nv);
    for (Eigen::Index i = 0; i < nv; ++i)
      pos_[i] = mesh.vertices.row (i).transpose ();
    faces_.resize (mesh.numFaces ());
    alive_face_.assign (faces_.size (), 1);
    alive_vertex_.assign (nv, 1);
    version_.assign (nv, 0);
    vf_.resize (nv);
    quadric_.assign (nv, Eigen::Matrix4d::Zero ());
    for (Eigen::Index f = 0; f < mesh.numFaces (); ++f) {
      faces_[f] = {mesh.faces (f, 0), mesh.faces (f, 1), mesh.faces (f, 2)};
      for (int k = 0; k < 3; ++k)
        vf_[faces_[f][k]].push_back (static_cast<int> (f));
      // Area-weighted plane quadric (Garland and Heckbert 1997).
      const Eigen::Vector3d n = (pos_[faces_[f][1]] - pos_[faces_[f][0]]).cross (pos_[faces_[f][2]] - pos_[faces_[f][0]]);
      const double area2 = n.norm ();
      if (area2 > 0.0) {
        Eigen::Vector4d plane;
        plane << n / area2, -n.dot (pos_[faces_[f][0]]) / area2;
        const Eigen::Matrix4d q = 0.5 * area2 * plane * plane.transpose ();
        for (int k = 0; k < 3; ++k)
          quadric_[faces_[f][k]] += q;
      }
    }
    live_faces_ = static_cast<int> (faces_.size ());
    if (options_.prevent_self_intersections) {
      // Cells about the size of the final triangles: few cells per query, few faces per cell.
      const double area = surfaceArea (mesh);
      const double cell = 1.5 * std::sqrt (2.0 * area / std::max (options_.target_faces, 8));
      grid_ = FaceGrid (cell, mesh.vertices.colwise ().minCoeff ().transpose ());
      for (std::size_t f = 0; f < faces_.size (); ++f)
        insertInGrid (static_cast<int> (f));
    }
    stamp_.assign (faces_.size (), 0);
    tainted_.assign (faces_.size (), 0);
    if (options_.prevent_self_intersections) {
      // Templates often intersect themselves already (touching folds, fingers: 56 pairs in the
      // default template, 11 in ama_bouncing). Their triangles are "tainted": new triangles may
      // cross them (they are removed by the collapses or by the clean-up pass at the end), and
      // must cross nothing else.
      for (const auto& pair : intersectingPairs (mesh))
        tainted_[pair.first] = tainted_[pair.second] = 1;
    }
  }

  void
  run (ControlMeshReport& report)
  {
    for (std::size_t f = 0; f < faces_.size (); ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = faces_[f][k], b = faces_[f][(k + 1) % 3];
        if (a < b)
          push (a, b);
      }
    while (live_faces_ > options_.target_faces && !heap_.empty ()) {
      const Candidate c = heap_.top ();
      heap_.pop ();
      if (!alive_vertex_[c.a] || !alive_vertex_[c.b] || version_[c.a] != c.version_a ||
          version_[c.b] != c.version_b)
        continue;  // stale
      if (!collapse (c.a, c.b, c.position)) {
        ++report.refused_collapses;
        continue;
      }
      ++report.collapses;
    }
    if (options_.prevent_self_intersections)
      cleanUp (report);
  }

  // Collapses edges of the triangles that still intersect (inherited from the template) without
  // the intersection check, until none is left or no collapse helps (then buildControlMesh
  // reports them).
  void
  cleanUp (ControlMeshReport& report)
  {
    for (int round = 0; round < 20; ++round) {
      const TriangleMesh current = result (&current_face_ids_);
      const auto pairs = intersectingPairs (current);
      if (pairs.empty ())
        return;
      bool changed = false;
      const bool saved = options_.prevent_self_intersections;
      options_.prevent_self_intersections = false;
      for (const auto& pair : pairs)
        for (int f : {current_face_ids_[pair.first], current_face_ids_[pair.second]}) {
          if (!alive_face_[f])
            continue;
          // Shortest edge first: the smallest change that removes the triangle.
          int best = -1;
          double best_length = std::numeric_limits<double>::infinity ();
          for (int k = 0; k < 3; ++k) {
            const double l = (pos_[faces_[f][k]] - pos_[faces_[f][(k + 1) % 3]]).squaredNorm ();
            if (l < best_length) {
              best_length = l;
              best = k;
            }
          }
          for (int t = 0; t < 3 && alive_face_[f]; ++t) {
            const int k = (best + t) % 3;
            const int a = faces_[f][k], b = faces_[f][(k + 1) % 3];
            if (collapse (a, b, 0.5 * (pos_[a] + pos_[b]))) {
              ++report.collapses;
              changed = true;
            }
          }
        }
      options_.prevent_self_intersections = saved;
      if (!changed)
        return;
    }
  }

  static std::vector<std::pair<int, int>>
  intersectingPairs (const TriangleMesh& mesh)
  {
    std::vector<std::pair<int, int>> pairs;
    const detail::FaceSweep sweep (mesh);
    for (Eigen::Index i = 0; i < sweep.size (); ++i)
      sweep.intersectionsAt (i, [&pairs] (int f, int g) { pairs.emplace_back (f, g); });
    return pairs;
  }

  TriangleMesh
  result (std::vector<int>* face_ids = nullptr) const
  {
    if (face_ids)
      face_ids->clear ();
    std::vector<int> remap (pos_.size (), -1);
    int nv = 0;
    for (std::size_t f = 0; f < faces_.size (); ++f)
      if (alive_face_[f])
        for (int v : faces_[f])
          if (remap[v] < 0)
            remap[v] = nv++;
    TriangleMesh out;
    out.vertices.resize (nv, 3);
    for (std::size_t v = 0; v < pos_.size (); ++v)
      if (remap[v] >= 0)
        out.vertices.row (remap[v]) = pos_[v].transpose ();
    out.faces.resize (live_faces_, 3);
    int k = 0;
    for (std::size_t f = 0; f < faces_.size (); ++f)
      if (alive_face_[f]) {
        out.faces.row (k++) << remap[faces_[f][0]], remap[faces_[f][1]], remap[faces_[f][2]];
        if (face_ids)
          face_ids->push_back (static_cast<int> (f));
      }
    return out;
  }

private:
  void
  insertInGrid (int f)
  {
    Eigen::Vector3d lo, hi;
    bounds (f, lo, hi);
    grid_.insert (f, lo, hi);
  }

  void
  bounds (int f, Eigen::Vector3d& lo, Eigen::Vector3d& hi) const
  {
    lo = pos_[faces_[f][0]].cwiseMin (pos_[faces_[f][1]]).cwiseMin (pos_[faces_[f][2]]);
    hi = pos_[faces_[f][0]].cwiseMax (pos_[faces_[f][1]]).cwiseMax (pos_[faces_[f][2]]);
  }

  // Cost and position of collapsing edge ab (optimal point of the summed quadric when it is
  // well defined and near the edge, else the best of the ends and the midpoint).
  void
  push (int a, int b)
  {
    const Eigen::Matrix4d q = quadric_[a] + quadric_[b];
    const Eigen::Matrix3d A = q.topLeftCorner<3, 3> ();
    const Eigen::Vector3d rhs = -q.topRightCorner<3, 1> ();
    const Eigen::Vector3d mid = 0.5 * (pos_[a] + pos_[b]);
    const double length = (pos_[a] - pos_[b]).norm ();
    auto cost = [&q] (const Eigen::Vector3d& p) {
      Eigen::Vector4d h;
      h << p, 1.0;
      return std::max (0.0, h.dot (q * h));
    };
    Eigen::Vector3d best = mid;
    double best_cost = cost (mid);
    for (const Eigen::Vector3d& p : {pos_[a], pos_[b]}) {
      const double c = cost (p);
      if (c < best_cost) {
        best_cost = c;
        best = p;
      }
    }
    const Eigen::FullPivLU<Eigen::Matrix3d> lu (A);
    if (lu.rank () == 3) {
      const Eigen::Vector3d p = lu.solve (rhs);
      // Far optimal points come from nearly flat quadrics; they would move the surface away.
      if (p.allFinite () && (p - mid).norm () <= length) {
        const double c = cost (p);
        if (c <= best_cost) {
          best_cost = c;
          best = p;
        }
      }
    }
    heap_.push ({best_cost, std::min (a, b), std::max (a, b), version_[std::min (a, b)],
                 version_[std::max (a, b)], best});
  }

  static double
  quality (const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2)
  {
    const double l = (p1 - p0).squaredNorm () + (p2 - p1).squaredNorm () + (p0 - p2).squaredNorm ();
    const double area = 0.5 * (p1 - p0).cross (p2 - p0).norm ();
    return l > 0.0 ? 4.0 * std::sqrt (3.0) * area / l : 0.0;
  }

  bool
  collapse (int a, int b, const Eigen::Vector3d& v)
  {
    // Faces on edge ab (removed) and the others around a or b (kept, b replaced by a).
    removed_.clear ();
    kept_.clear ();
    for (int f : vf_[a])
      if (alive_face_[f])
        (contains (f, b) ? removed_ : kept_).push_back (f);
    for (int f : vf_[b])
      if (alive_face_[f] && !contains (f, a))
        kept_.push_back (f);
    if (removed_.size () != 2)
      return false;  // not a manifold edge
    // Link condition: the common neighbours of a and b are exactly the two opposite vertices.
    ring (a, ring_a_);
    ring (b, ring_b_);
    int common = 0;
    for (int x : ring_a_)
      if (std::binary_search (ring_b_.begin (), ring_b_.end (), x))
        ++common;
    if (common != 2)
      return false;

    const double cos_max = std::cos (options_.max_normal_change * 3.14159265358979323846 / 180.0);
    new_tris_.clear ();
    for (int f : kept_) {
      std::array<int, 3> t = faces_[f];
      Eigen::Vector3d old_p[3], new_p[3];
      for (int k = 0; k < 3; ++k) {
        old_p[k] = pos_[t[k]];
        if (t[k] == b)
          t[k] = a;
        new_p[k] = t[k] == a ? v : pos_[t[k]];
      }
      const Eigen::Vector3d n_old = (old_p[1] - old_p[0]).cross (old_p[2] - old_p[0]);
      const Eigen::Vector3d n_new = (new_p[1] - new_p[0]).cross (new_p[2] - new_p[0]);
      // A kept triangle of zero area (VTK's pass leaves some) has no normal to keep: the quality
      // bound below alone decides, so that collapses around it can repair it.
      const double denom = n_old.norm () * n_new.norm ();
      if (!(n_new.norm () > 0.0) || (n_old.norm () > 0.0 && n_old.dot (n_new) < cos_max * denom))
        return false;
      if (quality (new_p[0], new_p[1], new_p[2]) < options_.min_triangle_quality)
        return false;
      new_tris_.push_back (t);
    }
    if (options_.prevent_self_intersections && !intersectionFree (a, b, v))
      return false;

    // Apply.
    for (int f : removed_) {
      alive_face_[f] = 0;
      --live_faces_;
    }
    for (int f : kept_)
      for (int k = 0; k < 3; ++k)
        if (faces_[f][k] == b)
          faces_[f][k] = a;
    alive_vertex_[b] = 0;
    pos_[a] = v;
    quadric_[a] += quadric_[b];
    ++version_[a];
    vf_[a] = kept_;
    vf_[b].clear ();
    // Remove dead faces from the opposite vertices' lists.
    for (int f : removed_)
      for (int x : faces_[f])
        if (x != a && x != b) {
          auto& l = vf_[x];
          l.erase (std::remove (l.begin (), l.end (), f), l.end ());
        }
    if (options_.prevent_self_intersections)
      for (int f : kept_)
        insertInGrid (f);
    ring (a, ring_a_);
    for (int x : ring_a_)
      push (a, x);
    return true;
  }

  bool
  intersectionFree (int a, int b, const Eigen::Vector3d& v)
  {
    // The kept faces' grid entries hold their old geometry: skipped (stamped) in the grid
    // query; their new versions are checked among themselves below.
    for (std::size_t i = 0; i < new_tris_.size (); ++i) {
      const auto& t = new_tris_[i];
      Eigen::Vector3d p[3];
      for (int k = 0; k < 3; ++k)
        p[k] = t[k] == a ? v : pos_[t[k]];
      const Eigen::Vector3d lo = p[0].cwiseMin (p[1]).cwiseMin (p[2]);
      const Eigen::Vector3d hi = p[0].cwiseMax (p[1]).cwiseMax (p[2]);
      bool hit = false;
      const std::uint32_t q = ++query_;
      for (int f : removed_)
        stamp_[f] = q;
      for (int f : kept_)
        stamp_[f] = q;
      grid_.query (lo, hi, [&] (int f) {
        if (hit || stamp_[f] == q || !alive_face_[f] || tainted_[f])
          return;
        stamp_[f] = q;
        Eigen::Vector3d flo, fhi;
        bounds (f, flo, fhi);
        if ((flo.array () > hi.array ()).any () || (fhi.array () < lo.array ()).any ())
          return;
        Eigen::Vector3d pf[3];
        int idf[3];
        for (int k = 0; k < 3; ++k) {
          idf[k] = faces_[f][k];
          pf[k] = pos_[idf[k]];
        }
        const int idt[3] = {t[0], t[1], t[2]};
        if (detail::trianglesIntersect (idt, p, idf, pf))
          hit = true;
      });
      if (hit)
        return false;
      // Among the new triangles (they share a, so only opposite edges can cross).
      for (std::size_t j = i + 1; j < new_tris_.size (); ++j) {
        const auto& s = new_tris_[j];
        Eigen::Vector3d ps[3];
        for (int k = 0; k < 3; ++k)
          ps[k] = s[k] == a ? v : pos_[s[k]];
        const int idt[3] = {t[0], t[1], t[2]}, ids[3] = {s[0], s[1], s[2]};
        if (detail::trianglesIntersect (idt, p, ids, ps))
          return false;
      }
    }
    (void) b;
    return true;
  }

  bool
  contains (int f, int v) const
  {
    return faces_[f][0] == v || faces_[f][1] == v || faces_[f][2] == v;
  }

  void
  ring (int v, std::vector<int>& out) const
  {
    out.clear ();
    for (int f : vf_[v])
      if (alive_face_[f])
        for (int x : faces_[f])
          if (x != v)
            out.push_back (x);
    std::sort (out.begin (), out.end ());
    out.erase (std::unique (out.begin (), out.end ()), out.end ());
  }

  ControlMeshOptions options_;
  std::vector<Eigen::Vector3d> pos_;
  std::vector<std::array<int, 3>> faces_;
  std::vector<char> alive_face_, alive_vertex_;
  std::vector<std::uint32_t> version_;
  std::vector<std::vector<int>> vf_;
  std::vector<Eigen::Matrix4d, Eigen::aligned_allocator<Eigen::Matrix4d>> quadric_;
  std::priority_queue<Candidate> heap_;
  int live_faces_ = 0;
  FaceGrid grid_;
  std::vector<std::uint32_t> stamp_;
  std::vector<char> tainted_;
  std::vector<int> current_face_ids_;
  std::uint32_t query_ = 0;
  std::vector<int> removed_, kept_, ring_a_, ring_b_;
  std::vector<std::array<int, 3>> new_tris_;
};

} // namespace

TriangleMesh
decimateQuadric (const TriangleMesh& mesh, const ControlMeshOptions& options, ControlMeshReport* report)
{
  if (options.target_faces < 8)
    throw InputError ("[autopose::decimateQuadric] target_faces = " + std::to_string (options.target_faces) +
                      ": a closed control mesh needs at least 8 triangles (1000 is the paper's)");
  if (mesh.empty ())
    throw InputError ("[autopose::decimateQuadric] the mesh is empty");
  if (mesh.faces.minCoeff () < 0 || mesh.faces.maxCoeff () >= mesh.numVertices ())
    throw InputError ("[autopose::decimateQuadric] face indices out of range");
  ControlMeshReport local;
  ControlMeshReport& r = report ? *report : local;
  Decimator decimator (mesh, options);
  decimator.run (r);
  return decimator.result ();
}

} // namespace autopose

#pragma once
// Small exact-enough geometric predicates shared by the control mesh code (private header).

#include <autopose/common/triangle_mesh.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <vector>

namespace autopose {
namespace detail {

/** Segment pq crosses triangle abc (not counting a parallel/coplanar segment). */
inline bool
segmentCrossesTriangle (const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                        const Eigen::Vector3d& b, const Eigen::Vector3d& c)
{
  const Eigen::Vector3d e1 = b - a, e2 = c - a, dir = q - p;
  const Eigen::Vector3d pvec = dir.cross (e2);
  const double det = e1.dot (pvec);
  // Parallel within round-off relative to the sizes involved: coplanar contact is not counted
  // (a coplanar overlap also shows as a flipped normal, which the decimator refuses anyway).
  if (std::abs (det) <= 1e-12 * dir.norm () * e1.norm () * e2.norm ())
    return false;
  const double inv = 1.0 / det;
  const Eigen::Vector3d tvec = p - a;
  const double u = tvec.dot (pvec) * inv;
  if (u < 0.0 || u > 1.0)
    return false;
  const Eigen::Vector3d qvec = tvec.cross (e1);
  const double v = dir.dot (qvec) * inv;
  if (v < 0.0 || u + v > 1.0)
    return false;
  const double t = e2.dot (qvec) * inv;
  return t >= 0.0 && t <= 1.0;
}

/** Triangles (indices ia, ib, positions pa, pb) intersect, ignoring the contact their shared
  * vertices or edge imply. */
inline bool
trianglesIntersect (const int ia[3], const Eigen::Vector3d pa[3], const int ib[3], const Eigen::Vector3d pb[3])
{
  int shared = 0, sa = -1, sb = -1;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (ia[i] == ib[j]) {
        ++shared;
        sa = i;
        sb = j;
      }
  if (shared >= 2)
    return shared == 3;  // a shared edge: folds are a normal check; a repeated face intersects
  if (shared == 1) {
    // Only the edges opposite the shared vertex can cross the other triangle (non-coplanar).
    return segmentCrossesTriangle (pa[(sa + 1) % 3], pa[(sa + 2) % 3], pb[0], pb[1], pb[2]) ||
           segmentCrossesTriangle (pb[(sb + 1) % 3], pb[(sb + 2) % 3], pa[0], pa[1], pa[2]);
  }
  for (int i = 0; i < 3; ++i) {
    if (segmentCrossesTriangle (pa[i], pa[(i + 1) % 3], pb[0], pb[1], pb[2]))
      return true;
    if (segmentCrossesTriangle (pb[i], pb[(i + 1) % 3], pa[0], pa[1], pa[2]))
      return true;
  }
  return false;
}

/** Squared distance of p to triangle abc (Ericson, Real-Time Collision Detection 5.1.5). */
inline double
squaredDistanceToTriangle (const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           const Eigen::Vector3d& c)
{
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot (ap), d2 = ac.dot (ap);
  if (d1 <= 0 && d2 <= 0)
    return ap.squaredNorm ();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot (bp), d4 = ac.dot (bp);
  if (d3 >= 0 && d4 <= d3)
    return bp.squaredNorm ();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0)
    return (p - (a + d1 / (d1 - d3) * ab)).squaredNorm ();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot (cp), d6 = ac.dot (cp);
  if (d6 >= 0 && d5 <= d6)
    return cp.squaredNorm ();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0)
    return (p - (a + d2 / (d2 - d6) * ac)).squaredNorm ();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).squaredNorm ();
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + vb * denom * ab + vc * denom * ac)).squaredNorm ();
}

/** Face bounding boxes in sweep order along x: the candidate pairs for triangle-triangle tests.
  * Used by countSelfIntersections (control_mesh.cpp) and the decimator's clean-up pass. */
class FaceSweep
{
public:
  explicit FaceSweep (const TriangleMesh& mesh)
    : mesh_ (mesh), lo_ (mesh.numFaces ()), hi_ (mesh.numFaces ()), order_ (mesh.numFaces ())
  {
    for (Eigen::Index f = 0; f < mesh.numFaces (); ++f) {
      lo_[f] = hi_[f] = mesh.vertices.row (mesh.faces (f, 0)).transpose ();
      for (int k = 1; k < 3; ++k) {
        lo_[f] = lo_[f].cwiseMin (mesh.vertices.row (mesh.faces (f, k)).transpose ());
        hi_[f] = hi_[f].cwiseMax (mesh.vertices.row (mesh.faces (f, k)).transpose ());
      }
      order_[f] = static_cast<int> (f);
    }
    std::sort (order_.begin (), order_.end (), [&] (int x, int y) { return lo_[x].x () < lo_[y].x (); });
  }

  Eigen::Index
  size () const
  {
    return (static_cast<Eigen::Index> (order_.size ()));
  }

  /** Calls visit (f, g) for every face g after the i-th face f of the sweep whose triangle
    * intersects f's (sharing vertices does not count, see trianglesIntersect), in sweep order. */
  template <typename Visit>
  void
  intersectionsAt (Eigen::Index i, Visit visit) const
  {
    const int f = order_[i];
    int idf[3];
    Eigen::Vector3d pf[3];
    for (int k = 0; k < 3; ++k) {
      idf[k] = mesh_.faces (f, k);
      pf[k] = mesh_.vertices.row (idf[k]).transpose ();
    }
    const Eigen::Index nf = size ();
    for (Eigen::Index j = i + 1; j < nf && lo_[order_[j]].x () <= hi_[f].x (); ++j) {
      const int g = order_[j];
      if ((lo_[g].array () > hi_[f].array ()).any () || (hi_[g].array () < lo_[f].array ()).any ())
        continue;
      int idg[3];
      Eigen::Vector3d pg[3];
      for (int k = 0; k < 3; ++k) {
        idg[k] = mesh_.faces (g, k);
        pg[k] = mesh_.vertices.row (idg[k]).transpose ();
      }
      if (trianglesIntersect (idf, pf, idg, pg))
        visit (f, g);
    }
  }

private:
  const TriangleMesh& mesh_;
  std::vector<Eigen::Vector3d> lo_, hi_;
  std::vector<int> order_;
};

} // namespace detail
} // namespace autopose

#include <autopose/common/exceptions.h>
#include <autopose/surface/mean_value_coordinates.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace autopose {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Closest point of triangle abc to p as barycentric weights (Ericson, Real-Time Collision
// Detection, 5.1.5); returns the squared distance.
double
closestOnTriangle (const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                   const Eigen::Vector3d& c, Eigen::Vector3d& bary)
{
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot (ap), d2 = ac.dot (ap);
  if (d1 <= 0 && d2 <= 0) {
    bary << 1, 0, 0;
    return ap.squaredNorm ();
  }
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot (bp), d4 = ac.dot (bp);
  if (d3 >= 0 && d4 <= d3) {
    bary << 0, 1, 0;
    return bp.squaredNorm ();
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    bary << 1 - v, v, 0;
    return (p - (a + v * ab)).squaredNorm ();
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot (cp), d6 = ac.dot (cp);
  if (d6 >= 0 && d5 <= d6) {
    bary << 0, 0, 1;
    return cp.squaredNorm ();
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    bary << 1 - w, 0, w;
    return (p - (a + w * ac)).squaredNorm ();
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    bary << 0, 1 - w, w;
    return (p - (b + w * (c - b))).squaredNorm ();
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  bary << 1 - v - w, v, w;
  return (p - (a + v * ab + w * ac)).squaredNorm ();
}

} // namespace

MeanValueControl::MeanValueControl (const TriangleMesh& control)
{
  const Eigen::Index n = control.numVertices ();
  if (control.empty () || control.numFaces () < 4)
    throw InputError ("[autopose::MeanValueControl] the control surface has " + std::to_string (n) +
                      " vertices and " + std::to_string (control.numFaces ()) +
                      " triangles; a closed surface needs at least 4 of each");
  if (control.faces.minCoeff () < 0 || control.faces.maxCoeff () >= n)
    throw InputError ("[autopose::MeanValueControl] control face indices out of range [0, " +
                      std::to_string (n) + ")");
  vertices = control.vertices;
  faces = control.faces;
  diagonal = boundingBoxExtent (vertices).norm ();
  const Eigen::Index nf = faces.rows ();
  planes.resize (nf, 4);
  face_edges.resize (nf, 3);
  std::unordered_map<std::uint64_t, int> edge_of;
  edge_of.reserve (static_cast<std::size_t> (2 * nf));
  std::vector<std::pair<int, int>> edge_list;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Vector3d a = vertices.row (faces (f, 0)).transpose ();
    const Eigen::Vector3d b = vertices.row (faces (f, 1)).transpose ();
    const Eigen::Vector3d c = vertices.row (faces (f, 2)).transpose ();
    const Eigen::Vector3d normal = (b - a).cross (c - a);
    const double length = normal.norm ();
    if (!(length > 0.0))
      throw InputError ("[autopose::MeanValueControl] control triangle " + std::to_string (f) +
                        " has zero area; the control surface must have none");
    planes.row (f) << normal.transpose () / length, normal.dot (a) / length;
    for (int i = 0; i < 3; ++i) {
      const int p = faces (f, (i + 1) % 3), q = faces (f, (i + 2) % 3);
      const std::uint64_t key = (static_cast<std::uint64_t> (std::min (p, q)) << 32) |
                                static_cast<std::uint32_t> (std::max (p, q));
      auto it = edge_of.find (key);
      if (it == edge_of.end ()) {
        it = edge_of.emplace (key, static_cast<int> (edge_list.size ())).first;
        edge_list.emplace_back (std::min (p, q), std::max (p, q));
      }
      face_edges (f, i) = it->second;
    }
  }
  edges.resize (static_cast<Eigen::Index> (edge_list.size ()), 2);
  for (std::size_t e = 0; e < edge_list.size (); ++e)
    edges.row (static_cast<Eigen::Index> (e)) << edge_list[e].first, edge_list[e].second;
}

void
meanValueCoordinates (const MeanValueControl& control, const Eigen::Vector3d& point,
                      const MeanValueOptions& options, Eigen::VectorXd& weights, MeanValueScratch& scratch)
{
  const Eigen::MatrixX3d& vertices = control.vertices;
  const Eigen::MatrixX3i& faces = control.faces;
  const Eigen::Index n = vertices.rows ();
  weights.setZero (n);
  if (scratch.vertex.rows () != n)
    scratch.vertex.resize (n, 4);
  if (scratch.edge.rows () != control.edges.rows ())
    scratch.edge.resize (control.edges.rows (), 8);
  const double diagonal = control.diagonal;

  // Snap points within surface_tolerance of a face to their closest point on it (see
  // MeanValueOptions::surface_tolerance); the plane distance is a cheap filter.
  const double surface_tolerance = options.surface_tolerance * diagonal;
  double best = surface_tolerance * surface_tolerance;
  Eigen::Index best_face = -1;
  Eigen::Vector3d best_bary;
  for (Eigen::Index f = 0; f < faces.rows (); ++f) {
    const double plane = control.planes (f, 0) * point.x () + control.planes (f, 1) * point.y () +
                         control.planes (f, 2) * point.z () - control.planes (f, 3);
    if (plane * plane > best)
      continue;
    Eigen::Vector3d bary;
    const double d2 = closestOnTriangle (point, vertices.row (faces (f, 0)).transpose (),
                                         vertices.row (faces (f, 1)).transpose (),
                                         vertices.row (faces (f, 2)).transpose (), bary);
    if (d2 <= best) {
      best = d2;
      best_face = f;
      best_bary = bary;
    }
  }
  if (best_face >= 0) {
    for (int k = 0; k < 3; ++k)
      weights[faces (best_face, k)] += best_bary[k];
    return;
  }

  // u_j, d_j: unit direction and distance from the point to each vertex.
  const double vertex_tolerance = options.vertex_tolerance * diagonal;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double rx = vertices (j, 0) - point.x (), ry = vertices (j, 1) - point.y (),
                 rz = vertices (j, 2) - point.z ();
    const double d = std::sqrt (rx * rx + ry * ry + rz * rz);
    if (d < vertex_tolerance) {
      weights[j] = 1.0;
      return;
    }
    scratch.vertex (j, 0) = rx / d;
    scratch.vertex (j, 1) = ry / d;
    scratch.vertex (j, 2) = rz / d;
    scratch.vertex (j, 3) = d;
  }
  // theta of each edge: the angle at the point between its ends' directions, shared by the
  // edge's two faces. Half angles from the chord and its complement, atan2(|a - b|, |a + b|),
  // are accurate for every angle in [0, pi] (the paper's 2 asin (l / 2) loses half the digits
  // near pi, i.e. near an edge).
  for (Eigen::Index e = 0; e < control.edges.rows (); ++e) {
    const Eigen::Index a = control.edges (e, 0), b = control.edges (e, 1);
    double dm = 0.0, dp = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double m = scratch.vertex (a, k) - scratch.vertex (b, k);
      const double p = scratch.vertex (a, k) + scratch.vertex (b, k);
      dm += m * m;
      dp += p * p;
    }
    const double half_sin = 0.5 * std::sqrt (dm), half_cos = 0.5 * std::sqrt (dp);
    const double sin_theta = 2.0 * half_sin * half_cos;
    double* row = scratch.edge.row (e).data ();
    row[0] = 2.0 * std::atan2 (half_sin, half_cos);
    row[1] = sin_theta;
    row[2] = half_cos * half_cos - half_sin * half_sin;
    row[3] = half_sin;
    row[4] = half_cos;
    row[5] = sin_theta > 0.0 ? 1.0 / sin_theta : 0.0;  // 0 marks an edge seen end-on
  }

  double total = 0.0;
  for (Eigen::Index f = 0; f < faces.rows (); ++f) {
    int idx[3];
    double theta[3], sin_theta[3], cos_theta[3], hs[3], hc[3], inv_sin[3], d[3];
    for (int i = 0; i < 3; ++i) {
      idx[i] = faces (f, i);
      const double* row = scratch.edge.row (control.face_edges (f, i)).data ();
      theta[i] = row[0];
      sin_theta[i] = row[1];
      cos_theta[i] = row[2];
      hs[i] = row[3];
      hc[i] = row[4];
      inv_sin[i] = row[5];
      d[i] = scratch.vertex (idx[i], 3);
    }
    const double h = 0.5 * (theta[0] + theta[1] + theta[2]);
    if (kPi - h < options.face_tolerance) {
      // On the face (Ju et al. 2005): 2D barycentric coordinates.
      weights.setZero ();
      double sum = 0.0;
      for (int i = 0; i < 3; ++i) {
        const double w = sin_theta[i] * d[(i + 2) % 3] * d[(i + 1) % 3];
        weights[idx[i]] += w;
        sum += w;
      }
      weights /= sum;
      return;
    }
    const Eigen::Vector3d u0 = scratch.vertex.block<1, 3> (idx[0], 0).transpose ();
    const Eigen::Vector3d u1 = scratch.vertex.block<1, 3> (idx[1], 0).transpose ();
    const Eigen::Vector3d u2 = scratch.vertex.block<1, 3> (idx[2], 0).transpose ();
    const double sign = u0.dot (u1.cross (u2)) < 0.0 ? -1.0 : 1.0;
    // sin h and cos h of h = sum of the half angles, by the addition formulas: no trigonometric
    // call per face.
    const double sin_h = hs[0] * hc[1] * hc[2] + hc[0] * hs[1] * hc[2] + hc[0] * hc[1] * hs[2] - hs[0] * hs[1] * hs[2];
    const double cos_h = hc[0] * hc[1] * hc[2] - hc[0] * hs[1] * hs[2] - hs[0] * hc[1] * hs[2] - hs[0] * hs[1] * hc[2];
    if (inv_sin[0] == 0.0 || inv_sin[1] == 0.0 || inv_sin[2] == 0.0)
      continue;  // two directions coincide: the triangle is seen edge-on, no contribution
    double c[3], s[3];
    bool coplanar = false;
    for (int i = 0; i < 3; ++i) {
      // sin (h - theta_i) by the difference formula (theta's sine and cosine are known).
      c[i] = 2.0 * sin_h * (sin_h * cos_theta[i] - cos_h * sin_theta[i]) * inv_sin[(i + 1) % 3] *
                 inv_sin[(i + 2) % 3] -
             1.0;
      const double one_minus = 1.0 - c[i] * c[i];
      s[i] = sign * std::sqrt (one_minus > 0.0 ? one_minus : 0.0);
      if (std::abs (s[i]) <= options.coplanar_tolerance)
        coplanar = true;
    }
    if (coplanar)
      continue;  // in the triangle's plane but outside it: no contribution
    for (int i = 0; i < 3; ++i) {
      const int ip = (i + 1) % 3, im = (i + 2) % 3;
      const double w = (theta[i] - c[ip] * theta[im] - c[im] * theta[ip]) * inv_sin[ip] / (d[i] * s[im]);
      weights[idx[i]] += w;
      total += w;
    }
  }
  if (total != 0.0 && std::isfinite (total))
    weights /= total;
}

void
computeMeanValueWeights (const TriangleMesh& control_mesh, const Eigen::MatrixX3d& points,
                         MeanValueWeights& out, const MeanValueOptions& options)
{
  const MeanValueControl control (control_mesh);
  const Eigen::Index n = control.vertices.rows ();
  const Eigen::Index m = points.rows ();
  out.weights.resize (m, n);
  bool failed = false;
  // Rows are computed a block at a time and stored column by column: the matrix is column-major,
  // and a row stored alone touches one cache line per control vertex.
  constexpr Eigen::Index kBlock = 64;
  const Eigen::Index blocks = (m + kBlock - 1) / kBlock;
#pragma omp parallel
  {
    Eigen::VectorXd w (n);
    MeanValueScratch scratch;
    Eigen::MatrixXf block (kBlock, n);
#pragma omp for schedule(dynamic, 1) reduction(|| : failed)
    for (Eigen::Index b = 0; b < blocks; ++b) {
      const Eigen::Index begin = b * kBlock, size = std::min (kBlock, m - begin);
      for (Eigen::Index r = 0; r < size; ++r) {
        meanValueCoordinates (control, points.row (begin + r).transpose (), options, w, scratch);
        if (!w.allFinite ())
          failed = true;
        block.row (r) = w.cast<float> ().transpose ();
      }
      out.weights.middleRows (begin, size) = block.topRows (size);
    }
  }
  if (failed)
    throw InputError ("[autopose::computeMeanValueWeights] non-finite coordinates: is the control "
                      "surface closed and free of degenerate triangles?");
}

void
MeanValueWeights::apply (const Eigen::MatrixX3d& control, Eigen::MatrixX3d& out) const
{
  const Eigen::Index n = weights.cols ();
  const Eigen::Index m = weights.rows ();
  if (control.rows () < n)
    throw InputError ("[autopose::MeanValueWeights::apply] control has " + std::to_string (control.rows ()) +
                      " rows; the weights need the " + std::to_string (n) + " control surface vertices");
  if (out.rows () != m)
    out.resize (m, 3);
  // Rows sum to 1, so weights * (control - c) + c = weights * control: centring on c keeps the
  // float products accurate wherever the body stands (float relative error times the body size,
  // not times its distance from the origin).
  const Eigen::RowVector3d centre = control.topRows (n).colwise ().mean ();
  constexpr Eigen::Index kBlock = 256;
  const Eigen::Index blocks = (m + kBlock - 1) / kBlock;
#pragma omp parallel for schedule(static)
  for (Eigen::Index b = 0; b < blocks; ++b) {
    const Eigen::Index begin = b * kBlock;
    const Eigen::Index size = std::min (kBlock, m - begin);
    float acc[3][kBlock] = {};
    for (Eigen::Index j = 0; j < n; ++j) {
      const float* w = weights.col (j).data () + begin;
      const float cx = static_cast<float> (control (j, 0) - centre[0]);
      const float cy = static_cast<float> (control (j, 1) - centre[1]);
      const float cz = static_cast<float> (control (j, 2) - centre[2]);
      for (Eigen::Index i = 0; i < size; ++i) {
        acc[0][i] += w[i] * cx;
        acc[1][i] += w[i] * cy;
        acc[2][i] += w[i] * cz;
      }
    }
    for (Eigen::Index i = 0; i < size; ++i)
      for (int k = 0; k < 3; ++k)
        out (begin + i, k) = static_cast<double> (acc[k][i]) + centre[k];
  }
}

} // namespace autopose

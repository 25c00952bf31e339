#include <autopose/common/default_template.h>
#include <autopose/common/exceptions.h>
#include <autopose/simulation/poseable_template.h>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <sstream>

namespace autopose {

namespace {

struct DualQuaternion
{
  Eigen::Quaterniond real, dual;
};

DualQuaternion
toDualQuaternion (const Eigen::Isometry3d& t)
{
  DualQuaternion dq;
  dq.real = Eigen::Quaterniond (t.linear ());
  const Eigen::Vector3d tr = t.translation ();
  const Eigen::Quaterniond tq (0.0, tr.x (), tr.y (), tr.z ());
  dq.dual.coeffs () = 0.5 * (tq * dq.real).coeffs ();
  return dq;
}

} // namespace

PoseableTemplate
PoseableTemplate::fromDefaultTemplate (const SkinningOptions& options)
{
  return PoseableTemplate (loadDefaultTemplate (), defaultTemplateSkeleton (), options);
}

PoseableTemplate::PoseableTemplate (const TriangleMesh& mesh, const Skeleton& skeleton, const SkinningOptions& options)
  : rest_ (mesh), skeleton_ (skeleton)
{
  if (mesh.empty ())
    throw InputError ("PoseableTemplate: the mesh is empty (no vertices or no faces)");
  const Eigen::Vector3d lo = mesh.vertices.colwise ().minCoeff ().transpose ();
  const Eigen::Vector3d hi = mesh.vertices.colwise ().maxCoeff ().transpose ();
  const double slack = 0.05 * (hi - lo).norm ();
  for (int j = 0; j < kNumJoints; ++j)
    if ((skeleton[j].array () < lo.array () - slack).any () || (skeleton[j].array () > hi.array () + slack).any ()) {
      std::ostringstream msg;
      msg << "PoseableTemplate: joint " << jointName (j) << " at (" << skeleton[j].transpose ()
          << ") lies outside the mesh's bounding box (" << lo.transpose () << ") - (" << hi.transpose ()
          << "); the skeleton does not belong to this mesh (units or axes differ?)";
      throw InputError (msg.str ());
    }
  computeWeights (options);
  extremities_ = findExtremities (rest_, skeleton_);
}

namespace {

/** Step 1 of the skinning: the nearest bone (a joint's bone = the segments to all its children)
  * of every vertex, its distance, and every vertex's distance to every bone. */
void
nearestBones (const TriangleMesh& rest, const Skeleton& skeleton, std::vector<int>& label, std::vector<double>& dist,
              Eigen::MatrixXd& bone_distance)
{
  const Eigen::Index nv = rest.numVertices ();
  label.assign (static_cast<std::size_t> (nv), -1);
  dist.assign (static_cast<std::size_t> (nv), 0.0);
  bone_distance.resize (nv, kNumSkinnedJoints);
  const double lateral = 0.3 * std::abs (skeleton[left_shoulder].x () - skeleton[right_shoulder].x ());
  for (Eigen::Index i = 0; i < nv; ++i) {
    const Eigen::Vector3d p = rest.vertices.row (i).transpose ();
    for (int j = 0; j < kNumSkinnedJoints; ++j)
      bone_distance (i, j) = std::numeric_limits<double>::infinity ();
    for (int c = 1; c < kNumJoints; ++c) {
      const int j = jointParent (c);
      bone_distance (i, j) = std::min (bone_distance (i, j), segmentDistance (p, skeleton[j], skeleton[c]));
    }
    // The torso is wide and its bones run down its middle: without a lateral extent, the sides
    // of the chest are nearer to the clavicles and shoulders than to the spine, and raising an
    // arm would swing them out. Spine and chest get a segment across the body, 60 % of the
    // shoulder half-width each way.
    for (int j : {spine, chest}) {
      const Eigen::Vector3d across (lateral, 0.0, 0.0);
      bone_distance (i, j) = std::min (bone_distance (i, j), segmentDistance (p, skeleton[j] - across, skeleton[j] + across));
    }
    Eigen::Index best;
    dist[static_cast<std::size_t> (i)] = bone_distance.row (i).minCoeff (&best);
    label[static_cast<std::size_t> (i)] = static_cast<int> (best);
  }
}

/** The vertices sharing an edge with each vertex, sorted, each once. */
std::vector<std::vector<int>>
vertexNeighbours (const TriangleMesh& rest)
{
  const Eigen::Index nv = rest.numVertices ();
  const Eigen::Index nf = rest.numFaces ();
  std::vector<std::vector<int>> adjacency (static_cast<std::size_t> (nv));
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = rest.faces (f, k), b = rest.faces (f, (k + 1) % 3);
      adjacency[static_cast<std::size_t> (a)].push_back (b);
      adjacency[static_cast<std::size_t> (b)].push_back (a);
    }
  for (auto& n : adjacency) {
    std::sort (n.begin (), n.end ());
    n.erase (std::unique (n.begin (), n.end ()), n.end ());
  }
  return adjacency;
}

/** Step 2: regions connected on the surface. A piece of a bone's region cut off from its main
  * part (e.g. inner-thigh vertices nearer to the hand's bone than to the thigh's) is wrong; it is
  * handed to its surface neighbours instead. */
void
handOverCutOffPieces (const std::vector<std::vector<int>>& adjacency, const Eigen::MatrixXd& bone_distance,
                      std::vector<int>& label, std::vector<double>& dist)
{
  const Eigen::Index nv = static_cast<Eigen::Index> (adjacency.size ());
  std::vector<int> component (static_cast<std::size_t> (nv), -1);
  std::vector<std::size_t> size;
  std::vector<int> component_label;
  for (Eigen::Index s = 0; s < nv; ++s) {
    if (component[static_cast<std::size_t> (s)] >= 0)
      continue;
    const int id = static_cast<int> (size.size ());
    const int l = label[static_cast<std::size_t> (s)];
    std::deque<int> queue {static_cast<int> (s)};
    component[static_cast<std::size_t> (s)] = id;
    std::size_t count = 0;
    while (!queue.empty ()) {
      const int v = queue.front ();
      queue.pop_front ();
      ++count;
      for (int w : adjacency[static_cast<std::size_t> (v)])
        if (component[static_cast<std::size_t> (w)] < 0 && label[static_cast<std::size_t> (w)] == l) {
          component[static_cast<std::size_t> (w)] = id;
          queue.push_back (w);
        }
    }
    size.push_back (count);
    component_label.push_back (l);
  }
  std::vector<int> main (kNumSkinnedJoints, -1);
  for (std::size_t c = 0; c < size.size (); ++c) {
    int& m = main[static_cast<std::size_t> (component_label[c])];
    if (m < 0 || size[c] > size[static_cast<std::size_t> (m)])
      m = static_cast<int> (c);
  }
  std::deque<int> queue;
  for (Eigen::Index v = 0; v < nv; ++v) {
    const std::size_t vi = static_cast<std::size_t> (v);
    if (main[static_cast<std::size_t> (label[vi])] != component[vi])
      label[vi] = -1;
    else
      queue.push_back (static_cast<int> (v));
  }
  // Breadth-first from the kept regions; a reached vertex takes its first neighbour's label.
  while (!queue.empty ()) {
    const int v = queue.front ();
    queue.pop_front ();
    for (int w : adjacency[static_cast<std::size_t> (v)])
      if (label[static_cast<std::size_t> (w)] < 0) {
        label[static_cast<std::size_t> (w)] = label[static_cast<std::size_t> (v)];
        dist[static_cast<std::size_t> (w)] = bone_distance (w, label[static_cast<std::size_t> (v)]);
        queue.push_back (w);
      }
  }
}

/** Step 3, bone heat (Baran & Popovic 2007): (L + M H) w_j = M H p_j, L the cotangent Laplacian
  * (positive semi-definite), M the lumped area, H = c / d^2, p_j the indicator of region j. The
  * rows of the solution sum to 1 because the p_j do and L 1 = 0. */
Eigen::MatrixXd
boneHeatWeights (const TriangleMesh& rest, const std::vector<int>& label, const std::vector<double>& dist,
                 double heat_strength)
{
  const Eigen::Index nv = rest.numVertices ();
  const Eigen::Index nf = rest.numFaces ();
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve (static_cast<std::size_t> (nf) * 12);
  Eigen::VectorXd mass = Eigen::VectorXd::Zero (nv);
  for (Eigen::Index f = 0; f < nf; ++f) {
    const int idx[3] = {rest.faces (f, 0), rest.faces (f, 1), rest.faces (f, 2)};
    const Eigen::Vector3d p[3] = {rest.vertices.row (idx[0]), rest.vertices.row (idx[1]), rest.vertices.row (idx[2])};
    const double area = 0.5 * (p[1] - p[0]).cross (p[2] - p[0]).norm ();
    for (int k = 0; k < 3; ++k) {
      mass[idx[k]] += area / 3.0;
      // Cotangent of the angle at vertex k, weighting the opposite edge.
      const Eigen::Vector3d u = p[(k + 1) % 3] - p[k], v = p[(k + 2) % 3] - p[k];
      const double cross = u.cross (v).norm ();
      const double cot = cross > 1e-20 ? u.dot (v) / cross : 0.0;
      const double w = 0.5 * std::max (-1e3, std::min (1e3, cot));
      const int a = idx[(k + 1) % 3], b = idx[(k + 2) % 3];
      triplets.emplace_back (a, b, -w);
      triplets.emplace_back (b, a, -w);
      triplets.emplace_back (a, a, w);
      triplets.emplace_back (b, b, w);
    }
  }
  Eigen::VectorXd heat (nv);
  for (Eigen::Index v = 0; v < nv; ++v) {
    // Distances under 5 mm (vertices almost on a bone) would make the heat arbitrarily sharp.
    const double d = std::max (0.005, dist[static_cast<std::size_t> (v)]);
    heat[v] = heat_strength * mass[v] / (d * d);
    triplets.emplace_back (static_cast<int> (v), static_cast<int> (v), heat[v]);
  }
  Eigen::SparseMatrix<double> a (nv, nv);
  a.setFromTriplets (triplets.begin (), triplets.end ());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver (a);
  if (solver.info () != Eigen::Success)
    throw InputError ("PoseableTemplate: the bone-heat system could not be factorised (degenerate mesh?)");
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero (nv, kNumSkinnedJoints);
  for (Eigen::Index v = 0; v < nv; ++v)
    rhs (v, label[static_cast<std::size_t> (v)]) = heat[v];
  return solver.solve (rhs);
}

/** Step 4: the weights made non-negative and sparse (below min_weight: 0), rows summing to 1
  * exactly; a row left empty takes its region's bone alone. */
void
sparsifyWeights (const std::vector<int>& label, double min_weight, Eigen::MatrixXd& weights)
{
  for (Eigen::Index v = 0; v < weights.rows (); ++v) {
    auto row = weights.row (v);
    for (int j = 0; j < kNumSkinnedJoints; ++j)
      if (!(row[j] >= min_weight))
        row[j] = 0.0;
    const double sum = row.sum ();
    if (sum > 0.0)
      row /= sum;
    else {
      row.setZero ();
      row[label[static_cast<std::size_t> (v)]] = 1.0;
    }
  }
}

} // namespace

void
PoseableTemplate::computeWeights (const SkinningOptions& options)
{
  std::vector<int> label;
  std::vector<double> dist;
  Eigen::MatrixXd bone_distance;
  nearestBones (rest_, skeleton_, label, dist, bone_distance);
  handOverCutOffPieces (vertexNeighbours (rest_), bone_distance, label, dist);
  weights_ = boneHeatWeights (rest_, label, dist, options.heat_strength);
  sparsifyWeights (label, options.min_weight, weights_);
}

std::vector<int>
PoseableTemplate::dominantJoint () const
{
  std::vector<int> out (static_cast<std::size_t> (weights_.rows ()));
  for (Eigen::Index v = 0; v < weights_.rows (); ++v) {
    Eigen::Index j;
    weights_.row (v).maxCoeff (&j);
    out[static_cast<std::size_t> (v)] = static_cast<int> (j);
  }
  return out;
}

void
PoseableTemplate::applyShape (const ShapeVariation& shape, Eigen::MatrixX3d& vertices, Skeleton& skeleton) const
{
  vertices = rest_.vertices;
  skeleton = skeleton_;
  if (shape.isIdentity ())
    return;
  if (shape.length_scale.size () != static_cast<std::size_t> (kNumJoints) ||
      shape.girth_scale.size () != static_cast<std::size_t> (kNumJoints))
    throw InputError ("ShapeVariation: length_scale and girth_scale need one entry per joint (" +
                      std::to_string (kNumJoints) + ")");
  for (int j = 0; j < kNumJoints; ++j)
    if (!(shape.length_scale[static_cast<std::size_t> (j)] > 0.0) || !(shape.girth_scale[static_cast<std::size_t> (j)] > 0.0))
      throw InputError (std::string ("ShapeVariation: the scales of joint ") + jointName (j) + " must be positive");
  if (!(shape.height_scale > 0.0))
    throw InputError ("ShapeVariation: height_scale must be positive");

  // Each body part j is scaled about its joint: along its bone by length_scale, across by
  // girth_scale; children follow the parent's scaled part. Vertices blend the parts' affine maps
  // with the skinning weights, which keeps the surface smooth across joints.
  std::vector<Eigen::Matrix3d> s (kNumJoints, Eigen::Matrix3d::Identity ());
  for (int j = 0; j < kNumSkinnedJoints; ++j) {
    const Eigen::Vector3d d = (skeleton_[jointBoneChild (j)] - skeleton_[j]).normalized ();
    const Eigen::Matrix3d along = d * d.transpose ();
    s[static_cast<std::size_t> (j)] = shape.length_scale[static_cast<std::size_t> (j)] * along +
                                      shape.girth_scale[static_cast<std::size_t> (j)] * (Eigen::Matrix3d::Identity () - along);
  }
  for (int c = 1; c < kNumJoints; ++c) {
    const int p = jointParent (c);
    skeleton[c] = skeleton[p] + s[static_cast<std::size_t> (p)] * (skeleton_[c] - skeleton_[p]);
  }
  for (Eigen::Index v = 0; v < vertices.rows (); ++v) {
    const Eigen::Vector3d x = rest_.vertices.row (v).transpose ();
    Eigen::Vector3d y = Eigen::Vector3d::Zero ();
    for (int j = 0; j < kNumSkinnedJoints; ++j) {
      const double w = weights_ (v, j);
      if (w > 0.0)
        y += w * (skeleton[j] + s[static_cast<std::size_t> (j)] * (x - skeleton_[j]));
    }
    vertices.row (v) = y.transpose ();
  }
  // Back on the rest floor (longer legs would push the feet through it), then the overall
  // height about the floor point under the pelvis.
  const double lift = rest_.vertices.col (1).minCoeff () - vertices.col (1).minCoeff ();
  vertices.col (1).array () += lift;
  for (int j = 0; j < kNumJoints; ++j)
    skeleton[j].y () += lift;
  const Eigen::Vector3d floor (skeleton[pelvis].x (), rest_.vertices.col (1).minCoeff (), skeleton[pelvis].z ());
  for (Eigen::Index v = 0; v < vertices.rows (); ++v)
    vertices.row (v) = (floor + shape.height_scale * (vertices.row (v).transpose () - floor)).transpose ();
  for (int j = 0; j < kNumJoints; ++j)
    skeleton[j] = floor + shape.height_scale * (skeleton[j] - floor);
}

std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>
PoseableTemplate::jointMotions (const Pose& pose, const Skeleton& shaped_rest) const
{
  if (pose.rotations.size () != static_cast<std::size_t> (kNumJoints))
    throw InputError ("Pose: rotations needs one entry per joint (" + std::to_string (kNumJoints) + "), got " +
                      std::to_string (pose.rotations.size ()));
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> g (kNumJoints);
  for (int j = 0; j < kNumJoints; ++j) {
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity ();
    local.linear () = pose.rotations[static_cast<std::size_t> (j)].normalized ().toRotationMatrix ();
    local.translation () = shaped_rest[j] - local.linear () * shaped_rest[j];
    const int p = jointParent (j);
    if (p < 0) {
      Eigen::Isometry3d root = Eigen::Isometry3d::Identity ();
      root.translation () = pose.root_translation;
      g[static_cast<std::size_t> (j)] = root * local;
    }
    else
      g[static_cast<std::size_t> (j)] = g[static_cast<std::size_t> (p)] * local;
  }
  return g;
}

std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>
PoseableTemplate::jointTransforms (const Pose& pose, const ShapeVariation& shape) const
{
  Eigen::MatrixX3d v;
  Skeleton s;
  applyShape (shape, v, s);
  return jointMotions (pose, s);
}

TriangleMesh
PoseableTemplate::shaped (const ShapeVariation& shape) const
{
  TriangleMesh out;
  out.faces = rest_.faces;
  Skeleton s;
  applyShape (shape, out.vertices, s);
  return out;
}

Skeleton
PoseableTemplate::posedSkeleton (const Pose& pose, const ShapeVariation& shape) const
{
  Eigen::MatrixX3d v;
  Skeleton s;
  applyShape (shape, v, s);
  const auto g = jointMotions (pose, s);
  Skeleton out;
  for (int j = 0; j < kNumJoints; ++j) {
    const int p = jointParent (j);
    // A joint moves with its parent's body part (the root with its own).
    out[j] = g[static_cast<std::size_t> (p < 0 ? j : p)] * s[j];
  }
  return out;
}

TriangleMesh
PoseableTemplate::posed (const Pose& pose, const ShapeVariation& shape, SkinningMethod method) const
{
  TriangleMesh out;
  out.faces = rest_.faces;
  Skeleton s;
  Eigen::MatrixX3d shaped_vertices;
  applyShape (shape, shaped_vertices, s);
  const auto g = jointMotions (pose, s);
  const Eigen::Index nv = shaped_vertices.rows ();
  out.vertices.resize (nv, 3);
  if (method == SkinningMethod::linear) {
#pragma omp parallel for
    for (Eigen::Index v = 0; v < nv; ++v) {
      const Eigen::Vector3d x = shaped_vertices.row (v).transpose ();
      Eigen::Vector3d y = Eigen::Vector3d::Zero ();
      for (int j = 0; j < kNumSkinnedJoints; ++j) {
        const double w = weights_ (v, j);
        if (w > 0.0)
          y += w * (g[static_cast<std::size_t> (j)] * x);
      }
      out.vertices.row (v) = y.transpose ();
    }
    return out;
  }
  std::vector<DualQuaternion> dq (kNumSkinnedJoints);
  for (int j = 0; j < kNumSkinnedJoints; ++j)
    dq[static_cast<std::size_t> (j)] = toDualQuaternion (g[static_cast<std::size_t> (j)]);
#pragma omp parallel for
  for (Eigen::Index v = 0; v < nv; ++v) {
    // Blend in the hemisphere of the vertex's dominant joint (antipodal quaternions are the same
    // rotation but would cancel).
    Eigen::Index dom;
    weights_.row (v).maxCoeff (&dom);
    const Eigen::Quaterniond& pivot = dq[static_cast<std::size_t> (dom)].real;
    Eigen::Vector4d real = Eigen::Vector4d::Zero (), dual = Eigen::Vector4d::Zero ();
    for (int j = 0; j < kNumSkinnedJoints; ++j) {
      const double w = weights_ (v, j);
      if (w <= 0.0)
        continue;
      const DualQuaternion& d = dq[static_cast<std::size_t> (j)];
      const double sign = d.real.coeffs ().dot (pivot.coeffs ()) < 0.0 ? -1.0 : 1.0;
      real += sign * w * d.real.coeffs ();
      dual += sign * w * d.dual.coeffs ();
    }
    const double norm = real.norm ();
    Eigen::Quaterniond qr, qd;
    qr.coeffs () = real / norm;
    qd.coeffs () = dual / norm;
    // Translation t = 2 qd qr*, rotation qr.
    const Eigen::Quaterniond tq = qd * qr.conjugate ();
    const Eigen::Vector3d t = 2.0 * tq.vec ();
    out.vertices.row (v) = (qr * shaped_vertices.row (v).transpose () + t).transpose ();
  }
  return out;
}

} // namespace autopose

#include <autopose/registration/missing_limb.h>

#include "mesh_adjacency.h"
#include "nearest_neighbour.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

namespace autopose {
namespace registration {

namespace {

/** Rotation about a fixed pivot taking the centred from-points onto the centred to-points in the
  * least-squares sense (Kabsch without translation; a proper rotation). */
Eigen::Matrix3d
pivotRotation (const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to, const Eigen::Vector3d& pivot)
{
  const Eigen::Matrix3d H = (from.colwise () - pivot) * (to.colwise () - pivot).transpose ();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd (H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity ();
  D (2, 2) = (svd.matrixV () * svd.matrixU ().transpose ()).determinant () < 0.0 ? -1.0 : 1.0;
  return svd.matrixV () * D * svd.matrixU ().transpose ();
}

} // namespace

void
geodesicLimbRegions (const TriangleMesh& mesh, const std::vector<int>& sample_vertex, const Eigen::MatrixX3d& labelled_tips,
                     const Eigen::MatrixX3d& pair_points, int missing_count, double root_fraction, double joint_fraction,
                     std::vector<LimbRegion>& regions)
{
  regions.clear ();
  const Eigen::Index nv = mesh.numVertices ();
  if (nv == 0 || mesh.numFaces () == 0 || labelled_tips.rows () == 0 || missing_count < 1 || !(root_fraction > 0.0) ||
      !(joint_fraction > 0.0 && joint_fraction < 1.0))
    return;
  std::vector<int> start, adj;
  detail::meshVertexAdjacency (mesh, start, adj);
  std::vector<int> tips;
  for (Eigen::Index t = 0; t < labelled_tips.rows (); ++t)
  {
    Eigen::Index v;
    (mesh.vertices.rowwise () - labelled_tips.row (t)).rowwise ().squaredNorm ().minCoeff (&v);
    tips.push_back (static_cast<int> (v));
  }
  // The missing tips in turn: each the vertex farthest from every labelled tip and every missing
  // one found before (the extremities are the peaks of geodesic distance; finite: on the labelled
  // tips' component).
  std::vector<int> missing;
  std::vector<double> from_tips, nearest_tip;
  for (int m = 0; m < missing_count; ++m)
  {
    detail::meshGeodesicFrom (mesh, start, adj, tips, from_tips);
    int far = -1;
    for (Eigen::Index v = 0; v < nv; ++v)
      if (std::isfinite (from_tips[v]) && (far < 0 || from_tips[v] > from_tips[far]))
        far = static_cast<int> (v);
    if (far < 0 || !(from_tips[far] > 0.0))
      return;
    missing.push_back (far);
    nearest_tip.push_back (from_tips[far]);  // to the labelled tips and the missing ones before
    tips.push_back (far);
  }
  // Each limb's root radius from the nearest other tip, labelled or missing (a hand: the head);
  // a sample within two limbs' radii (legs meeting at the crotch) goes to the nearer tip.
  const std::size_t nm = missing.size ();
  std::vector<std::vector<double>> dist (nm);
  std::vector<double> root (nm);
  for (std::size_t m = 0; m < nm; ++m)
  {
    detail::meshGeodesicFrom (mesh, start, adj, std::vector<int> (1, missing[m]), dist[m]);
    double nearest = nearest_tip[m];
    for (std::size_t o = m + 1; o < nm; ++o)  // the missing ones found after it
      nearest = std::min (nearest, dist[m][missing[o]]);
    root[m] = root_fraction * nearest;
  }
  auto nearer_other = [&] (std::size_t m, int v) {
    for (std::size_t o = 0; o < nm; ++o)
      if (o != m && dist[o][v] < dist[m][v])
        return true;
    return false;
  };
  regions.resize (nm);
  for (std::size_t m = 0; m < nm; ++m)
  {
    LimbRegion& region = regions[m];
    region.tip = mesh.vertices.row (missing[m]);
    const double joint = joint_fraction * root[m], joint_half_width = 0.1 * root[m];
    for (std::size_t s = 0; s < sample_vertex.size (); ++s)
    {
      const int v = sample_vertex[s];
      if (v < 0 || v >= nv || nearer_other (m, v))
        continue;
      const double g = dist[m][v];
      const int si = static_cast<int> (s);
      if (g < joint)
        region.distal.push_back (si);
      else if (g < root[m])
        region.proximal.push_back (si);
      else if (g < 1.3 * root[m])
        region.root.push_back (si);
      if (std::abs (g - joint) < joint_half_width)
        region.joint.push_back (si);
    }
    for (Eigen::Index j = 0; j < pair_points.rows (); ++j)
    {
      Eigen::Index v;
      (mesh.vertices.rowwise () - pair_points.row (j)).rowwise ().squaredNorm ().minCoeff (&v);
      if (dist[m][v] < root[m] && !nearer_other (m, static_cast<int> (v)))
        region.pairs.push_back (static_cast<int> (j));
    }
  }
}

void
geodesicLimbRegion (const TriangleMesh& mesh, const std::vector<int>& sample_vertex, const Eigen::MatrixX3d& labelled_tips,
                    const Eigen::MatrixX3d& pair_points, double root_fraction, double joint_fraction, LimbRegion& region)
{
  std::vector<LimbRegion> regions;
  geodesicLimbRegions (mesh, sample_vertex, labelled_tips, pair_points, 1, root_fraction, joint_fraction, regions);
  region = regions.empty () ? LimbRegion () : regions.front ();
}

int
mirrorTip (const TriangleMesh& mesh, const Eigen::MatrixX3d& labelled_tips, const Eigen::RowVector3d& missing_tip)
{
  const Eigen::Index nt = labelled_tips.rows ();
  if (mesh.numVertices () == 0 || nt < 2)
    return -1;
  std::vector<int> start, adj;
  detail::meshVertexAdjacency (mesh, start, adj);
  auto nearestVertex = [&mesh] (const Eigen::RowVector3d& p) {
    Eigen::Index v;
    (mesh.vertices.rowwise () - p).rowwise ().squaredNorm ().minCoeff (&v);
    return static_cast<int> (v);
  };
  std::vector<int> tips;
  for (Eigen::Index t = 0; t < nt; ++t)
    tips.push_back (nearestVertex (labelled_tips.row (t)));
  std::vector<double> from_missing;
  detail::meshGeodesicFrom (mesh, start, adj, std::vector<int> (1, nearestVertex (missing_tip)), from_missing);
  std::vector<std::vector<double>> from (static_cast<std::size_t> (nt));
  for (Eigen::Index t = 0; t < nt; ++t)
    detail::meshGeodesicFrom (mesh, start, adj, std::vector<int> (1, tips[static_cast<std::size_t> (t)]), from[static_cast<std::size_t> (t)]);
  int best = -1;
  double best_mismatch = std::numeric_limits<double>::infinity ();
  for (Eigen::Index p = 0; p < nt; ++p)
  {
    double mismatch = 0.0;
    for (Eigen::Index o = 0; o < nt; ++o)
      if (o != p)
        mismatch += std::abs (from[static_cast<std::size_t> (p)][tips[static_cast<std::size_t> (o)]] - from_missing[tips[static_cast<std::size_t> (o)]]);
    if (std::isfinite (mismatch) && mismatch < best_mismatch)
    {
      best_mismatch = mismatch;
      best = static_cast<int> (p);
    }
  }
  return best;
}

namespace {

/** The articulated fit of one limb's rest shape to its scan points: the upper part turns about
  * the root pivot, the lower part about the joint. Limb pose: upper part q = Rp a + pivot; joint
  * E = Rp e0 + pivot; lower part q = Rd Rp (a - e0) + E. */
class LimbFit
{
public:
  LimbFit (const Eigen::MatrixX3d& sample_pos, const Eigen::MatrixX3d& rest_pos, const LimbRegion& region,
           const Eigen::MatrixX3d& points, double truncation)
    : sample_pos_ (sample_pos), rest_pos_ (rest_pos), region_ (region), points_ (points), truncation_ (truncation),
      nd_ (static_cast<Eigen::Index> (region.distal.size ())), n_ (nd_ + static_cast<Eigen::Index> (region.proximal.size ()))
  {}

  /** A limb sample by its index, distal then proximal. */
  int
  sampleAt (Eigen::Index i) const { return i < nd_ ? region_.distal[i] : region_.proximal[i - nd_]; }

  /** The pivots and the subsampled limb and points; false when the joint lies on the pivot. */
  bool
  prepare ();

  /** The current placement's score (the flow's). */
  double
  currentScore ();

  /** The seeded starts: the upper part's direction on a Fibonacci sphere (evenly spread, no
    * random choice), its twist, and the lower part bent at the joint about an axis across the
    * upper part (the twists turn that hinge round the upper part), each scored as placed. */
  void
  scoreStarts (int directions, int twists);

  /** The best few starts settled by articulated ICP (the score of a start tells the basin, the
    * ICP the fit); returns the best score and sets the best placement. */
  double
  refineBest (std::size_t kept);

  /** Every limb sample (distal then proximal) at the best placement. */
  void
  placeAll (Eigen::MatrixX3d& placed) const;

  int
  numStarts () const { return static_cast<int> (starts_.size ()); }

private:
  struct Start
  {
    double score;
    Eigen::Matrix3d Rp, Rd;
  };

  /** Symmetric truncated Chamfer score of a limb placement (m x 3). */
  double
  score (const Eigen::MatrixX3d& limb);

  void
  place (const Eigen::Matrix3d& Rp, const Eigen::Matrix3d& Rd, const Eigen::Matrix3Xd& rest, Eigen::Matrix3Xd& out,
         const std::vector<char>& lower) const;

  /** The ICP's pairs of the placed limb (pos_) both ways within reach (squared), into from_ /
    * to_: every limb sample, or only the lower part's. Returns their count. */
  Eigen::Index
  gatherPairs (double reach2, bool lower_only);

  const Eigen::MatrixX3d& sample_pos_;
  const Eigen::MatrixX3d& rest_pos_;
  const LimbRegion& region_;
  const Eigen::MatrixX3d& points_;
  const double truncation_;
  const Eigen::Index nd_, n_;
  Eigen::Vector3d pivot_, rest_pivot_, e0_;
  Eigen::Index m_ = 0, mp_ = 0;  // subsampled limb samples and points
  Eigen::Matrix3Xd a_, current_;  // rest shape relative to the rest pivot; posed
  std::vector<char> is_distal_;
  Eigen::MatrixX3d few_points_, q_;
  detail::NearestNeighbour point_tree_, limb_tree_;
  std::vector<int> index_, back_index_;
  std::vector<float> d2_, back_d2_;
  Eigen::Matrix3Xd pos_, from_, to_;
  std::vector<Start> starts_;
  Eigen::Matrix3d best_p_ = Eigen::Matrix3d::Identity (), best_d_ = Eigen::Matrix3d::Identity ();
};

bool
LimbFit::prepare ()
{
  pivot_.setZero ();
  rest_pivot_.setZero ();
  Eigen::Vector3d rest_joint = Eigen::Vector3d::Zero ();
  for (int s : region_.root)
  {
    pivot_ += sample_pos_.row (s).transpose ();
    rest_pivot_ += rest_pos_.row (s).transpose ();
  }
  pivot_ /= static_cast<double> (region_.root.size ());
  rest_pivot_ /= static_cast<double> (region_.root.size ());
  for (int s : region_.joint)
    rest_joint += rest_pos_.row (s).transpose ();
  rest_joint /= static_cast<double> (region_.joint.size ());
  e0_ = rest_joint - rest_pivot_;
  if (!(e0_.norm () > 0.0))
    return false;
  // Every s-th limb sample and point: the score is a mean (at most ~250 samples and ~500 points).
  const Eigen::Index step = (n_ + 249) / 250, point_step = (points_.rows () + 499) / 500;
  m_ = (n_ + step - 1) / step;
  mp_ = (points_.rows () + point_step - 1) / point_step;
  a_.resize (3, m_);
  current_.resize (3, m_);
  is_distal_.resize (static_cast<std::size_t> (m_));
  for (Eigen::Index i = 0; i < m_; ++i)
  {
    const int s = sampleAt (i * step);
    a_.col (i) = rest_pos_.row (s).transpose () - rest_pivot_;
    current_.col (i) = sample_pos_.row (s).transpose ();
    is_distal_[static_cast<std::size_t> (i)] = i * step < nd_;
  }
  few_points_.resize (mp_, 3);
  for (Eigen::Index i = 0; i < mp_; ++i)
    few_points_.row (i) = points_.row (i * point_step);
  point_tree_.build (few_points_, mp_);
  q_.resize (m_, 3);
  pos_.resize (3, m_);
  from_.resize (3, m_ + mp_);
  to_.resize (3, m_ + mp_);
  return true;
}

double
LimbFit::score (const Eigen::MatrixX3d& limb)
{
  const double to_points = detail::truncatedMeanDistance (point_tree_, limb, m_, truncation_, index_, d2_);
  limb_tree_.build (limb, m_);
  return to_points + detail::truncatedMeanDistance (limb_tree_, few_points_, mp_, truncation_, back_index_, back_d2_);
}

double
LimbFit::currentScore ()
{
  q_ = current_.transpose ();
  return score (q_);
}

void
LimbFit::place (const Eigen::Matrix3d& Rp, const Eigen::Matrix3d& Rd, const Eigen::Matrix3Xd& rest, Eigen::Matrix3Xd& out,
                const std::vector<char>& lower) const
{
  const Eigen::Vector3d joint = Rp * e0_ + pivot_;
  for (Eigen::Index i = 0; i < rest.cols (); ++i)
    out.col (i) = lower[static_cast<std::size_t> (i)] ? Eigen::Vector3d (Rd * Rp * (rest.col (i) - e0_) + joint)
                                                      : Eigen::Vector3d (Rp * rest.col (i) + pivot_);
}

void
LimbFit::scoreStarts (int directions, int twists)
{
  const Eigen::Vector3d u0 = e0_.normalized ();
  const Eigen::Vector3d hinge0 = u0.unitOrthogonal ();
  const double golden = M_PI * (3.0 - std::sqrt (5.0));
  const int bends = 4;  // 0, 45, 90, 135 degrees: a straight to a folded elbow
  starts_.reserve (static_cast<std::size_t> (directions * twists * bends));
  for (int k = 0; k < directions; ++k)
  {
    const double z = 1.0 - (2.0 * k + 1.0) / directions, r = std::sqrt (std::max (0.0, 1.0 - z * z));
    const Eigen::Vector3d dir (r * std::cos (golden * k), r * std::sin (golden * k), z);
    const Eigen::Matrix3d base = Eigen::Quaterniond::FromTwoVectors (u0, dir).toRotationMatrix ();
    for (int t = 0; t < twists; ++t)
    {
      const Eigen::Matrix3d Rp = Eigen::AngleAxisd (2.0 * M_PI * t / twists, dir).toRotationMatrix () * base;
      for (int b = 0; b < bends; ++b)
      {
        // The bend in the rest frame (about the hinge at the joint), carried by Rp: Rd = Rp B Rp^T.
        const Eigen::Matrix3d B = Eigen::AngleAxisd (M_PI * b / bends, hinge0).toRotationMatrix ();
        Start st;
        st.Rp = Rp;
        st.Rd = Rp * B * Rp.transpose ();
        place (st.Rp, st.Rd, a_, pos_, is_distal_);
        q_ = pos_.transpose ();
        st.score = score (q_);
        starts_.push_back (st);
      }
    }
  }
}

Eigen::Index
LimbFit::gatherPairs (double reach2, bool lower_only)
{
  q_ = pos_.transpose ();
  point_tree_.query (q_, m_, index_, d2_);
  limb_tree_.build (q_, m_);
  limb_tree_.query (few_points_, mp_, back_index_, back_d2_);
  Eigen::Index n_pairs = 0;
  for (Eigen::Index i = 0; i < m_; ++i)
    if ((!lower_only || is_distal_[static_cast<std::size_t> (i)]) && d2_[i] <= reach2)
    {
      from_.col (n_pairs) = pos_.col (i);
      to_.col (n_pairs++) = few_points_.row (index_[i]).transpose ();
    }
  for (Eigen::Index i = 0; i < mp_; ++i)
    if ((!lower_only || is_distal_[static_cast<std::size_t> (back_index_[i])]) && back_d2_[i] <= reach2)
    {
      from_.col (n_pairs) = pos_.col (back_index_[i]);
      to_.col (n_pairs++) = few_points_.row (i).transpose ();
    }
  return n_pairs;
}

double
LimbFit::refineBest (std::size_t max_kept)
{
  const std::size_t kept = std::min<std::size_t> (starts_.size (), max_kept);
  std::partial_sort (starts_.begin (), starts_.begin () + static_cast<std::ptrdiff_t> (kept), starts_.end (),
                     [] (const Start& x, const Start& y) { return x.score < y.score; });
  double best = std::numeric_limits<double>::infinity ();
  for (std::size_t c = 0; c < kept; ++c)
  {
    Eigen::Matrix3d Rp = starts_[c].Rp, Rd = starts_[c].Rd;
    // Articulated ICP: the whole limb about the root pivot, then the lower part about the joint;
    // pairs both ways (limb -> points, points -> limb) within a truncation that starts wide.
    for (int it = 0; it < 10; ++it)
    {
      const double reach = (it < 4 ? 2.0 : 1.0) * truncation_;
      const double reach2 = reach * reach;
      place (Rp, Rd, a_, pos_, is_distal_);
      const Eigen::Index np = gatherPairs (reach2, false);
      if (np < 10)
        break;
      const Eigen::Matrix3d dR = pivotRotation (from_.leftCols (np), to_.leftCols (np), pivot_);
      Rp = dR * Rp;
      Rd = dR * Rd * dR.transpose ();  // the lower part turns with the whole limb
      // The lower part about the joint, on its own pairs (both ways).
      place (Rp, Rd, a_, pos_, is_distal_);
      const Eigen::Vector3d joint = Rp * e0_ + pivot_;
      const Eigen::Index nl = gatherPairs (reach2, true);
      if (nl >= 10)
        Rd = pivotRotation (from_.leftCols (nl), to_.leftCols (nl), joint) * Rd;
    }
    place (Rp, Rd, a_, pos_, is_distal_);
    q_ = pos_.transpose ();
    const double s = score (q_);
    if (s < best)
    {
      best = s;
      best_p_ = Rp;
      best_d_ = Rd;
    }
  }
  return best;
}

void
LimbFit::placeAll (Eigen::MatrixX3d& placed) const
{
  Eigen::Matrix3Xd all (3, n_), out (3, n_);
  std::vector<char> lower (static_cast<std::size_t> (n_));
  for (Eigen::Index i = 0; i < n_; ++i)
  {
    all.col (i) = rest_pos_.row (sampleAt (i)).transpose () - rest_pivot_;
    lower[static_cast<std::size_t> (i)] = i < nd_;
  }
  place (best_p_, best_d_, all, out, lower);
  placed = out.transpose ();
}

} // namespace

LimbSearchResult
searchMissingLimb (const Eigen::MatrixX3d& sample_pos, const Eigen::MatrixX3d& rest_pos, const LimbRegion& region,
                   const Eigen::MatrixX3d& points, int directions, int twists, double truncation, Eigen::MatrixX3d& placed)
{
  LimbSearchResult result;
  placed.resize (0, 3);
  result.unexplained_points = static_cast<int> (points.rows ());
  const Eigen::Index nd = static_cast<Eigen::Index> (region.distal.size ());
  const Eigen::Index n = nd + static_cast<Eigen::Index> (region.proximal.size ());
  // Too little to place a limb: a tiny region, no pivots, or too few unexplained points (the limb
  // is where the scan has it, or the scan does not show it).
  if (nd < 10 || n - nd < 10 || region.root.size () < 3 || region.joint.size () < 3 || points.rows () < 30 ||
      directions < 1 || twists < 1 || rest_pos.rows () != sample_pos.rows () || !(truncation > 0.0))
    return result;
  LimbFit fit (sample_pos, rest_pos, region, points, truncation);
  if (!fit.prepare ())
    return result;
  result.score_current = fit.currentScore ();
  fit.scoreStarts (directions, twists);
  result.starts = fit.numStarts ();
  result.score_best = fit.refineBest (24);
  fit.placeAll (placed);
  return result;
}

} // namespace registration
} // namespace autopose

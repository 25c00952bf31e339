// Non-template core of the GPS embedding (paper §2.1); every decision is explained in doc/gps.md.
#include <autopose/common/exceptions.h>
#include <autopose/features/spectral_embedding.h>

#include <pcl/console/print.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <Spectra/SymEigsShiftSolver.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>
#include <utility>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace autopose {

namespace {

using Clock = std::chrono::steady_clock;
using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

double
secondsSince (const Clock::time_point& start)
{
  return std::chrono::duration<double> (Clock::now () - start).count ();
}

/** (A - sigma I)^{-1} x for Spectra::SymEigsShiftSolver, with A given by its lower triangle whose
  * diagonal is the first stored entry of every column. SimplicialLDLT (AMD ordering) instead of
  * Spectra's own SparseSymShiftSolve, which uses a general SparseLU. */
class LDLTShiftInvert
{
public:
  using Scalar = double;

  explicit LDLTShiftInvert (const SparseMatrix& lower) : lower_ (lower) {}

  Eigen::Index
  rows () const
  {
    return lower_.rows ();
  }

  Eigen::Index
  cols () const
  {
    return lower_.cols ();
  }

  void
  set_shift (double sigma)
  {
    SparseMatrix shifted = lower_;
    for (Eigen::Index c = 0; c < shifted.outerSize (); ++c)
      shifted.valuePtr ()[shifted.outerIndexPtr ()[c]] -= sigma;
    solver_.compute (shifted);
    if (solver_.info () != Eigen::Success)
      throw pcl::PCLException ("computeSpectralEmbedding: the LDLT factorisation of the shifted "
                               "Laplacian failed (numerically singular graph)");
  }

  void
  perform_op (const double* x_in, double* y_out) const
  {
    Eigen::Map<const Eigen::VectorXd> x (x_in, lower_.rows ());
    Eigen::Map<Eigen::VectorXd> y (y_out, lower_.rows ());
    y.noalias () = solver_.solve (x);
  }

private:
  const SparseMatrix& lower_;
  Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<int>> solver_;
};

void
checkParameters (const SpectralEmbeddingParameters& p)
{
  std::ostringstream s;
  if (p.num_eigenpairs < 1 || p.num_eigenpairs > 256)
    s << "num_eigenpairs is " << p.num_eigenpairs << "; it must be in [1, 256] (3 = squeezed GPS)";
  else if (p.neighbour_rank < 1)
    s << "neighbour_rank is " << p.neighbour_rank << "; it must be >= 1 (paper: 20)";
  else if (p.radius_probe_points < 1)
    s << "radius_probe_points is " << p.radius_probe_points << "; it must be >= 1 (paper: 10)";
  else if (!(p.radius_scale > 0.0) || !std::isfinite (p.radius_scale))
    s << "radius_scale is " << p.radius_scale << "; it must be a finite number > 0 (default 1)";
  else if (!(p.fixed_radius >= 0.0) || !std::isfinite (p.fixed_radius))
    s << "fixed_radius is " << p.fixed_radius << "; it must be 0 (estimate r) or a finite radius > 0";
  else if (!(p.kernel_scale > 0.0) || !std::isfinite (p.kernel_scale))
    s << "kernel_scale is " << p.kernel_scale << "; it must be a finite number > 0 (default 1)";
  else if (!(p.edge_weight_cutoff >= 0.0 && p.edge_weight_cutoff < 1.0))
    s << "edge_weight_cutoff is " << p.edge_weight_cutoff
      << "; it must be in [0, 1) (default 0.01; 0 keeps every edge shorter than r)";
  else if (!(p.degeneracy_threshold >= 0.0) || !std::isfinite (p.degeneracy_threshold))
    s << "degeneracy_threshold is " << p.degeneracy_threshold
      << "; it must be a finite number >= 0 (default 0.1)";
  else
    return;
  throw InputError ("computeSpectralEmbedding: parameter " + s.str ());
}

/** Collapses exact duplicates (found by a lexicographic sort), then orders the distinct points
  * by distance to their centroid (ties: lexicographically). Working in this canonical order makes
  * the probe points, and so the whole result, independent of the input order, of duplicates and
  * of rigid motion and uniform scale. */
int
uniquePoints (const Eigen::MatrixX3d& points, std::vector<int>& unique_of_input,
              std::vector<int>& first_input_of_unique)
{
  const Eigen::Index n = points.rows ();
  const auto lex_less = [&points] (int a, int b) {
    for (int c = 0; c < 3; ++c)
      if (points (a, c) != points (b, c))
        return points (a, c) < points (b, c);
    return a < b;
  };
  std::vector<int> order (n);
  std::iota (order.begin (), order.end (), 0);
  std::sort (order.begin (), order.end (), lex_less);
  std::vector<int> group_of_input (n);
  std::vector<int> firsts;
  for (Eigen::Index k = 0; k < n; ++k) {
    const int i = order[k];
    if (k == 0 || points.row (i) != points.row (order[k - 1]))
      firsts.push_back (i);
    group_of_input[i] = static_cast<int> (firsts.size ()) - 1;
  }
  const int m = static_cast<int> (firsts.size ());
  Eigen::RowVector3d centroid = Eigen::RowVector3d::Zero ();
  for (const int i : firsts)
    centroid += points.row (i);
  centroid /= m;
  std::vector<double> dist2 (m);
  for (int g = 0; g < m; ++g)
    dist2[g] = (points.row (firsts[g]) - centroid).squaredNorm ();
  std::vector<int> groups (m);
  std::iota (groups.begin (), groups.end (), 0);
  std::sort (groups.begin (), groups.end (), [&] (int a, int b) {
    if (dist2[a] != dist2[b])
      return dist2[a] < dist2[b];
    return lex_less (firsts[a], firsts[b]);
  });
  std::vector<int> rank_of_group (m);
  first_input_of_unique.resize (m);
  for (int k = 0; k < m; ++k) {
    rank_of_group[groups[k]] = k;
    first_input_of_unique[k] = firsts[groups[k]];
  }
  unique_of_input.resize (n);
  for (Eigen::Index i = 0; i < n; ++i)
    unique_of_input[i] = rank_of_group[group_of_input[i]];
  return m;
}

struct ForcedEdge
{
  int p, q;  // p < q
  double w;
};

/** Inserts rare extra upper-triangle edges (p < q) into CSR rows kept sorted by q; an edge
  * already present is not added twice. */
void
insertEdges (std::vector<ForcedEdge> extra, std::vector<int>& upper_count, std::vector<long>& row_start,
             std::vector<int>& edge_q, std::vector<double>& edge_w)
{
  std::sort (extra.begin (), extra.end (), [] (const ForcedEdge& a, const ForcedEdge& b) {
    return a.p != b.p ? a.p < b.p : a.q < b.q;
  });
  const int m = static_cast<int> (upper_count.size ());
  std::vector<int> new_q;
  std::vector<double> new_w;
  new_q.reserve (edge_q.size () + extra.size ());
  new_w.reserve (edge_q.size () + extra.size ());
  std::size_t x = 0;
  for (int p = 0; p < m; ++p) {
    const std::size_t row_begin = new_q.size ();
    long e = row_start[p];
    while (e < row_start[p + 1] || (x < extra.size () && extra[x].p == p)) {
      const bool take_extra = x < extra.size () && extra[x].p == p &&
                              (e == row_start[p + 1] || extra[x].q <= edge_q[e]);
      if (take_extra) {
        if (new_q.size () == row_begin || new_q.back () != extra[x].q) {
          if (e < row_start[p + 1] && edge_q[e] == extra[x].q) {
            ++x;
            continue;  // already an ordinary edge
          }
          new_q.push_back (extra[x].q);
          new_w.push_back (extra[x].w);
        }
        ++x;
      }
      else {
        new_q.push_back (edge_q[e]);
        new_w.push_back (edge_w[e]);
        ++e;
      }
    }
    upper_count[p] = static_cast<int> (new_q.size () - row_begin);
  }
  for (int p = 0; p < m; ++p)
    row_start[p + 1] = row_start[p] + upper_count[p];
  edge_q.swap (new_q);
  edge_w.swap (new_w);
}

int
findRoot (std::vector<int>& parent, int a)
{
  while (parent[a] != a) {
    parent[a] = parent[parent[a]];  // path halving
    a = parent[a];
  }
  return a;
}

std::string
describeComponents (const std::vector<int>& sizes_descending, int total)
{
  std::ostringstream s;
  s << sizes_descending.size () << " pieces of ";
  const std::size_t shown = std::min<std::size_t> (sizes_descending.size (), 5);
  for (std::size_t c = 0; c < shown; ++c)
    s << (c ? ", " : "") << sizes_descending[c];
  if (shown < sizes_descending.size ())
    s << ", ...";
  s << " points (of " << total << " distinct points)";
  return s.str ();
}

} // namespace

Eigen::VectorXd
SpectralEmbedding::eigengaps () const
{
  const Eigen::Index k = eigenvalues.size ();
  Eigen::VectorXd gaps (std::max<Eigen::Index> (k - 1, 0));
  for (Eigen::Index i = 0; i + 1 < k; ++i)
    gaps[i] = (eigenvalues[i + 1] - eigenvalues[i]) / eigenvalues[i];
  return gaps;
}

namespace {

/** Throws InputError when the cloud is too small or has a non-finite point. */
void
checkPoints (const Eigen::MatrixX3d& points, const SpectralEmbeddingParameters& parameters, int min_points)
{
  const Eigen::Index n_in = points.rows ();
  if (n_in < min_points) {
    std::ostringstream s;
    s << "computeSpectralEmbedding: the cloud has " << n_in << " point" << (n_in == 1 ? "" : "s")
      << "; it needs at least " << min_points << " distinct points (neighbour_rank + 1 = "
      << parameters.neighbour_rank + 1 << ", num_eigenpairs + 2 = " << parameters.num_eigenpairs + 2 << ")";
    throw InputError (s.str ());
  }
  if (!points.allFinite ())
    for (Eigen::Index i = 0; i < n_in; ++i)
      if (!points.row (i).allFinite ())
        throw InputError ("computeSpectralEmbedding: point " + std::to_string (i) +
                          " has a NaN or infinite coordinate; remove non-finite points first");
}

/** The distinct points, centred (float loses little near the origin for the kd-tree; weights
  * use doubles), and their kd-tree. */
struct CentredCloud
{
  Eigen::MatrixX3d pts;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::KdTreeFLANN<pcl::PointXYZ> tree{false};  // unsorted radius results: sorted by index below

  CentredCloud (const Eigen::MatrixX3d& points, const std::vector<int>& first_input, int m) : pts (m, 3)
  {
    for (int j = 0; j < m; ++j)
      pts.row (j) = points.row (first_input[j]);
    const Eigen::RowVector3d centre = pts.colwise ().mean ();
    pts.rowwise () -= centre;
    cloud->resize (m);
    for (int j = 0; j < m; ++j)
      (*cloud)[j].getVector3fMap () = pts.row (j).transpose ().cast<float> ();
    tree.setInputCloud (cloud);
  }
};

/** Step 2: r = mean distance to the neighbour_rank-th neighbour of seeded probe points (or the
  * fixed radius). */
double
neighbourRadius (const CentredCloud& c, int m, const SpectralEmbeddingParameters& parameters)
{
  if (parameters.fixed_radius > 0.0)
    return parameters.fixed_radius;
  const int k_nb = parameters.neighbour_rank;
  std::mt19937_64 rng (parameters.seed);
  std::vector<int> idx (k_nb + 1);
  std::vector<float> d2 (k_nb + 1);
  double sum = 0.0;
  for (int s = 0; s < parameters.radius_probe_points; ++s) {
    const int j = static_cast<int> (rng () % static_cast<std::uint64_t> (m));
    c.tree.nearestKSearch ((*c.cloud)[j], k_nb + 1, idx, d2);  // includes the point itself
    sum += (c.pts.row (idx.back ()) - c.pts.row (j)).norm ();
  }
  return parameters.radius_scale * sum / parameters.radius_probe_points;
}

/** The radius graph's upper triangle (q > p in canonical order), rows in CSR. */
struct RadiusGraph
{
  std::vector<int> upper_count;
  std::vector<long> row_start;
  std::vector<int> edge_q;
  std::vector<double> edge_w;
};

/** Step 3: the radius graph, upper triangle so that it is exactly symmetric. Weights are the
  * paper's Gaussian without its constant 1 / (4 pi h^2): the constant cancels in the
  * density-normalised operator and is restored analytically in the area. */
void
buildRadiusGraph (const CentredCloud& c, int m, int k_nb, double support2, double inv_4h, RadiusGraph& g)
{
  g.upper_count.assign (m, 0);
#ifdef _OPENMP
  const int max_threads = omp_get_max_threads ();
#else
  const int max_threads = 1;
#endif
  std::vector<std::vector<int>> thread_nb (max_threads);
  std::vector<std::vector<double>> thread_w (max_threads);
  std::vector<int> thread_begin (max_threads + 1, m);
  const float search_radius = static_cast<float> (std::sqrt (support2) * (1.0 + 1e-6));
  std::vector<int>& upper_count = g.upper_count;
#pragma omp parallel num_threads(max_threads)
  {
#ifdef _OPENMP
    const int t = omp_get_thread_num ();
    const int nt = omp_get_num_threads ();
#else
    const int t = 0, nt = 1;
#endif
    const int begin = static_cast<int> (static_cast<long> (m) * t / nt);
    const int end = static_cast<int> (static_cast<long> (m) * (t + 1) / nt);
    thread_begin[t] = begin;
    std::vector<int> k_idx;
    std::vector<float> k_d2;
    std::vector<std::pair<int, double>> row;
    k_idx.reserve (8 * k_nb);
    k_d2.reserve (8 * k_nb);
    row.reserve (8 * k_nb);
    auto& nb = thread_nb[t];
    auto& w = thread_w[t];
    nb.reserve (static_cast<std::size_t> (end - begin) * (k_nb / 2 + 4));
    w.reserve (nb.capacity ());
    for (int p = begin; p < end; ++p) {
      c.tree.radiusSearch ((*c.cloud)[p], search_radius, k_idx, k_d2);
      row.clear ();
      for (const int q : k_idx) {
        if (q <= p)
          continue;
        const double d2 = (c.pts.row (q) - c.pts.row (p)).squaredNorm ();
        if (d2 < support2)
          row.emplace_back (q, std::exp (-d2 * inv_4h));
      }
      std::sort (row.begin (), row.end ());
      upper_count[p] = static_cast<int> (row.size ());
      for (const auto& e : row) {
        nb.push_back (e.first);
        w.push_back (e.second);
      }
    }
  }
  // Concatenate per-thread rows (threads own ascending, contiguous ranges of p).
  g.row_start.assign (m + 1, 0);
  for (int p = 0; p < m; ++p)
    g.row_start[p + 1] = g.row_start[p] + upper_count[p];
  const long num_edges = g.row_start[m];
  g.edge_q.resize (num_edges);
  g.edge_w.resize (num_edges);
  for (int t = 0; t < max_threads; ++t)
    if (thread_begin[t] < m) {
      std::copy (thread_nb[t].begin (), thread_nb[t].end (), g.edge_q.begin () + g.row_start[thread_begin[t]]);
      std::copy (thread_w[t].begin (), thread_w[t].end (), g.edge_w.begin () + g.row_start[thread_begin[t]]);
      std::vector<int> ().swap (thread_nb[t]);
      std::vector<double> ().swap (thread_w[t]);
    }
}

/** Step 4, first half: the union-find of the truncated graph, and the shortest dropped edges of
  * the radius-r graph that join its pieces put back (Kruskal), so that both graphs have the same
  * components. Any such edge has an end outside the largest piece: only those (usually few)
  * points are searched again with radius r. */
void
joinTruncatedPieces (const CentredCloud& c, int m, double r, double support2, double inv_4h, RadiusGraph& g,
                     std::vector<int>& parent)
{
  const double r2 = r * r;
  parent.resize (m);
  std::iota (parent.begin (), parent.end (), 0);
  for (int p = 0; p < m; ++p)
    for (long e = g.row_start[p]; e < g.row_start[p + 1]; ++e) {
      const int a = findRoot (parent, p), b = findRoot (parent, g.edge_q[e]);
      if (a != b)
        parent[std::max (a, b)] = std::min (a, b);
    }
  std::vector<ForcedEdge> bridges;
  if (support2 < r2) {
    std::vector<int> piece_size (m, 0);
    for (int p = 0; p < m; ++p)
      ++piece_size[findRoot (parent, p)];
    const int largest_piece = static_cast<int> (std::max_element (piece_size.begin (), piece_size.end ()) - piece_size.begin ());
    std::vector<int> k_idx;
    std::vector<float> k_d2;
    const float r_search = static_cast<float> (r * (1.0 + 1e-6));
    for (int p = 0; p < m; ++p) {
      if (findRoot (parent, p) == largest_piece)
        continue;
      c.tree.radiusSearch ((*c.cloud)[p], r_search, k_idx, k_d2);
      for (const int q : k_idx) {
        const double d2 = (c.pts.row (q) - c.pts.row (p)).squaredNorm ();
        if (q != p && d2 >= support2 && d2 < r2 && findRoot (parent, p) != findRoot (parent, q))
          bridges.push_back ({std::min (p, q), std::max (p, q), d2});
      }
    }
  }
  std::sort (bridges.begin (), bridges.end (), [] (const ForcedEdge& a, const ForcedEdge& b) {
    return a.w != b.w ? a.w < b.w : (a.p != b.p ? a.p < b.p : a.q < b.q);  // w holds d^2 here
  });
  std::vector<ForcedEdge> restored;
  for (const auto& e : bridges) {
    const int a = findRoot (parent, e.p), b = findRoot (parent, e.q);
    if (a != b) {
      parent[std::max (a, b)] = std::min (a, b);
      restored.push_back ({e.p, e.q, std::exp (-e.w * inv_4h)});
    }
  }
  if (!restored.empty ())
    insertEdges (restored, g.upper_count, g.row_start, g.edge_q, g.edge_w);
}

/** Step 4, second half: the component embedded (the largest; the others refused or warned about
  * by the policy) as a local index per point (-1: off it). Returns its size. */
int
largestComponent (std::vector<int>& parent, int m, int min_points, double r, const SpectralEmbeddingParameters& parameters,
                  SpectralEmbedding& result, std::vector<int>& local)
{
  std::vector<int> comp_size (m, 0);
  for (int p = 0; p < m; ++p)
    ++comp_size[findRoot (parent, p)];
  int largest_root = 0;
  std::vector<int> sizes;
  for (int p = 0; p < m; ++p)
    if (comp_size[p] > 0) {
      sizes.push_back (comp_size[p]);
      if (comp_size[p] > comp_size[largest_root])
        largest_root = p;  // ties: the first in canonical order
    }
  std::sort (sizes.rbegin (), sizes.rend ());
  result.num_components = static_cast<int> (sizes.size ());
  if (result.num_components > 1) {
    if (parameters.component_policy == ComponentPolicy::kRefuse)
      throw InputError ("computeSpectralEmbedding: the neighbour graph (radius " + std::to_string (r) +
                        ") falls into " + describeComponents (sizes, m) +
                        "; use ComponentPolicy::kLargest, a larger radius_scale, or remove the "
                        "separated pieces");
    PCL_WARN ("[autopose::computeSpectralEmbedding] the neighbour graph falls into %s; embedding "
              "the largest, the other %d points get NaN.\n",
              describeComponents (sizes, m).c_str (), m - sizes[0]);
  }
  const int nc = sizes[0];
  if (nc < min_points)
    throw InputError ("computeSpectralEmbedding: the largest piece of the neighbour graph has " +
                      std::to_string (nc) + " points; at least " + std::to_string (min_points) +
                      " are needed (the graph falls into " + describeComponents (sizes, m) + ")");
  local.assign (m, -1);
  int c = 0;
  for (int p = 0; p < m; ++p)
    if (findRoot (parent, p) == largest_root)
      local[p] = c++;
  return nc;
}

/** Step 5: the density-normalised kernel (Coifman-Lafon alpha = 1): w~ = w / (d_p d_q) removes the
  * sampling density, its degree m_p is the mass (area per point up to 4 pi h), and
  * N = I - M^-1/2 W~ M^-1/2 is the symmetric form of L~ phi = mu M phi. Fills the lower triangle of
  * N and the masses; returns their sum. */
double
normalisedOperator (RadiusGraph& g, const std::vector<int>& local, int m, int nc, SparseMatrix& lower,
                    std::vector<double>& mass)
{
  const std::vector<long>& row_start = g.row_start;
  const std::vector<int>& edge_q = g.edge_q;
  std::vector<double>& edge_w = g.edge_w;
  std::vector<double> degree (nc, 0.0);
  mass.assign (nc, 0.0);
  for (int p = 0; p < m; ++p)
    if (local[p] >= 0)
      for (long e = row_start[p]; e < row_start[p + 1]; ++e) {
        degree[local[p]] += edge_w[e];
        degree[local[edge_q[e]]] += edge_w[e];
      }
  for (int p = 0; p < m; ++p)
    if (local[p] >= 0)
      for (long e = row_start[p]; e < row_start[p + 1]; ++e) {
        const int a = local[p], b = local[edge_q[e]];
        edge_w[e] /= degree[a] * degree[b];
        mass[a] += edge_w[e];
        mass[b] += edge_w[e];
      }
  long nnz = nc;
  for (int p = 0; p < m; ++p)
    if (local[p] >= 0)
      nnz += g.upper_count[p];
  lower.resize (nc, nc);
  lower.resizeNonZeros (nnz);
  int* outer = lower.outerIndexPtr ();
  int* inner = lower.innerIndexPtr ();
  double* value = lower.valuePtr ();
  long k = 0;
  for (int p = 0; p < m; ++p) {
    const int a = local[p];
    if (a < 0)
      continue;
    outer[a] = static_cast<int> (k);
    inner[k] = a;
    value[k++] = 1.0;
    const double sa = 1.0 / std::sqrt (mass[a]);
    for (long e = row_start[p]; e < row_start[p + 1]; ++e) {
      const int b = local[edge_q[e]];
      inner[k] = b;
      value[k++] = -edge_w[e] * sa / std::sqrt (mass[b]);
    }
  }
  outer[nc] = static_cast<int> (k);
  double mass_sum = 0.0;
  for (const double v : mass)
    mass_sum += v;
  return mass_sum;
}

/** Step 6: shift-invert Lanczos around sigma < 0: N - sigma I is positive definite, and the wanted
  * eigenvalues (the smallest) become the largest and best separated of the inverse. mu_1 ~ h
  * lambda_1 = lambda~_1 h / A with lambda~_1 (unit-area body) ~ 1 for a thin rod and ~25 for a
  * sphere; sigma a twentieth of h / A stays far below mu_1 (doc/gps.md). The order sorts mu. */
void
smallestEigenpairs (const SparseMatrix& lower, int nc, int nev, double sigma, Eigen::VectorXd& mu, Eigen::MatrixXd& psi,
                    std::vector<int>& order)
{
  const int ncv = std::min (nc, std::max (2 * nev + 1, 20));
  LDLTShiftInvert op (lower);
  Spectra::SymEigsShiftSolver<LDLTShiftInvert> eigs (op, nev, ncv, sigma);
  eigs.init ();
  eigs.compute (Spectra::SortRule::LargestMagn, 1000, 1e-10, Spectra::SortRule::SmallestAlge);
  if (eigs.info () != Spectra::CompInfo::Successful)
    throw pcl::PCLException ("computeSpectralEmbedding: the eigen-solver did not converge on " +
                             std::to_string (nc) + " points (try a larger radius_scale)");
  mu = eigs.eigenvalues ();
  psi = eigs.eigenvectors ();
  order.resize (nev);
  std::iota (order.begin (), order.end (), 0);
  std::sort (order.begin (), order.end (), [&mu] (int a, int b) { return mu[a] < mu[b]; });
}

/** Step 7: normalisation. phi = M^-1/2 psi has sum_p m_p phi_p^2 = 1; scaled by sqrt(sum m) it has
  * unit area-weighted RMS (a continuous eigenfunction of the body scaled to unit area), and
  * lambda~ = mu / (h f) * A is the eigenvalue of that unit-area body. GPS = phi~ / sqrt(lambda~)
  * is then independent of size, unit, point count and density. Fills the eigenvalues, skewness,
  * degeneracies and phi (nc x k). */
void
normaliseEigenpairs (const Eigen::VectorXd& mu, const Eigen::MatrixXd& psi, const std::vector<int>& order,
                     const std::vector<double>& mass, double mass_sum, double h, double moment_factor, int k_eig,
                     const SpectralEmbeddingParameters& parameters, SpectralEmbedding& result, Eigen::MatrixXd& phi)
{
  const int nc = static_cast<int> (mass.size ());
  result.eigenvalues.resize (k_eig);
  result.skewness.resize (k_eig);
  phi.resize (nc, k_eig);
  const double rms_scale = std::sqrt (mass_sum);
  for (int i = 0; i < k_eig; ++i) {
    const int c = order[i + 1];
    result.eigenvalues[i] = mu[c] / (h * moment_factor) * result.surface_area;
    double skew = 0.0;
    for (int a = 0; a < nc; ++a) {
      const double v = psi (a, c) / std::sqrt (mass[a]) * rms_scale;
      phi (a, i) = v;
      skew += mass[a] * v * v * v;
    }
    skew /= mass_sum;
    // Sign convention (only a convention): positive area-weighted third moment.
    if (skew < 0.0) {
      phi.col (i) *= -1.0;
      skew = -skew;
    }
    result.skewness[i] = skew;
  }
  if (!(mu[order[0]] < 0.1 * mu[order[1]]) || !(mu[order[1]] > 0.0))
    throw pcl::PCLException ("computeSpectralEmbedding: the smallest eigenvalue of the connected "
                             "graph is not the expected zero (numerical failure)");
  for (int i = 0; i + 1 < k_eig; ++i)
    if (result.eigenvalues[i + 1] - result.eigenvalues[i] <
        parameters.degeneracy_threshold * result.eigenvalues[i])
      result.near_degenerate.push_back (i);
}

} // namespace

SpectralEmbedding
computeSpectralEmbedding (const Eigen::MatrixX3d& points, const SpectralEmbeddingParameters& parameters)
{
  const auto t_start = Clock::now ();
  checkParameters (parameters);
  const int k_nb = parameters.neighbour_rank;
  const int k_eig = parameters.num_eigenpairs;
  const Eigen::Index n_in = points.rows ();
  const int min_points = std::max (k_nb + 1, k_eig + 2);
  checkPoints (points, parameters, min_points);

  // 1. Canonical order, duplicates collapsed (a duplicate would be a zero-length edge of maximal
  //    weight and double the density estimate at that spot).
  std::vector<int> unique_of_input, first_input;
  const int m = uniquePoints (points, unique_of_input, first_input);
  if (m < min_points) {
    std::ostringstream s;
    s << "computeSpectralEmbedding: the cloud has " << n_in << " points but only " << m
      << " distinct positions (the rest are duplicates); at least " << min_points
      << " distinct points are needed";
    throw InputError (s.str ());
  }
  if (m < n_in)
    PCL_WARN ("[autopose::computeSpectralEmbedding] %ld duplicate points collapsed onto %d distinct "
              "positions; duplicates receive the embedding of their position.\n",
              static_cast<long> (n_in - m), m);
  const CentredCloud cloud (points, first_input, m);

  // 2. The neighbour radius and the kernel width.
  SpectralEmbedding result;
  result.num_unique_points = m;
  result.radius = neighbourRadius (cloud, m, parameters);
  const double r = result.radius;
  const double r2 = r * r;
  const double h = parameters.kernel_scale * r2 / 36.0;
  result.kernel_width = h;
  if (!(r > 0.0) || !std::isfinite (r))
    throw InputError ("computeSpectralEmbedding: the neighbour radius r is " + std::to_string (r) +
                      ": the probe points coincide with their neighbours; give distinct points");

  // 3. Radius graph. Support: the paper's r, or where the weight falls below edge_weight_cutoff of
  //    its peak.
  double support2 = r2;
  if (parameters.edge_weight_cutoff > 0.0)
    support2 = std::min (r2, -4.0 * h * std::log (parameters.edge_weight_cutoff));
  const double inv_4h = 1.0 / (4.0 * h);
  RadiusGraph graph;
  buildRadiusGraph (cloud, m, k_nb, support2, inv_4h, graph);

  // 4. Connected components of the paper's graph (radius r, union-find); truncation must not split it.
  std::vector<int> parent, local;
  joinTruncatedPieces (cloud, m, r, support2, inv_4h, graph, parent);
  const int nc = largestComponent (parent, m, min_points, r, parameters, result, local);

  // 5. Density-normalised operator and masses.
  SparseMatrix lower;
  std::vector<double> mass;
  const double mass_sum = normalisedOperator (graph, local, m, nc, lower, mass);
  // Area: a_p = 4 pi h (1 - e^-u) m_p, the Gaussian's integral over the disc of the support
  // (u = support^2 / 4h). The generator of the random walk is h f Laplace-Beltrami, f the
  // truncated kernel's second moment relative to the full one (doc/gps.md).
  const double u = support2 / (4.0 * h);
  const double kernel_mass = 1.0 - std::exp (-u);
  const double moment_factor = (1.0 - (1.0 + u) * std::exp (-u)) / kernel_mass;
  result.surface_area = 4.0 * M_PI * h * kernel_mass * mass_sum;
  result.build_seconds = secondsSince (t_start);

  // 6. The smallest eigenpairs, + the constant eigenvector (mu_0 = 0).
  const auto t_solve = Clock::now ();
  const double sigma = -0.05 * h * moment_factor / result.surface_area;
  Eigen::VectorXd mu;
  Eigen::MatrixXd psi;
  std::vector<int> order;
  smallestEigenpairs (lower, nc, k_eig + 1, sigma, mu, psi, order);

  // 7. Normalisation, then the embedding of every input point (NaN off the embedded component).
  Eigen::MatrixXd phi;
  normaliseEigenpairs (mu, psi, order, mass, mass_sum, h, moment_factor, k_eig, parameters, result, phi);
  const double nan = std::numeric_limits<double>::quiet_NaN ();
  result.eigenvectors.setConstant (n_in, k_eig, nan);
  result.gps.setConstant (n_in, k_eig, nan);
  const Eigen::RowVectorXd inv_sqrt_lambda = result.eigenvalues.cwiseSqrt ().cwiseInverse ().transpose ();
  for (Eigen::Index i = 0; i < n_in; ++i) {
    const int a = local[unique_of_input[i]];
    if (a < 0)
      continue;
    result.used_indices.push_back (static_cast<int> (i));
    result.eigenvectors.row (i) = phi.row (a);
    result.gps.row (i) = phi.row (a).cwiseProduct (inv_sqrt_lambda);
  }
  result.solve_seconds = secondsSince (t_solve);
  return result;
}

} // namespace autopose

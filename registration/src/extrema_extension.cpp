#include <autopose/registration/extrema_extension.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace autopose {
namespace registration {

std::vector<int>
farthestPointNodes (const BodyGraph& graph, const std::vector<int>& seeds, int count)
{
  const int n = graph.size ();
  std::vector<int> out;
  if (n == 0)
    return out;
  count = std::min (count, n);
  std::vector<double> nearest (static_cast<std::size_t> (n), std::numeric_limits<double>::infinity ());
  auto add = [&] (int s) {
    out.push_back (s);
    const Eigen::RowVector3d p = graph.nodes.row (s);
    for (int v = 0; v < n; ++v)
      nearest[static_cast<std::size_t> (v)] = std::min (nearest[static_cast<std::size_t> (v)], (graph.nodes.row (v) - p).squaredNorm ());
  };
  for (int s : seeds)
    if (static_cast<int> (out.size ()) < count && s >= 0 && s < n)
      add (s);
  if (out.empty ())
    add (0);
  while (static_cast<int> (out.size ()) < count) {
    const int far = static_cast<int> (std::max_element (nearest.begin (), nearest.end ()) - nearest.begin ());
    if (!(nearest[static_cast<std::size_t> (far)] > 0.0))
      break;
    add (far);
  }
  return out;
}

void
addFrontLandmark (const BodyGraph& graph, LabelledBody& body)
{
  body.front = -1;
  body.front_distance.clear ();
  const auto& head = body.distance[static_cast<std::size_t> (Extremity::kHead)];
  // Without the head (a partial labelling) there is no landmark: the descriptor keeps the others.
  if (head.empty () || body.node[static_cast<std::size_t> (Extremity::kHead)] < 0 || body.up.norm () == 0.0 ||
      body.forward.norm () == 0.0)
    return;
  const double length = headToFeetLength (body);
  if (!(length > 0.0))
    return;
  const Eigen::Vector3d left = body.up.cross (body.forward).normalized ();
  // The mid-plane through the head and the middle of the hands' and feet's lateral positions.
  const Eigen::Vector3d head_position = graph.nodes.row (body.node[0]).transpose ();
  int best = -1;
  double best_forward = -std::numeric_limits<double>::infinity ();
  for (int v = 0; v < graph.size (); ++v) {
    const double d = head[static_cast<std::size_t> (v)];
    if (!(d > 0.22 * length && d < 0.32 * length))
      continue;
    const Eigen::Vector3d p = graph.nodes.row (v).transpose () - head_position;
    if (std::abs (p.dot (left)) > 0.06 * length)
      continue;
    if (p.dot (body.forward) > best_forward) {
      best_forward = p.dot (body.forward);
      best = v;
    }
  }
  if (best < 0)
    return;
  body.front = best;
  geodesicDistances (graph, best, body.front_distance);
}

namespace {
/** Weight of the front-landmark distance in the Manhattan descriptor distance: the same as each
  * extremity distance (a larger weight did not lower the pairs' errors further). */
constexpr double kFrontWeight = 1.0;

double
headFoot (const LabelledBody& body)
{
  const auto& head = body.distance[static_cast<std::size_t> (Extremity::kHead)];
  return 0.5 * (head[static_cast<std::size_t> (body.node[static_cast<std::size_t> (Extremity::kLeftFoot)])] +
                head[static_cast<std::size_t> (body.node[static_cast<std::size_t> (Extremity::kRightFoot)])]);
}
/** The extremities the scan body has (a partial labelling lacks one); returns their number. */
int
presentExtremities (const LabelledBody& body, int* present)
{
  int count = 0;
  for (int e = 0; e < kNumExtremities; ++e)
    if (body.node[static_cast<std::size_t> (e)] >= 0 && !body.distance[static_cast<std::size_t> (e)].empty ())
      present[count++] = e;
  return count;
}
} // namespace

void
matchByDescriptor (const LabelledBody& template_body, const LabelledBody& scan_body, double scale,
                   const std::vector<int>& template_nodes, std::vector<int>& scan_nodes, std::vector<double>& residual,
                   int threads)
{
  int present[kNumExtremities];
  const int count = presentExtremities (scan_body, present);
  const int ns = count > 0 ? static_cast<int> (scan_body.distance[static_cast<std::size_t> (present[0])].size ()) : 0;
  const int nt = static_cast<int> (template_nodes.size ());
  scan_nodes.assign (static_cast<std::size_t> (nt), -1);
  residual.assign (static_cast<std::size_t> (nt), std::numeric_limits<double>::infinity ());
  const double norm = 1.0 / (scale * headFoot (template_body));
  const bool front = !template_body.front_distance.empty () && !scan_body.front_distance.empty ();
  const double front_weight = front ? kFrontWeight : 0.0;
  if (count == 0)
    return;
  // The search is pruned by one descriptor component: the Manhattan sum is at least each of its
  // (non-negative) terms, so scan nodes whose distance to the first extremity differs from the
  // template node's by more than the best sum so far cannot win. The scan nodes are visited in
  // order of that distance outward from the template node's; the winner is the node of least sum,
  // the lowest index among equal sums, exactly as the full scan over every node in index order.
  const std::vector<double>& key = scan_body.distance[static_cast<std::size_t> (present[0])];
  bool finite = true;
  for (double k : key)
    finite = finite && std::isfinite (k);
  std::vector<int> order (static_cast<std::size_t> (ns));
  for (int v = 0; v < ns; ++v)
    order[static_cast<std::size_t> (v)] = v;
  std::sort (order.begin (), order.end (), [&key] (int a, int b) {
    return key[static_cast<std::size_t> (a)] < key[static_cast<std::size_t> (b)] ||
           (key[static_cast<std::size_t> (a)] == key[static_cast<std::size_t> (b)] && a < b);
  });
  std::vector<double> sorted_key (static_cast<std::size_t> (ns));
  for (int i = 0; i < ns; ++i)
    sorted_key[static_cast<std::size_t> (i)] = key[static_cast<std::size_t> (order[static_cast<std::size_t> (i)])];
  threads = std::max (1, threads);
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (int t = 0; t < nt; ++t) {
    double q[kNumExtremities];
    for (int e = 0; e < kNumExtremities; ++e)
      q[e] = scale * template_body.distance[static_cast<std::size_t> (e)][static_cast<std::size_t> (template_nodes[static_cast<std::size_t> (t)])];
    const double qf = front ? scale * template_body.front_distance[static_cast<std::size_t> (template_nodes[static_cast<std::size_t> (t)])] : 0.0;
    double best = std::numeric_limits<double>::infinity ();
    int best_node = -1;
    // The same sum, term for term, as the unpruned search; continued while it does not exceed
    // best, so that a tie is recognised.
    auto visit = [&] (int v) {
      double sum = front ? front_weight * std::abs (qf - scan_body.front_distance[static_cast<std::size_t> (v)]) : 0.0;
      for (int k = 0; k < count && sum <= best; ++k)
        sum += std::abs (q[present[k]] - scan_body.distance[static_cast<std::size_t> (present[k])][static_cast<std::size_t> (v)]);
      if (sum < best || (sum == best && v < best_node)) {
        best = sum;
        best_node = v;
      }
    };
    const double q0 = q[present[0]];
    if (!finite || !std::isfinite (q0)) {
      for (int v = 0; v < ns; ++v)
        visit (v);
    }
    else {
      int up = static_cast<int> (std::lower_bound (sorted_key.begin (), sorted_key.end (), q0) - sorted_key.begin ());
      int down = up - 1;
      bool go_up = up < ns, go_down = down >= 0;
      while (go_up || go_down) {
        if (go_up) {
          if (sorted_key[static_cast<std::size_t> (up)] - q0 > best)
            go_up = false;
          else {
            visit (order[static_cast<std::size_t> (up)]);
            go_up = ++up < ns;
          }
        }
        if (go_down) {
          if (q0 - sorted_key[static_cast<std::size_t> (down)] > best)
            go_down = false;
          else {
            visit (order[static_cast<std::size_t> (down)]);
            go_down = --down >= 0;
          }
        }
      }
    }
    scan_nodes[static_cast<std::size_t> (t)] = best_node;
    residual[static_cast<std::size_t> (t)] = best * norm;
  }
}

void
matchScanToTemplate (const LabelledBody& template_body, const LabelledBody& scan_body, double scale,
                     const std::vector<int>& template_candidates, const std::vector<int>& scan_nodes,
                     std::vector<int>& template_nodes)
{
  template_nodes.assign (scan_nodes.size (), -1);
  int present[kNumExtremities];
  const int count = presentExtremities (scan_body, present);
  const bool front = !template_body.front_distance.empty () && !scan_body.front_distance.empty ();
  for (std::size_t s = 0; s < scan_nodes.size (); ++s) {
    double best = std::numeric_limits<double>::infinity ();
    for (int t : template_candidates) {
      double sum = front ? kFrontWeight * std::abs (scale * template_body.front_distance[static_cast<std::size_t> (t)] -
                                                    scan_body.front_distance[static_cast<std::size_t> (scan_nodes[s])])
                         : 0.0;
      for (int k = 0; k < count && sum < best; ++k)
        sum += std::abs (scale * template_body.distance[static_cast<std::size_t> (present[k])][static_cast<std::size_t> (t)] -
                         scan_body.distance[static_cast<std::size_t> (present[k])][static_cast<std::size_t> (scan_nodes[s])]);
      if (sum < best) {
        best = sum;
        template_nodes[s] = t;
      }
    }
  }
}

} // namespace registration
} // namespace autopose

#include <autopose/registration/extrema_extension.h>

#include <algorithm>
#include <cmath>
#include <limits>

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

namespace {
double
headFoot (const LabelledBody& body)
{
  const auto& head = body.distance[static_cast<std::size_t> (Extremity::kHead)];
  return 0.5 * (head[static_cast<std::size_t> (body.node[static_cast<std::size_t> (Extremity::kLeftFoot)])] +
                head[static_cast<std::size_t> (body.node[static_cast<std::size_t> (Extremity::kRightFoot)])]);
}
} // namespace

void
matchByDescriptor (const LabelledBody& template_body, const LabelledBody& scan_body, double scale,
                   const std::vector<int>& template_nodes, std::vector<int>& scan_nodes, std::vector<double>& residual)
{
  const int ns = static_cast<int> (scan_body.distance[0].size ());
  const int nt = static_cast<int> (template_nodes.size ());
  scan_nodes.assign (static_cast<std::size_t> (nt), -1);
  residual.assign (static_cast<std::size_t> (nt), std::numeric_limits<double>::infinity ());
  const double norm = 1.0 / (scale * headFoot (template_body));
#pragma omp parallel for schedule(static)
  for (int t = 0; t < nt; ++t) {
    double q[kNumExtremities];
    for (int e = 0; e < kNumExtremities; ++e)
      q[e] = scale * template_body.distance[static_cast<std::size_t> (e)][static_cast<std::size_t> (template_nodes[static_cast<std::size_t> (t)])];
    double best = std::numeric_limits<double>::infinity ();
    int best_node = -1;
    for (int v = 0; v < ns; ++v) {
      double sum = 0.0;
      for (int e = 0; e < kNumExtremities && sum < best; ++e)
        sum += std::abs (q[e] - scan_body.distance[static_cast<std::size_t> (e)][static_cast<std::size_t> (v)]);
      if (sum < best) {
        best = sum;
        best_node = v;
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
  for (std::size_t s = 0; s < scan_nodes.size (); ++s) {
    double best = std::numeric_limits<double>::infinity ();
    for (int t : template_candidates) {
      double sum = 0.0;
      for (int e = 0; e < kNumExtremities && sum < best; ++e)
        sum += std::abs (scale * template_body.distance[static_cast<std::size_t> (e)][static_cast<std::size_t> (t)] -
                         scan_body.distance[static_cast<std::size_t> (e)][static_cast<std::size_t> (scan_nodes[s])]);
      if (sum < best) {
        best = sum;
        template_nodes[s] = t;
      }
    }
  }
}

} // namespace registration
} // namespace autopose

// Is a template a person, and which way is up: the posing's extremity detection on its samples,
// over the template mesh's own connectivity.
#include <autopose/common/exceptions.h>
#include <autopose/registration/extrema_detection.h>
#include <autopose/registration/extrema_mesh_graph.h>
#include <autopose/registration/template_check.h>
#include <autopose/surface/mesh_sampling.h>

#include <algorithm>
#include <limits>
#include <array>
#include <cmath>
#include <numeric>
#include <sstream>
#include <vector>

namespace autopose {
namespace registration {

namespace {

// Up from five extremities. Feet: the two of largest summed geodesic distance to the others
// (a foot is a leg plus the trunk from a hand, a leg from the other foot). Head: of the other three,
// the one whose geodesic distances to the two feet agree, and to the two remaining ones: a person
// is bilaterally symmetric and the head is the one extremity on the symmetry plane, whereas a hand
// is nearer its own foot and much nearer the head than the other hand. (The least summed distance
// is not a rule: with long hanging arms, as in HUMAN.blend of assimp-testmodels, a hand has it.)
void
upFromExtremities (const BodyAnalysis& body, const std::vector<int>& five, TemplateShapeCheck& out)
{
  std::array<std::array<double, 5>, 5> g{};
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      g[i][j] = body.distance[static_cast<std::size_t> (five[j])]
                             [static_cast<std::size_t> (body.candidates[static_cast<std::size_t> (five[i])])];
  std::array<int, 5> order{{0, 1, 2, 3, 4}};
  std::array<double, 5> sum{};
  for (int i = 0; i < 5; ++i)
    sum[i] = std::accumulate (g[i].begin (), g[i].end (), 0.0);
  std::sort (order.begin (), order.end (), [&] (int a, int b) { return sum[a] > sum[b]; });
  const std::array<int, 2> feet{{order[0], order[1]}};
  int head = order[2];
  double best = std::numeric_limits<double>::infinity ();
  for (int k = 2; k < 5; ++k) {
    const int c = order[k], a = order[k == 2 ? 3 : 2], b = order[k == 4 ? 3 : 4];
    const double asymmetry = (std::abs (g[c][feet[0]] - g[c][feet[1]]) + std::abs (g[c][a] - g[c][b])) / sum[c];
    if (asymmetry < best) {
      best = asymmetry;
      head = c;
    }
  }
  auto position = [&] (int i) {
    return body.graph.nodes.row (body.candidates[static_cast<std::size_t> (five[i])]).transpose ().eval ();
  };
  const Eigen::Vector3d up = position (head) - 0.5 * (position (feet[0]) + position (feet[1]));
  if (!(up.norm () > 0.0))
    return;
  out.up = up.normalized ();
  out.up.cwiseAbs ().maxCoeff (&out.up_axis);
  out.up_sign = out.up[out.up_axis] >= 0.0 ? 1 : -1;
  out.up_alignment = std::abs (out.up[out.up_axis]);
}

} // namespace

TemplateShapeCheck
checkTemplateShape (const TriangleMesh& mesh, const ExtremaParameters& parameters, int samples)
{
  TemplateShapeCheck out;
  const MeshSamples sampled = sampleMeshUniform (mesh, static_cast<std::size_t> (std::max (samples, 1000)), 42);
  // As the posing analyses it: the point graph, or the graph over the template's own mesh edges
  // when parts that nearly touch (hands beside the thighs) merged on the point graph.
  BodyGraph graph;
  buildMeshBodyGraph (mesh, sampled, parameters.graph, graph);
  BodyAnalysis body;
  analyseTemplateBody (sampled.points, nullptr, parameters, &graph, body);
  // Geodesic candidates (strongest first), and those of labelling strength.
  std::vector<int> geodesic, strong;
  for (std::size_t c = 0; c < body.candidates.size (); ++c)
    if (!body.from_embedding[c]) {
      geodesic.push_back (static_cast<int> (c));
      if (body.strength[c] >= parameters.min_labelled_strength)
        strong.push_back (static_cast<int> (c));
    }
  // The rest-pose labelling takes the five strongest geodesic candidates: a person shows exactly
  // five, or more of which exactly five are strong (a weak bump besides the limbs). A cube has
  // eight equal corners, a tetrahedron four, a torus none.
  out.extremities = geodesic.size () > 5 ? static_cast<int> (strong.size ()) : static_cast<int> (geodesic.size ());
  out.looks_human = out.extremities == kNumExtremities;
  if (out.looks_human)
    strong.assign (geodesic.begin (), geodesic.begin () + kNumExtremities);
  if (out.looks_human)
    upFromExtremities (body, strong, out);
  else {
    std::ostringstream s;
    s << "this mesh does not look like a person: " << out.extremities
      << " extremities found (the posing needs exactly 5: the head, both hands and both feet, as tips "
         "of limbs held apart from the body)";
    out.message = s.str ();
  }
  return out;
}

Eigen::Vector3d
resolveTemplateUp (const std::string& value, const TemplateShapeCheck& check, const std::string& option)
{
  std::string v = value;
  double sign = 1.0;
  if (!v.empty () && (v[0] == '-' || v[0] == '+')) {
    sign = v[0] == '-' ? -1.0 : 1.0;
    v = v.substr (1);
  }
  if (v == "x" || v == "y" || v == "z")
    return sign * Eigen::Vector3d::Unit (v[0] - 'x');
  if (value != "auto")
    throw InputError (option + " '" + value + "' is not an up axis: use x, y, z (optionally -x, -y, -z) or auto");
  if (!check.looks_human)
    throw InputError (option + " auto: cannot detect the up axis, " + check.message + "; give it (" + option +
                      " x|y|z)");
  if (check.up_alignment < 0.8) {
    std::ostringstream s;
    s << option << " auto: the template's head-to-feet direction " << axisName (check.up)
      << " is not along an axis (cos " << check.up_alignment << " < 0.8); give the up axis (" << option << " x|y|z)";
    throw InputError (s.str ());
  }
  return check.up_sign * Eigen::Vector3d::Unit (check.up_axis);
}

std::string
axisName (const Eigen::Vector3d& axis)
{
  for (int k = 0; k < 3; ++k)
    for (double s : {1.0, -1.0})
      if ((axis - s * Eigen::Vector3d::Unit (k)).norm () < 1e-12)
        return std::string (s > 0 ? "+" : "-") + static_cast<char> ('x' + k);
  std::ostringstream o;
  o.precision (2);
  o << std::fixed << "(" << axis.x () << ", " << axis.y () << ", " << axis.z () << ")";
  return o.str ();
}

} // namespace registration
} // namespace autopose

// Is a template a person, and which way is up: the posing's extremity detection on its samples.
#include <autopose/common/exceptions.h>
#include <autopose/registration/extrema_detection.h>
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

// Up from five extremities: head = smallest summed geodesic distance, feet = the two farthest
// from the head.
void
upFromExtremities (const BodyAnalysis& body, const std::vector<int>& five, TemplateShapeCheck& out)
{
  std::array<std::array<double, 5>, 5> g{};
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      g[i][j] = body.distance[static_cast<std::size_t> (five[j])]
                             [static_cast<std::size_t> (body.candidates[static_cast<std::size_t> (five[i])])];
  int head = 0;
  double best = std::numeric_limits<double>::infinity ();
  for (int i = 0; i < 5; ++i) {
    const double sum = std::accumulate (g[i].begin (), g[i].end (), 0.0);
    if (sum < best) {
      best = sum;
      head = i;
    }
  }
  std::vector<int> others;
  for (int i = 0; i < 5; ++i)
    if (i != head)
      others.push_back (i);
  std::sort (others.begin (), others.end (), [&] (int a, int b) { return g[head][a] > g[head][b]; });
  auto position = [&] (int i) {
    return body.graph.nodes.row (body.candidates[static_cast<std::size_t> (five[i])]).transpose ().eval ();
  };
  const Eigen::Vector3d up = position (head) - 0.5 * (position (others[0]) + position (others[1]));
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
  BodyAnalysis body;
  analyseBody (sampled.points, nullptr, parameters, body);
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

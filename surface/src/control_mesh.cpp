#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_validation.h>
#include <autopose/surface/control_mesh.h>
#include <autopose/surface/vtk_simplification.h>

#include <pcl/console/print.h>

#include "mesh_geometry.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace autopose {

namespace {

std::string
problems (const MeshValidationReport& r)
{
  std::string out;
  for (const auto& p : r.problems)
    out += (out.empty () ? "" : "; ") + p;
  return out;
}

} // namespace

double
pointTriangleDistance (const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                       const Eigen::Vector3d& c)
{
  return std::sqrt (detail::squaredDistanceToTriangle (p, a, b, c));
}

double
windingNumber (const TriangleMesh& mesh, const Eigen::Vector3d& point)
{
  double total = 0.0;
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f) {
    const Eigen::Vector3d a = mesh.vertices.row (mesh.faces (f, 0)).transpose () - point;
    const Eigen::Vector3d b = mesh.vertices.row (mesh.faces (f, 1)).transpose () - point;
    const Eigen::Vector3d c = mesh.vertices.row (mesh.faces (f, 2)).transpose () - point;
    const double la = a.norm (), lb = b.norm (), lc = c.norm ();
    // van Oosterom and Strackee 1983: tan (omega / 2).
    const double num = a.dot (b.cross (c));
    const double den = la * lb * lc + a.dot (b) * lc + b.dot (c) * la + c.dot (a) * lb;
    total += 2.0 * std::atan2 (num, den);
  }
  return total / (4.0 * 3.14159265358979323846);
}

Eigen::Index
countSelfIntersections (const TriangleMesh& mesh, Eigen::Index max_count)
{
  // Sweep along x over face bounding boxes (control meshes are small; O(F log F + pairs)).
  const detail::FaceSweep sweep (mesh);
  const Eigen::Index nf = sweep.size ();
  Eigen::Index count = 0;
#pragma omp parallel for schedule(dynamic, 16) reduction(+ : count)
  for (Eigen::Index i = 0; i < nf; ++i) {
    if (count >= max_count)
      continue;
    sweep.intersectionsAt (i, [&count] (int, int) { ++count; });
  }
  return std::min (count, max_count);
}

void
measureControlMesh (const TriangleMesh& template_mesh, const TriangleMesh& control, ControlMeshReport& report)
{
  report.template_vertices = template_mesh.numVertices ();
  report.template_faces = template_mesh.numFaces ();
  report.control_vertices = control.numVertices ();
  report.control_faces = control.numFaces ();
  report.template_genus = validateMesh (template_mesh).genus;
  report.control_genus = validateMesh (control).genus;
  auto distanceToMesh = [] (const Eigen::Vector3d& p, const TriangleMesh& m) {
    double best = std::numeric_limits<double>::infinity ();
    for (Eigen::Index f = 0; f < m.numFaces (); ++f)
      best = std::min (best, detail::squaredDistanceToTriangle (p, m.vertices.row (m.faces (f, 0)).transpose (),
                                                                m.vertices.row (m.faces (f, 1)).transpose (),
                                                                m.vertices.row (m.faces (f, 2)).transpose ()));
    return std::sqrt (best);
  };
  double max_tc = 0.0, sum_tc = 0.0, max_ct = 0.0;
  Eigen::Index outside = 0;
#pragma omp parallel for schedule(dynamic, 64) reduction(max : max_tc) reduction(+ : sum_tc, outside)
  for (Eigen::Index i = 0; i < template_mesh.numVertices (); ++i) {
    const Eigen::Vector3d p = template_mesh.vertices.row (i).transpose ();
    const double d = distanceToMesh (p, control);
    max_tc = std::max (max_tc, d);
    sum_tc += d;
    if (windingNumber (control, p) < 0.5)
      ++outside;
  }
#pragma omp parallel for schedule(dynamic, 16) reduction(max : max_ct)
  for (Eigen::Index i = 0; i < control.numVertices (); ++i)
    max_ct = std::max (max_ct, distanceToMesh (control.vertices.row (i).transpose (), template_mesh));
  report.max_template_to_control = max_tc;
  report.max_control_to_template = max_ct;
  report.mean_template_to_control = template_mesh.numVertices () ? sum_tc / template_mesh.numVertices () : 0.0;
  report.fraction_outside =
      template_mesh.numVertices () ? static_cast<double> (outside) / template_mesh.numVertices () : 0.0;
  report.self_intersections = countSelfIntersections (control);
}

namespace {

using Clock = std::chrono::steady_clock;

double
since (Clock::time_point t)
{
  return std::chrono::duration<double> (Clock::now () - t).count ();
}

double
meanEdgeLength (const TriangleMesh& mesh)
{
  double sum = 0.0;
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f)
    for (int k = 0; k < 3; ++k)
      sum += (mesh.vertices.row (mesh.faces (f, k)) - mesh.vertices.row (mesh.faces (f, (k + 1) % 3))).norm ();
  return mesh.numFaces () ? sum / (3.0 * mesh.numFaces ()) : 0.0;
}

// A pass's result is kept only when it is still one closed, oriented manifold piece of the
// template's genus (VTK's passes guarantee neither). Zero-area triangles are allowed: the checked
// collapse removes them (collapsing one of their edges turns no remaining normal) and the final
// check refuses any left.
bool
keepsTopology (const TriangleMesh& mesh, int genus, std::string& why)
{
  const MeshValidationReport r = validateMesh (mesh);
  std::vector<std::string> other;
  for (const std::string& p : r.problems)
    if (p.find ("degenerate") == std::string::npos)
      other.push_back (p);
  // Euler: V - E + F = 2 - 2g with E = 3F/2 on a closed triangle mesh.
  const Eigen::Index euler = mesh.numVertices () - mesh.numFaces () / 2;
  if (!other.empty ()) {
    MeshValidationReport o;
    o.problems = other;
    why = problems (o);
  }
  else if (r.components != 1 || euler != 2 - 2 * genus)
    why = "genus " + std::to_string ((2 - euler) / 2) + " instead of " + std::to_string (genus);
  else if (signedVolume (mesh) <= 0.0)
    why = "it faces inwards";
  else
    return true;
  return false;
}

// Why a control mesh is unusable, or empty.
std::string
controlMeshProblem (const TriangleMesh& control, int genus, ControlMeshReport& r)
{
  const MeshValidationReport out = validateMesh (control);
  std::ostringstream why;
  if (!out.isValidTemplate ())
    why << "it is not a closed manifold (" << problems (out) << ")";
  else if (out.genus != genus)
    why << "its genus is " << out.genus << ", the template's " << genus;
  r.control_genus = out.genus;
  r.self_intersections = countSelfIntersections (control);
  if (why.str ().empty () && r.self_intersections > 0)
    why << "it has " << r.self_intersections << " self-intersecting triangle pairs";
  return why.str ();
}

void
step (const ControlMeshOptions& options, const std::string& text, double seconds)
{
  if (options.verbose)
    PCL_INFO ("[autopose::buildControlMesh] %s: %.2f s\n", text.c_str (), seconds);
}

} // namespace

TriangleMesh
buildControlMesh (const TriangleMesh& template_mesh, const ControlMeshOptions& options, ControlMeshReport* report)
{
  Clock::time_point start = Clock::now ();
  const MeshValidationReport in = validateMesh (template_mesh);
  if (!in.isValidTemplate ())
    throw InputError ("[autopose::buildControlMesh] the template cannot be simplified into a control "
                      "mesh: " + problems (in) + ". A template must be one closed, manifold, "
                      "consistently oriented piece");
  if (signedVolume (template_mesh) <= 0.0)
    throw InputError ("[autopose::buildControlMesh] the template's triangles face inwards (negative "
                      "enclosed volume); flip them (requireTemplateMesh does)");
  ControlMeshReport local;
  ControlMeshReport& r = report ? *report : local;
  r = ControlMeshReport ();
  r.template_vertices = template_mesh.numVertices ();
  r.template_faces = template_mesh.numFaces ();
  r.template_genus = in.genus;
  r.seconds_check += since (start);
  step (options, "template checked (" + std::to_string (template_mesh.numFaces ()) + " triangles, genus " +
                     std::to_string (in.genus) + ")", since (start));

  // Clustering first for huge templates, kept only when it keeps the topology.
  TriangleMesh source = template_mesh;
  std::string why;
  if (options.cluster_above_faces > 0 && template_mesh.numFaces () > options.cluster_above_faces) {
    start = Clock::now ();
    TriangleMesh clustered = clusterWithVtk (template_mesh, options.cluster_cell_edges * meanEdgeLength (template_mesh));
    const bool kept = clustered.numFaces () > 8 * options.target_faces && keepsTopology (clustered, in.genus, why);
    r.seconds_cluster = since (start);
    step (options, "voxel clustering " + std::to_string (template_mesh.numFaces ()) + " -> " +
                       std::to_string (clustered.numFaces ()) + " triangles" + (kept ? "" : " (not kept: " + why + ")"),
          r.seconds_cluster);
    if (kept) {
      r.clustered_faces = clustered.numFaces ();
      source = std::move (clustered);
    }
  }

  TriangleMesh control;
  std::string problem;
  for (double factor = options.presimplify_factor;; factor *= 2.0) {
    ++r.attempts;
    const Eigen::Index middle = static_cast<Eigen::Index> (factor * options.target_faces);
    const bool presimplify = factor > 0.0 && source.numFaces () > options.presimplify_above_faces &&
                             middle < source.numFaces () / 2;
    TriangleMesh coarse;
    if (presimplify) {
      start = Clock::now ();
      coarse = decimateWithVtk (source, static_cast<int> (middle));
      const bool kept = keepsTopology (coarse, in.genus, why);
      r.seconds_presimplify += since (start);
      step (options, "VTK quadric decimation " + std::to_string (source.numFaces ()) + " -> " +
                         std::to_string (coarse.numFaces ()) + " triangles" + (kept ? "" : " (retried: " + why + ")"),
            since (start));
      if (!kept)
        continue;
      r.presimplified_faces = coarse.numFaces ();
    }
    else
      r.presimplified_faces = 0;
    const TriangleMesh& input = presimplify ? coarse : source;
    start = Clock::now ();
    ControlMeshReport pass;
    control = input.numFaces () > options.target_faces ? decimateQuadric (input, options, &pass) : input;
    r.collapses += pass.collapses;
    r.refused_collapses += pass.refused_collapses;
    r.seconds_decimate += since (start);
    step (options, "checked quadric collapse " + std::to_string (input.numFaces ()) + " -> " +
                       std::to_string (control.numFaces ()) + " triangles", since (start));
    start = Clock::now ();
    problem = controlMeshProblem (control, in.genus, r);
    r.seconds_check += since (start);
    step (options, "control mesh checked" + (problem.empty () ? std::string () : ": " + problem), since (start));
    if (problem.empty () || !presimplify)
      break;  // done, or nothing left to change
  }
  r.control_vertices = control.numVertices ();
  r.control_faces = control.numFaces ();
  if (!problem.empty ())
    throw InputError ("[autopose::buildControlMesh] the control mesh of " + std::to_string (control.numFaces ()) +
                      " triangles is unusable: " + problem +
                      ". Try a larger -faces, or a template whose parts do not touch");
  if (control.numFaces () > 2 * options.target_faces)
    PCL_WARN ("[autopose::buildControlMesh] stopped at %ld triangles (target %d): no further collapse "
              "keeps the mesh manifold, well shaped and free of self-intersections\n",
              static_cast<long> (control.numFaces ()), options.target_faces);
  return control;
}

} // namespace autopose

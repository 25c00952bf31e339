// Test templates of the surface benchmark, generated in a work folder (never committed): the
// default template refined unevenly and evenly, reposed by the simulator, Debian's HUMAN.blend
// and the closed meshes of ../shared/data. Each comes with a simulated scan to pose it to.
#pragma once

#include <autopose/common/default_template.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/mesh_validation.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/surface/control_mesh.h>
#include <autopose/surface/mesh_refinement.h>

#include <Eigen/Geometry>

#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace autopose {
namespace tools {

/** One benchmark template and how to check that it poses. */
struct SurfaceTestTemplate
{
  std::string name;          ///< table row
  std::string path;          ///< the template file (generated PLY, or a data file)
  bool held_out = false;     ///< never looked at while choosing the method and its parameters
  std::string up = "y";      ///< its true up axis (for the -up auto check)
  /** Mesh scanned by autopose_simulate -i (vertex i = template vertex i, posed); empty: the
    * default template posed by the simulator to scan_pose (its vertices are the template's). */
  std::string scan_mesh;
  std::string scan_pose = "walking";  ///< pose of the scan (a preset name, or "rest")
  std::string unit = "m";             ///< the template's unit for autopose_simulate -unit
  std::string note;                   ///< what the template is
};

namespace detail {

inline double
topOf (const TriangleMesh& m)
{
  return m.vertices.col (1).maxCoeff ();
}

inline double
heightOf (const TriangleMesh& m)
{
  return m.vertices.col (1).maxCoeff () - m.vertices.col (1).minCoeff ();
}

// Smallest distance from the vertices of the from-joints to the triangles of the to-joints.
inline double
partDistance (const TriangleMesh& mesh, const std::vector<int>& dominant, const std::vector<int>& from,
              const std::vector<int>& to)
{
  auto in = [] (const std::vector<int>& set, int j) { return std::find (set.begin (), set.end (), j) != set.end (); };
  std::vector<Eigen::Index> faces;
  for (Eigen::Index f = 0; f < mesh.numFaces (); ++f)
    if (in (to, dominant[static_cast<std::size_t> (mesh.faces (f, 0))]))
      faces.push_back (f);
  double best = std::numeric_limits<double>::infinity ();
#pragma omp parallel for reduction(min : best)
  for (Eigen::Index v = 0; v < mesh.numVertices (); ++v) {
    if (!in (from, dominant[static_cast<std::size_t> (v)]))
      continue;
    const Eigen::Vector3d p = mesh.vertices.row (v).transpose ();
    for (Eigen::Index f : faces)
      best = std::min (best, pointTriangleDistance (p, mesh.vertices.row (mesh.faces (f, 0)).transpose (),
                                                   mesh.vertices.row (mesh.faces (f, 1)).transpose (),
                                                   mesh.vertices.row (mesh.faces (f, 2)).transpose ()));
  }
  return best;
}

// The rest A-pose with each arm turned at the shoulder towards its thigh until the hand is gap
// (mesh units) from the legs. The turn is about the axis normal to shoulder->hand and
// shoulder->thigh, so the hand moves on the shortest arc to the outer side of its thigh (the
// default template holds its hands forward of the body: a turn about the forward axis alone swings
// them in front of the hips). The distance falls as the arm turns; step by a fortieth of the
// turn that would bring the hand's centre onto the thigh until it is below the gap, then bisect. achieved: the smaller hand-leg distance of the two sides.
inline Pose
handsNearThighs (const PoseableTemplate& poseable, double gap, double& achieved)
{
  const std::vector<int> dominant = poseable.dominantJoint ();
  const Skeleton& joints = poseable.skeleton ();
  const TriangleMesh& rest = poseable.restMesh ();
  Pose pose;
  achieved = std::numeric_limits<double>::infinity ();
  struct Side
  {
    int shoulder, wrist, tip, hip, knee;
    double sign;  // the side's sign along x (the person's left is +x on the default template)
  };
  for (const Side& side : {Side{left_shoulder, left_wrist, left_hand_tip, left_hip, left_knee, 1.0},
                           Side{right_shoulder, right_wrist, right_hand_tip, right_hip, right_knee, -1.0}}) {
    const Eigen::Vector3d s = joints[side.shoulder];
    const Eigen::Vector3d h = 0.5 * (joints[side.wrist] + joints[side.tip]);
    const double reach = (h - s).norm ();
    // The outermost thigh vertex at the hand's reach from the shoulder.
    Eigen::Vector3d target = h;
    double outer = -std::numeric_limits<double>::infinity ();
    for (Eigen::Index v = 0; v < rest.numVertices (); ++v) {
      const int j = dominant[static_cast<std::size_t> (v)];
      const Eigen::Vector3d p = rest.vertices.row (v).transpose ();
      if ((j == side.hip || j == side.knee) && std::abs ((p - s).norm () - reach) < 0.02 * reach &&
          side.sign * p.x () > outer) {
        outer = side.sign * p.x ();
        target = p;
      }
    }
    const Eigen::Vector3d axis = (h - s).cross (target - s);
    if (!(axis.norm () > 0.0))
      continue;
    const double full = std::atan2 (axis.norm (), (h - s).dot (target - s));
    const std::vector<int> hand{side.wrist}, legs{left_hip, right_hip, left_knee, right_knee, pelvis};
    auto distanceAt = [&] (double angle) {
      Pose p = pose;
      p.rotations[static_cast<std::size_t> (side.shoulder)] = Eigen::AngleAxisd (angle, axis.normalized ());
      return partDistance (poseable.posed (p), dominant, hand, legs);
    };
    const double step = full / 40.0;
    double lo = 0.0, hi = 0.0;
    for (double a = 0.0; a <= full; a += step) {
      hi = a;
      if (distanceAt (a) <= gap)
        break;
      lo = a;
    }
    for (int i = 0; i < 12; ++i) {
      const double mid = 0.5 * (lo + hi);
      (distanceAt (mid) > gap ? lo : hi) = mid;
    }
    achieved = std::min (achieved, distanceAt (lo));
    pose.rotations[static_cast<std::size_t> (side.shoulder)] = Eigen::AngleAxisd (lo, axis.normalized ());
  }
  return pose;
}

inline void
save (const std::string& path, const TriangleMesh& mesh)
{
  saveMeshPLY (path, mesh);
}

/** A refined template (dir/name.ply) and its scan mesh (dir/name_walking.ply): the refinement
  * replayed on the parent's posed vertices, so that vertex i of the scan mesh is vertex i posed. */
inline SurfaceTestTemplate
refinedTemplate (const std::string& dir, const std::string& name, const RefinedMesh& r,
                 const Eigen::MatrixX3d& parent_posed, bool held_out, const std::string& note)
{
  SurfaceTestTemplate t;
  t.name = name;
  t.path = dir + "/" + name + ".ply";
  t.scan_mesh = dir + "/" + name + "_walking.ply";
  t.held_out = held_out;
  t.note = note;
  save (t.path, r.mesh);
  TriangleMesh posed = r.mesh;
  posed.vertices = replayRefinement (r, parent_posed);
  save (t.scan_mesh, posed);
  return t;
}

/** The default refined unevenly (its head 4x and 16x denser) and evenly (107K to 500K triangles). */
inline void
addRefinedTemplates (const std::string& dir, const TriangleMesh& base, const TriangleMesh& walking,
                     const std::function<void (const std::string&)>& log, std::vector<SurfaceTestTemplate>& out)
{
  const double top = topOf (base), height = heightOf (base);
  auto vertices = [] (const RefinedMesh& r) { return std::to_string (r.mesh.numVertices ()) + " vertices"; };
  // Head (top 15 % of the height, chin to crown) one 1-to-4 step denser: 4x the vertex density.
  auto above_chin = [&] (const Eigen::Vector3d& c) { return c.y () > top - 0.15 * height; };
  const RefinedMesh head = refineRegion (base, above_chin);
  out.push_back (refinedTemplate (dir, "head_4x", head, walking.vertices, false, "default, head 4x denser (1-to-4 split above the chin)"));
  log ("head_4x: " + vertices (head) + ", " + std::to_string (head.mesh.numFaces ()) + " triangles");
  const RefinedMesh head16 = refineRegion (head.mesh, above_chin);
  out.push_back (refinedTemplate (dir, "head_16x", head16, replayRefinement (head, walking.vertices), true,
                                  "default, head 16x denser (two 1-to-4 splits): 41 % of the vertices on the head, as in issue 21"));
  log ("head_16x: " + vertices (head16));
  const RefinedMesh even1 = splitLongestEdges (base, 4 * base.numFaces ());
  out.push_back (refinedTemplate (dir, "even_107k", even1, walking.vertices, false, "default, every edge split once (1-to-4)"));
  log ("even_107k: " + vertices (even1) + ", " + std::to_string (even1.mesh.numFaces ()) + " triangles");
  const Eigen::MatrixX3d posed1 = replayRefinement (even1, walking.vertices);
  const RefinedMesh even200 = splitLongestEdges (even1.mesh, 200000);
  out.push_back (refinedTemplate (dir, "even_200k", even200, posed1, true, "even_107k with its longest edges split to 200K triangles"));
  log ("even_200k: " + vertices (even200));
  const RefinedMesh even428 = splitLongestEdges (even1.mesh, 4 * even1.mesh.numFaces ());
  const RefinedMesh even500 = splitLongestEdges (even428.mesh, 500000);
  out.push_back (refinedTemplate (dir, "even_500k", even500, replayRefinement (even428, posed1), true,
                                  "even_107k split 1-to-4 again, then its longest edges to 500K triangles"));
  log ("even_500k: " + vertices (even500));
}

/** The default reposed by the simulator: to its t_pose preset, and with the hands 15 mm from the
  * thighs. */
inline void
addReposedTemplates (const std::string& dir, const PoseableTemplate& poseable,
                     const std::function<void (const std::string&)>& log, std::vector<SurfaceTestTemplate>& out)
{
  SurfaceTestTemplate t;
  t.name = "t_pose";
  t.path = dir + "/t_pose.ply";
  t.held_out = true;
  t.note = "default reposed by the simulator to its t_pose preset";
  save (t.path, poseable.posed (poseable.presetPose ("t_pose")));
  out.push_back (t);
  double gap = 0.0;
  const Pose a = handsNearThighs (poseable, 0.015, gap);
  const TriangleMesh near = poseable.posed (a);
  SurfaceTestTemplate s;
  s.name = "a_pose_hands_1.5cm";
  s.path = dir + "/a_pose_hands.ply";
  s.note = "default, each arm turned at the shoulder towards its thigh until the hands are " +
           std::to_string (static_cast<int> (std::round (gap * 1000.0))) + " mm from the thighs";
  save (s.path, near);
  log (s.name + ": hand-thigh gap " + std::to_string (gap * 1000.0) + " mm, " +
       std::to_string (countSelfIntersections (near)) + " self-intersecting triangle pairs (the rest pose: " +
       std::to_string (countSelfIntersections (poseable.restMesh ())) + ")");
  out.push_back (s);
  // The same near contact on the scan's side: a scan has no connectivity, so its graph bridges it.
  SurfaceTestTemplate self = s;
  self.name = "a_pose_hands_1.5cm_self_scan";
  self.scan_mesh = s.path;
  self.scan_pose = "rest";
  self.note = "a_pose_hands_1.5cm scanned in its own pose (the near contact on both sides)";
  out.push_back (self);
}

/** The unit of bodies_apose/13 (0.17 units tall) on a development template: the default at a
  * tenth of its size, posed to a metre-sized scan of itself (the similarity finds the scale). */
inline SurfaceTestTemplate
scaledTemplate (const std::string& dir, const TriangleMesh& base)
{
  SurfaceTestTemplate t;
  t.name = "default_0.1x";
  t.path = dir + "/default_0.1x.ply";
  t.scan_mesh = t.path;
  t.scan_pose = "rest";
  t.note = "default scaled by 0.1 (0.17 units tall)";
  TriangleMesh small = base;
  small.vertices *= 0.1;
  save (t.path, small);
  return t;
}

/** The closed meshes of Debian's assimp-testmodels and of data_dir; a missing file is left out
  * with a line. */
inline void
addDataTemplates (const std::string& data_dir, const std::function<void (const std::string&)>& log,
                  std::vector<SurfaceTestTemplate>& out)
{
  auto data = [&] (const std::string& name, const std::string& file, bool held_out, const std::string& up,
                   const std::string& scan, const std::string& note) {
    if (!std::ifstream (file).good ()) {
      log (name + ": " + file + " not found, left out");
      return;
    }
    SurfaceTestTemplate t;
    t.name = name;
    t.path = file;
    t.held_out = held_out;
    t.up = up;
    t.scan_mesh = scan.empty () ? file : scan;
    t.scan_pose = scan.empty () ? "rest" : "other frame";
    t.note = note;
    out.push_back (t);
  };
  data ("HUMAN.blend", "/usr/share/assimp/models/BLEND/HUMAN.blend", false, "z", "",
        "Debian assimp-testmodels, Z up, ~10.7 units tall");
  data ("ama_bouncing", data_dir + "/ama_bouncing/source.obj", false, "y", data_dir + "/ama_bouncing/whole_target.obj",
        "../shared/data, clothed man");
  data ("ama_jumping", data_dir + "/ama_jumping_noise/mesh_0000_source.obj", true, "y", "", "../shared/data");
  data ("bodies_apose/01", data_dir + "/bodies_apose/01.obj", true, "y", "", "../shared/data, another person");
  data ("bodies_apose/09", data_dir + "/bodies_apose/09.obj", true, "y", "", "../shared/data, genus 1");
  // Development, not held out: its failure (feet swapped by touching thighs) was diagnosed on it.
  data ("bodies_apose/13", data_dir + "/bodies_apose/13.obj", false, "y", "", "../shared/data, 0.17 units tall; held out until its failure was diagnosed on it");
}

} // namespace detail

/** \brief Generates (or finds) every benchmark template in dir and returns the list; log gets
  * one line per template made. Data files missing from data_dir are left out with a line. */
inline std::vector<SurfaceTestTemplate>
makeSurfaceTestTemplates (const std::string& dir, const std::string& data_dir,
                          const std::function<void (const std::string&)>& log)
{
  std::vector<SurfaceTestTemplate> out;
  const PoseableTemplate poseable = PoseableTemplate::fromDefaultTemplate ();
  const TriangleMesh& base = poseable.restMesh ();
  const TriangleMesh walking = poseable.posed (poseable.presetPose ("walking"));
  SurfaceTestTemplate d;
  d.name = "default";
  d.path = dir + "/default.ply";
  d.note = "MakeHuman base mesh (Debian assimp-testmodels), A-pose";
  detail::save (d.path, base);
  out.push_back (d);
  detail::addRefinedTemplates (dir, base, walking, log, out);
  detail::addReposedTemplates (dir, poseable, log, out);
  out.push_back (detail::scaledTemplate (dir, base));
  detail::addDataTemplates (data_dir, log, out);
  return out;
}

} // namespace tools
} // namespace autopose

// TetGen wrapper (AGPL-3+ through libtet). TETLIBRARY must precede tetgen.h: it makes TetGen
// throw its exit code instead of calling exit().
#define TETLIBRARY
#include <tetgen.h>

#include <autopose/surface/tetgen/tetrahedralize.h>

#include <Eigen/Geometry>

#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <set>
#include <sstream>
#include <vector>

namespace autopose {
namespace tetgen {

namespace {

std::string
describeTetGenCode (int code)
{
  switch (code) {
  case 1:
    return "out of memory";
  case 2:
    return "internal error of TetGen";
  case 3:
    return "the surface intersects itself (a control mesh must be free of self-intersections)";
  case 4:
    return "a very small input feature size was detected (nearly coincident vertices or a "
           "needle-thin part; simplify less or clean the surface)";
  case 5:
    return "two very close input facets were detected (nearly touching parts of the surface)";
  case 10:
    return "TetGen rejected its input (not a closed surface, or degenerate triangles)";
  default:
    return "TetGen stopped with code " + std::to_string (code);
  }
}

using Face = std::array<int, 3>;

Face
sortedFace (int a, int b, int c)
{
  Face f{a, b, c};
  std::sort (f.begin (), f.end ());
  return f;
}

// What the TetGen child process sends back through its pipe.
struct ChildHeader
{
  int code = 0;  // 0: success, else TetGen's exit code
  int points = 0;
  int tets = 0;
  int corners = 0;
};

bool
writeAll (int fd, const void* data, std::size_t size)
{
  const char* p = static_cast<const char*> (data);
  while (size > 0) {
    const ssize_t n = ::write (fd, p, size);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
      return false;
    p += n;
    size -= static_cast<std::size_t> (n);
  }
  return true;
}

// Runs TetGen in a forked child. libtet 1.5.0 frees its memory pools twice on every error path
// (terminatetetgen () frees them, then ~tetgenmesh () during unwinding frees them again), so an
// error there crashes the process (SIGSEGV) before any catch is reached; in a child the crash is
// only a status the parent reads. The child writes the result to a pipe and _exit ()s.
std::vector<char>
runTetGenIsolated (char* switches, tetgenio& in, int& status)
{
  int fds[2];
  if (::pipe (fds) != 0)
    throw TetGenError (std::string ("[autopose::tetgen::tetrahedralize] pipe () failed: ") +
                       std::strerror (errno));
  std::fflush (stdout);
  std::fflush (stderr);
  const pid_t pid = ::fork ();
  if (pid < 0) {
    ::close (fds[0]);
    ::close (fds[1]);
    throw TetGenError (std::string ("[autopose::tetgen::tetrahedralize] fork () failed: ") +
                       std::strerror (errno));
  }
  if (pid == 0) {
    ::close (fds[0]);
    ChildHeader header;
    tetgenio result;
    try {
      ::tetrahedralize (switches, &in, &result);
    }
    catch (int code) {
      header.code = code == 0 ? 2 : code;
    }
    catch (...) {
      header.code = 1;
    }
    if (header.code == 0) {
      header.points = result.numberofpoints;
      header.tets = result.tetrahedronlist ? result.numberoftetrahedra : 0;
      header.corners = result.numberofcorners;
    }
    bool ok = writeAll (fds[1], &header, sizeof (header));
    if (ok && header.code == 0) {
      ok = writeAll (fds[1], result.pointlist, sizeof (REAL) * 3 * static_cast<std::size_t> (header.points));
      if (ok && header.tets > 0)
        ok = writeAll (fds[1], result.tetrahedronlist,
                       sizeof (int) * static_cast<std::size_t> (header.corners) * header.tets);
    }
    ::close (fds[1]);
    ::_exit (ok ? 0 : 3);
  }
  ::close (fds[1]);
  std::vector<char> data;
  char buffer[65536];
  for (;;) {
    const ssize_t n = ::read (fds[0], buffer, sizeof (buffer));
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
      break;
    data.insert (data.end (), buffer, buffer + n);
  }
  ::close (fds[0]);
  while (::waitpid (pid, &status, 0) < 0 && errno == EINTR) {
  }
  return data;
}

} // namespace

std::string
switchesFor (const TetrahedralizeOptions& options)
{
  // p: input is a piecewise linear complex (our surface); Y: keep the surface mesh as is (no
  // Steiner point on it, so the control surface vertices are the volume's surface vertices);
  // z: zero-based indices; Q: quiet (TetGen would print to stdout); q: quality bound.
  char quality[64];
  std::snprintf (quality, sizeof (quality), "q%g/%g", options.max_radius_edge_ratio,
                 options.min_dihedral_angle);
  return std::string ("pYzQ") + quality + options.extra_switches;
}

namespace {

/** Refuses a surface or quality bound TetGen cannot take, with the reason. */
void
checkInput (const TriangleMesh& surface, const TetrahedralizeOptions& options)
{
  const Eigen::Index nv = surface.numVertices ();
  const Eigen::Index nf = surface.numFaces ();
  if (nv < 4 || nf < 4)
    throw InputError ("[autopose::tetgen::tetrahedralize] the surface has " + std::to_string (nv) +
                      " vertices and " + std::to_string (nf) +
                      " triangles; a closed surface needs at least 4 of each");
  if (surface.faces.minCoeff () < 0 || surface.faces.maxCoeff () >= nv)
    throw InputError ("[autopose::tetgen::tetrahedralize] face indices out of range [0, " +
                      std::to_string (nv) + ")");
  if (!(options.max_radius_edge_ratio >= 1.1) || !(options.min_dihedral_angle >= 0.0) ||
      options.min_dihedral_angle > 30.0)
    throw InputError ("[autopose::tetgen::tetrahedralize] quality bound radius-edge " +
                      std::to_string (options.max_radius_edge_ratio) + ", dihedral " +
                      std::to_string (options.min_dihedral_angle) +
                      " deg: TetGen needs radius-edge >= 1.1 and a dihedral angle in [0, 30]");
}

/** The surface as TetGen's piecewise linear complex: its points, one facet per triangle. */
void
fillTetGenInput (const TriangleMesh& surface, tetgenio& in)
{
  const Eigen::Index nv = surface.numVertices ();
  const Eigen::Index nf = surface.numFaces ();
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int> (nv);
  in.pointlist = new REAL[static_cast<std::size_t> (nv) * 3];
  for (Eigen::Index i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k)
      in.pointlist[3 * i + k] = surface.vertices (i, k);
  in.numberoffacets = static_cast<int> (nf);
  in.facetlist = new tetgenio::facet[static_cast<std::size_t> (nf)];
  in.facetmarkerlist = new int[static_cast<std::size_t> (nf)];
  for (Eigen::Index f = 0; f < nf; ++f) {
    tetgenio::facet& facet = in.facetlist[f];
    tetgenio::init (&facet);
    facet.numberofpolygons = 1;
    facet.polygonlist = new tetgenio::polygon[1];
    tetgenio::init (&facet.polygonlist[0]);
    facet.polygonlist[0].numberofvertices = 3;
    facet.polygonlist[0].vertexlist = new int[3];
    for (int k = 0; k < 3; ++k)
      facet.polygonlist[0].vertexlist[k] = surface.faces (f, k);
    in.facetmarkerlist[f] = 1;
  }
}

/** The isolated TetGen run's result, checked whole: its points (3 per point) and tets (4 corners
  * each). where starts every message. */
void
readChildResult (const std::vector<char>& data, int status, const std::string& where, std::vector<REAL>& point_list,
                 std::vector<int>& tet_list)
{
  ChildHeader header;
  if (data.size () >= sizeof (header))
    std::memcpy (&header, data.data (), sizeof (header));
  if (WIFSIGNALED (status) || data.size () < sizeof (header))
    throw TetGenError (where + "failed (" +
                       (WIFSIGNALED (status) ? "crashed with signal " + std::to_string (WTERMSIG (status))
                                             : std::string ("no result")) +
                       ": libtet 1.5.0 crashes on its own error path, typically for a self-intersecting "
                       "surface, nearly touching facets, or a surface that is not closed)");
  if (header.code != 0)
    throw TetGenError (where + "failed: " + describeTetGenCode (header.code));
  if (header.tets <= 0 || header.corners != 4)
    throw TetGenError (where + "returned no tetrahedra (is the surface closed?)");
  const std::size_t expected = sizeof (header) + sizeof (REAL) * 3 * static_cast<std::size_t> (header.points) +
                               sizeof (int) * 4 * static_cast<std::size_t> (header.tets);
  if (data.size () != expected || !WIFEXITED (status) || WEXITSTATUS (status) != 0)
    throw TetGenError (where + "returned a truncated result (" + std::to_string (data.size ()) + " of " +
                       std::to_string (expected) + " bytes)");
  tet_list.resize (4 * static_cast<std::size_t> (header.tets));
  std::memcpy (tet_list.data (), data.data () + sizeof (header) + sizeof (REAL) * 3 * header.points,
               tet_list.size () * sizeof (int));
  point_list.resize (3 * static_cast<std::size_t> (header.points));
  std::memcpy (point_list.data (), data.data () + sizeof (header), point_list.size () * sizeof (REAL));
}

/** out's vertices (the surface's first, unmoved: checked rather than trusted) and its tets, each
  * turned to positive volume; a zero-volume tet is refused. */
void
fillVolume (const TriangleMesh& surface, const std::vector<REAL>& point_list, const std::vector<int>& tet_list,
            const std::string& where, TetrahedralMesh& out)
{
  const Eigen::Index nv = surface.numVertices ();
  const int num_points = static_cast<int> (point_list.size () / 3);
  if (num_points < nv)
    throw TetGenError (where + "dropped surface vertices (" + std::to_string (num_points) +
                       " output points for " + std::to_string (nv) +
                       " input vertices): duplicate or unused vertices in the surface?");
  out.vertices.resize (num_points, 3);
  for (int i = 0; i < num_points; ++i)
    for (int k = 0; k < 3; ++k)
      out.vertices (i, k) = point_list[3 * static_cast<std::size_t> (i) + k];
  for (Eigen::Index i = 0; i < nv; ++i)
    if (out.vertices.row (i) != surface.vertices.row (i))
      throw TetGenError (where + "reordered or moved surface vertex " + std::to_string (i));
  out.num_surface_vertices = nv;

  const int nt = static_cast<int> (tet_list.size () / 4);
  out.tetrahedra.resize (nt, 4);
  for (int t = 0; t < nt; ++t) {
    const int* tet = tet_list.data () + 4 * t;
    for (int k = 0; k < 4; ++k) {
      if (tet[k] < 0 || tet[k] >= num_points)
        throw TetGenError (where + "returned a tet with an out-of-range vertex index");
    }
    const Eigen::Vector3d a = out.vertices.row (tet[0]);
    const Eigen::Vector3d b = out.vertices.row (tet[1]);
    const Eigen::Vector3d c = out.vertices.row (tet[2]);
    const Eigen::Vector3d d = out.vertices.row (tet[3]);
    const double six_volume = (b - a).dot ((c - a).cross (d - a));
    const double scale = std::max ({(b - a).norm (), (c - a).norm (), (d - a).norm ()});
    // Zero-volume tets: relative to the longest edge cubed, well above round-off (1e-16).
    if (!(std::abs (six_volume) > 1e-12 * scale * scale * scale))
      throw TetGenError (where + "returned a zero-volume tet (" + std::to_string (t) + ")");
    if (six_volume > 0)
      out.tetrahedra.row (t) << tet[0], tet[1], tet[2], tet[3];
    else
      out.tetrahedra.row (t) << tet[0], tet[2], tet[1], tet[3];
  }
}

/** -Y: the boundary of the volume is exactly the input surface. Faces of tets that occur once are
  * the boundary; the two sets are compared. */
void
checkBoundary (const TriangleMesh& surface, const TetrahedralMesh& out, const std::string& where)
{
  std::set<Face> input_faces;
  for (Eigen::Index f = 0; f < surface.numFaces (); ++f)
    input_faces.insert (sortedFace (surface.faces (f, 0), surface.faces (f, 1), surface.faces (f, 2)));
  std::vector<Face> tet_faces;
  tet_faces.reserve (static_cast<std::size_t> (out.numTetrahedra ()) * 4);
  for (Eigen::Index t = 0; t < out.numTetrahedra (); ++t) {
    const Eigen::Vector4i v = out.tetrahedra.row (t);
    tet_faces.push_back (sortedFace (v[1], v[2], v[3]));
    tet_faces.push_back (sortedFace (v[0], v[2], v[3]));
    tet_faces.push_back (sortedFace (v[0], v[1], v[3]));
    tet_faces.push_back (sortedFace (v[0], v[1], v[2]));
  }
  std::sort (tet_faces.begin (), tet_faces.end ());
  std::size_t boundary = 0;
  for (std::size_t i = 0; i < tet_faces.size ();) {
    std::size_t j = i;
    while (j < tet_faces.size () && tet_faces[j] == tet_faces[i])
      ++j;
    if (j - i == 1) {
      ++boundary;
      if (!input_faces.count (tet_faces[i]))
        throw TetGenError (where + "changed the surface: boundary triangle (" +
                           std::to_string (tet_faces[i][0]) + ", " + std::to_string (tet_faces[i][1]) +
                           ", " + std::to_string (tet_faces[i][2]) + ") is not an input triangle");
    }
    else if (j - i > 2)
      throw TetGenError (where + "returned a non-manifold volume (a triangle shared by 3+ tets)");
    i = j;
  }
  if (boundary != input_faces.size ())
    throw TetGenError (where + "returned " + std::to_string (boundary) + " boundary triangles for " +
                       std::to_string (input_faces.size ()) + " input triangles");
}

} // namespace

void
tetrahedralize (const TriangleMesh& surface, const TetrahedralizeOptions& options, TetrahedralMesh& out)
{
  out = TetrahedralMesh ();
  checkInput (surface, options);
  tetgenio in;
  fillTetGenInput (surface, in);
  std::string switches = switchesFor (options);
  std::vector<char> switches_c (switches.begin (), switches.end ());
  switches_c.push_back ('\0');
  const std::string where = "[autopose::tetgen::tetrahedralize] TetGen -" + switches + " ";
  int status = 0;
  const std::vector<char> data = runTetGenIsolated (switches_c.data (), in, status);
  std::vector<REAL> point_list;
  std::vector<int> tet_list;
  readChildResult (data, status, where, point_list, tet_list);
  fillVolume (surface, point_list, tet_list, where, out);
  checkBoundary (surface, out, where);
  out.surface_faces = surface.faces;
}

} // namespace tetgen
} // namespace autopose

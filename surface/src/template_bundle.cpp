#include <autopose/common/exceptions.h>
#include <autopose/surface/control_mesh.h>
#include <autopose/surface/mean_value_coordinates.h>
#include <autopose/surface/template_bundle.h>
#include <autopose/surface/template_bundle_observer.h>

#include "bundle_cache_file.h"

#include <pcl/console/print.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <sys/stat.h>
#include <type_traits>
#include <vector>

namespace autopose {

namespace {

// Bump when the layout or the meaning of any field changes: old files then fail the key check.
constexpr std::uint32_t kFormatVersion = 3;
constexpr char kMagic[8] = {'A', 'P', 'B', 'U', 'N', 'D', 'L', 'E'};

using Clock = std::chrono::steady_clock;

double
since (Clock::time_point t)
{
  return std::chrono::duration<double> (Clock::now () - t).count ();
}

// 64-bit FNV-1a, eight bytes at a time (then the tail), so a 27 MB weight matrix hashes in ms.
class Hasher
{
public:
  void
  add (const void* data, std::size_t size)
  {
    const unsigned char* p = static_cast<const unsigned char*> (data);
    std::size_t i = 0;
    for (; i + 8 <= size; i += 8) {
      std::uint64_t w;
      std::memcpy (&w, p + i, 8);
      h_ = (h_ ^ w) * 0x100000001b3ULL;
    }
    for (; i < size; ++i)
      h_ = (h_ ^ p[i]) * 0x100000001b3ULL;
    h_ ^= size;  // length: "ab" + "c" differs from "a" + "bc"
    h_ *= 0x100000001b3ULL;
  }
  template <typename T>
  void
  addValue (const T& v)
  {
    static_assert (std::is_trivially_copyable<T>::value, "plain values only");
    add (&v, sizeof (T));
  }
  std::uint64_t
  value () const
  {
    return h_;
  }

private:
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
};

/** The payload checksum: the same value as Hasher::add over the concatenation of every range
  * given, without concatenating them. */
class RangeHasher
{
public:
  void
  add (const char* p, std::size_t n)
  {
    total_ += n;
    while (n > 0) {
      if (fill_ == 0) {
        for (; n >= 8; p += 8, n -= 8)
          word (p);
        if (n == 0)
          break;
      }
      const std::size_t take = std::min<std::size_t> (8 - fill_, n);
      std::memcpy (tail_ + fill_, p, take);
      fill_ += take;
      p += take;
      n -= take;
      if (fill_ == 8) {
        word (tail_);
        fill_ = 0;
      }
    }
  }
  std::uint64_t
  value () const
  {
    std::uint64_t h = h_;
    for (std::size_t i = 0; i < fill_; ++i)
      h = (h ^ static_cast<unsigned char> (tail_[i])) * 0x100000001b3ULL;
    return (h ^ total_) * 0x100000001b3ULL;
  }

private:
  void
  word (const char* p)
  {
    std::uint64_t w;
    std::memcpy (&w, p, 8);
    h_ = (h_ ^ w) * 0x100000001b3ULL;
  }
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
  std::uint64_t total_ = 0;
  char tail_[8] = {};
  std::size_t fill_ = 0;
};

/** Serialises as a list of byte ranges: values and matrices are copied into owned storage, except
  * matrices given with in_place, which are referenced (they must outlive the writer), so that a
  * bundle's weight matrix (0.5 GB for 250K vertices) is written without a copy. */
class Writer
{
public:
  template <typename T>
  void
  value (const T& v)
  {
    copy (reinterpret_cast<const char*> (&v), sizeof (T));
  }
  template <typename Derived>
  void
  matrix (const Eigen::PlainObjectBase<Derived>& m, bool in_place = false)
  {
    value (static_cast<std::uint64_t> (m.rows ()));
    value (static_cast<std::uint64_t> (m.cols ()));
    if (m.size () == 0)
      return;
    const char* p = reinterpret_cast<const char*> (m.data ());
    const std::size_t n = sizeof (typename Derived::Scalar) * static_cast<std::size_t> (m.size ());
    if (in_place)
      ranges_.push_back ({false, reinterpret_cast<std::uintptr_t> (p), n});
    else
      copy (p, n);
  }
  /** The ranges in order (pointers into the owned storage are valid until the next write). */
  std::vector<std::pair<const char*, std::size_t>>
  ranges () const
  {
    std::vector<std::pair<const char*, std::size_t>> out;
    for (const Range& r : ranges_)
      out.emplace_back (r.owned ? owned_.data () + r.at : reinterpret_cast<const char*> (r.at), r.size);
    return out;
  }
  std::size_t
  size () const
  {
    std::size_t n = 0;
    for (const Range& r : ranges_)
      n += r.size;
    return n;
  }

private:
  struct Range
  {
    bool owned;          ///< in owned_ (at = offset) or referenced (at = address)
    std::uintptr_t at;
    std::size_t size;
  };
  void
  copy (const char* p, std::size_t n)
  {
    if (!ranges_.empty () && ranges_.back ().owned && ranges_.back ().at + ranges_.back ().size == owned_.size ())
      ranges_.back ().size += n;
    else
      ranges_.push_back ({true, owned_.size (), n});
    owned_.insert (owned_.end (), p, p + n);
  }
  std::vector<char> owned_;
  std::vector<Range> ranges_;
};

class Reader
{
public:
  Reader (const char* data, std::size_t size) : p_ (data), end_ (data + size) {}
  template <typename T>
  bool
  value (T& v)
  {
    if (static_cast<std::size_t> (end_ - p_) < sizeof (T))
      return false;
    std::memcpy (&v, p_, sizeof (T));
    p_ += sizeof (T);
    return true;
  }
  template <typename Derived>
  bool
  matrix (Eigen::PlainObjectBase<Derived>& m)
  {
    std::uint64_t rows = 0, cols = 0;
    if (!value (rows) || !value (cols))
      return false;
    using Scalar = typename Derived::Scalar;
    if ((Derived::ColsAtCompileTime != Eigen::Dynamic && cols != static_cast<std::uint64_t> (Derived::ColsAtCompileTime)) ||
        (Derived::RowsAtCompileTime != Eigen::Dynamic && rows != static_cast<std::uint64_t> (Derived::RowsAtCompileTime)))
      return false;
    const std::uint64_t left = static_cast<std::uint64_t> (end_ - p_) / sizeof (Scalar);
    if (cols != 0 && rows > left / cols)
      return false;  // sizes larger than the file: corrupt
    m.resize (static_cast<Eigen::Index> (rows), static_cast<Eigen::Index> (cols));
    if (rows * cols > 0)  // an empty matrix has no data pointer (memcpy from/to null is UB)
      std::memcpy (m.data (), p_, sizeof (Scalar) * rows * cols);
    p_ += sizeof (Scalar) * rows * cols;
    return true;
  }
  bool
  atEnd () const
  {
    return p_ == end_;
  }

private:
  const char* p_;
  const char* end_;
};

void
writePayload (Writer& w, const TemplateBundle& b)
{
  w.matrix (b.template_mesh.vertices);
  w.matrix (b.template_mesh.faces);
  w.matrix (b.control_mesh.vertices);
  w.matrix (b.control_mesh.faces);
  w.matrix (b.volume.vertices);
  w.matrix (b.volume.tetrahedra);
  w.matrix (b.volume.surface_faces);
  w.value (static_cast<std::int64_t> (b.volume.num_surface_vertices));
  w.matrix (b.weights.weights, true);
  w.matrix (b.samples.points);
  Eigen::VectorXi faces (static_cast<Eigen::Index> (b.samples.locations.size ()));
  Eigen::MatrixX3d bary (static_cast<Eigen::Index> (b.samples.locations.size ()), 3);
  for (std::size_t i = 0; i < b.samples.locations.size (); ++i) {
    faces[static_cast<Eigen::Index> (i)] = b.samples.locations[i].face;
    bary.row (static_cast<Eigen::Index> (i)) = b.samples.locations[i].barycentric.transpose ();
  }
  w.matrix (faces);
  w.matrix (bary);
  w.matrix (b.sample_embedding);
  w.matrix (b.sample_eigenvalues);
}

bool
readPayload (Reader& r, TemplateBundle& b, std::string& why)
{
  std::int64_t num_surface = 0;
  Eigen::VectorXi faces;
  Eigen::MatrixX3d bary;
  if (!r.matrix (b.template_mesh.vertices) || !r.matrix (b.template_mesh.faces) ||
      !r.matrix (b.control_mesh.vertices) || !r.matrix (b.control_mesh.faces) || !r.matrix (b.volume.vertices) ||
      !r.matrix (b.volume.tetrahedra) || !r.matrix (b.volume.surface_faces) || !r.value (num_surface) ||
      !r.matrix (b.weights.weights) || !r.matrix (b.samples.points) || !r.matrix (faces) || !r.matrix (bary) ||
      !r.matrix (b.sample_embedding) || !r.matrix (b.sample_eigenvalues) || !r.atEnd ()) {
    why = "its content does not parse (truncated or corrupt)";
    return false;
  }
  b.volume.num_surface_vertices = num_surface;
  if (faces.size () != bary.rows ()) {
    why = "its sample locations are inconsistent";
    return false;
  }
  b.samples.locations.resize (static_cast<std::size_t> (faces.size ()));
  for (Eigen::Index i = 0; i < faces.size (); ++i) {
    b.samples.locations[static_cast<std::size_t> (i)].face = faces[i];
    b.samples.locations[static_cast<std::size_t> (i)].barycentric = bary.row (i).transpose ();
  }
  // Consistency of what the posing relies on.
  const Eigen::Index n = b.control_mesh.numVertices ();
  if (b.weights.weights.rows () != b.template_mesh.numVertices () || b.weights.weights.cols () != n ||
      b.volume.num_surface_vertices != n || b.volume.numVertices () < n ||
      !(b.volume.vertices.topRows (n) == b.control_mesh.vertices) ||
      (b.volume.numTetrahedra () > 0 &&
       (b.volume.tetrahedra.minCoeff () < 0 || b.volume.tetrahedra.maxCoeff () >= b.volume.numVertices ())) ||
      (b.control_mesh.numFaces () > 0 &&
       (b.control_mesh.faces.minCoeff () < 0 || b.control_mesh.faces.maxCoeff () >= n))) {
    why = "its parts do not fit together (sizes or indices)";
    return false;
  }
  return true;
}

} // namespace

std::uint64_t
templateBundleKey (const TriangleMesh& template_mesh, const TemplateBundleOptions& options)
{
  Hasher h;
  h.addValue (kFormatVersion);
  h.addValue (static_cast<std::int64_t> (template_mesh.numVertices ()));
  h.addValue (static_cast<std::int64_t> (template_mesh.numFaces ()));
  h.add (template_mesh.vertices.data (), sizeof (double) * template_mesh.vertices.size ());
  h.add (template_mesh.faces.data (), sizeof (int) * template_mesh.faces.size ());
  h.addValue (options.control_faces);
  h.addValue (options.max_normal_change);
  h.addValue (options.min_triangle_quality);
  h.addValue (options.presimplify_factor);
  h.addValue (options.volume.max_radius_edge_ratio);
  h.addValue (options.volume.min_dihedral_angle);
  h.add (options.volume.extra_switches.data (), options.volume.extra_switches.size ());
  return h.value ();
}

TemplateBundle
buildTemplateBundle (const TriangleMesh& template_mesh, const TemplateBundleOptions& options,
                     TemplateBundleTimings* timings)
{
  TemplateBundleTimings local;
  TemplateBundleTimings& t = timings ? *timings : local;
  TemplateBundle b;
  b.template_mesh = template_mesh;
  ControlMeshOptions control_options;
  control_options.target_faces = options.control_faces;
  control_options.max_normal_change = options.max_normal_change;
  control_options.min_triangle_quality = options.min_triangle_quality;
  control_options.presimplify_factor = options.presimplify_factor;
  control_options.verbose = options.verbose;
  notifyTemplateBundleStep ("control mesh", 1, 3);
  Clock::time_point start = Clock::now ();
  b.control_mesh = buildControlMesh (template_mesh, control_options);
  t.control_mesh = since (start);
  notifyTemplateBundleStep ("volume", 2, 3);
  start = Clock::now ();
  tetgen::tetrahedralize (b.control_mesh, options.volume, b.volume);
  t.volume = since (start);
  notifyTemplateBundleStep ("mean value weights", 3, 3);
  start = Clock::now ();
  computeMeanValueWeights (b.control_mesh, template_mesh.vertices, b.weights);
  t.weights = since (start);
  char summary[256];
  std::snprintf (summary, sizeof (summary),
                 "control mesh %ld triangles %.2f s, TetGen %ld tets %.2f s, mean value coordinates %.2f s",
                 static_cast<long> (b.control_mesh.numFaces ()), t.control_mesh,
                 static_cast<long> (b.volume.numTetrahedra ()), t.volume, t.weights);
  if (options.verbose)
    PCL_INFO ("[autopose::buildTemplateBundle] %s\n", summary);
  t.from_cache = false;
  return b;
}

void
saveTemplateBundle (const std::string& path, const TemplateBundle& bundle, std::uint64_t key)
{
  Writer payload;
  writePayload (payload, bundle);
  const std::vector<std::pair<const char*, std::size_t>> ranges = payload.ranges ();
  RangeHasher checksum;
  for (const auto& [data, size] : ranges)
    checksum.add (data, size);
  Writer header;
  for (char c : kMagic)
    header.value (c);
  header.value (kFormatVersion);
  header.value (key);
  header.value (static_cast<std::uint64_t> (payload.size ()));
  header.value (checksum.value ());
  std::vector<std::pair<const char*, std::size_t>> parts = header.ranges ();
  parts.insert (parts.end (), ranges.begin (), ranges.end ());
  bundle_cache::writeWhole (path, parts);
}

bool
loadTemplateBundle (const std::string& path, std::uint64_t key, TemplateBundle& bundle, std::string* why)
{
  std::string reason;
  auto fail = [&] (const std::string& r) {
    if (why)
      *why = "cache '" + path + "' not used: " + r;
    return false;
  };
  std::ifstream in (path, std::ios::binary | std::ios::ate);
  if (!in)
    return fail ("no such file");
  const std::streamoff size = in.tellg ();
  constexpr std::size_t kHeader = sizeof (kMagic) + sizeof (std::uint32_t) + 3 * sizeof (std::uint64_t);
  if (size < static_cast<std::streamoff> (kHeader))
    return fail ("too short to be a bundle (" + std::to_string (size) + " bytes)");
  std::vector<char> data (static_cast<std::size_t> (size));
  in.seekg (0);
  if (!in.read (data.data (), size))
    return fail ("read error");
  Reader header (data.data (), kHeader);
  char magic[8];
  for (char& c : magic)
    header.value (c);
  std::uint32_t version = 0;
  std::uint64_t file_key = 0, payload_size = 0, checksum = 0;
  header.value (version);
  header.value (file_key);
  header.value (payload_size);
  header.value (checksum);
  if (std::memcmp (magic, kMagic, sizeof (kMagic)) != 0)
    return fail ("not an autopose template bundle");
  if (version != kFormatVersion)
    return fail ("format version " + std::to_string (version) + ", this build reads " +
                 std::to_string (kFormatVersion));
  if (file_key != key)
    return fail ("it belongs to another template or other options (stale)");
  if (payload_size != data.size () - kHeader)
    return fail ("its size does not match its header (truncated)");
  Hasher h;
  h.add (data.data () + kHeader, payload_size);
  if (h.value () != checksum)
    return fail ("checksum mismatch (corrupt)");
  Reader payload (data.data () + kHeader, payload_size);
  TemplateBundle b;
  if (!readPayload (payload, b, reason))
    return fail (reason);
  bundle = std::move (b);
  return true;
}

TemplateBundle
loadOrBuildTemplateBundle (const TriangleMesh& template_mesh, const std::string& cache_path,
                           const TemplateBundleOptions& options, TemplateBundleTimings* timings, std::string* status)
{
  TemplateBundleTimings local;
  TemplateBundleTimings& t = timings ? *timings : local;
  const std::uint64_t key = templateBundleKey (template_mesh, options);
  TemplateBundle bundle;
  std::string why = "no cache file given";
  // The cache's bundle when it is this template's (the key covers the template's content; comparing
  // the stored template as well costs little and rules out a hash collision).
  const auto load = [&] (const char* remark) {
    TemplateBundle b;
    const Clock::time_point start = Clock::now ();
    const bool ok = loadTemplateBundle (cache_path, key, b, &why);
    t.cache_load += since (start);
    if (ok && !(b.template_mesh.vertices == template_mesh.vertices && b.template_mesh.faces == template_mesh.faces)) {
      why = "cache '" + cache_path + "' not used: its template differs (hash collision)";
      return false;
    }
    if (ok) {
      t.from_cache = true;
      if (status)
        *status = "loaded from '" + cache_path + "'" + remark;
      bundle = std::move (b);
    }
    return ok;
  };
  if (!cache_path.empty () && load (""))
    return bundle;
  // One process builds, the others wait and then load its bundle (GNU Parallel jobs or a Slurm array
  // starting at once); a build takes seconds to minutes, so an hour's wait means a stuck holder.
  std::unique_ptr<bundle_cache::BuildLock> lock;
  if (!cache_path.empty ()) {
    lock = std::make_unique<bundle_cache::BuildLock> (cache_path, 3600.0);
    if (lock->held () && load (lock->waited () ? " (built by another process meanwhile)" : ""))
      return bundle;
  }
  TemplateBundle b = buildTemplateBundle (template_mesh, options, &t);
  std::string saved;
  if (!cache_path.empty ()) {
    const Clock::time_point start = Clock::now ();
    try {
      saveTemplateBundle (cache_path, b, key);
    }
    catch (const FileError& e) {
      // The bundle is good; only the next run will have to build it again.
      PCL_WARN ("[autopose::loadOrBuildTemplateBundle] %s: the bundle is not cached\n", e.what ());
      saved = "; not cached: " + std::string (e.what ());
    }
    t.cache_save = since (start);
  }
  if (status)
    *status = "built (" + why + ")" + saved;
  return b;
}

std::string
defaultTemplateBundleCachePath (const TriangleMesh& template_mesh, const TemplateBundleOptions& options)
{
  std::string dir;
  if (const char* xdg = std::getenv ("XDG_CACHE_HOME"); xdg && *xdg)
    dir = xdg;
  else if (const char* home = std::getenv ("HOME"); home && *home)
    dir = std::string (home) + "/.cache";
  else
    dir = "/tmp";
  ::mkdir (dir.c_str (), 0755);
  dir += "/autopose";
  ::mkdir (dir.c_str (), 0755);
  char name[64];
  std::snprintf (name, sizeof (name), "/bundle-%016llx.bin",
                 static_cast<unsigned long long> (templateBundleKey (template_mesh, options)));
  return dir + name;
}

} // namespace autopose

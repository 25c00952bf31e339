#pragma once

#include <autopose/common/triangle_mesh.h>
#include <autopose/surface/mesh_sampling.h>
#include <autopose/surface/tetrahedral_mesh.h>
#include <autopose/surface/tetgen/tetrahedralize.h>

#include <Eigen/Core>

#include <cstdint>
#include <string>

namespace autopose {

/** \brief Mean value coordinates (Ju, Schaefer, Warren 2005) of template vertices with respect
  * to the control surface: posed template = weights * posed control vertices. \ingroup surface */
struct MeanValueWeights
{
  Eigen::MatrixXf weights;  ///< template V x control-surface V, rows sum to 1

  /** \brief out = weights * control (OpenMP). control holds at least the surface vertices of the
    * control volume (extra interior rows are ignored). */
  void
  apply (const Eigen::MatrixX3d& control, Eigen::MatrixX3d& out) const;
};

/** \brief Everything that depends only on the template (paper §3.1), built once and cached.
  * \ingroup surface */
struct TemplateBundle
{
  TriangleMesh template_mesh;   ///< the template as given (validated)
  TriangleMesh control_mesh;    ///< decimated control surface; vertices == volume.vertices.topRows(n)
  TetrahedralMesh volume;       ///< TetGen volume of the control surface
  MeanValueWeights weights;     ///< template vertices from control surface vertices
  /** The template's GPS resampling (paper: 25K), when computed; empty otherwise. */
  MeshSamples samples;
  Eigen::MatrixXd sample_embedding;    ///< samples x k GPS embedding (empty when not computed)
  Eigen::VectorXd sample_eigenvalues;  ///< k eigenvalues of the samples' Laplacian
};

/** \brief Everything that decides the bundle besides the template (part of the cache key). */
struct TemplateBundleOptions
{
  int control_faces = 1000;                   ///< ControlMeshOptions::target_faces
  double max_normal_change = 60.0;            ///< ControlMeshOptions::max_normal_change
  double min_triangle_quality = 0.1;          ///< ControlMeshOptions::min_triangle_quality
  tetgen::TetrahedralizeOptions volume;       ///< TetGen quality bounds
  double presimplify_factor = 8.0;            ///< ControlMeshOptions::presimplify_factor
  /** Print one line per step of a build with its time (PCL_INFO; not part of the key). */
  bool verbose = true;
};

/** \brief Seconds spent in each step (zero for steps not run). */
struct TemplateBundleTimings
{
  double control_mesh = 0.0;  ///< decimation and its checks
  double volume = 0.0;        ///< TetGen
  double weights = 0.0;       ///< mean value coordinates
  double cache_load = 0.0;    ///< reading and checking the cache file
  double cache_save = 0.0;    ///< writing it
  bool from_cache = false;    ///< true when the bundle was loaded, not built
};

/** \brief Builds the bundle: control mesh (buildControlMesh), TetGen volume, MVC weights of the
  * template vertices. GPS samples are left empty.
  * \throws InputError when the template is not a closed manifold or its control mesh fails a check
  * \throws tetgen::TetGenError when TetGen fails */
TemplateBundle
buildTemplateBundle (const TriangleMesh& template_mesh, const TemplateBundleOptions& options = TemplateBundleOptions (),
                     TemplateBundleTimings* timings = nullptr);

/** \brief Content key of a template and options: 64-bit FNV-1a over the vertex coordinates,
  * faces, options and the cache format version. */
std::uint64_t
templateBundleKey (const TriangleMesh& template_mesh, const TemplateBundleOptions& options);

/** \brief Writes the bundle (binary, with its key and a checksum of the content), whole or not
  * at all: a uniquely named temporary beside path (mkstemp), fsync, rename, so that a process
  * reading the cache meanwhile sees the old file or the new one, never a mix.
  * \throws FileError naming the file when it cannot be written */
void
saveTemplateBundle (const std::string& path, const TemplateBundle& bundle, std::uint64_t key);

/** \brief Reads a bundle written by saveTemplateBundle. Never trusts the file: magic, format
  * version, key, size, checksum and the bundle's own consistency are all checked.
  * \param[in] path the cache file
  * \param[in] key the expected key (templateBundleKey of the template in hand)
  * \param[out] bundle the bundle when true is returned
  * \param[out] why when false is returned: why the file was not usable (missing, other template,
  *            corrupt, ...)
  * \return true when the file held a valid bundle of that key */
bool
loadTemplateBundle (const std::string& path, std::uint64_t key, TemplateBundle& bundle, std::string* why = nullptr);

/** \brief Loads the bundle from cache_path when it is the bundle of this template and these
  * options, else builds it and (re)writes the cache. An empty cache_path builds without caching.
  * Safe for processes starting at once (GNU Parallel, a Slurm array): the builder holds a lock on
  * "<cache_path>.lock" (flock), and another process wanting the bundle waits for it and then loads
  * what it wrote; where the file system has no locks each builds, and the writes stay whole. A
  * corrupt or truncated cache is rebuilt, its defect named in status.
  * \param[out] status what happened ("loaded ...", or "built: <why the cache was not used>") */
TemplateBundle
loadOrBuildTemplateBundle (const TriangleMesh& template_mesh, const std::string& cache_path,
                           const TemplateBundleOptions& options = TemplateBundleOptions (),
                           TemplateBundleTimings* timings = nullptr, std::string* status = nullptr);

/** \brief A per-user cache file for a template: $XDG_CACHE_HOME (or ~/.cache, or /tmp) +
  * /autopose/bundle-<key>.bin. */
std::string
defaultTemplateBundleCachePath (const TriangleMesh& template_mesh, const TemplateBundleOptions& options);

} // namespace autopose

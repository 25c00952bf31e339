#pragma once
// The template bundle cache's file handling, safe when several processes (GNU Parallel jobs, a
// Slurm array on a shared home) want the same bundle at once: a file appears whole or not at all,
// and one process builds while the others wait for it (template_bundle.cpp uses both).

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace autopose {
namespace bundle_cache {

/** \brief Writes the parts, in order, to a temporary file beside path with a unique name (mkstemp:
  * unique across processes and hosts sharing the folder), flushes it to the disk (fsync) and
  * renames it over path, so that a reader sees the old file or the new one, never a mix. Temporaries
  * of path left by killed writers more than an hour ago are removed first.
  * \throws FileError naming the file when it cannot be written */
void
writeWhole (const std::string& path, const std::vector<std::pair<const char*, std::size_t>>& parts);

/** \brief An exclusive advisory lock (flock) on "<cache path>.lock", held while this process builds
  * the bundle; a process that dies releases it. Where the folder cannot hold a lock file or the file
  * system has no locks, it holds nothing and every process builds (each write is still whole). */
class BuildLock
{
public:
  /** Takes the lock, waiting up to max_wait_s seconds for a process that holds it (then goes on
    * without it: a stuck holder must not stop this one). */
  BuildLock (const std::string& cache_path, double max_wait_s);
  ~BuildLock ();
  BuildLock (const BuildLock&) = delete;
  BuildLock& operator= (const BuildLock&) = delete;

  /** True when another process held the lock at first (it was building: its bundle may be there). */
  bool
  waited () const
  {
    return waited_;
  }
  /** True when the lock is held. */
  bool
  held () const
  {
    return held_;
  }

private:
  int fd_ = -1;
  bool waited_ = false, held_ = false;
};

} // namespace bundle_cache
} // namespace autopose

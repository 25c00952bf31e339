#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace autopose {

/** \brief Writes text (e.g. a correspondence list) whole or not at all: to a temporary file beside
  * path, then renamed over it, so that a failed write never leaves a truncated file.
  * \throws FileError naming the file when it cannot be written
  */
void
saveTextFile (const std::string& path, const std::string& text);

/** \brief Writes any file whole or not at all: write_temp writes to the temporary name it is given
  * (beside path) and returns false on failure; the file is then renamed over path. For writers
  * this library has no saver for (e.g. pcl::io::savePCDFileBinary of a descriptor cloud).
  * \throws FileError naming path when it cannot be written (the temporary file is removed)
  */
void
writeFileAtomically (const std::string& path, const std::function<bool (const std::string&)>& write_temp);

/** \brief One output of a set: its path and the writer of its temporary file (returns false on
  * failure). */
using OutputWriter = std::pair<std::string, std::function<bool (const std::string&)>>;

/** \brief Writes a set of files all or none: every temporary file is written first, and only when
  * all are whole are they renamed over their paths. Before writing, each path is checked
  * (checkOutputPath: a symlink, device or folder is refused, never replaced) and stale temporary
  * files of this library beside it ("<path>.tmp.<pid>" of a process that no longer runs) are
  * removed.
  * \throws FileError naming the first path that cannot be written; no temporary file is left */
void
writeFilesAtomically (const std::vector<OutputWriter>& outputs);

} // namespace autopose

#pragma once
// Where each item of a batch writes, and whether an item is already done (skip-done).

#include <string>
#include <vector>

namespace autopose {
namespace tools {

/** \brief outdir/<input's file name without its extension><suffix> for every input, e.g.
  * "scans/s07.pcd" -> "out/s07.ply" with suffix ".ply".
  * \throws InputError naming both inputs when two would write the same output (same file name in
  *         two folders: rename one or run them with two -o folders) */
std::vector<std::string>
outputPathsIn (const std::string& outdir, const std::vector<std::string>& inputs, const std::string& suffix);

/** \brief True when every file of an item's output set exists as a non-empty regular file. The
  * tools write an item's set whole or not at all (writeFilesAtomically), so a set that exists is a
  * finished item; one that is partly there (an option added since the last run) is not done. An
  * empty set is never done. */
bool
outputsDone (const std::vector<std::string>& outputs);

/** \brief Makes the output folder (and its parents) when missing.
  * \throws FileError naming it when it cannot be made or is not a folder */
void
makeOutputFolder (const std::string& outdir);

} // namespace tools
} // namespace autopose

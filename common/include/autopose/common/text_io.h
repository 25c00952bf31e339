#pragma once

#include <functional>
#include <string>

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

} // namespace autopose

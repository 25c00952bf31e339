#pragma once

#include <string>

namespace autopose {

/** \brief Writes text (e.g. a correspondence list) whole or not at all: to a temporary file beside
  * path, then renamed over it, so that a failed write never leaves a truncated file.
  * \throws FileError naming the file when it cannot be written
  */
void
saveTextFile (const std::string& path, const std::string& text);

} // namespace autopose

#pragma once
// Frames or scans named on a command line, expanded into one ordered list of files.

#include <string>
#include <vector>

namespace autopose {
namespace tools {

/** \brief Expands the file arguments of a batch or sequence tool, in the order given, into files.
  * Each argument is one of:
  *  - a numbered pattern with one printf integer field, "scan_%04d.ply" or "f%d.pcd": every file of
  *    its folder that matches, in the order of the number (gaps allowed);
  *  - a glob with * ? or [...] (e.g. scans/s*.ply, POSIX glob): its matches in natural order (digit runs
  *    compared as numbers, so "s2" before "s10");
  *  - "@list.txt": a list file, one path a line (blank lines and lines starting with '#' skipped;
  *    relative paths are relative to the current folder, as on the command line);
  *  - anything else: one file, which must exist.
  * \throws InputError naming the argument (and the list file's line) when a pattern or glob matches
  *         nothing, a file is missing or not a regular file, a pattern has no or several fields, or
  *         one file comes twice (a frame posed twice would be written twice) */
std::vector<std::string>
expandFrameArguments (const std::vector<std::string>& arguments);

/** \brief True when the argument is a numbered pattern (one %d or %0Nd field). */
bool
isNumberedPattern (const std::string& argument);

/** \brief a before b in natural order: digit runs compared by value, the rest byte by byte. */
bool
naturalLess (const std::string& a, const std::string& b);

} // namespace tools
} // namespace autopose

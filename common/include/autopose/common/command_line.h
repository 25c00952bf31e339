#pragma once

#include <string>
#include <vector>

namespace autopose {

/** \brief The options a command-line tool accepts, so that a misspelt or unknown option is
  * reported instead of silently ignored (pcl::console's parse_argument skips what it does not
  * know). \ingroup common */
struct CommandLineOptions
{
  std::vector<std::string> with_value; ///< options followed by one value, e.g. "-k"
  std::vector<std::string> switches;   ///< options without a value, e.g. "-vis"
};

/** \brief The positional arguments: those that are neither an option nor an option's value.
  * A lone "-" counts as positional. */
std::vector<std::string>
positionalArguments (int argc, const char* const* argv, const CommandLineOptions& options);

/** \brief Checks every argument that starts with '-' against options.
  * \return an empty string when all are known and every option with a value has one; otherwise a
  * message naming the first bad argument and what would be right (the nearest known option when
  * one is close, e.g. "-sigma" for "-sigam"). "-h" and "--help" are always known.
  */
std::string
checkCommandLine (int argc, const char* const* argv, const CommandLineOptions& options);

/** \brief Checks, before any long work, that an output file can be written: its folder exists and
  * is writable, and path is not a folder.
  * \return an empty string when it can; otherwise a message naming path and what is wrong.
  */
std::string
checkOutputPath (const std::string& path);

} // namespace autopose

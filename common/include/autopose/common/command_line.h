#pragma once

#include <string>
#include <type_traits>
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
  * is writable, path is not a folder, and what is there now (if anything) is a regular file.
  * A symbolic link is refused, not followed: the write replaces the file by renaming a temporary
  * over it, which would replace the link itself (give the link's target instead).
  * \return an empty string when it can; otherwise a message naming path and what is wrong.
  */
std::string
checkOutputPath (const std::string& path);

/** \brief checkOutputPath for every output, plus: no output is one of the inputs (same file
  * identity, st_dev and st_ino, so "./a.ply", "a.ply" and a hard link are one file), and no two
  * outputs are the same file. Empty entries are skipped (an option not given).
  * \return an empty string when all can be written; otherwise a message naming the first problem */
std::string
checkOutputPaths (const std::vector<std::string>& outputs, const std::vector<std::string>& inputs);

/** \brief Checks, before any long work, that an input file exists, is a regular file and can be
  * read. \return an empty string when it can; otherwise a message naming what and path
  * \param[in] what what the file is for, e.g. "the -truth mesh" */
std::string
checkInputFile (const std::string& path, const std::string& what);

/** \brief Reads the value of option name (its last occurrence), parsed in full and range-checked:
  * "-n abc", "-n 1e3" (for an integer), "-n 99999999999", "-weld nan" or a value outside
  * [min, max] throw InputError naming the option, the value and the accepted range.
  * pcl::console::parse_argument keeps the default without a word in all these cases.
  * \param[in,out] value the option's value when given; left as it is (the default) otherwise
  * \return true when the option was given */
bool
parseIntegerOption (int argc, const char* const* argv, const std::string& name, long long& value, long long min,
                    long long max);

/** \brief As parseIntegerOption, for a real value (decimal or exponent form; NaN and infinities
  * are refused). */
bool
parseRealOption (int argc, const char* const* argv, const std::string& name, double& value, double min, double max);

/** \brief Reads option name's value as a list of count numbers separated by commas or spaces
  * (e.g. "-up 0,1,0"), each parsed in full, finite and in [min, max]: a wrong count, a number
  * that is not one ("0x"), NaN or one out of range throws InputError naming the option.
  * \param[out] values the numbers when given; left as they are otherwise
  * \return true when the option was given */
bool
parseRealListOption (int argc, const char* const* argv, const std::string& name, std::vector<double>& values,
                     std::size_t count, double min, double max);

/** \brief As parseRealListOption, for whole numbers (e.g. vertex indices "-extremities 1,2,3,4,5"). */
bool
parseIntegerListOption (int argc, const char* const* argv, const std::string& name, std::vector<long long>& values,
                        std::size_t count, long long min, long long max);

/** \brief parseIntegerOption / parseRealOption for any arithmetic type: the range is inclusive,
  * e.g. parseOption (argc, argv, "-n", n, 1, 16). */
template <typename T, typename Bound>
bool
parseOption (int argc, const char* const* argv, const std::string& name, T& value, Bound min, Bound max)
{
  static_assert (std::is_arithmetic<T>::value, "parseOption reads numbers");
  if constexpr (std::is_integral<T>::value) {
    long long v = static_cast<long long> (value);
    const bool given = parseIntegerOption (argc, argv, name, v, static_cast<long long> (min), static_cast<long long> (max));
    value = static_cast<T> (v);
    return given;
  }
  else {
    double v = static_cast<double> (value);
    const bool given = parseRealOption (argc, argv, name, v, static_cast<double> (min), static_cast<double> (max));
    value = static_cast<T> (v);
    return given;
  }
}

/** \brief Non-const argv overload (main's). */
template <typename T, typename Bound>
bool
parseOption (int argc, char** argv, const std::string& name, T& value, Bound min, Bound max)
{
  return parseOption (argc, const_cast<const char* const*> (argv), name, value, min, max);
}

/** \brief When fewer positional arguments than names were given: a sentence naming the missing
  * ones, e.g. "Missing the scan and out.txt (syntax: template scan out.txt [options]; see -h)."
  * \param[in] given the positional arguments (positionalArguments)
  * \param[in] names what each positional argument is, in order
  * \return an empty string when none is missing */
std::string
missingArgumentsMessage (const std::vector<std::string>& given, const std::vector<std::string>& names);

} // namespace autopose

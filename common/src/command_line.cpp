#include <autopose/common/command_line.h>
#include <autopose/common/exceptions.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <system_error>

namespace autopose {
namespace {

bool
contains (const std::vector<std::string>& list, const std::string& s)
{
  return std::find (list.begin (), list.end (), s) != list.end ();
}

// Optimal string alignment distance (edits, with adjacent swaps): small for typing slips.
std::size_t
editDistance (const std::string& a, const std::string& b)
{
  std::vector<std::vector<std::size_t>> d (a.size () + 1, std::vector<std::size_t> (b.size () + 1));
  for (std::size_t i = 0; i <= a.size (); ++i)
    d[i][0] = i;
  for (std::size_t j = 0; j <= b.size (); ++j)
    d[0][j] = j;
  for (std::size_t i = 1; i <= a.size (); ++i)
    for (std::size_t j = 1; j <= b.size (); ++j)
    {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min ({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min (d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size ()][b.size ()];
}

bool
isOption (const std::string& a)
{
  return a.size () > 1 && a[0] == '-';
}

} // namespace

std::vector<std::string>
positionalArguments (int argc, const char* const* argv, const CommandLineOptions& options)
{
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (!isOption (a))
      positional.push_back (a);
    else if (contains (options.with_value, a))
      ++i; // its value, which may itself start with '-' (a negative number)
  }
  return positional;
}

std::string
checkCommandLine (int argc, const char* const* argv, const CommandLineOptions& options)
{
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (!isOption (a) || a == "-h" || a == "--help" || contains (options.switches, a))
      continue;
    if (contains (options.with_value, a))
    {
      if (i + 1 >= argc)
        return "The option " + a + " needs a value after it.";
      ++i;
      continue;
    }
    std::string nearest;
    std::size_t best = 3; // at most two slips away, else no suggestion
    for (const auto* list : {&options.with_value, &options.switches})
      for (const std::string& known : *list)
      {
        const std::size_t d = editDistance (a, known);
        if (d < best)
        {
          best = d;
          nearest = known;
        }
      }
    std::string message = "Unknown option '" + a + "'";
    message += nearest.empty () ? std::string (" (see -h for the options).") : "; did you mean " + nearest + "? (see -h)";
    return message;
  }
  return std::string ();
}

namespace {

/** The value after the last occurrence of name, or nullptr when name is not given. */
const char*
optionValue (int argc, const char* const* argv, const std::string& name)
{
  const char* value = nullptr;
  for (int i = 1; i + 1 < argc; ++i)
    if (name == argv[i])
      value = argv[i + 1];
  for (int i = 1; i < argc; ++i)  // given last, without its value
    if (name == argv[i] && i + 1 == argc)
      throw InputError ("The option " + name + " needs a value after it.");
  return value;
}

std::string
rangeText (double min, double max, bool integer)
{
  std::ostringstream s;
  s.precision (integer ? 20 : 6);
  s << (integer ? "an integer" : "a number") << " in " << min << ".." << max;
  return s.str ();
}

std::string
rangeText (long long min, long long max)
{
  return "an integer in " + std::to_string (min) + ".." + std::to_string (max);
}

/** text as a whole number in [min, max] (the whole text), else InputError naming option name. */
long long
integerFromText (const std::string& name, const std::string& given, long long min, long long max)
{
  const char* text = given.c_str ();
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll (text, &end, 10);
  if (end == text || *end != '\0' || given.find_first_of (" \t") != std::string::npos) {
    const double as_real = std::strtod (text, &end);
    const bool real = end != text && *end == '\0';
    throw InputError ("The option " + name + " is '" + given + "': " +
                      (real && std::isfinite (as_real) ? "not a whole number written as one" : "not a number") +
                      "; give " + rangeText (min, max) + ".");
  }
  if (errno == ERANGE || v < min || v > max)
    throw InputError ("The option " + name + " is " + given + ", out of range; give " + rangeText (min, max) + ".");
  return v;
}

/** text as a finite number in [min, max] (the whole text), else InputError naming option name. */
double
realFromText (const std::string& name, const std::string& given, double min, double max)
{
  const char* text = given.c_str ();
  char* end = nullptr;
  const double v = std::strtod (text, &end);
  if (end == text || *end != '\0' || given.find_first_of (" \t") != std::string::npos)
    throw InputError ("The option " + name + " is '" + given + "': not a number; give " + rangeText (min, max, false) + ".");
  if (!std::isfinite (v))
    throw InputError ("The option " + name + " is " + given + ", not a finite number; give " + rangeText (min, max, false) + ".");
  if (v < min || v > max)
    throw InputError ("The option " + name + " is " + given + ", out of range; give " + rangeText (min, max, false) + ".");
  return v;
}

/** The numbers of a list value, separated by commas and/or white space; InputError unless there
  * are count of them and no piece between two commas is empty ("1,,2"). */
std::vector<std::string>
listItems (const std::string& name, const std::string& given, std::size_t count)
{
  std::vector<std::string> items;
  bool empty_piece = !given.empty () && given.back () == ',';
  std::istringstream pieces (given);
  for (std::string piece; std::getline (pieces, piece, ',');) {
    std::istringstream words (piece);
    const std::size_t before = items.size ();
    for (std::string word; words >> word;)
      items.push_back (word);
    empty_piece = empty_piece || items.size () == before;
  }
  if (empty_piece || items.size () != count)
    throw InputError ("The option " + name + " is '" + given + "': give " + std::to_string (count) +
                      " numbers separated by commas or spaces.");
  return items;
}

} // namespace

bool
parseIntegerOption (int argc, const char* const* argv, const std::string& name, long long& value, long long min,
                    long long max)
{
  const char* text = optionValue (argc, argv, name);
  if (!text)
    return false;
  value = integerFromText (name, text, min, max);
  return true;
}

bool
parseRealOption (int argc, const char* const* argv, const std::string& name, double& value, double min, double max)
{
  const char* text = optionValue (argc, argv, name);
  if (!text)
    return false;
  value = realFromText (name, text, min, max);
  return true;
}

bool
parseRealListOption (int argc, const char* const* argv, const std::string& name, std::vector<double>& values,
                     std::size_t count, double min, double max)
{
  const char* text = optionValue (argc, argv, name);
  if (!text)
    return false;
  std::vector<double> parsed;
  for (const std::string& item : listItems (name, text, count))
    parsed.push_back (realFromText (name, item, min, max));
  values = parsed;
  return true;
}

bool
parseIntegerListOption (int argc, const char* const* argv, const std::string& name, std::vector<long long>& values,
                        std::size_t count, long long min, long long max)
{
  const char* text = optionValue (argc, argv, name);
  if (!text)
    return false;
  std::vector<long long> parsed;
  for (const std::string& item : listItems (name, text, count))
    parsed.push_back (integerFromText (name, item, min, max));
  values = parsed;
  return true;
}

std::string
missingArgumentsMessage (const std::vector<std::string>& given, const std::vector<std::string>& names)
{
  if (given.size () >= names.size ())
    return std::string ();
  std::string missing, syntax;
  for (std::size_t i = 0; i < names.size (); ++i) {
    syntax += (i ? " " : "") + names[i];
    if (i < given.size ())
      continue;
    const bool last = i + 1 == names.size ();
    missing += (i == given.size () ? "" : last ? " and " : ", ") + names[i];
  }
  return "Missing " + missing + " (syntax: " + syntax + " [options]; options may come before or after the files; see -h).";
}

namespace {

/** Identity of an existing file (device, inode); false when it does not exist. */
bool
fileIdentity (const std::string& path, dev_t& dev, ino_t& ino)
{
  struct stat st;
  if (::stat (path.c_str (), &st) != 0)
    return false;
  dev = st.st_dev;
  ino = st.st_ino;
  return true;
}

} // namespace

std::string
checkOutputPath (const std::string& path)
{
  namespace fs = std::filesystem;
  if (path.empty ())
    return "The output file name is empty.";
  std::error_code ec;
  const fs::path p (path);
  if (fs::is_symlink (p, ec))
    return "The output '" + path + "' is a symbolic link; it is not replaced or followed: give the file it points to.";
  if (fs::is_directory (p, ec))
    return "The output '" + path + "' is a folder; give a file name.";
  if (fs::exists (p, ec) && !fs::is_regular_file (p, ec))
    return "The output '" + path + "' exists and is not a regular file (a device, pipe or socket); it is not replaced.";
  const fs::path folder = p.has_parent_path () ? p.parent_path () : fs::path (".");
  if (!fs::is_directory (folder, ec))
    return "The output '" + path + "' cannot be written: its folder '" + folder.string () + "' does not exist.";
  if (::access (folder.c_str (), W_OK) != 0)
    return "The output '" + path + "' cannot be written: its folder '" + folder.string () + "' is not writable.";
  if (fs::exists (p, ec) && ::access (p.c_str (), W_OK) != 0)
    return "The output '" + path + "' exists and is not writable.";
  return std::string ();
}

std::string
checkOutputPaths (const std::vector<std::string>& outputs, const std::vector<std::string>& inputs)
{
  namespace fs = std::filesystem;
  for (std::size_t i = 0; i < outputs.size (); ++i) {
    const std::string& out = outputs[i];
    if (out.empty ())
      continue;
    if (const std::string why = checkOutputPath (out); !why.empty ())
      return why;
    dev_t dev, in_dev;
    ino_t ino, in_ino;
    const bool exists = fileIdentity (out, dev, ino);
    for (const std::string& in : inputs)
      if (exists && !in.empty () && fileIdentity (in, in_dev, in_ino) && in_dev == dev && in_ino == ino)
        return "The output '" + out + "' is the input '" + in + "'; an input is never replaced: give another output name.";
    std::error_code ec;
    const fs::path absolute = fs::weakly_canonical (fs::absolute (out, ec), ec);
    for (std::size_t j = 0; j < i; ++j) {
      if (outputs[j].empty ())
        continue;
      const fs::path other = fs::weakly_canonical (fs::absolute (outputs[j], ec), ec);
      if (other == absolute)
        return "The outputs '" + outputs[j] + "' and '" + out + "' are the same file; give two names.";
    }
  }
  return std::string ();
}

std::string
checkInputFile (const std::string& path, const std::string& what)
{
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.empty ())
    return "No file name given for " + what + ".";
  if (!fs::exists (path, ec))
    return what + " '" + path + "': no such file.";
  if (!fs::is_regular_file (path, ec))
    return what + " '" + path + "': not a regular file (a folder?).";
  if (::access (path.c_str (), R_OK) != 0)
    return what + " '" + path + "': cannot be read (permissions?).";
  return std::string ();
}

} // namespace autopose

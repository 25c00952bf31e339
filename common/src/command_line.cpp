#include <autopose/common/command_line.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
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

std::string
checkOutputPath (const std::string& path)
{
  namespace fs = std::filesystem;
  if (path.empty ())
    return "The output file name is empty.";
  std::error_code ec;
  const fs::path p (path);
  if (fs::is_directory (p, ec))
    return "The output '" + path + "' is a folder; give a file name.";
  const fs::path folder = p.has_parent_path () ? p.parent_path () : fs::path (".");
  if (!fs::is_directory (folder, ec))
    return "The output '" + path + "' cannot be written: its folder '" + folder.string () + "' does not exist.";
  if (::access (folder.c_str (), W_OK) != 0)
    return "The output '" + path + "' cannot be written: its folder '" + folder.string () + "' is not writable.";
  if (fs::exists (p, ec) && ::access (p.c_str (), W_OK) != 0)
    return "The output '" + path + "' exists and is not writable.";
  return std::string ();
}

} // namespace autopose

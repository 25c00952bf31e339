#include "batch/frame_list.h"

#include <autopose/common/exceptions.h>

#include <glob.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>

namespace autopose {
namespace tools {
namespace {

namespace fs = std::filesystem;

/** Position and length of the one "%d" / "%0Nd" field; npos when there is none. Throws on two. */
std::pair<std::size_t, std::size_t>
numberField (const std::string& pattern)
{
  static const std::regex field ("%0?[0-9]*d");
  std::pair<std::size_t, std::size_t> found (std::string::npos, 0);
  for (auto it = std::sregex_iterator (pattern.begin (), pattern.end (), field); it != std::sregex_iterator (); ++it) {
    if (found.first != std::string::npos)
      throw InputError ("'" + pattern + "': a numbered pattern has one number field (e.g. scan_%04d.ply), this one has several");
    found = {static_cast<std::size_t> (it->position ()), static_cast<std::size_t> (it->length ())};
  }
  return found;
}

std::string
regexEscape (const std::string& text)
{
  static const std::string special = R"(\^$.|?*+()[]{})";
  std::string out;
  for (char c : text) {
    if (special.find (c) != std::string::npos)
      out += '\\';
    out += c;
  }
  return out;
}

void
expandPattern (const std::string& pattern, std::vector<std::string>& files)
{
  const auto [at, length] = numberField (pattern);
  const fs::path path (pattern);
  const std::string name = path.filename ().string ();
  if (name.find ('%') == std::string::npos)
    throw InputError ("'" + pattern + "': the number field must be in the file name, not in a folder");
  const fs::path folder = path.has_parent_path () ? path.parent_path () : fs::path (".");
  const std::size_t name_at = at - (pattern.size () - name.size ());
  const std::string width_text = pattern.substr (at + 1, length - 2);  // "04", "4", ""
  // A frame number has at most 18 digits (a long long); a wider field matches no file, and would build a huge regex.
  if (width_text.size () > 2 || (!width_text.empty () && std::stoi (width_text) > 18))
    throw InputError ("'" + pattern + "': the number field's width " + width_text +
                      " is too wide; a frame number has at most 18 digits (e.g. scan_%04d.ply)");
  const bool padded = !width_text.empty () && width_text[0] == '0';
  const int width = width_text.empty () ? 0 : std::stoi (width_text);
  // %04d matches exactly 4 digits (or more for numbers past 9999); %d any digits without a leading 0.
  const std::string digits = padded ? "([0-9]{" + std::to_string (width) + ",})" : "(0|[1-9][0-9]*)";
  const std::regex match (regexEscape (name.substr (0, name_at)) + digits + regexEscape (name.substr (name_at + length)));
  std::vector<std::pair<long long, std::string>> found;
  std::error_code ec;
  if (!fs::is_directory (folder, ec))
    throw InputError ("'" + pattern + "': no folder '" + folder.string () + "'");
  for (fs::directory_iterator it (folder, ec), end; !ec && it != end; it.increment (ec)) {
    std::smatch m;
    const std::string entry = it->path ().filename ().string ();
    if (!std::regex_match (entry, m, match) || !it->is_regular_file (ec))
      continue;
    if (padded && m[1].length () > width && m[1].str ()[0] == '0')
      continue;  // "00012" is not what %04d prints
    found.emplace_back (std::stoll (m[1].str ()), (path.has_parent_path () ? folder / entry : fs::path (entry)).string ());
  }
  if (found.empty ())
    throw InputError ("'" + pattern + "': no file in '" + folder.string () + "' matches this numbered pattern");
  std::sort (found.begin (), found.end ());
  for (const auto& f : found)
    files.push_back (f.second);
}

void
expandGlob (const std::string& argument, std::vector<std::string>& files)
{
  glob_t g{};
  const int rc = ::glob (argument.c_str (), GLOB_NOSORT, nullptr, &g);
  std::vector<std::string> found;
  std::error_code ec;
  for (std::size_t i = 0; rc == 0 && i < g.gl_pathc; ++i)
    if (fs::is_regular_file (g.gl_pathv[i], ec))
      found.emplace_back (g.gl_pathv[i]);
  ::globfree (&g);
  if (found.empty ())
    throw InputError ("'" + argument + "': no file matches this pattern (quote it so the shell does not expand it, "
                      "and check the folder)");
  std::sort (found.begin (), found.end (), naturalLess);
  files.insert (files.end (), found.begin (), found.end ());
}

void
addFile (const std::string& file, const std::string& where, std::vector<std::string>& files)
{
  std::error_code ec;
  if (!fs::exists (file, ec))
    throw InputError (where + "'" + file + "': no such file");
  if (!fs::is_regular_file (file, ec))
    throw InputError (where + "'" + file + "': not a regular file (a frame is one scan file)");
  files.push_back (file);
}

void
expandListFile (const std::string& list, std::vector<std::string>& files)
{
  std::ifstream in (list);
  if (!in)
    throw InputError ("'@" + list + "': cannot read the list file '" + list + "'");
  std::string line;
  for (int number = 1; std::getline (in, line); ++number) {
    const auto first = line.find_first_not_of (" \t\r");
    if (first == std::string::npos || line[first] == '#')
      continue;
    const auto last = line.find_last_not_of (" \t\r");
    addFile (line.substr (first, last - first + 1), list + " line " + std::to_string (number) + ": ", files);
  }
}

} // namespace

bool
isNumberedPattern (const std::string& argument)
{
  return numberField (argument).first != std::string::npos;
}

bool
naturalLess (const std::string& a, const std::string& b)
{
  std::size_t i = 0, j = 0;
  while (i < a.size () && j < b.size ()) {
    if (std::isdigit (static_cast<unsigned char> (a[i])) && std::isdigit (static_cast<unsigned char> (b[j]))) {
      std::size_t ie = i, je = j;
      while (ie < a.size () && std::isdigit (static_cast<unsigned char> (a[ie])))
        ++ie;
      while (je < b.size () && std::isdigit (static_cast<unsigned char> (b[je])))
        ++je;
      // Compare by value: strip leading zeros, then the longer run is larger, else lexically.
      std::size_t is = a.find_first_not_of ('0', i), js = b.find_first_not_of ('0', j);
      is = std::min (is, ie);
      js = std::min (js, je);
      if (ie - is != je - js)
        return ie - is < je - js;
      if (const int c = a.compare (is, ie - is, b, js, je - js); c != 0)
        return c < 0;
      if (ie - i != je - j)
        return ie - i < je - j;  // "01" before "001": fewer leading zeros first, a total order
      i = ie;
      j = je;
      continue;
    }
    if (a[i] != b[j])
      return static_cast<unsigned char> (a[i]) < static_cast<unsigned char> (b[j]);
    ++i;
    ++j;
  }
  return a.size () - i < b.size () - j;
}

std::vector<std::string>
expandFrameArguments (const std::vector<std::string>& arguments)
{
  std::vector<std::string> files;
  for (const std::string& argument : arguments) {
    if (argument.size () > 1 && argument[0] == '@')
      expandListFile (argument.substr (1), files);
    else if (isNumberedPattern (argument))
      expandPattern (argument, files);
    else if (argument.find_first_of ("*?[") != std::string::npos)
      expandGlob (argument, files);
    else
      addFile (argument, "", files);
  }
  std::set<std::string> seen;
  for (const std::string& file : files) {
    std::error_code ec;
    const fs::path canonical = fs::weakly_canonical (file, ec);
    if (!seen.insert (ec ? file : canonical.string ()).second)
      throw InputError ("'" + file + "' is given twice (by two arguments, or a pattern and a file): each scan once");
  }
  return files;
}

} // namespace tools
} // namespace autopose

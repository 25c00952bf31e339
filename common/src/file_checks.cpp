#include "file_checks.h"

#include <autopose/common/exceptions.h>
#include <autopose/common/text_io.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <system_error>

#include <filesystem>
#include <unistd.h>

namespace autopose {
namespace detail {

std::string
fileExtension (const std::string& path)
{
  std::string ext = std::filesystem::path (path).extension ().string ();
  if (!ext.empty () && ext[0] == '.')
    ext.erase (0, 1);
  std::transform (ext.begin (), ext.end (), ext.begin (),
                  [] (unsigned char c) { return static_cast<char> (std::tolower (c)); });
  return ext;
}

void
requireReadableFile (const std::string& path)
{
  std::error_code ec;
  const std::filesystem::path p (path);
  if (!std::filesystem::exists (p, ec))
    throw FileError ("'" + path + "': no such file");
  if (!std::filesystem::is_regular_file (p, ec))
    throw FileError ("'" + path + "': not a regular file (a folder?); give a mesh or cloud file");
  std::ifstream in (path, std::ios::binary);
  if (!in)
    throw FileError ("'" + path + "': cannot be opened for reading (permissions?)");
  if (std::filesystem::file_size (p, ec) == 0)
    throw FileError ("'" + path + "': the file is empty (0 bytes)");
}

std::uintmax_t
fileSize (const std::string& path)
{
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size (path, ec);
  return ec ? 0 : size;
}

namespace {
std::uintmax_t
plyTypeSize (const std::string& type)
{
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8")
    return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16")
    return 2;
  if (type == "int" || type == "uint" || type == "float" || type == "int32" || type == "uint32" ||
      type == "float32")
    return 4;
  if (type == "double" || type == "float64")
    return 8;
  return 0;
}
} // namespace

namespace {

/** A count in a header: digits only (no sign), at most max; throws FileError otherwise. */
std::uintmax_t
headerCount (const std::string& path, const std::string& key, const std::string& text, std::uintmax_t max)
{
  if (text.empty () || text.size () > 19 || text.find_first_not_of ("0123456789") != std::string::npos)
    throw FileError ("'" + path + "': its header's " + key + " is '" + text + "', not a count (a whole number >= 0)");
  const std::uintmax_t v = std::stoull (text);
  if (v > max)
    throw FileError ("'" + path + "': its header's " + key + " is " + text + ", more than the " + std::to_string (max) +
                     " a reader can hold");
  return v;
}

std::vector<std::string>
splitWords (const std::string& line)
{
  std::istringstream in (line);
  std::vector<std::string> words;
  for (std::string w; in >> w;)
    words.push_back (w);
  return words;
}

} // namespace

std::uintmax_t
minimumPLYSize (const std::string& path)
{
  // Only the header is read here (element counts and property types); the data is left to the
  // PLY readers of PCL and Assimp.
  constexpr std::uintmax_t max_count = 0x7fffffff;  // the readers index elements with int
  std::ifstream in (path, std::ios::binary);
  std::string line;
  if (!std::getline (in, line) || line.compare (0, 3, "ply") != 0)
    return 0;
  bool binary = false;
  std::uintmax_t total = 0, count = 0, elements = 0;
  std::size_t header_bytes = 0;
  while (std::getline (in, line) && (header_bytes += line.size () + 1) < (1u << 20)) {
    if (!line.empty () && line.back () == '\r')
      line.pop_back ();
    std::istringstream words (line);
    std::string key;
    words >> key;
    if (key == "format") {
      std::string format;
      words >> format;
      binary = format.compare (0, 6, "binary") == 0;
    }
    else if (key == "element") {
      std::string name, text;
      words >> name >> text;
      count = headerCount (path, "element " + name, text, max_count);
      elements += count;
    }
    else if (key == "property") {
      std::string type;
      words >> type;
      // Binary: each scalar's size (a list counts only its length field); ASCII: at least a
      // digit and a separator per value.
      if (type == "list") {
        std::string count_type;
        words >> count_type;
        total += count * (binary ? plyTypeSize (count_type) : 2);
      }
      else
        total += count * (binary ? plyTypeSize (type) : 2);
    }
    else if (key == "end_header")
      return static_cast<std::uintmax_t> (in.tellg ()) + total;
  }
  throw FileError ("'" + path + "': not a PLY file, or its header is cut: no end_header line");
}

void
requireSanePCDHeader (const std::string& path)
{
  constexpr std::uintmax_t max_points = 0x7fffffff;  // PCL indexes points with int
  std::ifstream in (path, std::ios::binary);
  std::string line, data;
  std::vector<std::string> fields, sizes, types, counts;
  std::uintmax_t width = 1, height = 1, points = 0;
  bool has_width = false, has_points = false;
  std::size_t header_bytes = 0;
  while (data.empty () && std::getline (in, line)) {
    header_bytes += line.size () + 1;
    if (header_bytes > (1u << 20))
      break;
    if (!line.empty () && line.back () == '\r')
      line.pop_back ();
    const std::vector<std::string> w = splitWords (line);
    if (w.empty () || w[0][0] == '#')
      continue;
    const std::vector<std::string> rest (w.begin () + 1, w.end ());
    if (w[0] == "FIELDS") fields = rest;
    else if (w[0] == "SIZE") sizes = rest;
    else if (w[0] == "TYPE") types = rest;
    else if (w[0] == "COUNT") counts = rest;
    else if (w[0] == "WIDTH" || w[0] == "HEIGHT" || w[0] == "POINTS") {
      const std::uintmax_t v = headerCount (path, w[0], rest.empty () ? "" : rest[0], max_points);
      if (w[0] == "WIDTH")
        width = v, has_width = true;
      else if (w[0] == "HEIGHT")
        height = v;
      else
        points = v, has_points = true;
    }
    else if (w[0] == "DATA")
    {
      if (rest.empty ())
        throw FileError ("'" + path + "': its header is cut: the DATA line has no value (ascii, binary or binary_compressed)");
      data = rest[0];
    }
  }
  if (data.empty () || !in)
    throw FileError ("'" + path + "': not a PCD file, or its header is cut: no complete DATA line");
  if (data != "ascii" && data != "binary" && data != "binary_compressed")
    throw FileError ("'" + path + "': its header's DATA is '" + data + "' (expected ascii, binary or binary_compressed)");
  if (fields.empty () || sizes.size () != fields.size () || types.size () != fields.size () ||
      (!counts.empty () && counts.size () != fields.size ()))
    throw FileError ("'" + path + "': malformed PCD header: FIELDS, SIZE, TYPE and COUNT must list as many entries (" +
                     std::to_string (fields.size ()) + ", " + std::to_string (sizes.size ()) + ", " +
                     std::to_string (types.size ()) + ", " + std::to_string (counts.size ()) + ")");
  std::uintmax_t point_step = 0, values = 0;
  for (std::size_t f = 0; f < fields.size (); ++f) {
    const std::uintmax_t size = headerCount (path, "SIZE of " + fields[f], sizes[f], 8);
    const std::uintmax_t count = counts.empty () ? 1 : headerCount (path, "COUNT of " + fields[f], counts[f], 1u << 20);
    if ((size != 1 && size != 2 && size != 4 && size != 8) || (types[f] != "I" && types[f] != "U" && types[f] != "F") ||
        (types[f] == "F" && size != 4 && size != 8))
      throw FileError ("'" + path + "': field '" + fields[f] + "' has SIZE " + sizes[f] + " and TYPE " + types[f] +
                       " (expected I or U of 1, 2, 4 or 8 bytes, or F of 4 or 8)");
    point_step += size * count;
    values += count;
  }
  if (!has_width && has_points)
    width = points;
  if (width * height > max_points)
    throw FileError ("'" + path + "': its header announces WIDTH x HEIGHT = " + std::to_string (width * height) +
                     " points, more than a reader can hold");
  if (has_points && has_width && points != width * height)
    throw FileError ("'" + path + "': its header announces POINTS " + std::to_string (points) + " but WIDTH x HEIGHT = " +
                     std::to_string (width * height));
  const std::uintmax_t n = width * height;
  const std::uintmax_t data_bytes = fileSize (path) - std::min<std::uintmax_t> (fileSize (path), static_cast<std::uintmax_t> (in.tellg ()));
  const std::string announced = std::to_string (n) + " points of " + std::to_string (point_step) + " bytes";
  if (data == "binary" && data_bytes < n * point_step)
    throw FileError ("'" + path + "': truncated binary PCD (" + std::to_string (data_bytes) + " bytes of data, its header announces " +
                     announced + " = " + std::to_string (n * point_step) + ")");
  if (data == "ascii" && data_bytes < n * values * 2)
    throw FileError ("'" + path + "': truncated or malformed ASCII PCD (" + std::to_string (data_bytes) +
                     " bytes of data cannot hold the " + std::to_string (n) + " points of " + std::to_string (values) +
                     " values its header announces)");
  if (data == "binary_compressed") {
    std::uint32_t sizes_of[2] = {0, 0};  // compressed, uncompressed
    if (!in.read (reinterpret_cast<char*> (sizes_of), sizeof (sizes_of)))
      throw FileError ("'" + path + "': truncated compressed PCD (no compressed-size record after DATA)");
    // LZF encodes at most 264 repeated bytes in 3 bytes (88:1); 100:1 leaves a margin.
    if (sizes_of[1] != n * point_step || sizes_of[0] > data_bytes - 8 ||
        static_cast<std::uintmax_t> (sizes_of[1]) > 100 * static_cast<std::uintmax_t> (sizes_of[0]) + 1024)
      throw FileError ("'" + path + "': malformed compressed PCD (its header announces " + announced + " = " +
                       std::to_string (n * point_step) + " bytes; the data claims " + std::to_string (sizes_of[1]) +
                       " bytes from " + std::to_string (sizes_of[0]) + " compressed, in a file of " +
                       std::to_string (fileSize (path)) + " bytes)");
  }
}

void
requireWholeOBJVertexLines (const std::string& path)
{
  std::ifstream in (path, std::ios::binary);
  std::string line;
  for (std::size_t number = 1; std::getline (in, line); ++number) {
    const std::vector<std::string> words = splitWords (line);
    if (!words.empty () && (words[0] == "v" || words[0] == "vn") && words.size () < 4)
      throw FileError ("'" + path + "': line " + std::to_string (number) + " ('" + line.substr (0, 60) +
                       "') has fewer than three coordinates (is the file cut?)");
  }
}

namespace {

/** An ASCII legacy cell list (the classic "n size" form: per cell its vertex count k >= 1, then k
  * point indices below points): exactly n cells of size values in all. VTK 9.1 reads past its
  * buffer when a cell's count disagrees with the list's size (a bit flipped in a count). */
void
requireConsistentASCIICells (std::istream& in, const std::string& path, const std::string& keyword, std::uintmax_t cells,
                             std::uintmax_t size, std::uintmax_t points)
{
  std::uintmax_t read = 0, cell = 0, left = 0;
  std::string word;
  while (cell < cells || left > 0) {
    if (!(in >> word))
      throw FileError ("'" + path + "': " + keyword + " ends after " + std::to_string (read) + " values, in cell " +
                       std::to_string (cell) + " of the " + std::to_string (cells) + " declared (" + std::to_string (size) +
                       " values): the file is cut or a cell's vertex count is wrong");
    if (read == 0 && word == "OFFSETS")
      return;  // the version-5 layout (offsets and connectivity arrays): VTK checks it
    char* end = nullptr;
    const unsigned long long value = std::strtoull (word.c_str (), &end, 10);
    if (end == word.c_str () || *end != '\0' || word[0] == '-')
      throw FileError ("'" + path + "': " + keyword + " value " + std::to_string (read + 1) + " is '" + word.substr (0, 20) +
                       "', not a count or point index");
    if (++read > size)
      throw FileError ("'" + path + "': " + keyword + " holds more than the " + std::to_string (size) +
                       " values its header declares (a cell's vertex count is wrong)");
    if (left > 0) {
      if (value >= points)
        throw FileError ("'" + path + "': " + keyword + " cell " + std::to_string (cell) + " names point " + std::to_string (value) +
                         "; the file has " + std::to_string (points));
      --left;
    }
    else if (value == 0)
      throw FileError ("'" + path + "': " + keyword + " cell " + std::to_string (cell + 1) + " has no vertex");
    else {
      left = value;
      ++cell;
    }
  }
  if (read != size)
    throw FileError ("'" + path + "': " + keyword + " holds " + std::to_string (read) + " values, its header declares " +
                     std::to_string (size) + " (a cell's vertex count is wrong)");
}

} // namespace

void
requireSaneVTKCounts (const std::string& path)
{
  std::ifstream in (path, std::ios::binary);
  std::string line;
  bool binary = false, pending = false;
  std::uintmax_t num_points = 0;
  const std::uintmax_t size = fileSize (path);
  for (int number = 1; (pending || std::getline (in, line)) && number < 100000; ++number) {
    pending = false;
    const std::vector<std::string> w = splitWords (line);
    if (w.empty ())
      continue;
    if (w[0] == "BINARY")
      binary = true;
    const bool points = w[0] == "POINTS";
    const bool cells = w[0] == "POLYGONS" || w[0] == "TRIANGLE_STRIPS" || w[0] == "LINES" || w[0] == "VERTICES";
    if (!points && !cells)
      continue;
    const std::uintmax_t count = headerCount (path, w[0], w.size () > 1 ? w[1] : "", 0x7fffffff);
    // Values that follow: 3 per point, or the cell list's total size; binary: 4 bytes at least.
    const std::uintmax_t values = points ? 3 * count : w.size () > 2 ? headerCount (path, w[0] + " size", w[2], 0xffffffff) : count;
    const std::uintmax_t rest = size - std::min<std::uintmax_t> (size, static_cast<std::uintmax_t> (in.tellg ()));
    if (values * (binary ? 4 : 2) > rest + 1)
      throw FileError ("'" + path + "': truncated VTK file: " + w[0] + " " + w[1] + " needs " + std::to_string (values) +
                       " values, more than the " + std::to_string (rest) + " bytes left can hold");
    if (binary)
      return;
    if (cells) {
      requireConsistentASCIICells (in, path, w[0], count, values, num_points > 0 ? num_points : UINTMAX_MAX);
      std::getline (in, line);  // the rest of the last cell's line
      continue;
    }
    // The points are what a cut file loses silently: in an ASCII file their values run up to the
    // next keyword line (then read as the next header).
    num_points = count;
    std::uintmax_t found = 0;
    while (found < values && std::getline (in, line)) {
      const std::vector<std::string> v = splitWords (line);
      if (!v.empty () && std::isalpha (static_cast<unsigned char> (v[0][0])) && v[0] != "nan" && v[0] != "inf") {
        pending = true;
        break;
      }
      found += v.size ();
    }
    if (found < values)
      throw FileError ("'" + path + "': truncated VTK file: POINTS " + w[1] + " needs " + std::to_string (values) +
                       " values, the file has " + std::to_string (found));
  }
}

void
requireCompleteOFF (const std::string& path)
{
  std::ifstream in (path, std::ios::binary);
  std::string line;
  std::vector<std::string> counts;
  bool keyword = false;
  std::uintmax_t lines = 0;
  while (std::getline (in, line)) {
    const std::size_t hash = line.find ('#');
    const std::vector<std::string> w = splitWords (hash == std::string::npos ? line : line.substr (0, hash));
    if (w.empty ())
      continue;
    if (!keyword) {
      keyword = true;
      const std::string& k = w[0];
      if (k.size () < 3 || k.compare (k.size () - 3, 3, "OFF") != 0 || k.find_first_of ("n4") != std::string::npos)
        return;  // not a plain OFF header (Assimp's own checks apply)
      counts.assign (w.begin () + 1, w.end ());
      continue;
    }
    if (counts.empty ()) {
      counts = w;
      continue;
    }
    ++lines;
  }
  if (counts.size () < 2)
    throw FileError ("'" + path + "': its OFF header is cut or malformed (no vertex and face counts)");
  const std::uintmax_t vertices = headerCount (path, "vertex count", counts[0], 0x7fffffff);
  const std::uintmax_t faces = headerCount (path, "face count", counts[1], 0x7fffffff);
  if (lines < vertices + faces)
    throw FileError ("'" + path + "': truncated OFF file: " + std::to_string (lines) + " data lines, its header announces " +
                     std::to_string (vertices) + " vertices and " + std::to_string (faces) + " faces");
}

void
writeAtomically (const std::string& path, const std::function<bool (const std::string&)>& write_temp)
{
  writeFilesAtomically ({{path, write_temp}});
}

} // namespace detail
} // namespace autopose

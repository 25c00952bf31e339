#include "file_checks.h"

#include <autopose/common/exceptions.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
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

std::uintmax_t
minimumBinaryPLYSize (const std::string& path)
{
  // Only the header is read here (element counts and property types); the data is left to the
  // PLY readers of PCL and Assimp.
  std::ifstream in (path, std::ios::binary);
  std::string line;
  if (!std::getline (in, line) || line.compare (0, 3, "ply") != 0)
    return 0;
  bool binary = false;
  std::uintmax_t total = 0, count = 0;
  while (std::getline (in, line)) {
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
      std::string name;
      words >> name >> count;
    }
    else if (key == "property") {
      std::string type;
      words >> type;
      if (type == "list") {
        std::string count_type;
        words >> count_type;
        total += count * plyTypeSize (count_type);
      }
      else
        total += count * plyTypeSize (type);
    }
    else if (key == "end_header") {
      if (!binary)
        return 0;
      return static_cast<std::uintmax_t> (in.tellg ()) + total;
    }
  }
  return 0;
}

void
writeAtomically (const std::string& path, const std::function<bool (const std::string&)>& write_temp)
{
  const std::string temp = path + ".tmp." + std::to_string (static_cast<long> (::getpid ()));
  bool ok = false;
  try {
    ok = write_temp (temp);
  }
  catch (...) {
    ok = false;
  }
  if (!ok) {
    std::remove (temp.c_str ());
    throw FileError ("'" + path + "': could not be written (is the folder there and writable?)");
  }
  if (std::rename (temp.c_str (), path.c_str ()) != 0) {
    std::remove (temp.c_str ());
    throw FileError ("'" + path + "': could not be written (rename of the temporary file failed)");
  }
}

} // namespace detail
} // namespace autopose

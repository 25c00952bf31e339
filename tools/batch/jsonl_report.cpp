#include "batch/jsonl_report.h"

#include <autopose/common/exceptions.h>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace autopose {
namespace tools {
namespace {

std::string
jsonNumber (double value)
{
  if (!std::isfinite (value))
    return "null";
  char text[32];
  std::snprintf (text, sizeof (text), "%.6g", value);
  return text;
}

} // namespace

std::string
jsonString (const std::string& text)
{
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char> (c) < 0x20) {
          char escaped[8];
          std::snprintf (escaped, sizeof (escaped), "\\u%04x", static_cast<unsigned> (static_cast<unsigned char> (c)));
          out += escaped;
        }
        else
          out += c;  // UTF-8 passes through as is
    }
  }
  return out + "\"";
}

std::string
reportLine (const ReportItem& item)
{
  std::string line = "{\"input\":" + jsonString (item.input) + ",\"output\":" + jsonString (item.output) +
                     ",\"status\":" + jsonString (item.status) + ",\"time_s\":" + jsonNumber (item.time_s) +
                     ",\"fit_mm\":" + jsonNumber (item.fit_mm) + ",\"confidence\":" + jsonNumber (item.confidence) +
                     ",\"warnings\":[";
  for (std::size_t i = 0; i < item.warnings.size (); ++i)
    line += (i ? "," : "") + jsonString (item.warnings[i]);
  line += "]";
  for (const auto& [key, value] : item.text_fields)
    line += "," + jsonString (key) + ":" + jsonString (value);
  for (const auto& [key, value] : item.number_fields)
    line += "," + jsonString (key) + ":" + jsonNumber (value);
  return line + "}\n";
}

JsonLinesReport::JsonLinesReport (const std::string& path) : path_ (path)
{
  fd_ = ::open (path.c_str (), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw FileError ("report '" + path + "': cannot be opened for appending (" + std::strerror (errno) +
                     "; is the folder there and writable?)");
  // A killed run can leave a last line without its newline: end it, so the next line stays whole.
  const int in = ::open (path.c_str (), O_RDONLY | O_CLOEXEC);
  char last = '\n';
  if (in >= 0) {
    const off_t size = ::lseek (in, 0, SEEK_END);
    if (size > 0 && ::pread (in, &last, 1, size - 1) != 1)
      last = '\n';
    ::close (in);
  }
  if (last != '\n' && ::write (fd_, "\n", 1) != 1) {
    ::close (fd_);
    throw FileError ("report '" + path + "': cannot be written (" + std::strerror (errno) + ")");
  }
}

JsonLinesReport::~JsonLinesReport ()
{
  if (fd_ >= 0)
    ::close (fd_);
}

void
JsonLinesReport::append (const ReportItem& item)
{
  const std::string line = reportLine (item);
  const ssize_t written = ::write (fd_, line.data (), line.size ());
  if (written != static_cast<ssize_t> (line.size ()))
    throw FileError ("report '" + path_ + "': a line could not be written (" +
                     (written < 0 ? std::string (std::strerror (errno)) : "short write: disk full?") + ")");
  ::fdatasync (fd_);
}

} // namespace tools
} // namespace autopose

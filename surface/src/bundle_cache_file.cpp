#include "bundle_cache_file.h"

#include <autopose/common/exceptions.h>

#include <pcl/console/print.h>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <thread>

namespace autopose {
namespace bundle_cache {
namespace {

namespace fs = std::filesystem;

/** A temporary lives for the seconds of one write; one older than this is a killed writer's. */
constexpr auto kStaleTemporaryAge = std::chrono::hours (1);

void
removeStaleTemporaries (const std::string& path)
{
  std::error_code ec;
  const fs::path p (path);
  const fs::path folder = p.has_parent_path () ? p.parent_path () : fs::path (".");
  const std::string prefix = p.filename ().string () + ".tmp.";
  const auto now = fs::file_time_type::clock::now ();
  for (fs::directory_iterator it (folder, ec), end; !ec && it != end; it.increment (ec)) {
    const std::string name = it->path ().filename ().string ();
    std::error_code time_ec;
    if (name.compare (0, prefix.size (), prefix) == 0 && now - it->last_write_time (time_ec) > kStaleTemporaryAge && !time_ec)
      fs::remove (it->path (), time_ec);
  }
}

bool
writeAll (int fd, const char* data, std::size_t size)
{
  while (size > 0) {
    const ssize_t n = ::write (fd, data, size);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
      return false;
    data += n;
    size -= static_cast<std::size_t> (n);
  }
  return true;
}

} // namespace

void
writeWhole (const std::string& path, const std::vector<std::pair<const char*, std::size_t>>& parts)
{
  removeStaleTemporaries (path);
  std::string temp = path + ".tmp.XXXXXX";
  const int fd = ::mkstemp (temp.data ());
  if (fd < 0)
    throw FileError ("[autopose::saveTemplateBundle] cannot write a temporary file beside '" + path + "' (" +
                     std::strerror (errno) + "; does the folder exist and is it writable?)");
  ::fchmod (fd, 0644);  // readable as any file the user writes (mkstemp makes it 0600)
  int error = 0;
  for (const auto& [data, size] : parts)
    if (error == 0 && !writeAll (fd, data, size))
      error = errno != 0 ? errno : ENOSPC;
  if (error == 0 && ::fsync (fd) != 0)  // the content on the disk before the name points to it
    error = errno;
  if (::close (fd) != 0 && error == 0)
    error = errno;
  if (error != 0) {
    ::unlink (temp.c_str ());
    throw FileError ("[autopose::saveTemplateBundle] writing '" + temp + "' failed (" + std::strerror (error) +
                     "; disk full?)");
  }
  if (std::rename (temp.c_str (), path.c_str ()) != 0) {
    ::unlink (temp.c_str ());
    throw FileError ("[autopose::saveTemplateBundle] cannot rename '" + temp + "' to '" + path + "'");
  }
}

BuildLock::BuildLock (const std::string& cache_path, double max_wait_s)
{
  const std::string lock_path = cache_path + ".lock";
  fd_ = ::open (lock_path.c_str (), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    return;  // an unwritable cache folder: saveTemplateBundle will say so
  const auto start = std::chrono::steady_clock::now ();
  while (::flock (fd_, LOCK_EX | LOCK_NB) != 0) {
    if (errno != EWOULDBLOCK && errno != EINTR)
      return;  // no locks on this file system (ENOLCK, EOPNOTSUPP...): build without
    if (!waited_)
      PCL_INFO ("[autopose::loadOrBuildTemplateBundle] another process is building this template's bundle (%s): "
                "waiting for it\n", lock_path.c_str ());
    waited_ = true;
    if (std::chrono::duration<double> (std::chrono::steady_clock::now () - start).count () > max_wait_s) {
      PCL_WARN ("[autopose::loadOrBuildTemplateBundle] waited %.0f s for %s: building without it\n", max_wait_s,
                lock_path.c_str ());
      return;
    }
    std::this_thread::sleep_for (std::chrono::milliseconds (100));
  }
  held_ = true;
}

BuildLock::~BuildLock ()
{
  if (fd_ >= 0)
    ::close (fd_);  // releases the flock
}

} // namespace bundle_cache
} // namespace autopose

#include <autopose/common/command_line.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/text_io.h>

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <system_error>

namespace autopose {
namespace {

std::string
temporaryName (const std::string& path)
{
  return path + ".tmp." + std::to_string (static_cast<long> (::getpid ()));
}

/** Removes "<path>.tmp.<pid>" files beside path whose process no longer runs (a killed write). */
void
removeStaleTemporaries (const std::string& path)
{
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path p (path);
  const fs::path folder = p.has_parent_path () ? p.parent_path () : fs::path (".");
  const std::string prefix = p.filename ().string () + ".tmp.";
  for (fs::directory_iterator it (folder, ec), end; !ec && it != end; it.increment (ec)) {
    const std::string name = it->path ().filename ().string ();
    if (name.size () <= prefix.size () || name.compare (0, prefix.size (), prefix) != 0)
      continue;
    const std::string digits = name.substr (prefix.size ());
    if (digits.find_first_not_of ("0123456789") != std::string::npos || digits.size () > 9)
      continue;
    const long pid = std::stol (digits);
    if (pid <= 0 || pid == static_cast<long> (::getpid ()))
      continue;
    if (::kill (static_cast<pid_t> (pid), 0) != 0 && errno == ESRCH && it->is_regular_file (ec))
      fs::remove (it->path (), ec);
  }
}

} // namespace

void
writeFilesAtomically (const std::vector<OutputWriter>& outputs)
{
  for (const OutputWriter& out : outputs)
    if (const std::string why = checkOutputPath (out.first); !why.empty ())
      throw FileError (why);
  std::vector<std::string> written;
  const auto removeWritten = [&written] {
    for (const std::string& temp : written)
      std::remove (temp.c_str ());
  };
  for (const OutputWriter& out : outputs) {
    removeStaleTemporaries (out.first);
    const std::string temp = temporaryName (out.first);
    bool ok = false;
    try {
      ok = out.second (temp);
    }
    catch (...) {
      ok = false;
    }
    written.push_back (temp);
    if (!ok) {
      removeWritten ();
      throw FileError ("'" + out.first + "': could not be written (is the folder there and writable? is the disk full?)" +
                       (outputs.size () > 1 ? "; none of the " + std::to_string (outputs.size ()) + " outputs was written" : ""));
    }
  }
  for (std::size_t i = 0; i < outputs.size (); ++i)
    if (std::rename (written[i].c_str (), outputs[i].first.c_str ()) != 0) {
      for (std::size_t j = i; j < written.size (); ++j)
        std::remove (written[j].c_str ());
      throw FileError ("'" + outputs[i].first + "': could not be written (rename of the temporary file failed)" +
                       (i > 0 ? "; " + std::to_string (i) + " of the " + std::to_string (outputs.size ()) +
                                    " outputs were already replaced" : ""));
    }
}

} // namespace autopose

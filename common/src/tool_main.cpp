#include <autopose/common/exceptions.h>
#include <autopose/common/tool_main.h>

#include <pcl/exceptions.h>

#include <cstdio>
#include <filesystem>
#include <new>
#include <stdexcept>
#include <string>

namespace autopose {
namespace {

void
report (const char* program, const std::string& sentence)
{
  const std::string name = program ? std::filesystem::path (program).filename ().string () : "autopose";
  std::fprintf (stderr, "%s: error: %s\n", name.c_str (), sentence.c_str ());
  std::fflush (stderr);
}

} // namespace

int
runToolMain (int argc, char** argv, const std::function<int (int, char**)>& body)
{
  const char* program = argc > 0 ? argv[0] : nullptr;
  try {
    return body (argc, argv);
  }
  catch (const InputError& e) {
    report (program, e.what ());
  }
  catch (const FileError& e) {
    report (program, e.what ());
  }
  catch (const pcl::PCLException& e) {
    // PCL's own exceptions prefix the message with its location ("func in file @ line : ").
    const std::string what = e.what ();
    const bool located = e.getFileName () || e.getFunctionName ();
    const std::size_t colon = what.compare (0, 2, ": ") == 0 ? 0 : located ? what.find (": ") : std::string::npos;
    report (program, colon != std::string::npos ? what.substr (colon + 2) : what);
  }
  catch (const std::bad_alloc&) {
    report (program, "out of memory: an input file or an option asks for more memory than this machine has "
                     "(a huge point count or -samples?); nothing was written");
  }
  catch (const std::length_error& e) {
    report (program, std::string ("a size is too large to hold (a count in an input file or an option; ") + e.what () +
                     "); nothing was written");
  }
  catch (const std::exception& e) {
    report (program, std::string ("internal error (please report it with the command line): ") + e.what ());
  }
  catch (...) {
    report (program, "internal error of an unknown kind (please report it with the command line)");
  }
  return 1;
}

} // namespace autopose

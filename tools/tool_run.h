#pragma once
// The shape of a tool's body: parse the command line, then do the work. Tools only.

#include <pcl/console/print.h>
#include <pcl/exceptions.h>

namespace autopose {
namespace tools {

/** A tool's parseArguments returns this when nothing stops the tool (no help asked, no bad
  * option): any other value is the exit code. */
constexpr int kGoOn = -1;

/** Parses the command line into Arguments (parse returns kGoOn or an exit code), then runs work on
  * them. A PCL exception from the work (InputError, FileError among them) is printed as its
  * message, exit 1; anything else reaches autopose::runToolMain, which main wraps around this.
  * \param[in] parse int (int argc, char** argv, Arguments&)
  * \param[in] work int (const Arguments&): the exit code */
template <typename Arguments, typename Parse, typename Work>
int
parseThenRun (int argc, char** argv, const Parse& parse, const Work& work)
{
  Arguments arguments;
  if (const int stop = parse (argc, argv, arguments); stop != kGoOn)
    return stop;
  try {
    return work (arguments);
  }
  catch (const pcl::PCLException& e) {
    pcl::console::print_error ("%s\n", e.what ());
    return 1;
  }
}

} // namespace tools
} // namespace autopose

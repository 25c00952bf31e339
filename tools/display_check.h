#pragma once
// Tools only: -vis and -screenshot need an X display; without one VTK aborts the process when the
// render window opens (after the long work). Checked first, with a message instead.

#include <pcl/console/print.h>

#include <cstdlib>

namespace autopose {
namespace tools {

/** False (and a message saying how to get one) when a view is wanted and there is no display. */
inline bool
displayAvailable (bool view_wanted)
{
  const char* display = std::getenv ("DISPLAY");
  if (!view_wanted || (display && *display))
    return true;
  pcl::console::print_error ("-vis/-screenshot need a display (DISPLAY is not set): run under xvfb-run -a, or leave "
                             "them out.\n");
  return false;
}

} // namespace tools
} // namespace autopose

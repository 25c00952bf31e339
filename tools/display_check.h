#pragma once
// Tools only: -vis and -screenshot need an X display; without one VTK aborts the process when the
// render window opens (after the long work). Checked first, with a message instead.

#include <pcl/console/print.h>

#include <cstdlib>

namespace autopose {
namespace tools {

/** A display to render on: DISPLAY set and not empty. */
inline bool
hasDisplay ()
{
  const char* display = std::getenv ("DISPLAY");
  return display && *display;
}

/** False (and a message saying how to get one) when a view is wanted and there is no display. */
inline bool
displayAvailable (bool view_wanted)
{
  if (!view_wanted || hasDisplay ())
    return true;
  pcl::console::print_error ("-vis/-screenshot need a display (DISPLAY is not set): run under xvfb-run -a, or leave "
                             "them out.\n");
  return false;
}

} // namespace tools
} // namespace autopose

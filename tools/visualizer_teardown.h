#pragma once
// Tools only (pcl_visualization is never linked into a library).

#include <pcl/visualization/pcl_visualizer.h>

#include <vtkLogger.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>

#if defined(__SANITIZE_ADDRESS__)
#include <dlfcn.h>
#include <link.h>

#include <cstring>
#include <string>
#include <vector>
#endif

namespace autopose {
namespace tools {

#if defined(__SANITIZE_ADDRESS__)
namespace detail {

inline int
collectDriDriver (dl_phdr_info* info, std::size_t, void* names)
{
  const char* name = info->dlpi_name;
  if (name && std::strstr (name, "/dri/") && std::strstr (name, "_dri.so"))
    static_cast<std::vector<std::string>*> (names)->emplace_back (name);
  return (0);
}

/** Sanitizer builds only: keeps Mesa's DRI driver mapped until exit. Closing the last window
  * closes the X display and dlclose()s the driver, whose globals still point to two 56-byte
  * blocks; LeakSanitizer then sees them unreferenced and cannot even name the module:
  *   Indirect leak of 56 byte(s) in 1 object(s) allocated from:
  *     #0 0x7fc0d9ab83b7 in __interceptor_calloc .../asan_malloc_linux.cpp:77
  *     #1 0x7fc0c358ecb3  (<unknown module>)      [= swrast_dri.so+0xb8ecb3, Mesa 22.3.6]
  * (a known false-positive class: leaks "in" dlclose()d libraries). The handle is kept. */
inline void
pinDriDrivers ()
{
  std::vector<std::string> names;
  dl_iterate_phdr (collectDriDriver, &names);  // no dlopen inside: it holds the loader lock
  for (const std::string& name : names)
    dlopen (name.c_str (), RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
}

} // namespace detail
#endif

/** \brief Keeps VTK's own warnings off the terminal; errors are still shown. VTK 9.1 logs a dozen
  * deprecation WARN lines (vtkOpenGLPolyDataMapper::SetVertexShaderCode ...) for the text actors
  * PCL 1.13 draws, which bury the tool's own output. Call before a viewer is created. */
inline void
quietVtkWarnings ()
{
  vtkLogger::SetStderrVerbosity (vtkLogger::VERBOSITY_ERROR);
}

/** \brief Breaks PCL 1.13's reference cycle so that the viewer's scene is freed with it (see
  * VisualizerTeardown); call it when the viewer will not be used again. */
inline void
releaseVisualizer (pcl::visualization::PCLVisualizer& viewer)
{
  vtkRenderWindow* window = viewer.getRenderWindow ();
  if (window && window->GetInteractor ())
    window->GetInteractor ()->SetInteractorStyle (nullptr);
#if defined(__SANITIZE_ADDRESS__)
  detail::pinDriDrivers ();
#endif
}

/** \brief Frees a PCLVisualizer's scene with the viewer (PCL 1.13 leaks it otherwise).
  *
  * PCL 1.13's PCLVisualizer leaves a reference cycle behind (PointCloudLibrary/pcl#2225): the
  * render window owns the interactor, the interactor owns PCL's interactor style, and the style
  * holds the render window and the cloud / shape actor maps. The viewer's destructor drops only
  * its own references, so the whole VTK scene outlives it; the sanitizer build reports it at exit
  * (LeakSanitizer, "Indirect leak of 2242460 byte(s) in 13 object(s) ... libvtkCommonCore",
  * ~6 MB in ~40k allocations for autopose_gps -screenshot). Detaching the style from the
  * interactor breaks the cycle; the viewer is not used after that. In sanitizer builds it also
  * keeps the GL driver loaded (detail::pinDriDrivers), so that freeing the scene does not turn
  * the driver's own static blocks into false leak reports.
  *
  * Declare it right after the viewer, so that it runs first on every way out of the scope (or
  * call releaseVisualizer for a viewer held by pointer):
  * \code
  * pcl::visualization::PCLVisualizer viewer ("name");
  * const autopose::tools::VisualizerTeardown teardown (viewer);
  * \endcode
  */
class VisualizerTeardown
{
public:
  explicit VisualizerTeardown (pcl::visualization::PCLVisualizer& viewer) : viewer_ (viewer) {}
  VisualizerTeardown (const VisualizerTeardown&) = delete;
  VisualizerTeardown&
  operator= (const VisualizerTeardown&) = delete;

  ~VisualizerTeardown () { releaseVisualizer (viewer_); }

private:
  pcl::visualization::PCLVisualizer& viewer_;
};

} // namespace tools
} // namespace autopose

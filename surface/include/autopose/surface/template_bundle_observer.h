#pragma once
// A progress hook for the template bundle build (buildTemplateBundle), kept out of
// template_bundle.h: a tool that wants a progress line installs an observer for the scope of the
// build, e.g. with autopose::Progress (common/progress.h):
//
//   autopose::Progress progress ("bundle build");
//   autopose::ScopedTemplateBundleObserver observe (
//       [&progress] (const std::string& step, int i, int n) { progress.stage (step, i, n); });
//   const auto bundle = autopose::loadOrBuildTemplateBundle (mesh, cache_path);
//
// The observer is per thread and nests (the previous one is restored when the guard ends).

#include <functional>
#include <string>

namespace autopose {

/** \brief Told as each step of a bundle build starts: its name ("control mesh", "volume", "mean
  * value weights"), its index from 1 and the number of steps. */
using TemplateBundleStepObserver = std::function<void (const std::string& step, int index, int count)>;

/** \brief Installs an observer of the bundle build on this thread while it lives.
  * \ingroup surface */
class ScopedTemplateBundleObserver
{
public:
  explicit ScopedTemplateBundleObserver (TemplateBundleStepObserver observer);
  ~ScopedTemplateBundleObserver ();
  ScopedTemplateBundleObserver (const ScopedTemplateBundleObserver&) = delete;
  ScopedTemplateBundleObserver& operator= (const ScopedTemplateBundleObserver&) = delete;

private:
  TemplateBundleStepObserver previous_;
};

/** \brief Tells this thread's observer, if any, that a build step starts (called by buildTemplateBundle). */
void
notifyTemplateBundleStep (const char* step, int index, int count);

} // namespace autopose

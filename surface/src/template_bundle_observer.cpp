#include <autopose/surface/template_bundle_observer.h>

#include <utility>

namespace autopose {

namespace {

TemplateBundleStepObserver&
currentObserver ()
{
  thread_local TemplateBundleStepObserver observer;
  return observer;
}

} // namespace

ScopedTemplateBundleObserver::ScopedTemplateBundleObserver (TemplateBundleStepObserver observer)
  : previous_ (std::exchange (currentObserver (), std::move (observer)))
{}

ScopedTemplateBundleObserver::~ScopedTemplateBundleObserver ()
{
  currentObserver () = std::move (previous_);
}

void
notifyTemplateBundleStep (const char* step, int index, int count)
{
  if (const TemplateBundleStepObserver& observer = currentObserver ())
    observer (step, index, count);
}

} // namespace autopose

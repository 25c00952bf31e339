#include "batch/batch_progress.h"

#include <cmath>
#include <filesystem>

namespace autopose {
namespace tools {

BatchRate
batchRate (std::size_t worked, double work_seconds, std::size_t remaining)
{
  BatchRate r;
  if (worked == 0)
    return r;
  r.seconds_per_item = work_seconds / static_cast<double> (worked);
  r.eta_s = r.seconds_per_item * static_cast<double> (remaining);
  return r;
}

std::string
batchStatusText (std::size_t done, std::size_t skipped, std::size_t total, const BatchRate& rate)
{
  std::string text = std::to_string (done) + "/" + std::to_string (total) + " done";
  if (skipped > 0)
    text += " (" + std::to_string (skipped) + " skipped)";
  char figures[96];
  if (rate.eta_s < 0.0)
    return text + ", ETA ?";
  const long eta = std::lround (rate.eta_s);
  if (eta >= 3600)
    std::snprintf (figures, sizeof (figures), ", %.1f s/item, ETA %ld:%02ld:%02ld", rate.seconds_per_item, eta / 3600,
                   eta / 60 % 60, eta % 60);
  else
    std::snprintf (figures, sizeof (figures), ", %.1f s/item, ETA %ld:%02ld", rate.seconds_per_item, eta / 60, eta % 60);
  return text + figures;
}

BatchProgress::BatchProgress (const std::string& task, std::size_t total, std::FILE* out, Progress::Mode mode)
  : progress_ (task, out, mode), total_ (total)
{}

void
BatchProgress::start (const std::string& item)
{
  item_start_ = progress_.elapsed ();
  // One forced line per item (Progress::stage): its name, position, and the run's figures so far.
  const std::size_t worked = done_ - skipped_;
  progress_.stage (std::filesystem::path (item).filename ().string () + " (" + std::to_string (done_ + 1) + "/" +
                   std::to_string (total_) + "): " +
                   batchStatusText (done_, skipped_, total_, batchRate (worked, work_seconds_, total_ - done_)));
}

void
BatchProgress::done (bool skipped)
{
  ++done_;
  if (skipped)
    ++skipped_;
  else
    work_seconds_ += progress_.elapsed () - item_start_;
}

void
BatchProgress::finish ()
{
  std::string summary = std::to_string (done_) + "/" + std::to_string (total_) + " done";
  if (skipped_ > 0)
    summary += " (" + std::to_string (skipped_) + " skipped)";
  progress_.finish (summary);  // Progress adds the elapsed time
}

} // namespace tools
} // namespace autopose

#pragma once
// Progress of a batch or a sequence over autopose::Progress: the item at hand, items done, the rate
// and the time left (one updating line on a terminal, plain lines in a log).
//
//   BatchProgress progress ("autopose_pose", files.size ());
//   for (file : files) { progress.start (file); ...; progress.done (skipped); }
//   progress.finish ();

#include <autopose/common/progress.h>

#include <cstddef>
#include <cstdio>
#include <string>

namespace autopose {
namespace tools {

/** \brief Rate and time left of a run: items done by work (not skipped) per second, and the
  * remaining items at that rate. */
struct BatchRate
{
  double seconds_per_item = 0.0;  ///< 0 until one item was worked on
  double eta_s = -1.0;            ///< seconds left; -1 when unknown (nothing worked on yet)
};

/** \brief The rate after worked items took work_seconds, with remaining items still to run.
  * Skipped items cost nothing and do not count. */
BatchRate
batchRate (std::size_t worked, double work_seconds, std::size_t remaining);

/** \brief "12/40 done (3 skipped), 4.2 s/item, ETA 1:57" (ETA h:mm:ss past an hour; "ETA ?" before
  * the first worked item). */
std::string
batchStatusText (std::size_t done, std::size_t skipped, std::size_t total, const BatchRate& rate);

/** \brief The progress line of a run of total items. */
class BatchProgress
{
public:
  /** \param[in] task the run's name, e.g. "batch" \param[in] total items to run (after selection) */
  BatchProgress (const std::string& task, std::size_t total, std::FILE* out = stderr,
                 Progress::Mode mode = Progress::Mode::automatic);

  /** The item at hand (its file name is shown). */
  void
  start (const std::string& item);

  /** The item at hand is finished; skipped: it was done by an earlier run (no work). */
  void
  done (bool skipped);

  /** The run ends: a summary line (items done, skipped; Progress adds the time). */
  void
  finish ();

  std::size_t
  doneCount () const
  {
    return done_;
  }

private:
  Progress progress_;
  std::size_t total_, done_ = 0, skipped_ = 0;
  double item_start_ = 0.0, work_seconds_ = 0.0;
};

} // namespace tools
} // namespace autopose

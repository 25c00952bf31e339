#pragma once
// Usage: a long piece of work makes one Progress and reports to it; the class decides how that is
// shown. On a terminal it is one line, rewritten in place (at most 10 times a second): the task,
// the current stage, the percentage or the iteration with its convergence measure, the elapsed
// time. When the stream is not a terminal (a log, a pipe, ctest) it writes plain lines instead: one
// when a stage starts, one at most every 10 s while it runs, one at the end, so logs stay short.
//
//   autopose::Progress progress ("posing");           // on stderr
//   progress.stage ("flow", 2, 3);                    // stage 2 of 3
//   for (int i = 0; i < n; ++i)
//     progress.iteration (i + 1, n, "energy change", delta);   // or progress.fraction (done / total)
//   progress.finish ("converged");                    // else the destructor says "done" (or
//                                                     // "stopped" when an exception unwinds it)
//
// Figures are formatted by the caller's measure name and value (%.3g); the elapsed time counts from
// construction. Not thread-safe: report from one thread.

#include <chrono>
#include <cstdio>
#include <string>

namespace autopose {

/** \brief Progress of one long task on a stream: an updating line on a terminal, plain lines otherwise.
  * \ingroup common */
class Progress
{
public:
  /** How the progress is shown. */
  enum class Mode
  {
    automatic,  ///< terminal line when the stream is a terminal, plain lines otherwise
    terminal,   ///< one line rewritten in place ('\r')
    plain,      ///< whole lines (a log)
    quiet       ///< nothing
  };

  /** \param[in] task what the whole work is, e.g. "bundle build" (printed first on every line)
    * \param[in] out the stream (stderr by default: stdout stays for results)
    * \param[in] mode automatic asks isatty; the environment variable AUTOPOSE_PROGRESS=plain|quiet
    *            overrides automatic (e.g. for a terminal recording) */
  explicit Progress (std::string task, std::FILE* out = stderr, Mode mode = Mode::automatic);
  ~Progress ();
  Progress (const Progress&) = delete;
  Progress& operator= (const Progress&) = delete;

  /** A new stage begins: index of count (count 0: unknown). Always shown. */
  void
  stage (const std::string& name, int index = 0, int count = 0);

  /** Share of the current stage done, 0..1; what: the item at hand (e.g. "walking"), shown after it. */
  void
  fraction (double done, const std::string& what = std::string ());

  /** Iteration i of at most max_iterations (0: no limit) with its convergence measure. */
  void
  iteration (int i, int max_iterations, const std::string& measure, double value);

  /** Before other output on the same terminal (a result row on stdout): blanks the terminal line
    * and puts the cursor at its start; the next report draws it again. Nothing in plain mode. */
  void
  clear ();

  /** The task ends; the summary (e.g. "converged after 41 iterations") is shown. Idempotent. */
  void
  finish (const std::string& summary = std::string ());

  /** The mode in use (automatic resolved). */
  Mode
  mode () const
  {
    return mode_;
  }

  /** Seconds since construction. */
  double
  elapsed () const;

private:
  void
  show (bool force);

  std::string task_;
  std::FILE* out_;
  Mode mode_;
  std::string stage_;   ///< "name (i/n)"
  std::string detail_;  ///< "45 %" or "iteration 12/200, energy change 0.0031"
  std::chrono::steady_clock::time_point start_, last_shown_;
  std::size_t last_width_ = 0;  ///< characters of the last terminal line (to blank its tail)
  bool finished_ = false;
  int exceptions_at_start_ = 0;  ///< std::uncaught_exceptions () at construction
};

} // namespace autopose

#include <autopose/common/progress.h>

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <unistd.h>

namespace autopose {

namespace {

/** Refresh period of the terminal line (10 Hz) and of the plain lines while a stage runs. */
constexpr double kTerminalPeriod = 0.1;
constexpr double kPlainPeriod = 10.0;

Progress::Mode
resolveMode (Progress::Mode mode, std::FILE* out)
{
  if (mode != Progress::Mode::automatic)
    return mode;
  if (const char* env = std::getenv ("AUTOPOSE_PROGRESS")) {
    const std::string value (env);
    if (value == "plain")
      return Progress::Mode::plain;
    if (value == "quiet")
      return Progress::Mode::quiet;
  }
  return out != nullptr && ::isatty (::fileno (out)) ? Progress::Mode::terminal : Progress::Mode::plain;
}

} // namespace

Progress::Progress (std::string task, std::FILE* out, Mode mode)
  : task_ (std::move (task))
  , out_ (out)
  , mode_ (resolveMode (mode, out))
  , start_ (std::chrono::steady_clock::now ())
  , last_shown_ (start_)
  , exceptions_at_start_ (std::uncaught_exceptions ())
{}

Progress::~Progress ()
{
  finish (std::uncaught_exceptions () > exceptions_at_start_ ? "stopped" : "done");
}

double
Progress::elapsed () const
{
  return std::chrono::duration<double> (std::chrono::steady_clock::now () - start_).count ();
}

void
Progress::stage (const std::string& name, int index, int count)
{
  stage_ = name;
  if (count > 0)
    stage_ += " (" + std::to_string (index) + "/" + std::to_string (count) + ")";
  detail_.clear ();
  show (true);
}

void
Progress::fraction (double done, const std::string& what)
{
  char text[32];
  std::snprintf (text, sizeof (text), "%.0f %%", 100.0 * std::clamp (done, 0.0, 1.0));
  detail_ = text;
  if (!what.empty ())
    detail_ += " (" + what + ")";
  show (false);
}

void
Progress::iteration (int i, int max_iterations, const std::string& measure, double value)
{
  char text[160];
  if (max_iterations > 0)
    std::snprintf (text, sizeof (text), "iteration %d/%d, %s %.3g", i, max_iterations, measure.c_str (), value);
  else
    std::snprintf (text, sizeof (text), "iteration %d, %s %.3g", i, measure.c_str (), value);
  detail_ = text;
  show (false);
}

void
Progress::finish (const std::string& summary)
{
  if (finished_)
    return;
  finished_ = true;
  stage_ = summary.empty () ? "done" : summary;
  detail_.clear ();
  show (true);
  if (mode_ == Mode::terminal)
    std::fputc ('\n', out_);
  if (mode_ != Mode::quiet)
    std::fflush (out_);
}

void
Progress::clear ()
{
  if (mode_ != Mode::terminal || out_ == nullptr || last_width_ == 0)
    return;
  std::fprintf (out_, "\r%s\r", std::string (last_width_, ' ').c_str ());
  last_width_ = 0;
  std::fflush (out_);
}

void
Progress::show (bool force)
{
  if (mode_ == Mode::quiet || out_ == nullptr)
    return;
  const auto now = std::chrono::steady_clock::now ();
  const double since_shown = std::chrono::duration<double> (now - last_shown_).count ();
  if (!force && since_shown < (mode_ == Mode::terminal ? kTerminalPeriod : kPlainPeriod))
    return;
  last_shown_ = now;
  std::string line = "[" + task_ + "] " + stage_;
  if (!detail_.empty ())
    line += ": " + detail_;
  char time[32];
  std::snprintf (time, sizeof (time), "  %.1f s", elapsed ());
  line += time;
  if (mode_ == Mode::terminal) {
    const std::size_t width = line.size ();
    // Blank what is left of a longer previous line.
    line.append (last_width_ > width ? last_width_ - width : 0, ' ');
    last_width_ = width;
    std::fprintf (out_, "\r%s", line.c_str ());
  }
  else
    std::fprintf (out_, "%s\n", line.c_str ());
  std::fflush (out_);
}

} // namespace autopose

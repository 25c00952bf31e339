// autopose::Progress: plain lines in a log (a stage start, the end; updates rate-limited), one
// rewritten line on a terminal, nothing when quiet.

#include <autopose/common/progress.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <thread>

namespace {

/** Everything written to a temporary stream by f (Progress&). */
template <typename F>
std::string
capture (autopose::Progress::Mode mode, F f)
{
  std::FILE* file = std::tmpfile ();
  try {
    autopose::Progress progress ("task", file, mode);
    f (progress);
  }
  catch (const std::runtime_error&) {
  }
  std::rewind (file);
  std::string text;
  for (int c = std::fgetc (file); c != EOF; c = std::fgetc (file))
    text += static_cast<char> (c);
  std::fclose (file);
  return text;
}

} // namespace

TEST (Progress, PlainLinesForAStageAndTheEndOnly)
{
  const std::string text = capture (autopose::Progress::Mode::plain, [] (autopose::Progress& p) {
    p.stage ("volume", 2, 3);
    for (int i = 1; i <= 1000; ++i)
      p.iteration (i, 1000, "energy change", 1.0 / i);  // well under 10 s: no line of its own
    p.finish ("converged");
  });
  EXPECT_EQ (std::count (text.begin (), text.end (), '\n'), 2) << text;
  EXPECT_EQ (text.find ('\r'), std::string::npos) << text;
  EXPECT_NE (text.find ("[task] volume (2/3)"), std::string::npos) << text;
  EXPECT_NE (text.find ("[task] converged"), std::string::npos) << text;
  EXPECT_NE (text.find (" s\n"), std::string::npos) << text;  // the elapsed time ends each line
}

TEST (Progress, TerminalRewritesOneLine)
{
  const std::string text = capture (autopose::Progress::Mode::terminal, [] (autopose::Progress& p) {
    p.stage ("a much longer first stage name");
    p.stage ("short");
    p.fraction (0.5);
  });  // finished by the destructor
  EXPECT_EQ (std::count (text.begin (), text.end (), '\n'), 1) << text;  // only the final newline
  EXPECT_EQ (text.back (), '\n');
  EXPECT_GE (std::count (text.begin (), text.end (), '\r'), 3) << text;
  // The shorter line blanks the tail of the longer one before it.
  const std::size_t short_line = text.find ("\r[task] short");
  ASSERT_NE (short_line, std::string::npos) << text;
  const std::size_t next = text.find ('\r', short_line + 1);
  const std::string line = text.substr (short_line + 1, next - short_line - 1);
  EXPECT_GE (line.size (), std::string ("[task] a much longer first stage name  0.0 s").size ()) << line;
}

TEST (Progress, FractionAndIterationTexts)
{
  // Terminal updates are shown at most every 0.1 s: each one waits that long.
  const auto wait = [] { std::this_thread::sleep_for (std::chrono::milliseconds (150)); };
  const std::string text = capture (autopose::Progress::Mode::terminal, [&] (autopose::Progress& p) {
    p.stage ("flow");
    wait ();
    p.fraction (1.7, "walking");  // clamped
    wait ();
    p.iteration (3, 0, "step", 0.5);
    wait ();
    p.iteration (4, 200, "energy change", 0.00123);
    p.finish ();
    p.finish ("twice");  // idempotent: no second end line
  });
  EXPECT_NE (text.find ("[task] flow: 100 % (walking)"), std::string::npos) << text;
  EXPECT_NE (text.find ("[task] flow: iteration 3, step 0.5"), std::string::npos) << text;
  EXPECT_NE (text.find ("[task] flow: iteration 4/200, energy change 0.00123"), std::string::npos) << text;
  EXPECT_NE (text.find ("[task] done"), std::string::npos) << text;
  EXPECT_EQ (text.find ("twice"), std::string::npos) << text;
}

TEST (Progress, TheEndSaysStoppedWhenAnExceptionLeavesTheWork)
{
  const std::string stopped = capture (autopose::Progress::Mode::plain, [] (autopose::Progress& p) {
    p.stage ("volume");
    throw std::runtime_error ("TetGen failed");
  });
  EXPECT_NE (stopped.find ("[task] stopped"), std::string::npos) << stopped;
  const std::string done = capture (autopose::Progress::Mode::plain, [] (autopose::Progress& p) { p.stage ("volume"); });
  EXPECT_NE (done.find ("[task] done"), std::string::npos) << done;
}

TEST (Progress, QuietWritesNothing)
{
  EXPECT_TRUE (capture (autopose::Progress::Mode::quiet, [] (autopose::Progress& p) {
                 p.stage ("x", 1, 2);
                 p.iteration (3, 0, "step", 0.5);
                 p.finish ("end");
               }).empty ());
}

TEST (Progress, ClearBlanksTheTerminalLineForOtherOutput)
{
  const std::string text = capture (autopose::Progress::Mode::terminal, [] (autopose::Progress& p) {
    p.stage ("case one", 1, 2);
    p.clear ();
  });
  // The stage line, then a carriage return, as many blanks as the line had and another carriage
  // return, so that the caller's next output starts on a clean line.
  const std::size_t start = text.find ("\r[task] case one (1/2)");
  ASSERT_NE (start, std::string::npos) << text;
  const std::size_t end = text.find ('\r', start + 1);
  ASSERT_NE (end, std::string::npos) << text;
  const std::size_t width = end - start - 1;
  const std::string blanked = "\r" + std::string (width, ' ') + "\r";
  EXPECT_EQ (text.compare (end, blanked.size (), blanked), 0) << text;
  // In a log, nothing.
  const std::string plain = capture (autopose::Progress::Mode::plain, [] (autopose::Progress& p) {
    p.stage ("case one", 1, 2);
    p.clear ();
  });
  EXPECT_EQ (plain.find ('\r'), std::string::npos) << plain;
}

// The batch helpers shared by autopose_pose and autopose_pose_sequence (tools/batch/): frame lists,
// -shard / -frames selection, skip-done, the JSON-lines report and the progress line.

#include "batch/batch_outputs.h"
#include "batch/batch_progress.h"
#include "batch/frame_list.h"
#include "batch/item_selection.h"
#include "batch/jsonl_report.h"

#include "test_helpers.h"

#include <autopose/common/exceptions.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>
#include <sys/wait.h>

namespace fs = std::filesystem;
using namespace autopose::tools;
using autopose::test::scratchDir;
using autopose::test::writeText;

namespace {

std::string
readAll (const std::string& path)
{
  std::ifstream in (path);
  std::stringstream s;
  s << in.rdbuf ();
  return s.str ();
}

/** The message of the InputError f throws ("" when it throws none). */
template <typename F>
std::string
inputError (F f)
{
  try {
    f ();
  }
  catch (const autopose::InputError& e) {
    return e.what ();
  }
  return std::string ();
}

} // namespace

TEST (FrameList, NumberedPatternInNumberOrderWithGaps)
{
  const std::string dir = scratchDir ("batch_helpers_pattern");
  for (int i : {10, 2, 0, 7})
  {
    char name[32];
    std::snprintf (name, sizeof (name), "/scan_%04d.ply", i);
    writeText (dir + name, "x");
  }
  writeText (dir + "/scan_12.ply", "x");       // not 4 digits: not the pattern's
  writeText (dir + "/scan_0003.pcd", "x");     // other extension
  const auto files = expandFrameArguments ({dir + "/scan_%04d.ply"});
  ASSERT_EQ (files.size (), 4u);
  EXPECT_EQ (fs::path (files[0]).filename (), "scan_0000.ply");
  EXPECT_EQ (fs::path (files[1]).filename (), "scan_0002.ply");
  EXPECT_EQ (fs::path (files[2]).filename (), "scan_0007.ply");
  EXPECT_EQ (fs::path (files[3]).filename (), "scan_0010.ply");
  // %d: unpadded numbers in value order (2 before 12)
  writeText (dir + "/f2.pcd", "x");
  writeText (dir + "/f12.pcd", "x");
  const auto plain = expandFrameArguments ({dir + "/f%d.pcd"});
  ASSERT_EQ (plain.size (), 2u);
  EXPECT_EQ (fs::path (plain[0]).filename (), "f2.pcd");
  EXPECT_NE (inputError ([&] { expandFrameArguments ({dir + "/none_%04d.ply"}); }).find ("no file"), std::string::npos);
  EXPECT_NE (inputError ([&] { expandFrameArguments ({dir + "/a%d_%d.ply"}); }).find ("several"), std::string::npos);
}

TEST (FrameList, GlobInNaturalOrderListFileAndPlainFiles)
{
  const std::string dir = scratchDir ("batch_helpers_glob");
  for (const char* name : {"s10.pcd", "s2.pcd", "s1.pcd", "notes.txt"})
    writeText (dir + "/" + name, "x");
  const auto files = expandFrameArguments ({dir + "/s*.pcd"});
  ASSERT_EQ (files.size (), 3u);
  EXPECT_EQ (fs::path (files[0]).filename (), "s1.pcd");
  EXPECT_EQ (fs::path (files[1]).filename (), "s2.pcd");
  EXPECT_EQ (fs::path (files[2]).filename (), "s10.pcd");
  writeText (dir + "/list.txt", "# scans\n" + dir + "/s10.pcd\n\n  " + dir + "/s1.pcd  \n");
  const auto listed = expandFrameArguments ({"@" + dir + "/list.txt", dir + "/s2.pcd"});
  ASSERT_EQ (listed.size (), 3u);
  EXPECT_EQ (fs::path (listed[0]).filename (), "s10.pcd");  // the list's order is kept
  EXPECT_EQ (fs::path (listed[1]).filename (), "s1.pcd");
  EXPECT_EQ (fs::path (listed[2]).filename (), "s2.pcd");
  writeText (dir + "/bad_list.txt", dir + "/s1.pcd\n" + dir + "/gone.pcd\n");
  EXPECT_NE (inputError ([&] { expandFrameArguments ({"@" + dir + "/bad_list.txt"}); }).find ("line 2"), std::string::npos);
  EXPECT_NE (inputError ([&] { expandFrameArguments ({dir + "/q*.pcd"}); }).find ("no file matches"), std::string::npos);
  EXPECT_NE (inputError ([&] { expandFrameArguments ({dir + "/gone.pcd"}); }).find ("no such file"), std::string::npos);
  EXPECT_NE (inputError ([&] { expandFrameArguments ({dir}); }).find ("not a regular file"), std::string::npos);
  EXPECT_NE (inputError ([&] { expandFrameArguments ({dir + "/s*.pcd", dir + "/s1.pcd"}); }).find ("twice"),
             std::string::npos);
}

TEST (FrameList, NaturalOrder)
{
  EXPECT_TRUE (naturalLess ("a2", "a10"));
  EXPECT_FALSE (naturalLess ("a10", "a2"));
  EXPECT_TRUE (naturalLess ("a", "a1"));
  EXPECT_TRUE (naturalLess ("a1b", "a1c"));
  EXPECT_TRUE (naturalLess ("a01", "a001") != naturalLess ("a001", "a01"));  // total: one before the other
  EXPECT_FALSE (naturalLess ("x", "x"));
}

TEST (ItemSelection, ShardsCoverTheRangeOnceInOrder)
{
  for (std::size_t n : {0u, 1u, 7u, 10u, 301u})
    for (int count : {1, 2, 3, 8})
    {
      const ItemRange all{5, 5 + n};
      std::size_t next = all.begin;
      for (int i = 1; i <= count; ++i)
      {
        const ItemRange c = shardOf (all, Shard{i, count});
        EXPECT_EQ (c.begin, next) << n << " items, shard " << i << "/" << count;
        EXPECT_LE (c.size (), n / count + 1);
        EXPECT_GE (c.size (), n / count);
        next = c.end;
      }
      EXPECT_EQ (next, all.end);
    }
}

TEST (ItemSelection, ParsesShardAndFramesWithClearErrors)
{
  const Shard s = parseShard ("2/8");
  EXPECT_EQ (s.index, 2);
  EXPECT_EQ (s.count, 8);
  for (const char* bad : {"0/4", "5/4", "1/0", "2", "a/b", "1/4x", "-1/4", ""})
    EXPECT_NE (inputError ([&] { parseShard (bad); }).find ("-shard"), std::string::npos) << bad;
  const ItemRange r = parseFrameRange ("3:7", 10);
  EXPECT_EQ (r.begin, 3u);
  EXPECT_EQ (r.end, 7u);
  EXPECT_EQ (parseFrameRange ("4:", 10).end, 10u);
  EXPECT_EQ (parseFrameRange (":2", 10).begin, 0u);
  EXPECT_EQ (parseFrameRange ("8:99", 10).end, 10u);  // clipped
  for (const char* bad : {"7:3", "10:", "3", "a:b", "-1:3", "5:5"})
    EXPECT_NE (inputError ([&] { parseFrameRange (bad, 10); }).find ("-frames"), std::string::npos) << bad;
}

TEST (ItemSelection, SequenceChunkOverlapStaysInTheRange)
{
  const ItemRange all{10, 40};  // -frames 10:40
  const SequenceChunk first = sequenceChunk (all, Shard{1, 3}, 4);
  EXPECT_EQ (first.kept.begin, 10u);
  EXPECT_EQ (first.overlap (), 0u);  // nothing before the selection
  const SequenceChunk second = sequenceChunk (all, Shard{2, 3}, 4);
  EXPECT_EQ (second.kept.begin, 20u);
  EXPECT_EQ (second.run_begin, 16u);
  EXPECT_EQ (second.overlap (), 4u);
  const SequenceChunk big = sequenceChunk (all, Shard{2, 3}, 100);
  EXPECT_EQ (big.run_begin, 10u);
}

TEST (BatchOutputs, NamesAndSkipDone)
{
  const std::string dir = scratchDir ("batch_helpers_outputs");
  const auto out = outputPathsIn (dir + "/out", {"a/s1.pcd", "b/s2.ply"}, ".ply");
  EXPECT_EQ (out[0], dir + "/out/s1.ply");
  EXPECT_EQ (out[1], dir + "/out/s2.ply");
  EXPECT_NE (inputError ([&] { outputPathsIn (dir, {"a/s1.pcd", "b/s1.ply"}, ".ply"); }).find ("same file name"),
             std::string::npos);
  makeOutputFolder (dir + "/out/deeper");
  EXPECT_TRUE (fs::is_directory (dir + "/out/deeper"));
  EXPECT_FALSE (outputsDone ({out[0]}));
  writeText (out[0], "ply");
  EXPECT_TRUE (outputsDone ({out[0]}));
  EXPECT_FALSE (outputsDone ({out[0], out[1]}));  // a set partly there is not done
  writeText (out[1], "");
  EXPECT_FALSE (outputsDone ({out[0], out[1]}));  // an empty file is not an output
  EXPECT_FALSE (outputsDone ({}));
  writeText (dir + "/file", "x");
  EXPECT_THROW (makeOutputFolder (dir + "/file"), autopose::FileError);
}

TEST (JsonLinesReport, LinesEscapedNullsAndAppendedAcrossRuns)
{
  ReportItem item;
  item.input = "dir/a \"b\".pcd";
  item.output = "out/a.ply";
  item.status = "refused";
  item.time_s = 1.5;
  item.warnings = {"line1\nline2\ttab\\", std::string ("bell\x07")};
  item.text_fields = {{"mode", "tracked"}};
  item.number_fields = {{"frame", 12}, {"jump", std::nan ("")}};
  EXPECT_EQ (reportLine (item),
             "{\"input\":\"dir/a \\\"b\\\".pcd\",\"output\":\"out/a.ply\",\"status\":\"refused\",\"time_s\":1.5,"
             "\"fit_mm\":null,\"confidence\":null,\"warnings\":[\"line1\\nline2\\ttab\\\\\",\"bell\\u0007\"],"
             "\"mode\":\"tracked\",\"frame\":12,\"jump\":null}\n");
  const std::string path = scratchDir ("batch_helpers_report") + "/report.jsonl";
  {
    JsonLinesReport report (path);
    report.append (item);
  }
  // A run killed mid-line leaves no '\n': the next run ends that line before its own.
  {
    std::ofstream torn (path, std::ios::app);
    torn << "{\"input\":\"torn";
  }
  {
    JsonLinesReport report (path);
    item.status = "posed";
    report.append (item);
  }
  const std::string text = readAll (path);
  std::vector<std::string> lines;
  std::istringstream in (text);
  for (std::string line; std::getline (in, line);)
    lines.push_back (line);
  ASSERT_EQ (lines.size (), 3u);
  EXPECT_EQ (lines[1], "{\"input\":\"torn");
  EXPECT_NE (lines[2].find ("\"status\":\"posed\""), std::string::npos);
  EXPECT_EQ (text.back (), '\n');
  EXPECT_THROW (JsonLinesReport (scratchDir ("batch_helpers_report") + "/no/such/report.jsonl"), autopose::FileError);
}

TEST (JsonLinesReport, ConcurrentProcessesAppendWholeLines)
{
  const std::string path = scratchDir ("batch_helpers_concurrent") + "/report.jsonl";
  constexpr int kProcesses = 4, kLines = 200;
  std::vector<pid_t> children;
  for (int p = 0; p < kProcesses; ++p)
  {
    const pid_t pid = ::fork ();
    ASSERT_GE (pid, 0);
    if (pid == 0)
    {
      JsonLinesReport report (path);
      ReportItem item;
      item.input = std::string (300, static_cast<char> ('a' + p));  // long lines: a torn write would show
      item.status = "posed";
      for (int i = 0; i < kLines; ++i)
        report.append (item);
      ::_exit (0);
    }
    children.push_back (pid);
  }
  for (pid_t pid : children)
  {
    int status = 0;
    ::waitpid (pid, &status, 0);
    EXPECT_TRUE (WIFEXITED (status) && WEXITSTATUS (status) == 0);
  }
  std::istringstream in (readAll (path));
  int count = 0;
  for (std::string line; std::getline (in, line); ++count)
  {
    ASSERT_EQ (line.rfind ("{\"input\":\"", 0), 0u) << "line " << count;
    const char c = line[10];
    EXPECT_EQ (line.substr (10, 300), std::string (300, c)) << "line " << count << " mixes two processes";
  }
  EXPECT_EQ (count, kProcesses * kLines);
}

TEST (BatchProgress, RateEtaAndText)
{
  EXPECT_LT (batchRate (0, 0.0, 10).eta_s, 0.0);
  const BatchRate r = batchRate (4, 10.0, 6);
  EXPECT_DOUBLE_EQ (r.seconds_per_item, 2.5);
  EXPECT_DOUBLE_EQ (r.eta_s, 15.0);
  EXPECT_EQ (batchStatusText (5, 1, 11, r), "5/11 done (1 skipped), 2.5 s/item, ETA 0:15");
  EXPECT_EQ (batchStatusText (0, 0, 3, BatchRate ()), "0/3 done, ETA ?");
  EXPECT_EQ (batchStatusText (1, 0, 2, batchRate (1, 4000.0, 1)), "1/2 done, 4000.0 s/item, ETA 1:06:40");
  std::FILE* file = std::tmpfile ();
  {
    BatchProgress progress ("batch", 2, file, autopose::Progress::Mode::plain);
    progress.start ("dir/a.pcd");
    progress.done (true);
    progress.start ("dir/b.pcd");
    progress.done (false);
    progress.finish ();
  }
  std::rewind (file);
  std::string text;
  for (int c = std::fgetc (file); c != EOF; c = std::fgetc (file))
    text += static_cast<char> (c);
  std::fclose (file);
  EXPECT_NE (text.find ("[batch] a.pcd (1/2): 0/2 done, ETA ?"), std::string::npos) << text;
  EXPECT_NE (text.find ("[batch] b.pcd (2/2): 1/2 done (1 skipped), ETA ?"), std::string::npos) << text;  // skips cost nothing
  EXPECT_NE (text.find ("[batch] 2/2 done (1 skipped)"), std::string::npos) << text;
}

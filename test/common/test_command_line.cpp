// Command-line checks shared by the tools: unknown options are reported, never silently ignored.

#include "test_helpers.h"

#include <autopose/common/command_line.h>

#include <gtest/gtest.h>

namespace {

const autopose::CommandLineOptions kOptions{{"-k", "-sigma", "-screenshot"}, {"-vis", "-rigid"}};

std::string
check (std::vector<const char*> args)
{
  args.insert (args.begin (), "tool");
  return autopose::checkCommandLine (static_cast<int> (args.size ()), args.data (), kOptions);
}

} // namespace

TEST (CommandLine, KnownOptionsPass)
{
  EXPECT_EQ (check ({"in.pcd", "-k", "2", "-vis", "out.ply", "-sigma", "-3"}), "");
  EXPECT_EQ (check ({"-h"}), "");
}

TEST (CommandLine, UnknownOptionIsNamedWithTheNearestKnownOne)
{
  const std::string m = check ({"in.pcd", "-sigam", "5", "out.ply"});
  EXPECT_NE (m.find ("'-sigam'"), std::string::npos) << m;
  EXPECT_NE (m.find ("-sigma"), std::string::npos) << m;
  const std::string far = check ({"-shape_weight", "3"});
  EXPECT_NE (far.find ("'-shape_weight'"), std::string::npos) << far;
  EXPECT_EQ (far.find ("did you mean"), std::string::npos) << far; // nothing close
}

TEST (CommandLine, MissingValueIsReported)
{
  const std::string m = check ({"in.pcd", "out.ply", "-k"});
  EXPECT_NE (m.find ("-k needs a value"), std::string::npos) << m;
}

TEST (CommandLine, PositionalArgumentsSkipOptionValues)
{
  std::vector<const char*> args{"tool", "a.ply", "-k", "-2", "b.pcd", "-vis", "c.ply"};
  const auto p = autopose::positionalArguments (static_cast<int> (args.size ()), args.data (), kOptions);
  ASSERT_EQ (p.size (), 3u);
  EXPECT_EQ (p[0], "a.ply");
  EXPECT_EQ (p[1], "b.pcd");
  EXPECT_EQ (p[2], "c.ply");
}

TEST (CommandLine, OutputPathChecks)
{
  const std::string dir = autopose::test::scratchDir ("command_line");
  EXPECT_EQ (autopose::checkOutputPath (dir + "/out.ply"), "");
  const std::string missing = autopose::checkOutputPath (dir + "/no_such_folder/out.ply");
  EXPECT_NE (missing.find ("does not exist"), std::string::npos) << missing;
  const std::string folder = autopose::checkOutputPath (dir);
  EXPECT_NE (folder.find ("is a folder"), std::string::npos) << folder;
  EXPECT_NE (autopose::checkOutputPath (""), "");
}

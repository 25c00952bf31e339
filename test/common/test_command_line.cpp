// Command-line checks shared by the tools: unknown options are reported, never silently ignored.

#include "test_helpers.h"

#include <autopose/common/command_line.h>
#include <autopose/common/exceptions.h>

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

namespace {

/** parseOption on "tool <option> <value>": the message of its InputError, or "" when accepted. */
template <typename T>
std::string
parseError (const char* option, const char* value, T& out, T min, T max)
{
  std::vector<const char*> args{"tool", "in.pcd", option, value, "out.ply"};
  try {
    autopose::parseOption (static_cast<int> (args.size ()), args.data (), option, out, min, max);
  }
  catch (const autopose::InputError& e) {
    return e.what ();
  }
  return "";
}

} // namespace

TEST (CommandLine, NumericOptionsParseInFullWithinTheirRange)
{
  int n = 3;
  EXPECT_EQ (parseError ("-n", "16", n, 1, 16), "");
  EXPECT_EQ (n, 16);
  EXPECT_EQ (parseError ("-n", "-2", n, -5, 5), "");
  EXPECT_EQ (n, -2);
  double s = 1.0;
  EXPECT_EQ (parseError ("-s", "2.5e-1", s, 0.0, 1.0), "");
  EXPECT_DOUBLE_EQ (s, 0.25);
  std::vector<const char*> none{"tool", "in.pcd"};
  int untouched = 7;
  EXPECT_FALSE (autopose::parseOption (2, none.data (), "-n", untouched, 1, 16));
  EXPECT_EQ (untouched, 7);  // the default stays when the option is not given
}

TEST (CommandLine, BadNumericValuesAreRefusedNamingTheOptionAndTheRange)
{
  int n = 3;
  for (const char* bad : {"abc", "12x", "", " 4", "0x10"}) {
    const std::string m = parseError ("-n", bad, n, 1, 16);
    EXPECT_NE (m.find ("The option -n is '"), std::string::npos) << bad << ": " << m;
    EXPECT_NE (m.find ("give an integer in 1..16"), std::string::npos) << m;
  }
  EXPECT_NE (parseError ("-n", "1e3", n, 1, 100000).find ("not a whole number"), std::string::npos);
  EXPECT_NE (parseError ("-n", "99999999999", n, 1, 16).find ("out of range"), std::string::npos);
  EXPECT_NE (parseError ("-n", "99999999999999999999999", n, 1, 16).find ("out of range"), std::string::npos);
  EXPECT_NE (parseError ("-n", "17", n, 1, 16).find ("-n is 17, out of range"), std::string::npos);
  EXPECT_EQ (n, 3);  // a refused value never lands
  double w = 0.0;
  EXPECT_NE (parseError ("-weld", "nan", w, 0.0, 1.0).find ("not a finite number"), std::string::npos);
  EXPECT_NE (parseError ("-weld", "inf", w, 0.0, 1.0).find ("not a finite number"), std::string::npos);
  EXPECT_NE (parseError ("-weld", "1e6", w, 0.0, 1.0).find ("-weld is 1e6, out of range"), std::string::npos);
  EXPECT_NE (parseError ("-weld", "abc", w, 0.0, 1.0).find ("not a number"), std::string::npos);
}

/** parseRealListOption on "tool -up <value>" with 3 numbers in [-1, 1]: its InputError's message, or "". */
std::string
listError (const char* value, std::vector<double>& out)
{
  std::vector<const char*> args{"tool", "-up", value, "out.ply"};
  try {
    autopose::parseRealListOption (static_cast<int> (args.size ()), args.data (), "-up", out, 3, -1.0, 1.0);
  }
  catch (const autopose::InputError& e) {
    return e.what ();
  }
  return "";
}

TEST (CommandLine, ListOptionsParseEveryNumberInFull)
{
  std::vector<double> up;
  EXPECT_EQ (listError ("0,1,0", up), "");
  EXPECT_EQ (up, (std::vector<double>{0.0, 1.0, 0.0}));
  EXPECT_EQ (listError ("0, -1 ,0.5", up), "");
  EXPECT_EQ (listError ("0 -1 0", up), "");
  EXPECT_EQ (up, (std::vector<double>{0.0, -1.0, 0.0}));
  const std::vector<double> kept = up;
  for (const char* wrong_count : {"0,1", "0,1,0,0", "0,,1", "0,1,0,", ",0,1,0", ""})
    EXPECT_NE (listError (wrong_count, up).find ("-up is '" + std::string (wrong_count) + "': give 3 numbers"), std::string::npos)
        << wrong_count;
  EXPECT_NE (listError ("0,1,0x", up).find ("-up is '0x': not a number"), std::string::npos);
  EXPECT_NE (listError ("0,nan,0", up).find ("not a finite number"), std::string::npos);
  EXPECT_NE (listError ("0,2,0", up).find ("-up is 2, out of range"), std::string::npos);
  EXPECT_EQ (up, kept);  // a refused list never lands
  std::vector<long long> ids;
  std::vector<const char*> args{"tool", "-extremities", "1,2,3,4,5.5"};
  EXPECT_THROW (autopose::parseIntegerListOption (3, args.data (), "-extremities", ids, 5, 0, 100), autopose::InputError);
  args[2] = "1,2,3,4,5";
  EXPECT_TRUE (autopose::parseIntegerListOption (3, args.data (), "-extremities", ids, 5, 0, 100));
  EXPECT_EQ (ids, (std::vector<long long>{1, 2, 3, 4, 5}));
}

TEST (CommandLine, MissingArgumentsAreNamed)
{
  EXPECT_EQ (autopose::missingArgumentsMessage ({"a", "b", "c"}, {"template", "scan", "out.txt"}), "");
  const std::string one = autopose::missingArgumentsMessage ({"a", "b"}, {"template", "scan", "out.txt"});
  EXPECT_EQ (one.find ("Missing out.txt (syntax: template scan out.txt"), 0u) << one;
  const std::string all = autopose::missingArgumentsMessage ({}, {"template", "scan", "out.txt"});
  EXPECT_EQ (all.find ("Missing template, scan and out.txt"), 0u) << all;
}

TEST (CommandLine, OutputsThatWouldDestroySomethingAreRefused)
{
  namespace fs = std::filesystem;
  const std::string dir = autopose::test::scratchDir ("command_line_outputs");
  autopose::test::writeText (dir + "/in.pcd", "x");
  EXPECT_EQ (autopose::checkOutputPaths ({dir + "/out.ply", "", dir + "/out.txt"}, {dir + "/in.pcd"}), "");
  EXPECT_NE (autopose::checkOutputPaths ({dir + "/./in.pcd"}, {dir + "/in.pcd"}).find ("is the input"), std::string::npos);
  fs::create_hard_link (dir + "/in.pcd", dir + "/hard.pcd");
  EXPECT_NE (autopose::checkOutputPaths ({dir + "/hard.pcd"}, {dir + "/in.pcd"}).find ("is the input"), std::string::npos);
  EXPECT_NE (autopose::checkOutputPaths ({dir + "/a.ply", dir + "/../command_line_outputs/a.ply"}, {}).find ("same file"),
             std::string::npos);
  fs::create_symlink ("in.pcd", dir + "/link.pcd");
  EXPECT_NE (autopose::checkOutputPath (dir + "/link.pcd").find ("symbolic link"), std::string::npos);
  EXPECT_NE (autopose::checkOutputPath ("/dev/null").find ("not a regular file"), std::string::npos);
  EXPECT_NE (autopose::checkInputFile (dir + "/none.ply", "The -truth mesh").find ("The -truth mesh '"), std::string::npos);
  EXPECT_EQ (autopose::checkInputFile (dir + "/in.pcd", "The scan"), "");
}

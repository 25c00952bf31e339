// Robustness of the command-line tools (issue 23), as a hostile user tries them: bad values for
// every numeric option of every tool, hostile input files, output paths that would destroy
// something. Each case asserts exit code 1, a message naming the problem, no output file and no
// stray temporary file. Usage: test_robustness_tools <folder of the autopose_* binaries>.

#include "robustness_inputs.h"
#include "tool_runs.h"
#include "../common/test_helpers.h"
#include "../common/tool_runner.h"

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

using namespace autopose::test;
namespace fs = std::filesystem;

namespace {

/** A scratch folder with a body cloud (body.pcd, body.xyz, body.txt) and mesh (body.ply). */
std::string
preparedDir (const std::string& name)
{
  const std::string dir = scratchDir (name);
  const pcl::PointCloud<pcl::PointXYZ> cloud = bodyCloud (3000);
  pcl::io::savePCDFileBinary (dir + "/body.pcd", cloud);
  writeAll (dir + "/body.xyz", xyzText (cloud));
  writeAll (dir + "/body.txt", xyzText (cloud));
  autopose::saveMeshPLY (dir + "/body.ply", bodyMesh ());
  return dir;
}

struct BadValue
{
  std::string value;
  std::string expected;  ///< in the message, beside the option's name
};

/** The bad values a numeric option must refuse: not a number, out of any range, NaN, for an
  * integer a real ("1e3"), for a real -1e300; plus one of a trailing letter, an empty string or a
  * negative huge value, rotated over the options (rotation keeps the suite quick). */
std::vector<BadValue>
badValues (bool integer, std::size_t rotation)
{
  std::vector<BadValue> v = {{"abc", "not a number"}, {"99999999999", "out of range"}, {"nan", integer ? "not a number" : "not a finite"},
                             integer ? BadValue {"1e3", "not a whole number"} : BadValue {"-1e300", "out of range"}};
  const BadValue rotated[] = {{"12x", "not a number"}, {"''", "not a number"}, {"-99999999999", "out of range"}};
  v.push_back (rotated[rotation % 3]);
  return v;
}

struct ToolOptions
{
  std::string tool;
  std::string files;                 ///< the positional arguments of a run that would work
  std::vector<std::string> outputs;  ///< files such a run writes
  std::vector<std::pair<std::string, bool>> options;  ///< numeric option, integer?
};

std::vector<ToolOptions>
everyNumericOption ()
{
  return {
      {"gps", "body.pcd out.pcd", {"out.pcd"},
       {{"-n", true}, {"-samples", true}, {"-max_points", true}, {"-k", true}, {"-radius_scale", false},
        {"-kernel_scale", false}, {"-cutoff", false}, {"-refuse", true}, {"-seed", true}}},
      {"correspond", "default body.pcd out.txt", {"out.txt"}, {{"-n", true}, {"-samples", true}}},
      {"pose", "default body.pcd out.ply", {"out.ply"},
       {{"-k", false}, {"-n", true}, {"-rounds", true}, {"-detail", true}, {"-anchor_points", true}, {"-scale", false},
        {"-samples", true}, {"-max_points", true}, {"-bone_stiffness", false}}},
      {"pose_sequence", "default body.pcd -o seq", {"seq"},
       {{"-reinit_every", true}, {"-overlap", true}, {"-k", false}, {"-max_points", true}}},
      {"template", "out.ply", {"out.ply"}, {{"-ascii", true}, {"-weld", false}}},
      {"control_mesh", "default prefix", {"prefix_control.ply", "prefix_tets.vtk", "prefix_bundle.bin"},
       {{"-faces", true}, {"-radius_edge", false}}},
      {"simulate", "out.pcd", {"out.pcd"},
       {{"-pose_seed", true}, {"-pose_amount", false}, {"-shape_seed", true}, {"-distance", false}, {"-points", true},
        {"-sigma", false}, {"-depth_noise", true}, {"-outliers", false}, {"-outlier_distance", false},
        {"-motion_seed", true}, {"-seed", true}, {"-frame", true}}},
      {"make_dataset", "dataset", {"dataset"}, {{"-points", true}, {"-random", true}, {"-hard", true}}},
  };
}

} // namespace

// Every numeric option of every tool, with every bad value: refused naming the option.
TEST (RobustnessTools, EveryNumericOptionRefusesBadValuesNamingIt)
{
  const std::string dir = preparedDir ("robustness_tool_options");
  int trials = 0;
  std::size_t rotation = 0;
  for (const ToolOptions& t : everyNumericOption ())
    for (const auto& [option, integer] : t.options)
      for (const BadValue& bad : badValues (integer, rotation++)) {
        expectRefused (t.tool, option + " " + bad.value + " " + t.files, {"The option " + option, bad.expected}, dir, t.outputs);
        ++trials;
      }
  EXPECT_GE (trials, 190);
}

// Options whose value is a list of numbers, a frame range, a shard or a numbered file pattern.
TEST (RobustnessTools, ListRangeAndPatternOptionsAreParsedInFull)
{
  const std::string dir = preparedDir ("robustness_tool_lists");
  const std::string correspond = "default body.pcd out.txt ";
  const std::vector<std::pair<std::string, std::vector<std::string>>> up_cases = {
      {"-up nan,0,1", {"The option -up", "not a finite"}}, {"-up 0,1,0x", {"The option -up", "'0x': not a number"}},
      {"-up 0,1", {"The option -up", "give 3 numbers"}},   {"-up 0,,1", {"The option -up", "give 3 numbers"}},
      {"-up 0,0,0", {"-up is a zero vector"}},             {"-up 1e400,0,0", {"The option -up", "not a finite"}},
      {"-extremities a,b,c,d,e", {"The option -extremities", "not a number"}},
      {"-extremities 1,2,3,4,5.5", {"The option -extremities", "not a whole number"}},
      {"-extremities -1,2,3,4,5", {"The option -extremities", "out of range"}},
      {"-extremities 1,2,3,4", {"The option -extremities", "give 5 numbers"}},
      {"-extremities 1,2,3,4,99999999", {"-extremities", "99999999 is not a vertex"}}};
  for (const auto& [args, expected] : up_cases)
    expectRefused ("correspond", correspond + args, expected, dir, {"out.txt"});
  // -motion: 12 finite numbers within 1e4 units (a translation of 1e300 wrote a cloud of infinities).
  const std::vector<std::pair<std::string, std::string>> motion_cases = {
      {"'1 0 0 1e300 0 1 0 0 0 0 1 0'", "out of range"}, {"'1 0 0 0 0 1 0 0 0 0 1 nan'", "not a finite"},
      {"'1 0 0 0 0 1 0 0 0 0 1 0 junk'", "give 12 numbers"}, {"randon", "none, random"}};
  for (const auto& [value, why] : motion_cases)
    expectRefused ("simulate", "out.pcd -points 500 -motion " + value, {"The option -motion", why}, dir,
                   {"out.pcd", "out_gt.txt"});
  expectRefused ("simulate", "out.pcd -points 50", {"The option -points is 50", "0 (every visible point)"}, dir,
                 {"out.pcd", "out_gt.txt"});
  // -frames a:b and -shard i/n of the batch (autopose_pose -o) and of autopose_pose_sequence.
  fs::copy_file (dir + "/body.pcd", dir + "/f_0001.pcd", fs::copy_options::overwrite_existing);
  fs::copy_file (dir + "/body.pcd", dir + "/f_0002.pcd", fs::copy_options::overwrite_existing);
  const std::vector<std::pair<std::string, std::string>> selections = {
      {"-frames 1:x", "-frames '1:x': expected a:b"},       {"-frames 99999999999999:1", "expected a:b"},
      {"-frames 5:9", "selects no frame of the 2"},          {"-frames nan", "expected a:b"},
      {"-shard 0/0", "-shard '0/0': expected i/n"},          {"-shard 1/999999999999", "expected i/n"},
      {"-shard abc", "expected i/n"},                        {"-shard 3/2", "expected i/n"}};
  for (const auto& [args, why] : selections) {
    expectRefused ("pose", "default f_0001.pcd f_0002.pcd -o batch " + args, {why}, dir, {"batch"});
    expectRefused ("pose_sequence", "default f_0001.pcd f_0002.pcd -o seq " + args, {why}, dir, {"seq"});
  }
  // A numbered pattern's width: 18 digits at most (a wider one built a regex past the library's limit).
  for (const std::string pattern : {"f_%099d.pcd", "f_%0999999999d.pcd", "f_%99999999999d.pcd"}) {
    expectRefused ("pose", "default " + pattern + " -o batch", {pattern, "too wide"}, dir, {"batch"});
    expectRefused ("pose_sequence", "default " + pattern + " -o seq", {pattern, "too wide"}, dir, {"seq"});
  }
}

// Hostile inputs through every tool that reads a cloud or a mesh.
TEST (RobustnessTools, HostileInputFilesAreRefusedNamingTheFile)
{
  const std::string dir = preparedDir ("robustness_tool_inputs");
  const std::vector<std::pair<std::string, std::string>> inputs = {
      {"huge_width.pcd", "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4000000000\nHEIGHT 1\nPOINTS 4000000000\nDATA binary\n"},
      {"negative.pcd", "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS -5\nDATA ascii\n1 2 3\n"},
      {"cut_header.pcd", "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA "},
      {"huge.ply", "ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\n"
                   "element face -5\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n"},
      {"far.xyz", xyzText (bodyCloud (3000)) + "1e30 0 0\n"},
      {"tiny.xyz", "1e-40 2e-40 0\n3e-40 1e-40 1e-40\n0 0 1e-40\n"},
  };
  for (const auto& [name, text] : inputs)
    writeAll (dir + "/" + name, text);
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"huge_width.pcd", "WIDTH is 4000000000"}, {"negative.pcd", "POINTS is '-5'"}, {"cut_header.pcd", "DATA line has no value"},
      {"huge.ply", "element vertex is 4000000000"}, {"far.xyz", "point 3000 at (1e+30"}, {"tiny.xyz", "units across"}};
  for (const auto& [name, why] : expected) {
    expectRefused ("gps", name + " out.pcd", {name, why}, dir, {"out.pcd"});
    expectRefused ("correspond", "default " + name + " out.txt", {name, why}, dir, {"out.txt"});
    expectRefused ("pose", "default " + name + " out.ply", {name, why}, dir, {"out.ply"});
  }
  // Meshes: the template readers.
  expectRefused ("template", "-i huge.ply out.ply", {"huge.ply", "element vertex is 4000000000"}, dir, {"out.ply"});
  expectRefused ("control_mesh", "huge.ply prefix", {"huge.ply", "element vertex is 4000000000"}, dir,
                 {"prefix_control.ply", "prefix_tets.vtk", "prefix_bundle.bin"});
  expectRefused ("pose", "huge.ply body.pcd out.ply", {"huge.ply"}, dir, {"out.ply"});
}

// Outputs that would destroy something, and sets of outputs that would be half written.
TEST (RobustnessTools, OutputPathHazardsAreRefusedBeforeAnyWork)
{
  const std::string dir = preparedDir ("robustness_tool_outputs");
  const std::string scan_before = readAll (dir + "/body.pcd");
  // The output is the input (by identity: a hard link counts).
  fs::create_hard_link (dir + "/body.pcd", dir + "/same.pcd");
  expectRefused ("gps", "body.pcd same.pcd", {"is the input"}, dir, {});
  expectRefused ("gps", "body.pcd out.pcd -points ./body.pcd", {"is the input"}, dir, {"out.pcd"});
  expectRefused ("correspond", "default body.pcd body.pcd", {"is the input"}, dir, {});
  expectRefused ("pose", "body.ply body.pcd body.ply", {"is the input"}, dir, {});
  expectRefused ("pose", "default body.pcd out.ply -corr body.pcd", {"is the input"}, dir, {"out.ply"});
  // The batch's and the sequence's report on a scan; refused before work, leaving no folder.
  fs::copy_file (dir + "/body.pcd", dir + "/f_0001.pcd", fs::copy_options::overwrite_existing);
  fs::copy_file (dir + "/body.pcd", dir + "/f_0002.pcd", fs::copy_options::overwrite_existing);
  expectRefused ("pose", "default f_0001.pcd f_0002.pcd -o batch -report f_0002.pcd", {"is the input"}, dir, {"batch"});
  expectRefused ("pose_sequence", "default f_0001.pcd f_0002.pcd -o seq -report f_0001.pcd", {"is the input"}, dir, {"seq"});
  expectRefused ("pose_sequence", "default f_0001.pcd f_0002.pcd -o seq -report ./f_0002.pcd", {"is the input"}, dir, {"seq"});
  EXPECT_EQ (readAll (dir + "/f_0001.pcd"), scan_before) << "a frame was replaced by the report";
  EXPECT_EQ (readAll (dir + "/f_0002.pcd"), scan_before) << "a frame was replaced by the report";
  expectRefused ("pose_sequence", "default f_0001.pcd -o body.pcd", {"-o 'body.pcd'", "not a folder"}, dir, {});
  EXPECT_EQ (readAll (dir + "/body.pcd"), scan_before) << "the input was modified";
  // Symbolic links and device nodes are not replaced.
  fs::create_symlink ("body.pcd", dir + "/link.pcd");
  expectRefused ("gps", "body.xyz link.pcd", {"symbolic link"}, dir, {});
  EXPECT_TRUE (fs::is_symlink (dir + "/link.pcd"));
  ASSERT_EQ (::mkfifo ((dir + "/fifo.pcd").c_str (), 0600), 0);
  expectRefused ("gps", "body.xyz fifo.pcd", {"not a regular file"}, dir, {});
  EXPECT_TRUE (fs::is_fifo (dir + "/fifo.pcd"));
  // Missing inputs and folders: refused before anything is written.
  expectRefused ("pose", "default body.pcd out.ply -truth missing.ply", {"missing.ply", "no such file"}, dir, {"out.ply"});
  expectRefused ("gps", "body.pcd out.pcd -points nofolder/p.pcd", {"nofolder", "does not exist"}, dir, {"out.pcd"});
  expectRefused ("control_mesh", "default nofolder/prefix", {"nofolder", "does not exist"}, dir, {});
  expectRefused ("gps", "body.pcd out.pcd -points out.pcd", {"same file"}, dir, {"out.pcd"});
  // Too few arguments: what is missing is named; options may come before the files.
  expectRefused ("correspond", "-n 30 default body.pcd", {"Missing out.txt"}, dir, {});
  expectRefused ("gps", "body.pcd", {"Missing out.pcd"}, dir, {});
  // A stale temporary of a dead process is removed by the next write of that output.
  writeAll (dir + "/out.pcd.tmp.999999999", "stale");
  writeAll (dir + "/out.pcd.tmp.1", "pid 1 runs: kept");
  const ToolRun ok = runTool ("gps", "-samples 0 -n 2 body.xyz out.pcd", dir);
  EXPECT_EQ (ok.exit_code, 0) << ok.output;
  EXPECT_TRUE (fs::exists (dir + "/out.pcd"));
  EXPECT_FALSE (fs::exists (dir + "/out.pcd.tmp.999999999"));
  EXPECT_TRUE (fs::exists (dir + "/out.pcd.tmp.1"));
  fs::remove (dir + "/out.pcd.tmp.1");
  // .txt clouds are read by autopose_gps as by loadCloud.
  const ToolRun txt = runTool ("gps", "-n 2 body.txt out.pcd", dir);
  EXPECT_EQ (txt.exit_code, 0) << txt.output;
}

int
main (int argc, char** argv)
{
  ::testing::InitGoogleTest (&argc, argv);
  if (!autopose::test::readToolArgument (argc, argv, "folder of the autopose_* tools", tool_dir))
    return 2;
  tool_dir = fs::absolute (tool_dir).string ();
  return RUN_ALL_TESTS ();
}

// The template bundle cache under concurrent processes (issue 24: GNU Parallel jobs or a Slurm
// array starting at once): two processes wanting the same missing bundle both get it and it is built
// once; a reader never sees a half-written file while another process rewrites it.

#include <gtest/gtest.h>

#include <autopose/surface/template_bundle.h>

#include "../common/synthetic_meshes.h"

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using autopose::TemplateBundle;
using autopose::TemplateBundleOptions;
using autopose::TemplateBundleTimings;
using autopose::TriangleMesh;

namespace {

std::string
scratch (const std::string& name)
{
  const fs::path dir = fs::path (AUTOPOSE_BINARY_DIR) / "test_scratch" / ("bundle_concurrent_" + name);
  fs::remove_all (dir);
  fs::create_directories (dir);
  return dir.string ();
}

TemplateBundleOptions
smallOptions ()
{
  TemplateBundleOptions o;
  o.control_faces = 400;
  o.verbose = false;
  return o;
}

/** Forks n children that start together (released by one pipe write) and run f (index); their
  * exit codes, in order. */
template <typename F>
std::vector<int>
runTogether (int n, F f)
{
  int go[2];
  if (::pipe (go) != 0)
    return {};
  std::vector<pid_t> children;
  for (int i = 0; i < n; ++i) {
    const pid_t pid = ::fork ();
    if (pid == 0) {
      ::close (go[1]);
      char c;
      const bool released = ::read (go[0], &c, 1) == 1;
      ::_exit (released ? f (i) : 2);
    }
    children.push_back (pid);
  }
  ::close (go[0]);
  const std::string release (static_cast<std::size_t> (n), 'x');
  const bool released = ::write (go[1], release.data (), release.size ()) == static_cast<ssize_t> (release.size ());
  ::close (go[1]);
  std::vector<int> codes;
  for (const pid_t pid : children) {
    int status = 0;
    ::waitpid (pid, &status, 0);
    codes.push_back (released && WIFEXITED (status) ? WEXITSTATUS (status) : -1);
  }
  return codes;
}

std::string
readText (const std::string& path)
{
  std::ifstream in (path);
  return std::string (std::istreambuf_iterator<char> (in), std::istreambuf_iterator<char> ());
}

} // namespace

TEST (TemplateBundleConcurrent, TwoProcessesAtOnceBothGetTheBundleBuiltOnce)
{
  const std::string dir = scratch ("two_builders");
  const std::string cache = dir + "/bundle.bin";
  const TriangleMesh t = autopose::test::icosphere (4);
  const std::vector<int> codes = runTogether (2, [&] (int i) {
    TemplateBundleTimings timings;
    std::string status;
    const TemplateBundle b = autopose::loadOrBuildTemplateBundle (t, cache, smallOptions (), &timings, &status);
    std::ofstream (dir + "/status_" + std::to_string (i) + ".txt") << status;
    const bool ok = b.weights.weights.rows () == t.numVertices () && b.control_mesh.numVertices () > 0 &&
                    b.weights.weights.cols () == b.control_mesh.numVertices ();
    return ok ? 0 : 1;
  });
  ASSERT_EQ (codes, (std::vector<int>{0, 0}));
  const std::string s0 = readText (dir + "/status_0.txt"), s1 = readText (dir + "/status_1.txt");
  // One built it; the other waited for it (or came after) and loaded it.
  EXPECT_EQ ((s0.rfind ("built", 0) == 0) + (s1.rfind ("built", 0) == 0), 1) << s0 << "\n" << s1;
  EXPECT_EQ ((s0.rfind ("loaded", 0) == 0) + (s1.rfind ("loaded", 0) == 0), 1) << s0 << "\n" << s1;
  // The cache holds the bundle a single process builds, bit for bit, and no temporary is left.
  TemplateBundle cached;
  std::string why;
  ASSERT_TRUE (autopose::loadTemplateBundle (cache, autopose::templateBundleKey (t, smallOptions ()), cached, &why)) << why;
  const TemplateBundle built = autopose::buildTemplateBundle (t, smallOptions ());
  EXPECT_TRUE (cached.control_mesh.vertices == built.control_mesh.vertices);
  EXPECT_TRUE (cached.volume.tetrahedra == built.volume.tetrahedra);
  EXPECT_TRUE (cached.weights.weights == built.weights.weights);
  for (const auto& entry : fs::directory_iterator (dir))
    EXPECT_EQ (entry.path ().filename ().string ().find (".tmp."), std::string::npos) << entry.path ();
}

TEST (TemplateBundleConcurrent, ReaderNeverSeesAHalfWrittenBundle)
{
  const std::string dir = scratch ("reader_writer");
  const std::string cache = dir + "/bundle.bin";
  const TriangleMesh t = autopose::test::icosphere (3);
  const std::uint64_t key = autopose::templateBundleKey (t, smallOptions ());
  const TemplateBundle b = autopose::buildTemplateBundle (t, smallOptions ());
  autopose::saveTemplateBundle (cache, b, key);
  // A writer rewrites the cache 20 times while a reader loads it 20 times; every load must find a
  // whole, valid bundle (the old file or the new one, never a mix).
  constexpr int kRounds = 20;
  const std::vector<int> codes = runTogether (2, [&] (int i) {
    for (int round = 0; round < kRounds; ++round) {
      if (i == 0) {
        autopose::saveTemplateBundle (cache, b, key);
        continue;
      }
      TemplateBundle read;
      std::string why;
      if (!autopose::loadTemplateBundle (cache, key, read, &why) || !(read.weights.weights == b.weights.weights)) {
        std::ofstream (dir + "/reader_failure.txt") << "round " << round << ": " << why;
        return 1;
      }
    }
    return 0;
  });
  EXPECT_EQ (codes, (std::vector<int>{0, 0})) << readText (dir + "/reader_failure.txt");
}

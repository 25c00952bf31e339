// main() of every GoogleTest executable without its own: gtest_main's, with the exit code of
// suiteExitCode (a skipped test makes ctest report the executable as skipped, not passed).

#include "shared_data.h"

int
main (int argc, char** argv)
{
  testing::InitGoogleTest (&argc, argv);
  return autopose::test::suiteExitCode (RUN_ALL_TESTS ());
}

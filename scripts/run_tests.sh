#!/usr/bin/env bash
# README command (b): install every dependency, build, and run the whole test suite.
# Usage: bash scripts/run_tests.sh [build-dir]
# Environment: AUTOPOSE_SANITIZE=ON builds with ASan+UBSan; AUTOPOSE_REQUIRE_DATA=1 makes a missing
# shared data folder (../shared/data, research-only) a failure instead of a skip; AUTOPOSE_DATA_DIR
# points the tests at another data folder at run time; AUTOPOSE_EXPECT_SKIPS=1 (CI's second run)
# fails the run unless some tests were skipped.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
bash "$here/scripts/install_deps.sh"
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DAUTOPOSE_SANITIZE="${AUTOPOSE_SANITIZE:-OFF}"
cmake --build "$build" --parallel "$(nproc)"
# Off-screen rendering tests need an X server; Xvfb stands in when there is no display.
runner=()
if [ -z "${DISPLAY:-}" ]; then runner=(xvfb-run -a -s "-screen 0 1280x1024x24"); fi
cd "$build"
log="$build/Testing/run_tests.log"
mkdir -p "$(dirname "$log")"
set +e
"${runner[@]}" ctest --output-on-failure --parallel "$(nproc)" --timeout 900 2>&1 | tee "$log"
rc=${PIPESTATUS[0]}
set -e
skipped=$(grep -c '(Skipped)$' "$log" || true)
if [ "$skipped" -gt 0 ]; then
  data_dir="${AUTOPOSE_DATA_DIR:-$(sed -n 's/^AUTOPOSE_DATA_DIR:PATH=//p' "$build/CMakeCache.txt")}"
  echo "[run_tests] $skipped tests skipped (listed above): the tests that read the shared data folder"
  echo "            $data_dir skip when it is missing (research-only scans; AUTOPOSE_REQUIRE_DATA=1 fails them instead)"
fi
if [ "${AUTOPOSE_EXPECT_SKIPS:-0}" = "1" ] && [ "$skipped" -eq 0 ]; then
  echo "[run_tests] AUTOPOSE_EXPECT_SKIPS=1 but no test was skipped: a test read the hidden data folder?" >&2
  exit 1
fi
exit "$rc"

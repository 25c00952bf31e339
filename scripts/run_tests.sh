#!/usr/bin/env bash
# README command (b): install every dependency, build, and run the whole test suite.
# Usage: bash scripts/run_tests.sh [build-dir]      (env: AUTOPOSE_SANITIZE=ON for ASan+UBSan)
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
"${runner[@]}" ctest --output-on-failure --parallel "$(nproc)" --timeout 900

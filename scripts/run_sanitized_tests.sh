#!/usr/bin/env bash
# Builds the readers' and the robustness tests with AddressSanitizer + UndefinedBehaviorSanitizer
# into build-asan/ and runs them (issue 23). Only the targets these tests need are built, one
# compile at a time under nice: a sanitized object compiles 1-2 min on a shared 2-core machine.
# Usage: bash scripts/run_sanitized_tests.sh [build-dir]
# Environment: AUTOPOSE_SANITIZE_TOOLS=1 adds test_robustness_tools (it builds every tool: hours
# at -j1); AUTOPOSE_SANITIZE_JOBS=N compiles N objects at once (default 1).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build-asan}"
jobs="${AUTOPOSE_SANITIZE_JOBS:-1}"
# The readers' unit tests, the robustness suite's reader part and the bounded fuzzer (1 s/reader).
tests=(test_cloud_io test_mesh_io test_robustness_readers)
targets=("${tests[@]}" autopose_benchmark_robustness)
regex="test_cloud_io|test_mesh_io|test_robustness_readers|fuzz_readers_bounded"
if [ "${AUTOPOSE_SANITIZE_TOOLS:-0}" = "1" ]; then
  targets+=(test_robustness_tools)
  regex="$regex|test_robustness_tools"
fi
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAUTOPOSE_SANITIZE=ON >/dev/null
nice ninja -C "$build" -j"$jobs" "${targets[@]}"
cd "$build"
# halt_on_error: the first report fails the test; UBSan prints a stack for every finding.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
nice ctest --output-on-failure -R "^($regex)\$"

#!/usr/bin/env bash
# Builds the readers' and the robustness tests with AddressSanitizer + UndefinedBehaviorSanitizer
# into build-asan/ and runs them (issue 23). Only the targets these tests need are built, one
# compile at a time under nice: a sanitized object compiles 1-5 min on a shared 2-core machine.
# Usage: bash scripts/run_sanitized_tests.sh [build-dir]
# Environment: AUTOPOSE_SANITIZE_TOOLS=1 adds the tools test_robustness_tools runs (gps, correspond,
# pose, template, control_mesh, simulate, make_dataset: their libraries are the long part, about
# 100 objects, hours at -j1), test_robustness_tools and the tools' quick tests (refusals, help,
# small runs); AUTOPOSE_SANITIZE_TOOLS=light only the three without the registration library (gps,
# simulate, make_dataset: about 20 objects) and their quick tests; AUTOPOSE_SANITIZE_TOOLS=hybrid
# every tool, with everything sanitized but the registration library, which is linked from a
# Release build (AUTOPOSE_RELEASE_BUILD, default build/, same sources): its 27 objects are most of
# the full build's hours; the tools' own code, the readers, option parsing and output writing
# (autopose_common), features, surface, simulation and the batch helpers are sanitized. It runs
# the Release test_robustness_tools and test_robustness_bodies drivers on these tools, and the
# tools' quick tests.
# AUTOPOSE_SANITIZE_JOBS=N compiles N objects at once (default 1).
# A finding fails the run, also where a test expects a non-zero exit (a refusal, WILL_FAIL) or the
# tools run as the tests' children: a report's exit code is 86, which no tool uses; ASan and LSan
# reports are written to <build>/sanitizer_reports/, and UBSan's (which ignore log_path in GCC's
# combined runtime) are found in ctest's log.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build-asan}"
jobs="${AUTOPOSE_SANITIZE_JOBS:-1}"
# The readers' unit tests, the robustness suite's reader part and the bounded fuzzer (1 s/reader).
targets=(test_cloud_io test_mesh_io test_robustness_readers autopose_benchmark_robustness)
regex="test_cloud_io|test_mesh_io|test_robustness_readers|fuzz_readers_bounded"
tools="${AUTOPOSE_SANITIZE_TOOLS:-0}"
if [ "$tools" = "1" ] || [ "$tools" = "light" ] || [ "$tools" = "hybrid" ]; then
  # The tools without the registration library first, so that a stopped build has covered some.
  targets+=(autopose_simulate autopose_make_dataset autopose_gps test_gps_tool)
  regex="$regex|autopose_simulate_.*|autopose_make_dataset_small|test_gps_tool"
fi
if [ "$tools" = "1" ]; then
  targets+=(autopose_template autopose_control_mesh test_control_mesh_tool autopose_correspond autopose_pose test_robustness_tools)
  regex="$regex|test_robustness_tools|tool_template_.*|test_control_mesh_tool|test_pose_tool_bad_.*|test_pose_tool_no_display"
  regex="$regex|test_pose_batch_bad_input"
fi
hybrid_tools=(pose correspond template control_mesh pose_sequence)
release="${AUTOPOSE_RELEASE_BUILD:-$here/build}"
if [ "$tools" = "hybrid" ]; then
  regex="$regex|tool_template_.*|test_control_mesh_tool|test_pose_tool_bad_.*|test_pose_tool_no_display"
  regex="$regex|test_pose_batch_bad_input|test_pose_sequence_bad_input"
  [ -x "$release/test/robustness/test_robustness_tools" ] && [ -f "$release/registration/libautopose_registration.so" ] || {
    echo "hybrid needs a Release build with test_robustness_tools and the registration library in $release"; exit 2; }
  targets+=(test_control_mesh_tool)
fi
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAUTOPOSE_SANITIZE=ON >/dev/null
cd "$build"
if [ "$tools" = "hybrid" ]; then
  # Each tool's objects and sanitized libraries, then its own link command with the Release
  # registration library in place of the sanitized one (same sources, same ABI).
  for t in "${hybrid_tools[@]}"; do
    objects=$(ninja -t query "tools/autopose_$t" | sed -n '/input:/,/outputs:/p' | grep -E '^ +(\| )?[a-z].*\.(o|a)$' |
              sed -E 's/^ +(\| )?//' | grep -v '^registration/')
    libs=$(ninja -t query "tools/autopose_$t" | grep -oE '(common|features|surface|surface/tetgen|simulation)/lib[a-z_]+\.so$' || true)
    nice ninja -j"$jobs" $objects $libs
    link=$(ninja -t commands "tools/autopose_$t" | tail -1)
    link="${link//registration\/libautopose_registration.so/$release/registration/libautopose_registration.so}"
    link="${link/ -o tools\/autopose_$t / -o tools/autopose_$t -Wl,-rpath,$release/registration }"
    eval "${link#: && }"
  done
fi
nice ninja -j"$jobs" "${targets[@]}"
reports="$build/sanitizer_reports"
rm -rf "$reports" && mkdir -p "$reports"
# halt_on_error: the first report ends the process; UBSan prints a stack for every finding.
# LeakSanitizer's suppressions are third-party leaks only, each with its reason (test/common/lsan.supp).
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1:exitcode=86:log_path=$reports/asan}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1:exitcode=86:log_path=$reports/ubsan}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$here/test/common/lsan.supp:print_suppressions=0}"
status=0
# The screenshot tests need a display: a virtual one when there is none.
display=()
[ -z "${DISPLAY:-}" ] && command -v xvfb-run >/dev/null && display=(xvfb-run -a)
nice "${display[@]}" ctest --output-on-failure -R "^($regex)\$" || status=$?
if [ "$tools" = "hybrid" ]; then
  # The Release drivers, their children the tools of this build (no sanitizer report may come from them).
  for driver in test_robustness_tools test_robustness_bodies; do
    log="$build/${driver}_hybrid.log"
    nice "$release/test/robustness/$driver" "$build/tools" > "$log" 2>&1 || { status=1; tail -60 "$log"; }
    grep -E "^\[  (PASSED|FAILED) " "$log" | sed "s/^/$driver: /" || true
  done
fi
found=$(find "$reports" -type f | wc -l)
log="$build/Testing/Temporary/LastTest.log"
in_log=$(grep -c -E "runtime error:|ERROR: (Address|Leak)Sanitizer" "$log" || true)
if [ "$found" -gt 0 ] || [ "$in_log" -gt 0 ]; then
  echo "Sanitizer reports: $found in $reports, $in_log in $log"
  for f in "$reports"/*; do [ -f "$f" ] && { echo "== $f"; head -40 "$f"; }; done
  grep -n -A12 -E "runtime error:|ERROR: (Address|Leak)Sanitizer" "$log" | head -80 || true
  exit 1
fi
echo "Sanitizer reports: 0"
exit "$status"

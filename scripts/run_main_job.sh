#!/usr/bin/env bash
# README command (a): install every dependency, build, and run the main job on the default data:
#   simulate a noisy three-camera scan of the default template (MakeHuman base mesh) in a pose
#   preset, pose the template to it, and print the accuracy against the simulator's ground truth.
# Leaves the scan, the posed mesh and a screenshot in <build>/main_job/.
# Usage: bash scripts/run_main_job.sh [build-dir] [pose preset] [noise sigma in mm]
set -euo pipefail
start_seconds=$SECONDS
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
pose="${2:-walking}"
sigma="${3:-5}"
bash "$here/scripts/install_deps.sh"
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
# Only the three tools the job runs (the test command, scripts/run_tests.sh, builds the rest).
cmake --build "$build" --parallel "$(nproc)" --target autopose_template autopose_simulate autopose_pose

out="$build/main_job"
mkdir -p "$out"
tools="$build/tools"
runner=()
if [ -z "${DISPLAY:-}" ]; then runner=(xvfb-run -a -s "-screen 0 1280x1024x24"); fi

echo "== 1/3 the default template"
"$tools/autopose_template" "$out/default_template.ply"

echo "== 2/3 simulate: pose '$pose', three depth cameras 120 deg apart, sigma $sigma mm, random rigid motion"
"$tools/autopose_simulate" "$out/scan.pcd" -pose "$pose" -cameras three -sigma "$sigma" \
  -motion random -motion_seed 7 -points 20000 -seed 7

echo "== 3/3 pose the default template to the scan"
# The scan is of the template's own body, so the pre-alignment is rigid (-rigid); for another
# person leave it out (similarity pre-alignment, see doc/posing.md).
"${runner[@]}" "$tools/autopose_pose" "$out/scan.pcd" "$out/posed.ply" -rigid \
  -truth "$out/scan_truth.ply" -screenshot "$out/posed.png"

echo "[main job] scan, posed mesh and screenshot in $out ($((SECONDS - start_seconds)) s in all)"

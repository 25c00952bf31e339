#!/usr/bin/env bash
# README command (a): install every dependency, build, and run the main job on the default data.
# The main job grows with the pipeline; today it writes the default template (MakeHuman base mesh).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
bash "$here/scripts/install_deps.sh"
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" --parallel "$(nproc)"
out="$build/main_job"
mkdir -p "$out"
"$build/tools/autopose_template" "$out/default_template.ply"
echo "[main job] results in $out"

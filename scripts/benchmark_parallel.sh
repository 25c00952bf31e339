#!/usr/bin/env bash
# The GNU Parallel recipe's speed-up on this machine (doc/scale_out.md): a batch of simulated scans
# posed by autopose_pose (i) as one batch process, (ii) by GNU Parallel with 1 job and (iii) with 2
# jobs (one job per scan, one OpenMP thread per job); wall and CPU time of each, as a Markdown table
# printed and written to doc/benchmark_scale_out.md. The bundle cache is warmed first (not timed).
#   scripts/benchmark_parallel.sh [build folder (default: build)] [scans (default: 6)] [points (default: 20000)]
# The machine's load average before and after is recorded: on a shared machine the figures show
# what the recipe gets, not what it would get alone.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$(cd "${1:-$here/build}" && pwd)"
count=${2:-6}
points=${3:-20000}
tool="$build/tools/autopose_pose"
simulate="$build/tools/autopose_simulate"
for exe in "$tool" "$simulate"; do
  [ -x "$exe" ] || { echo "missing $exe: nice ninja -C $build autopose_pose autopose_simulate" >&2; exit 1; }
done
command -v parallel > /dev/null || { echo "GNU Parallel missing: scripts/install_deps.sh (Debian package 'parallel')" >&2; exit 1; }
work="$build/benchmark_scale_out"
rm -rf "$work"
mkdir -p "$work/scans"
export XDG_CACHE_HOME="$work/cache" AUTOPOSE_PROGRESS=quiet
poses=(walking arms_raised knee_raised crouch t_pose arms_crossed rest)
scans=()
for i in $(seq 0 $((count - 1))); do
  pose=${poses[$((i % ${#poses[@]}))]}
  "$simulate" "$work/scans/scan_$i.pcd" -pose "$pose" -cameras three -sigma 5 -points "$points" -seed $((100 + i)) \
    -motion random -motion_seed $((100 + i)) > /dev/null 2>&1
  scans+=("$work/scans/scan_$i.pcd")
done
"$tool" default "${scans[0]}" -o "$work/warm" > /dev/null 2>&1  # the bundle built once, not timed

load_before=$(cut -d' ' -f1-3 /proc/loadavg)
# run <name> <outdir> <command...>: wall and CPU seconds (user + system, the children included) and
# how many scans the report says were posed.
rows=()
run () {
  local name=$1 out=$2
  shift 2
  local start end
  start=$(date +%s.%N)
  /usr/bin/time -f "%U %S" -o "$work/time.txt" "$@" > "$out.log" 2>&1 || true
  end=$(date +%s.%N)
  local wall cpu posed
  wall=$(awk -v a="$start" -v b="$end" 'BEGIN {printf "%.1f", b - a}')
  cpu=$(tail -n 1 "$work/time.txt" | awk '{printf "%.1f", $1 + $2}')
  posed=$(cat "$out/report.jsonl" 2>/dev/null | grep -c -E '"status":"(posed|uncertain)"' || true)
  rows+=("$name|$wall|$cpu|$posed")
}
run "one batch process, OpenMP threads as default" "$work/batch" "$tool" default "${scans[@]}" -o "$work/batch"
run "GNU Parallel -j 1, one job per scan, OMP_NUM_THREADS=1" "$work/j1" \
  env OMP_NUM_THREADS=1 parallel --will-cite -j 1 "$tool" default {} -o "$work/j1" ::: "${scans[@]}"
run "GNU Parallel -j 2, one job per scan, OMP_NUM_THREADS=1" "$work/j2" \
  env OMP_NUM_THREADS=1 parallel --will-cite -j 2 "$tool" default {} -o "$work/j2" ::: "${scans[@]}"
load_after=$(cut -d' ' -f1-3 /proc/loadavg)

j1_wall=$(echo "${rows[1]}" | cut -d'|' -f2)
j2_wall=$(echo "${rows[2]}" | cut -d'|' -f2)
table="$work/table.md"
{
  echo "# Scale-out benchmark: GNU Parallel on this machine"
  echo
  echo "Written by \`scripts/benchmark_parallel.sh $*\` ($(date -u +%Y-%m-%d), $(nproc) cores, commit"
  echo "$(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo unknown)). $count simulated scans (three cameras, sigma 5 mm,"
  echo "$points points, a random rigid motion, poses ${poses[*]:0:$count}), default posing options, the default"
  echo "template's bundle loaded from the cache (built before, not timed). Recipes of doc/scale_out.md."
  echo
  echo "| run | wall s | CPU s (user + system) | scans posed |"
  echo "|---|---|---|---|"
  for row in "${rows[@]}"; do
    echo "| ${row//|/ | } |"
  done
  echo
  echo "Speed-up of 2 jobs over 1 (wall): $(awk -v a="$j1_wall" -v b="$j2_wall" 'BEGIN {printf "%.2f", a / b}')x."
  echo "Load average (1, 5, 15 min) before: $load_before; after: $load_after."
  if awk -v l="${load_before%% *}" -v n="$(nproc)" 'BEGIN {exit !(l > 0.5 * n)}'; then
    echo "The machine was shared while this ran (load above half its cores): other processes took CPU"
    echo "from both runs, so the speed-up is what the recipe got here, not what it gets on an idle machine."
  fi
} > "$table"
cat "$table"
cp "$table" "$here/doc/benchmark_scale_out.md"
echo "[benchmark_parallel] wrote $here/doc/benchmark_scale_out.md"

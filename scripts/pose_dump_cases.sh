#!/bin/bash
# Poses cases of an autopose_benchmark_motion dump again with autopose_pose (the cage's MVC image,
# -detail 0, as the dump's readings) at a given -bone_stiffness, into a folder of the dump's layout
# that autopose_benchmark_limb_error reads; prints one line per case: vertex mean (mm), CPU user sys (s).
# usage: DUMP=build/motion_dump TOOL=build/tools/autopose_pose scripts/pose_dump_cases.sh outdir K case...
set -u
[ $# -ge 3 ] || { echo "usage: DUMP=dir TOOL=autopose_pose $0 outdir bone_stiffness case..." >&2; exit 1; }
out=$1; k=$2; shift 2
mkdir -p "$out"; touch "$out/readings.csv"
for c in "$@"; do
  ln -sf "$(realpath "$DUMP/${c}_truth.ply")" "$out/${c}_truth.ply"
  /usr/bin/time -f "%U %S" -o "$out/$c.time" nice "$TOOL" "$DUMP/${c}_scan.pcd" "$out/${c}_reading0.ply" -detail 0 \
    -bone_stiffness "$k" -truth "$DUMP/${c}_truth.ply" > "$out/$c.log" 2>&1
  v=$(grep -o "Vertex error.*mean [0-9.]* mm" "$out/$c.log" | grep -o "mean [0-9.]*" | cut -d' ' -f2)
  echo "$c,0,x,0,1,0,0,0,0,0,0,0,0,0,$v,0,0" >> "$out/readings.csv"
  echo "$c k=$k vertex ${v:-refused} cpu $(tail -1 "$out/$c.time")"
done

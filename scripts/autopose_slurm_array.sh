#!/usr/bin/env bash
# Poses a batch of scans (or a sequence) as a Slurm job array: task k of N runs chunk k of N of the
# ordered list (-shard k/N), so the tasks are independent and a rerun skips what is done
# (doc/scale_out.md).
#
#   sbatch --array=1-8 scripts/autopose_slurm_array.sh TEMPLATE OUTDIR SCANS...
#     TEMPLATE  a template mesh, or 'default'
#     OUTDIR    the output folder, on a file system every node sees
#     SCANS     files, a quoted glob ('scans/*.pcd'), a numbered pattern (scan_%04d.ply) or @list.txt:
#               the tool expands them, so every task sees the same ordered list
#   Environment: AUTOPOSE_TOOL   the tool (default autopose_pose; autopose_pose_sequence for a sequence)
#                AUTOPOSE_OPTIONS further options of the tool, e.g. "-unit mm"
# Each task writes its own report, OUTDIR/report_<k>.jsonl (appends from several nodes to one file on
# NFS are not atomic); cat OUTDIR/report_*.jsonl gives the whole report. The array may count from 0
# or 1 (--array=0-7 or 1-8), with step 1. Without Slurm, set SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_MIN
# and SLURM_ARRAY_TASK_MAX to run one task by hand (the test does).
#SBATCH --job-name=autopose
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=02:00:00
#SBATCH --output=autopose_%A_%a.log
set -euo pipefail

if [ $# -lt 3 ]; then
  echo "usage: sbatch --array=1-N $0 TEMPLATE OUTDIR SCANS..." >&2
  exit 1
fi
: "${SLURM_ARRAY_TASK_ID:?not a Slurm array task: submit with sbatch --array=1-N (doc/scale_out.md)}"
first=${SLURM_ARRAY_TASK_MIN:-1}
last=${SLURM_ARRAY_TASK_MAX:?SLURM_ARRAY_TASK_MAX is not set (an array task without its range)}
if [ "${SLURM_ARRAY_TASK_STEP:-1}" != 1 ]; then
  echo "$0: the array must have step 1 (got ${SLURM_ARRAY_TASK_STEP}): every chunk needs its task" >&2
  exit 1
fi
shard=$((SLURM_ARRAY_TASK_ID - first + 1))
count=$((last - first + 1))
template=$1
outdir=$2
shift 2
# The cores Slurm gave this task, for the posing's OpenMP loops.
export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-${OMP_NUM_THREADS:-1}}
tool=${AUTOPOSE_TOOL:-autopose_pose}
# shellcheck disable=SC2086  # AUTOPOSE_OPTIONS is a list of options
exec "$tool" "$template" "$@" -o "$outdir" -shard "$shard/$count" -report "$outdir/report_$shard.jsonl" ${AUTOPOSE_OPTIONS:-}

#!/bin/sh
#SBATCH --job-name=fitbench
#SBATCH --output=fitbench-%A_%a.out
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#
# fitbench as a Slurm job array: array task I of N fits shard I/N of the dataset cards
# under $DATASETS and writes its per-dataset outputs and shard manifest to $OUT/shard-I.
#
# The job reads three variables from the environment; pass them with sbatch --export
# (paths must be absolute and free of commas, since --export splits on commas):
#   FITBENCH  the fitbench binary
#   DATASETS  the folder of dataset cards
#   OUT       the folder that gets one shard-I subfolder per array task
#
# Run (the array indices must be 0..N-1; N is taken from the array's size):
#   sbatch --wait --array=0-2 \
#     --export=ALL,FITBENCH=$PWD/build/fitbench,DATASETS=$PWD/datasets,OUT=$PWD/shards \
#     examples/slurm/fitbench_array.sbatch
# then join the shards; the result is byte for byte that of one unsharded
# `fitbench run "$DATASETS" -o merged`:
#   build/fitbench merge shards/shard-0 shards/shard-1 shards/shard-2 -o merged
# sbatch --wait returns the highest exit code of the array's tasks, so a non-zero status
# means at least one shard failed (see its fitbench-<jobid>_<task>.out).
# More CPUs per shard: sbatch --cpus-per-task=4 ... (fitbench gets --jobs 4).
#
# Elsewhere the same split works without Slurm; e.g. a Kubernetes Indexed Job
# (completionMode: Indexed, completions: N) runs in each pod
#   fitbench run "$DATASETS" -o "$OUT/shard-$JOB_COMPLETION_INDEX" --shard "$JOB_COMPLETION_INDEX/N"
# and one fitbench merge afterwards.
#
# tools/slurm_test.sh runs this script on a one-node Slurm cluster that it starts itself.
set -eu

fail() {
  echo "fitbench_array.sbatch: error: $*" >&2
  exit 2
}

[ -n "${FITBENCH:-}" ] || fail "FITBENCH is not set: pass the fitbench binary, e.g. sbatch --export=ALL,FITBENCH=/abs/path/to/fitbench,DATASETS=...,OUT=..."
[ -n "${DATASETS:-}" ] || fail "DATASETS is not set: pass the folder of dataset cards, e.g. sbatch --export=ALL,FITBENCH=...,DATASETS=/abs/path/to/datasets,OUT=..."
[ -n "${OUT:-}" ] || fail "OUT is not set: pass the output folder, e.g. sbatch --export=ALL,FITBENCH=...,DATASETS=...,OUT=/abs/path/to/shards"
[ -x "$FITBENCH" ] || fail "FITBENCH=$FITBENCH is not an executable file (on $(hostname))"
[ -d "$DATASETS" ] || fail "DATASETS=$DATASETS is not a folder (on $(hostname))"
if [ -z "${SLURM_ARRAY_TASK_ID:-}" ] || [ -z "${SLURM_ARRAY_TASK_COUNT:-}" ]; then
  fail "not a job array task: submit with sbatch --array=0-<N-1>"
fi
if [ "${SLURM_ARRAY_TASK_MIN:-0}" -ne 0 ] || [ "${SLURM_ARRAY_TASK_MAX:-0}" -ne $((SLURM_ARRAY_TASK_COUNT - 1)) ]; then
  fail "the array indices must be exactly 0..N-1 (got min ${SLURM_ARRAY_TASK_MIN:-?}, max ${SLURM_ARRAY_TASK_MAX:-?}, count $SLURM_ARRAY_TASK_COUNT): submit with --array=0-$((SLURM_ARRAY_TASK_COUNT - 1))"
fi

shard="$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT"
dest="$OUT/shard-$SLURM_ARRAY_TASK_ID"
jobs="${SLURM_CPUS_PER_TASK:-1}"
mkdir -p "$OUT"
echo "fitbench_array: job ${SLURM_ARRAY_JOB_ID:-?}_$SLURM_ARRAY_TASK_ID on $(hostname): shard $shard, --jobs $jobs -> $dest"
rc=0
"$FITBENCH" run "$DATASETS" -o "$dest" --shard "$shard" --jobs "$jobs" || rc=$?
if [ "$rc" -ne 0 ]; then
  echo "fitbench_array: shard $shard FAILED (fitbench exit status $rc)" >&2
  exit "$rc"
fi
echo "fitbench_array: shard $shard done"

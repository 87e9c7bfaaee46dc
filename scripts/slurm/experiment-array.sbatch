#!/usr/bin/env bash
# One shard of `swpc experiment`, as one task of a Slurm array: task K of an array 0..N-1 runs
# `swpc experiment --shard K/N` and writes `$SWPC_RUN/shard-K-of-N`. Submit it with submit.sh
# (which also queues the merge), or by hand:
#
#   sbatch --array=0-7 scripts/slurm/experiment-array.sbatch --quick
#
# Arguments are passed to `swpc experiment` (every shard of a batch must get the same ones).
# Environment:
#   SWPC      the program (default: `swpc` on PATH)
#   SWPC_RUN  the batch folder on a file system every node sees (default: runs/slurm)
#   SWPC_DATA the dataset folder; unset, each task generates the synthetic dataset into its own
#             folder `$SWPC_RUN/data-K` (generation is deterministic and takes seconds, and
#             tasks never write the same folder at once). For scans you have, set it and pass
#             --no-generate.
#SBATCH --job-name=swpc-shard
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail

: "${SLURM_ARRAY_TASK_ID:?run this script as a Slurm array job (sbatch --array=0-N)}"
: "${SLURM_ARRAY_TASK_COUNT:?run this script as a Slurm array job (sbatch --array=0-N)}"
if [ "${SLURM_ARRAY_TASK_MIN:-0}" != 0 ] || [ "${SLURM_ARRAY_TASK_MAX:-}" != $((SLURM_ARRAY_TASK_COUNT - 1)) ]; then
  echo "experiment-array: the array must be 0..N-1 with no gaps (got ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?}, ${SLURM_ARRAY_TASK_COUNT} tasks)" >&2
  exit 2
fi
k=$SLURM_ARRAY_TASK_ID
n=$SLURM_ARRAY_TASK_COUNT
swpc=${SWPC:-swpc}
run=${SWPC_RUN:-runs/slurm}
data=${SWPC_DATA:-$run/data-$k}
mkdir -p "$run"
# --resume: a requeued task continues its shard (a fresh folder starts afresh).
exec "$swpc" experiment "$@" --shard "$k/$n" --data "$data" --out "$run/shard-$k-of-$n" --resume

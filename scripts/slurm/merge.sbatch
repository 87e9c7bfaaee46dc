#!/usr/bin/env bash
# Merges the shards of a batch written by experiment-array.sbatch into `$SWPC_RUN/merged`:
# the results of one run (results.json, curves.csv, episodes.jsonl and the figures). Queue it
# after the array (submit.sh does):
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID scripts/slurm/merge.sbatch N
#
# N is the number of shards. Environment: SWPC and SWPC_RUN as for experiment-array.sbatch.
#SBATCH --job-name=swpc-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%j.out
set -euo pipefail

n=${1:?usage: merge.sbatch N (the number of shards)}
swpc=${SWPC:-swpc}
run=${SWPC_RUN:-runs/slurm}
shards=()
for ((k = 0; k < n; k++)); do
  shards+=("$run/shard-$k-of-$n")
done
exec "$swpc" merge "${shards[@]}" --out "$run/merged"

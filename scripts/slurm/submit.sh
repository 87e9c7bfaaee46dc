#!/usr/bin/env bash
# Submits a sharded `swpc experiment` to Slurm: an array of N tasks (one shard each) and a merge
# job that starts once every task has succeeded. Prints the two job ids.
#
#   scripts/slurm/submit.sh N [swpc experiment arguments...]
#   SWPC=$PWD/target/release/swpc SWPC_RUN=/shared/swpc-run scripts/slurm/submit.sh 8
#
# Extra sbatch options (partition, account, time) go in SBATCH_ARGS, e.g.
# SBATCH_ARGS="--partition=cpu --time=01:00:00". The results end in $SWPC_RUN/merged.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
n=${1:?usage: submit.sh N [swpc experiment arguments...]}
shift
case $n in
  '' | *[!0-9]* | 0) echo "submit.sh: N must be a positive number, got '$n'" >&2; exit 2 ;;
esac
# Word splitting of SBATCH_ARGS is intended: it holds several options.
# shellcheck disable=SC2086
array=$(sbatch --parsable ${SBATCH_ARGS:-} --array="0-$((n - 1))" "$here/experiment-array.sbatch" "$@")
array=${array%%;*}
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_ARGS:-} --dependency="afterok:$array" --kill-on-invalid-dep=yes "$here/merge.sbatch" "$n")
merge=${merge%%;*}
echo "array job $array ($n shards), merge job $merge; results in ${SWPC_RUN:-runs/slurm}/merged"

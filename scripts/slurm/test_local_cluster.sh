#!/usr/bin/env bash
# Runs the Slurm recipe for real on a one-node cluster started on this machine, and checks that
# a sharded batch gives the same results as one process.
#
# Installs Debian's slurm-wlm and munge when missing (as root), starts munged, slurmctld and
# slurmd as plain background processes (no systemd) with their configuration, state and logs in
# a temporary folder, submits `swpc experiment --quick` as a 3-task array with submit.sh (one
# shard per task, then the dependent merge), waits for both jobs, and compares the merged
# results.json byte for byte with a one-process `swpc experiment --quick`. The daemons are
# stopped on exit. Run from anywhere; needs root and the release binary:
#
#   cargo build --release && scripts/slurm/test_local_cluster.sh
#
# SWPC names another binary; KEEP=1 keeps the temporary folder.
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
swpc=$(realpath "${SWPC:-$repo/target/release/swpc}")
shards=3
started=$SECONDS

if [ ! -x "$swpc" ]; then
  echo "test_local_cluster: $swpc is missing; build it with cargo build --release" >&2
  exit 1
fi
if [ "$(id -u)" != 0 ]; then
  echo "test_local_cluster: slurmd must run as root" >&2
  exit 1
fi
missing=()
for d in slurm-wlm munge; do
  dpkg -s "$d" >/dev/null 2>&1 || missing+=("$d")
done
if [ "${#missing[@]}" -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq "${missing[@]}" >/dev/null
fi

tmp=$(mktemp -d /tmp/swpc-slurm.XXXXXX)
pids=()
cleanup() {
  local rc=$?
  for p in "${pids[@]}"; do
    kill "$p" 2>/dev/null || true
  done
  for p in "${pids[@]}"; do
    wait "$p" 2>/dev/null || true
  done
  if [ "$rc" != 0 ]; then
    for f in "$tmp"/log/*.log "$tmp"/run/*.out; do
      [ -f "$f" ] && { echo "--- $f"; tail -n 20 "$f"; }
    done
  fi
  if [ "${KEEP:-0}" = 1 ]; then
    echo "kept $tmp"
  else
    rm -rf "$tmp"
  fi
  exit "$rc"
}
trap cleanup EXIT
mkdir -p "$tmp"/{munge,log,spool,state,run}
chmod 700 "$tmp/munge"

# munge: a fresh key and a private socket, so that nothing of the machine's own setup is used.
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge/munge.key"
socket=$tmp/munge/munge.socket
/usr/sbin/munged --foreground --force --key-file="$tmp/munge/munge.key" --socket="$socket" \
  --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/log/munged.log" \
  --seed-file="$tmp/munge/munged.seed" >>"$tmp/log/munged.log" 2>&1 &
pids+=($!)

host=$(hostname -s)
cpus=$(nproc)
# Ports away from Slurm's defaults, so that a cluster already on this machine is not disturbed.
cat >"$tmp/slurm.conf" <<CONF
ClusterName=swpc-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
SchedulerType=sched/backfill
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$tmp/slurm.conf
for _ in $(seq 50); do
  [ -S "$socket" ] && break
  sleep 0.1
done
# In the foreground (-D) they also log to stderr: into the log folder, shown if the test fails.
/usr/sbin/slurmctld -D -i >>"$tmp/log/slurmctld.stderr.log" 2>&1 &
pids+=($!)
/usr/sbin/slurmd -D >>"$tmp/log/slurmd.stderr.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do
  if sinfo -h -o '%T' 2>/dev/null | grep -qx idle; then
    break
  fi
  sleep 0.3
done
sinfo

# The batch through the recipe, as a user would submit it.
cd "$tmp/run"
export SWPC="$swpc" SWPC_RUN="$tmp/run/batch"
submitted=$SECONDS
out=$("$repo/scripts/slurm/submit.sh" "$shards" --quick)
echo "$out"
merge=$(echo "$out" | sed -n 's/.*merge job \([0-9]*\).*/\1/p')
array=$(echo "$out" | sed -n 's/^array job \([0-9]*\).*/\1/p')
while squeue -h -j "$array,$merge" 2>/dev/null | grep -q .; do
  sleep 1
done
echo "batch finished in $((SECONDS - submitted)) s"
state=$(scontrol show job "$merge" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
if [ "$state" != COMPLETED ]; then
  echo "test_local_cluster: the merge job $merge ended in state '${state:-unknown}'" >&2
  exit 1
fi
for f in "$tmp"/run/slurm-*.out; do
  echo "--- $(basename "$f")"
  cat "$f"
done

# The same experiment in one process.
"$swpc" experiment --quick --data "$tmp/single-data" --out "$tmp/single" >"$tmp/single.log" 2>&1
if cmp "$tmp/single/results.json" "$SWPC_RUN/merged/results.json"; then
  echo "OK: merged results.json of $shards Slurm shards is byte-identical to one process's ($(wc -c <"$tmp/single/results.json") bytes)"
else
  echo "test_local_cluster: merged results.json differs from one process's" >&2
  diff <(head -c 2000 "$tmp/single/results.json") <(head -c 2000 "$SWPC_RUN/merged/results.json") >&2 || true
  exit 1
fi
echo "total $((SECONDS - started)) s"

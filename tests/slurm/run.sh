#!/usr/bin/env bash
# A real Slurm: starts a single-node cluster on this machine (munged,
# slurmctld, slurmd from Debian's slurm-wlm), submits the shipped job script
# docs/slurm-sweep.sh on a small sweep, and checks that
#   1. the sharded + merged outputs equal the unsharded sweep byte for byte;
#   2. a requeued task (after losing some of its point files, as a preempted
#      task would) redoes only those points and the merge is unchanged;
#   3. a task that never ran (cancelled) makes the merge exit 1 and name the
#      missing shard.
# Needs root (munged and slurmd run as system daemons) and Debian's packages
# (installed here if missing). Usage:
#   tests/slurm/run.sh [path/to/drillsim]     (default: the release build)
# Called by .ci/run; exits non-zero, saying why, on any failure.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
TARGET="${CARGO_TARGET_DIR:-$ROOT/target}"
DRILLSIM="$(realpath "${1:-$TARGET/release/drillsim}")"
SWEEP="$ROOT/tests/slurm/sweep-small.toml"
JOB="$ROOT/docs/slurm-sweep.sh"
say() { echo "slurm test: $*" >&2; }
fail() { say "FAILED: $*"; exit 1; }

[ -x "$DRILLSIM" ] || fail "no drillsim binary at $DRILLSIM (build it: cargo build --release)"
[ "$(id -u)" = 0 ] || fail "needs root to start munged and slurmd (run it in CI or under sudo)"
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    say "installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -q slurm-wlm munge >/dev/null 2>&1 ||
        (apt-get update -q >/dev/null 2>&1 && apt-get install -y -q slurm-wlm munge >/dev/null) ||
        fail "could not install slurm-wlm and munge with apt-get"
fi

W="$(mktemp -d /tmp/drillsim-slurm.XXXXXX)"
export SLURM_CONF="$W/slurm.conf"
PIDS=()
cleanup() {
    scancel --quiet --user=root >/dev/null 2>&1 || true
    for p in "${PIDS[@]}"; do kill "$p" >/dev/null 2>&1 || true; done
    [ -f "$W/slurmctld.pid" ] && kill "$(cat "$W/slurmctld.pid")" >/dev/null 2>&1 || true
    [ -f "$W/slurmd.pid" ] && kill "$(cat "$W/slurmd.pid")" >/dev/null 2>&1 || true
}
trap cleanup EXIT

# munge: the authentication daemon Slurm requires (one per machine).
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown -R munge:munge /run/munge /var/log/munge /var/lib/munge
    chmod 0755 /run/munge
    [ -s /etc/munge/munge.key ] || { mungekey --create >/dev/null 2>&1 || /usr/sbin/create-munge-key -f >/dev/null; }
    chown munge:munge /etc/munge/munge.key
    chmod 0400 /etc/munge/munge.key
    runuser -u munge -- /usr/sbin/munged || fail "munged did not start"
    for _ in $(seq 50); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.1; done
    munge -n | unmunge >/dev/null || fail "munge does not answer"
    pgrep -x munged >/dev/null && PIDS+=("$(pgrep -x munged | head -1)")
fi

HOST="$(hostname)"
mkdir -p "$W/state" "$W/spool"
cat >"$SLURM_CONF" <<CONF
ClusterName=drillsim-test
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$W/state
SlurmdSpoolDir=$W/spool
SlurmctldPidFile=$W/slurmctld.pid
SlurmdPidFile=$W/slurmd.pid
SlurmctldLogFile=$W/slurmctld.log
SlurmdLogFile=$W/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$HOST CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -c || fail "slurmctld did not start (log: $W/slurmctld.log)"
slurmd -c || fail "slurmd did not start (log: $W/slurmd.log)"
for _ in $(seq 100); do sinfo -h -o %t 2>/dev/null | grep -q idle && break; sleep 0.2; done
sinfo -h -o %t | grep -q idle || fail "the node did not come up: $(sinfo 2>&1; tail -5 "$W/slurmd.log")"
say "cluster up ($(sinfo -h -o '%P %D %t %c' | head -1) cpus)"

# Waits until no job of ours is pending or running (at most $1 s).
drain() {
    for _ in $(seq $(( $1 * 5 ))); do
        [ -z "$(squeue -h -o %i)" ] && return 0
        sleep 0.2
    done
    fail "jobs still queued after $1 s: $(squeue)"
}
same() { cmp -s "$1" "$2" || fail "$1 differs from $2"; }

# The reference: the same sweep, unsharded, on this machine.
"$DRILLSIM" sweep "$SWEEP" --out "$W/ref" --quiet >/dev/null

# 1. The array job of the shipped script, 3 shards, and its merge.
mkdir -p "$W/a/out"
cd "$W/a"
export DRILLSIM
ARRAY="$(sbatch --parsable --array=1-3 --cpus-per-task=1 --output="$W/a/out/slurm-%A_%a.log" "$JOB" "$SWEEP")"
say "submitted array job $ARRAY"
drain 300
[ -f out/merged/runs.csv ] || fail "no merged runs.csv; logs: $(tail -n 3 out/slurm-*.log)"
for f in runs.csv poincare.csv; do same "out/merged/$f" "$W/ref/$f"; done
grep -q "shard 2/3" out/slurm-"${ARRAY}"_2.log || fail "task 2 did not run shard 2/3"
say "1. sharded + merged == unsharded (runs.csv, poincare.csv)"

# 2. Requeue task 2 after it lost two point files (a preempted task): it redoes
#    just those, and a new merge gives the same bytes.
lost=$(ls out/shards/2/points/*.json | head -2)
rm -f $lost
scontrol requeue "${ARRAY}_2"
drain 300
grep -q "restart 1" out/slurm-"${ARRAY}"_2.log || fail "task 2 was not requeued: $(cat out/slurm-"${ARRAY}"_2.log)"
grep -q "2 run now, 2 already done" out/slurm-"${ARRAY}"_2.log ||
    fail "the requeued task did not resume: $(cat out/slurm-"${ARRAY}"_2.log)"
"$DRILLSIM" merge out/shards/* --out out/merged-again >/dev/null
for f in runs.csv poincare.csv; do same "out/merged-again/$f" "$W/ref/$f"; done
say "2. a requeued task resumes (2 run now, 2 already done) and the merge is unchanged"

# 3. A task that never runs: the merge still runs, exits 1 and names the shard.
mkdir -p "$W/b/out"
cd "$W/b"
HELD="$(sbatch --parsable --hold --array=1-3 --cpus-per-task=1 --output="$W/b/out/slurm-%A_%a.log" "$JOB" "$SWEEP")"
scancel "${HELD}_3"
scontrol release "$HELD"
drain 300
log=$(ls out/slurm-merge-*.log 2>/dev/null | head -1)
[ -n "$log" ] || fail "the merge job did not run after a cancelled task"
grep -q "grid points are in none of the folders" "$log" || fail "the merge did not report missing points: $(cat "$log")"
grep -q "shard 3/3" "$log" || fail "the merge did not name the missing shard: $(cat "$log")"
[ ! -e out/merged/runs.csv ] || fail "the merge wrote runs.csv with points missing"
say "3. a cancelled task: the merge exits 1 naming shard 3/3"
say "passed"

#!/usr/bin/env bash
# Slurm job array for a sweep too large for one machine: each array task runs
# one shard of the grid into its own folder, and a dependent job merges the
# shards and writes runs.csv, poincare.csv, sweep.json and the figures.
#
#   mkdir -p out        # Slurm opens the log files below before the job runs
#   sbatch --array=1-16 docs/slurm-sweep.sh scenarios/sweep-figs-4.6-4.8.toml
#
# The array's size is the number of shards (any range: task MIN..MAX is shard
# 1..N). A task that is preempted, killed or requeued (`scontrol requeue`)
# resumes from the point files it already wrote. The merge runs once every task
# has ended, however it ended: if a task failed or was cancelled, the merge log
# names the shards whose points are missing and exits 1; rerun those shards
# (`sbatch --array=K ...` or by hand with `drillsim sweep ... --shard K/N`) and
# merge again by hand:
#
#   drillsim merge out/shards/* --out out/merged
#
# Environment: DRILLSIM (the binary, default `drillsim` on PATH), DRILLSIM_OUT
# (the output folder, default `out`, relative to the submission folder).
# Tested on a real single-node Slurm by tests/slurm/run.sh.
#
#SBATCH --job-name=drillsim-sweep
#SBATCH --array=1-16
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --requeue
#SBATCH --output=out/slurm-%A_%a.log
set -euo pipefail
SCENARIO="${1:?usage: sbatch --array=1-N docs/slurm-sweep.sh SCENARIO.toml}"
DRILLSIM="${DRILLSIM:-drillsim}"
OUT="${DRILLSIM_OUT:-out}"
ID="${SLURM_ARRAY_TASK_ID:?run under sbatch --array}"
MIN="${SLURM_ARRAY_TASK_MIN:-1}"
N="${SLURM_ARRAY_TASK_COUNT:?run under sbatch --array}"
I=$((ID - MIN + 1))
echo "drillsim sweep: shard $I/$N of $SCENARIO (job ${SLURM_ARRAY_JOB_ID}_$ID, restart ${SLURM_RESTART_COUNT:-0})"
# The first task submits the merge (once, not again when it is requeued), to
# start when every task of the array has ended.
if [ "$I" = "1" ] && [ "${SLURM_RESTART_COUNT:-0}" = "0" ]; then
    sbatch --dependency="afterany:${SLURM_ARRAY_JOB_ID}" \
        --job-name=drillsim-merge --output="$OUT/slurm-merge-%j.log" \
        --wrap="\"$DRILLSIM\" merge \"$OUT\"/shards/* --out \"$OUT/merged\""
fi
mkdir -p "$OUT/shards"
exec "$DRILLSIM" sweep "$SCENARIO" \
    --shard "$I/$N" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --out "$OUT/shards/$I"

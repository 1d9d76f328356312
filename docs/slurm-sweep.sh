#!/usr/bin/env bash
# Example Slurm job array for a sweep too large for one machine: each array
# task runs one shard of the grid into its own folder, and a dependent job
# merges the shards and writes runs.csv, poincare.csv, sweep.json and the
# figures. A task that is preempted or killed can simply be requeued: the
# sweep resumes from the point files already written.
#
#   sbatch docs/slurm-sweep.sh scenarios/sweep-figs-4.6-4.8.toml
#
# then, when the array has finished (or use the dependency below):
#
#   drillsim merge out/shards/* --out out/merged
#
#SBATCH --job-name=drillsim-sweep
#SBATCH --array=1-16
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --requeue
#SBATCH --output=out/slurm-%A_%a.log
set -euo pipefail
SCENARIO="${1:?usage: sbatch docs/slurm-sweep.sh SCENARIO.toml}"
N="${SLURM_ARRAY_TASK_COUNT:-16}"
I="${SLURM_ARRAY_TASK_ID:?run under sbatch --array}"
mkdir -p out/shards
drillsim sweep "$SCENARIO" \
    --shard "$I/$N" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --out "out/shards/$I" \
    --quiet
# Task 1 submits the merge, to start once every task of the array has ended
# well (merge also refuses, exit 1, while any grid point is missing):
if [ "$I" = "1" ]; then
    sbatch --dependency="afterok:${SLURM_ARRAY_JOB_ID}" \
        --job-name=drillsim-merge --output=out/slurm-merge-%j.log \
        --wrap="drillsim merge out/shards/* --out out/merged"
fi

#!/usr/bin/env bash
# The lab rig in drillsim and in MuJoCo side by side, in one run: ms per step
# and real-time factors free and in sustained contact at N = 8, 16, 32 and
# dt = 2e-4, 1e-4, their ratio, and each engine's stick creep and rolling
# ratio. MuJoCo (pinned, see MUJOCO in src/bench/mujoco.rs) lives in its own
# venv, made on first use: DRILLSIM_MUJOCO_VENV or ~/.cache/drillsim-mujoco-venv.
# Timings are only meaningful on a quiet machine (check `uptime`).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --release --quiet -- bench --engine rapier --against mujoco --reps "${REPS:-3}"

#!/usr/bin/env bash
# Wall time of the default ROM run with and without a Rerun recording, and the
# recording's size (docs/performance.md). Not a test: numbers depend on the
# machine and on what else runs. Usage: benches/rerun-overhead.sh [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-7}"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/drillsim-target}"
cargo build --release --quiet
bin="$CARGO_TARGET_DIR/release/drillsim"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
if command -v hyperfine >/dev/null; then
    hyperfine --warmup 1 --runs "$runs" \
        -n 'no recording' "$bin run --out $out/plain" \
        -n 'rerun save' "$bin run --out $out/rec --rerun save"
else
    for mode in plain rec; do
        args=(run --out "$out/$mode"); [ "$mode" = rec ] && args+=(--rerun save)
        for _ in $(seq "$runs"); do
            /usr/bin/time -f "$mode %e s" "$bin" "${args[@]}" >/dev/null 2>>"$out/times"
        done
    done
    grep -E '^(plain|rec) ' "$out/times"
fi
size=$(stat -c %s "$out/rec/recording.rrd")
echo "recording.rrd: $size bytes for 60 simulated seconds ($(( size / 1024 )) KiB per simulated minute)"

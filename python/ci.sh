#!/usr/bin/env bash
# The Python package's CI step (called by .ci/run after cargo test --release;
# runnable alone from the repository root): build the wheel, install it into
# a fresh venv, run pytest (against the CLI binary), mypy --strict and the
# notebook. Versions pinned; the maturin venv and pip's cache persist in
# $HOME/.cache, the test venv is made anew each time.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/drillsim-target}"
MATURIN_VERSION=1.16.0
TOOLS="${DRILLSIM_PY_TOOLS:-$HOME/.cache/drillsim-py-venv}"
PINS=(pytest==9.2.0 mypy==2.5.0 numpy==2.4.6 pandas==3.1.2 pandas-stubs==3.1.2.261202
      matplotlib==3.11.2 nbclient==0.11.0 nbformat==5.11.1 ipykernel==7.4.0)
PIP=(pip install --disable-pip-version-check --quiet)
start=$(date +%s)

if ! "$TOOLS/bin/maturin" --version 2>/dev/null | grep -qx "maturin $MATURIN_VERSION"; then
    echo "installing maturin $MATURIN_VERSION into $TOOLS"
    rm -rf "$TOOLS"
    python3 -m venv "$TOOLS"
    "$TOOLS/bin/${PIP[0]}" "${PIP[@]:1}" "maturin==$MATURIN_VERSION"
fi

# Resolved from the library's lock (only PyO3, numpy and theirs are new).
cp Cargo.lock python/Cargo.lock
# The binding's own Rust, as the library's: formatted, no clippy warning
# (after .ci/run's clippy of the library, only PyO3, numpy, the vendored
# rapier, the library and the binding are checked anew).
cargo fmt --check --manifest-path python/Cargo.toml
nice -n 10 cargo clippy --quiet --release --manifest-path python/Cargo.toml -- -D warnings
wheels="$(mktemp -d)"
work="$(mktemp -d)"
trap 'rm -rf "$wheels" "$work"' EXIT
nice -n 10 "$TOOLS/bin/maturin" build --release --quiet \
    --manifest-path python/Cargo.toml --out "$wheels" --interpreter python3
wheel=("$wheels"/*.whl)
echo "built $(basename "${wheel[0]}")"

# A fresh venv: the wheel as a user installs it, not the source tree.
python3 -m venv "$work/venv"
"$work/venv/bin/${PIP[0]}" "${PIP[@]:1}" "${PINS[@]}" "${wheel[0]}"
py="$work/venv/bin/python"

export DRILLSIM_BIN="${DRILLSIM_BIN:-$CARGO_TARGET_DIR/release/drillsim}"
# From a folder outside the source tree, so `import drillsim` is the wheel's.
repo="$PWD"
(cd "$work" && "$py" -m pytest -q -p no:cacheprovider "$repo/python/tests")
# mypy --strict: the package's sources against its own stubs; then, from
# outside the tree against the installed package (its .pyi and py.typed),
# the tests, the benchmark and the notebook's code cells as a script (copied
# out, so that no file's folder puts python/drillsim on mypy's path).
"$py" -m mypy --strict --no-incremental --cache-dir=/dev/null python/drillsim
"$py" python/run_notebook.py --extract examples/notebook.ipynb "$work/notebook_code.py"
cp python/bench_overhead.py "$work/"
(cd "$work" && "$py" -m mypy --strict --no-incremental --cache-dir=/dev/null \
    "$repo/python/tests" bench_overhead.py notebook_code.py)
# The notebook run (nbclient, a fresh kernel of the venv) from the
# repository root.
"$py" python/run_notebook.py examples/notebook.ipynb "$work/notebook-executed.ipynb"
echo "python: $(( $(date +%s) - start )) s"

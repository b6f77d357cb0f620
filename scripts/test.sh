#!/usr/bin/env bash
# Every test: formatting and lints, Rust unit and integration tests, then the Python suite that drives
# the built FMUs with fmpy. Creates .venv (or $DWT_VENV) and installs what the Python tests need into it.
set -euo pipefail
cd "$(dirname "$0")/.."

venv="${DWT_VENV:-.venv}"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r tests/python/requirements.txt

# Where cargo puts its output: CARGO_TARGET_DIR, build.target-dir of a cargo config, or ./target.
# Exported so that fmu-build, the tests and the Python suite all use the binaries just built.
target="$(cargo metadata --format-version 1 --no-deps | "$venv/bin/python" -c 'import json,sys; print(json.load(sys.stdin)["target_directory"])')"
export CARGO_TARGET_DIR="$target"

cargo fmt --all -- --check
# One release build serves the CLI, the cdylib inside the FMUs and the tests.
cargo build --release --workspace --quiet
cargo clippy --release --workspace --all-targets --quiet -- -D warnings
# The rig of each case ([rig] and [[exciters]]), then the loop's FMU family (DwtLoop, DwtRig at the loop's
# points, DwtAero, DwtController, DwtSystem.ssp) of each.
cargo run --release --quiet -p fmu-build -- paper-plate -o "$target/fmu" --no-build --rig-only
cargo run --release --quiet -p fmu-build -- experimental-plate -o "$target/fmu/experimental-plate" --no-build --rig-only
for case in paper-plate experimental-plate; do
  cargo run --release --quiet -p fmu-build -- "$case" -o "$target/fmu/family/$case" --no-build
done

cargo test --release --workspace --quiet
DWT_BIN="$target/release/dwt" DWT_FMU_DIR="$target/fmu" \
  "$venv/bin/python" -m pytest tests/python -q

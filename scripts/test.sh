#!/usr/bin/env bash
# Every test: formatting and lints, Rust unit and integration tests, then the Python suite that drives
# the built FMUs with fmpy. Creates .venv (or $DWT_VENV) and installs what the Python tests need into it.
# Each stage prints one line when it starts and its time when it ends.
set -euo pipefail
cd "$(dirname "$0")/.."

suite_start=$SECONDS
# stage NAME COMMAND...: run COMMAND, bracketed by a start line and an end line with its time.
stage() {
  local name="$1" start=$SECONDS
  shift
  echo "==> $name" >&2
  "$@"
  echo "<== $name: $((SECONDS - start)) s (total $((SECONDS - suite_start)) s)" >&2
}

venv="${DWT_VENV:-.venv}"
python_env() {
  if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
  fi
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r tests/python/requirements.txt
}
stage "python venv ($venv) and test requirements" python_env

# Where cargo puts its output: CARGO_TARGET_DIR, build.target-dir of a cargo config, or ./target.
# Exported so that fmu-build, the tests and the Python suite all use the binaries just built.
target="$(cargo metadata --format-version 1 --no-deps | "$venv/bin/python" -c 'import json,sys; print(json.load(sys.stdin)["target_directory"])')"
export CARGO_TARGET_DIR="$target"

stage "cargo fmt --check" cargo fmt --all -- --check
# One release build serves the CLI, the cdylib inside the FMUs and the tests.
stage "cargo build --release" cargo build --release --workspace --quiet
stage "cargo clippy -D warnings" cargo clippy --release --workspace --all-targets --quiet -- -D warnings

# The rig of each case ([rig] and [[exciters]]), then the loop's FMU family (DwtLoop, DwtRig at the loop's
# points, DwtAero, DwtController, DwtSystem.ssp) of each.
fmus() {
  cargo run --release --quiet -p fmu-build -- paper-plate -o "$target/fmu" --no-build --rig-only
  cargo run --release --quiet -p fmu-build -- experimental-plate -o "$target/fmu/experimental-plate" --no-build --rig-only
  for case in paper-plate experimental-plate; do
    cargo run --release --quiet -p fmu-build -- "$case" -o "$target/fmu/family/$case" --no-build
  done
}
stage "FMUs: the rigs and the families of paper-plate and experimental-plate" fmus

stage "cargo test --release (Rust unit and integration tests)" cargo test --release --workspace --quiet
stage "pytest tests/python (fmpy, PanelAero, python-control, scipy references)" \
  env DWT_BIN="$target/release/dwt" DWT_FMU_DIR="$target/fmu" "$venv/bin/python" -m pytest tests/python -q

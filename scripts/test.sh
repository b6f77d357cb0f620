#!/usr/bin/env bash
# Every test: formatting and lints, Rust unit and integration tests, then the Python suite that drives
# the built FMUs with fmpy. Creates .venv (or $DWT_VENV) and installs what the Python tests need into it.
# Each stage prints one line when it starts and its time when it ends.
set -euo pipefail
cd "$(dirname "$0")/.."

suite_start=$SECONDS
# stage NAME COMMAND...: run COMMAND, bracketed by a start line and an end line with its time.
# The CPU time beside the wall time tells a slow stage from a busy machine. fd 3 and 4 keep the suite's
# stdout and stderr for the stage's command while `time`'s line is captured.
exec 3>&1 4>&2
# It returns the command's status (a failing stage ends the suite through set -e where it is not tested).
stage() {
  local name="$1" start=$SECONDS TIMEFORMAT status=0
  shift
  echo "==> $name" >&2
  TIMEFORMAT="%0U s user + %0S s sys CPU"
  local cpu
  cpu="$( { time "$@" >&3 2>&4; } 2>&1 )" || status=$?
  local how=""
  [ "$status" -eq 0 ] || how=" FAILED (status $status)"
  echo "<== $name$how: $((SECONDS - start)) s, $cpu (total $((SECONDS - suite_start)) s)" >&2
  return "$status"
}

venv="${DWT_VENV:-.venv}"
python_env() {
  if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
  fi
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r tests/python/requirements.txt
}
# The venv is made while Rust compiles (pip waits on downloads and disk more than on the CPU); the suite
# waits for it before the Python tests, and fails there if it failed.
venv_log="$(mktemp)"
echo "==> python venv ($venv) and test requirements, in the background" >&2
venv_start=$SECONDS
python_env > "$venv_log" 2>&1 &
venv_pid=$!
# `wait` must run in this shell (the install is its child), so not through `stage`, whose command runs in
# a subshell.
venv_ready() {
  local start=$SECONDS
  echo "==> python venv: waiting for the background install" >&2
  if ! wait "$venv_pid"; then
    cat "$venv_log" >&2
    echo "the python venv ($venv) could not be made: the pip output is above" >&2
    exit 1
  fi
  cat "$venv_log" >&2
  echo "<== python venv: ready $((SECONDS - venv_start)) s after it started, waited $((SECONDS - start)) s (total $((SECONDS - suite_start)) s)" >&2
}

# Where cargo puts its output: CARGO_TARGET_DIR, build.target-dir of a cargo config, or ./target.
# Exported so that fmu-build, the tests and the Python suite all use the binaries just built.
target="$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json,sys; print(json.load(sys.stdin)["target_directory"])')"
export CARGO_TARGET_DIR="$target"

stage "cargo fmt --check" cargo fmt --all -- --check
# One release build of every target serves the CLI, the cdylib inside the FMUs, the test binaries and the
# lints: the workspace's crates compile through clippy-driver (what `cargo clippy` does, but producing the
# code instead of stopping at the check), so clippy's -D warnings holds for every target without a second
# compilation of the crate, and `cargo test` below finds its binaries built. The wrapper is part of cargo's
# fingerprint, so it stays set for every cargo command of this script.
clippy_driver="$(command -v clippy-driver || true)"
if [ -z "$clippy_driver" ]; then
  echo "clippy-driver is not on the PATH: install clippy (rustup component add clippy)" >&2
  exit 1
fi
export RUSTC_WORKSPACE_WRAPPER="$clippy_driver"
export CLIPPY_ARGS="-D__CLIPPY_HACKERY__warnings__CLIPPY_HACKERY__"
stage "cargo build --release --all-targets, linted by clippy (-D warnings)" \
  cargo build --release --workspace --all-targets --quiet

# The rig of each case ([rig] and [[exciters]]), then the loop's FMU family (DwtLoop, DwtRig at the loop's
# points, DwtAero, DwtController, DwtSystem.ssp) of each.
# The fmu-build binary the build above made, run directly: `cargo run -p fmu-build` would resolve the
# features of that one package and compile the dwt library a second time (68 s on 2 cores).
fmus() {
  local fmu_build="$target/release/fmu-build"
  "$fmu_build" paper-plate -o "$target/fmu" --no-build --rig-only
  "$fmu_build" experimental-plate -o "$target/fmu/experimental-plate" --no-build --rig-only
  for case in paper-plate experimental-plate; do
    "$fmu_build" "$case" -o "$target/fmu/family/$case" --no-build
  done
}
stage "FMUs: the rigs and the families of paper-plate and experimental-plate" fmus

# The Python suite runs beside the Rust tests: each keeps both cores busy only until its last long tests,
# and together they fill each other's tails. Its output is kept and printed when both are done, so the
# two suites' lines do not interleave.
venv_ready
pytest_log="$(mktemp)"
echo "==> pytest tests/python (fmpy, PanelAero, python-control, scipy references), beside the Rust tests" >&2
pytest_start=$SECONDS
( TIMEFORMAT="%0U s user + %0S s sys CPU"
  time env DWT_BIN="$target/release/dwt" DWT_FMU_DIR="$target/fmu" "$venv/bin/python" -m pytest tests/python -q -n auto
) > "$pytest_log" 2>&1 &
pytest_pid=$!

# Unit tests, the integration tests (one binary, tests/it/, plus the two that change the process) and the
# binaries' tests, all built above. Not the examples (timing and generator tools, built and linted above)
# nor doc tests (the docs hold no Rust code blocks), which would compile the crate again.
rust_status=0
stage "cargo test --release (Rust unit and integration tests)" \
  cargo test --release --workspace --quiet --lib --bins --tests || rust_status=$?

pytest_status=0
wait "$pytest_pid" || pytest_status=$?
cat "$pytest_log" >&2
echo "<== pytest: $((SECONDS - pytest_start)) s after it started, status $pytest_status (total $((SECONDS - suite_start)) s)" >&2
if [ "$rust_status" -ne 0 ] || [ "$pytest_status" -ne 0 ]; then
  echo "failed: cargo test status $rust_status, pytest status $pytest_status (the output of each is above)" >&2
  exit 1
fi

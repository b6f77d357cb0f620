#!/usr/bin/env bash
# Every test: Rust unit and integration tests, then the Python suite that drives the built FMUs
# with fmpy. Creates .venv (or $DWT_VENV) and installs what the Python tests need into it.
set -euo pipefail
cd "$(dirname "$0")/.."

venv="${DWT_VENV:-.venv}"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r tests/python/requirements.txt

# One release build serves the CLI, the cdylib inside the FMUs and the tests.
cargo build --release --workspace --quiet
cargo run --release --quiet -p fmu-build -- paper-plate -o target/fmu --no-build
cargo run --release --quiet -p fmu-build -- experimental-plate -o target/fmu/experimental-plate --no-build

cargo test --release --workspace --quiet
DWT_BIN="$PWD/target/release/dwt" DWT_FMU_DIR="$PWD/target/fmu" \
  "$venv/bin/python" -m pytest tests/python -q

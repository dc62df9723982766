#!/usr/bin/env bash
# The test command: set up a fresh machine, build the FMU, run the Rust and the Python tests.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
export BRAKE_PYTHON="$PWD/.venv/bin/python"
cargo build --release --workspace --all-targets
cargo run --release -p fmu
cargo test --release --workspace
.venv/bin/python -m pytest -q tests/python

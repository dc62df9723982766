#!/usr/bin/env bash
# The test command: set up a fresh machine, build the FMU, run the Rust and the Python tests.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh

# The repository stands alone: it cites its own docs/, never the sources it was written from.
outside='SPEC\.md|SPEC §[0-9]|ARCHITECTURE\.md|\.\./shared'
if git rev-parse --git-dir >/dev/null 2>&1 && git grep -nE "$outside"; then
  echo "test.sh: the lines above cite files outside the repository; cite docs/model.md or docs/architecture.md" >&2
  exit 1
fi
# Formatting and lints are part of the test: a tree that is not fmt- and clippy-clean fails.
cargo fmt --all --check
cargo clippy --workspace --all-targets -- -D warnings
export BRAKE_PYTHON="$PWD/.venv/bin/python"
cargo build --release --workspace --all-targets
cargo run --release -p fmu
cargo test --release --workspace
.venv/bin/python -m pytest -q tests/python

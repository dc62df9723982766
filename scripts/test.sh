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
# A maximum folded with f64::max drops a NaN, so a bound checked on it passes: use
# brake_corner::numeric::max_or_nan.
if git rev-parse --git-dir >/dev/null 2>&1 && git grep -nE 'fold\(0(\.0)?, *f64::max\)'; then
  echo "test.sh: the lines above fold a maximum that lets NaN through; use numeric::max_or_nan" >&2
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

# The Python package (python/, README "From Python"): its own workspace, so linted here; its
# wheel built on the workspace's target/ (the crates built above are reused) with the FMUs just
# written, installed into a fresh venv outside the repository, and its tests run from there
# with no cargo or rustc on PATH (they compare with target/release/brake-corner).
cargo fmt --manifest-path python/Cargo.toml --check
export CARGO_TARGET_DIR="$PWD/target" PYO3_PYTHON="$PWD/.venv/bin/python"
cargo clippy --release --manifest-path python/Cargo.toml --all-targets -- -D warnings
rm -f target/wheels/brakecorner-*.whl
.venv/bin/maturin build --release -m python/Cargo.toml --out target/wheels -i .venv/bin/python
wheel=$(ls target/wheels/brakecorner-*.whl)
fresh=$(mktemp -d)
trap 'rm -rf "$fresh"' EXIT
python3 -m venv "$fresh/venv"
"$fresh/venv/bin/pip" install -q -c tests/python/requirements.txt "$wheel[dask]" fmpy pytest
no_rust_path=$(tr ':' '\n' <<<"$PATH" | while read -r dir; do
  [ -x "$dir/cargo" ] || [ -x "$dir/rustc" ] || printf '%s:' "$dir"
done)
repo=$PWD
(
  cd "$fresh"
  export PATH="$fresh/venv/bin:${no_rust_path%:}" BRAKE_CORNER_CLI="$repo/target/release/brake-corner"
  if command -v cargo || command -v rustc; then
    echo "test.sh: cargo or rustc still on PATH for the package's tests" >&2
    exit 1
  fi
  python -m pytest -q -p no:cacheprovider "$repo/python/tests"
)

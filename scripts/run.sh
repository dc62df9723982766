#!/usr/bin/env bash
# The main job: build what is needed and open the dashboard on the paper's stop.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! ls /usr/lib/llvm-*/lib/libclang*.so* >/dev/null 2>&1 && ! ls /usr/lib/x86_64-linux-gnu/libclang*.so* >/dev/null 2>&1; then
  echo "run: the dashboard's FMI importer needs libclang at build time; installing it" >&2
  scripts/setup.sh
fi
[ -f target/fmu/BrakeCorner.fmu ] || cargo run --release -p fmu
exec cargo run --release -p brake-tui -- "$@"

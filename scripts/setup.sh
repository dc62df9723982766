#!/usr/bin/env bash
# Installs what building and testing need on a fresh machine: Debian packages (libclang for the
# `fmi` crate's bindgen, tmux for the dashboard's terminal test, fonts for the report's
# figures, TBB for the ecos co-simulation master) and a Python venv at .venv with the pinned
# fmpy/numpy/scipy/pytest, the masters libcosimpy/ecospy, and maturin/dask/pandas for the
# Python package (python/).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(libclang1-14 libclang-common-14-dev tmux fonts-dejavu-core libtbb12)
missing=()
for pkg in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" = 0 ] || sudo="sudo"
  echo "setup: installing ${missing[*]}"
  $sudo apt-get update -q
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

if ! .venv/bin/python -c "import fmpy, numpy, scipy, pytest, libcosimpy, ecospy, dask, distributed, pandas, SALib" 2>/dev/null \
  || ! .venv/bin/maturin --version >/dev/null 2>&1; then
  echo "setup: creating .venv with tests/python/requirements.txt"
  python3 -m venv .venv
  .venv/bin/pip install -q --upgrade pip
  .venv/bin/pip install -q -r tests/python/requirements.txt
fi

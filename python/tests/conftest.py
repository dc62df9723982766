"""Shared by the package's tests: the `brake-corner` binary they compare with (built before
the tests; BRAKE_CORNER_CLI points at another one), CSV read back exactly, bitwise equality."""

import csv
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
CLI = Path(os.environ.get("BRAKE_CORNER_CLI", ROOT / "target" / "release" / "brake-corner"))


def run_cli(*args):
    """Runs `brake-corner ARGS…` and returns its standard output."""
    assert CLI.is_file(), f"{CLI}: build it with `cargo build --release` (or set BRAKE_CORNER_CLI)"
    done = subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout


def read_csv(path):
    """The columns of a CSV of numbers, each parsed by float() (correctly rounded: the text
    the CLI writes round-trips to the very number it wrote)."""
    with open(path, newline="") as file:
        reader = csv.reader(file)
        names = next(reader)
        rows = [[float(v) for v in row] for row in reader]
    table = np.array(rows, dtype=np.float64).reshape(len(rows), len(names))
    return {name: table[:, i] for i, name in enumerate(names)}


def write_csv(path, columns):
    """Writes named columns with repr() numbers (shortest round-trip text)."""
    names = list(columns)
    with open(path, "w", newline="") as file:
        file.write(",".join(names) + "\n")
        for row in zip(*(columns[n] for n in names)):
            file.write(",".join(repr(float(v)) for v in row) + "\n")


def same_bits(a, b):
    """Equal bit for bit, with ±0 equal (the CLI's CSV writes -0 as 0): adding +0 turns -0
    into +0 and leaves every other number, NaN included, as it is."""
    a, b = np.asarray(a, dtype=np.float64) + 0.0, np.asarray(b, dtype=np.float64) + 0.0
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


@pytest.fixture(scope="session")
def cli():
    return run_cli

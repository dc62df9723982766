"""The FMI 3.0 archive through a third importer, `fmi-sim` (crate fmi-sim 0.7.0, installed
with cargo into target/tools on first use and kept there): plain, with early return, with
Event Mode and with both, on the 2^-11 s grid, the archive as built. Its model-description
parser (crate fmi-schema 0.8) refuses the Float64 attributes `unit` and `displayUnit` that the
FMI 3.0 schema allows; the archive gives the units through `<TypeDefinitions>` and
`declaredType` instead (docs/fmi3.md), which it reads."""

import csv
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fmu3_helpers import B, H, OUTPUTS, SWITCHES_TO_STANDSTILL, built_fmu3, fmi2_result, on_grid
from fmu_helpers import ROOT

FMI_SIM_VERSION = "0.7.0"
TOOLS = ROOT / "target" / "tools"


def fmi_sim():
    """The fmi-sim binary: on PATH, in ~/.cargo/bin, or installed into target/tools."""
    for candidate in (shutil.which("fmi-sim"), Path.home() / ".cargo" / "bin" / "fmi-sim", TOOLS / "bin" / "fmi-sim"):
        if candidate and Path(candidate).exists():
            return Path(candidate)
    subprocess.run(["cargo", "install", "--locked", "fmi-sim", "--version", FMI_SIM_VERSION, "--root", str(TOOLS)],
                   check=True)
    return TOOLS / "bin" / "fmi-sim"


@pytest.fixture(scope="module")
def archive():
    return built_fmu3()


def run(archive, tmp_path, *flags):
    """fmi-sim's rows (every communication point, every early return) as a structured array."""
    out = tmp_path / "out.csv"
    subprocess.run([str(fmi_sim()), "--model", str(archive), "-o", str(out), "co-simulation", "--step", repr(H),
                    "-n", "0", *flags], check=True, capture_output=True)
    with open(out) as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert {"time", *OUTPUTS} <= set(header)
    dtype = [(name, float) for name in header]
    values = [tuple(1.0 if v == "true" else 0.0 if v == "false" else float(v) for v in row) for row in body]
    return np.array(values, dtype=dtype)


@pytest.fixture(scope="module")
def plain():
    return fmi2_result()


def off_grid(result):
    return result[result["time"] != np.rint(result["time"] / H) * H]


def assert_grid_rows_are_plain(result, plain):
    grid = on_grid(result)
    for name in ("time", *OUTPUTS):
        assert np.array_equal(grid[name], plain[name].astype(float)), name


def test_fmi_sim_plain_is_the_fmi2_archive_bit_for_bit(archive, plain, tmp_path):
    result = run(archive, tmp_path)
    assert len(result) == len(plain)
    assert_grid_rows_are_plain(result, plain)


def test_fmi_sim_with_early_return_stops_at_every_contact_switch(archive, plain, tmp_path):
    result = run(archive, tmp_path, "--early-return-allowed")
    assert_grid_rows_are_plain(result, plain)
    returns = off_grid(result)
    assert np.all(np.diff(result["time"]) > 0), "no return at the same instant twice"
    standstill = plain["time"][np.argmax(plain["stuck"])]
    moved = np.diff(result["events"]) != 0
    switches = result[1:][moved]
    assert np.all(np.isin(switches["time"], returns["time"]))
    assert np.sum(switches["time"] <= standstill) == SWITCHES_TO_STANDSTILL
    assert np.max(np.abs(np.abs(switches["delta"]) - B)) < 1e-12


def test_fmi_sim_with_event_mode_switches_in_the_update(archive, plain, tmp_path):
    result = run(archive, tmp_path, "--early-return-allowed", "--event-mode-used")
    assert_grid_rows_are_plain(result, plain)
    returns = off_grid(result)
    before, after = returns[0::2], returns[1::2]
    assert np.array_equal(before["time"], after["time"]), "a row before and after each event's update"
    switched = before["events"] != after["events"]
    standstill = plain["time"][np.argmax(plain["stuck"])]
    assert np.sum(switched & (before["time"] <= standstill)) == SWITCHES_TO_STANDSTILL
    assert np.all(before["contact"][switched] != after["contact"][switched])


def test_fmi_sim_with_event_mode_only_is_asked_to_handle_events_at_step_ends(archive, plain, tmp_path):
    result = run(archive, tmp_path, "--event-mode-used")
    assert_grid_rows_are_plain(result, plain)
    # fmi-sim records the row again after the event handling the FMU asked for at a step's end.
    repeated = result["time"][1:] == result["time"][:-1]
    assert np.sum(repeated) > SWITCHES_TO_STANDSTILL / 2
    assert len(off_grid(result)) == 0

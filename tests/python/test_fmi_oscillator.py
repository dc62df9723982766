"""The FMI layer (fmi-export) proven generic: its second model, the damped oscillator of
fmi-export/tests/oscillator, exported through the same macro and packaged by the same code as
BrakeCorner.fmu, passes fmpy's validation and simulates to its closed-form solution."""

import pathlib
import subprocess

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def oscillator():
    """The packaged Oscillator.fmu, rebuilt if its sources changed (cargo prints its path)."""
    run = subprocess.run(["cargo", "run", "--release", "-q", "-p", "fmi-oscillator"], cwd=ROOT, check=True,
                         capture_output=True, text=True)
    return run.stdout.strip().splitlines()[-1]


def closed_form(t, omega, zeta, x0, v0):
    """x and v of x'' + 2 zeta omega x' + omega^2 x = 0, underdamped (zeta < 1)."""
    damped = omega * np.sqrt(1 - zeta**2)
    a, b = x0, (v0 + zeta * omega * x0) / damped
    decay = np.exp(-zeta * omega * t)
    cos, sin = np.cos(damped * t), np.sin(damped * t)
    x = decay * (a * cos + b * sin)
    v = decay * ((b * damped - zeta * omega * a) * cos - (a * damped + zeta * omega * b) * sin)
    return x, v


def test_passes_fmpys_validation(oscillator):
    assert validate_fmu(oscillator) == []
    md = read_model_description(oscillator, validate=True)
    assert (md.fmiVersion, md.coSimulation.modelIdentifier) == ("2.0", "Oscillator")


@pytest.mark.parametrize("start", [{}, {"zeta": 0.05, "x0": -0.5, "v0": 2.0, "omega": 3.0}])
def test_simulates_to_the_closed_form(oscillator, start):
    parameters = {"omega": 2 * np.pi, "zeta": 0.1, "x0": 1.0, "v0": 0.0} | start
    result = simulate_fmu(oscillator, validate=True, output_interval=0.01, start_values=start, output=["x", "v"])
    assert result["time"][-1] == pytest.approx(10.0)
    x, v = closed_form(result["time"], **parameters)
    assert np.max(np.abs(result["x"] - x)) < 1e-6
    assert np.max(np.abs(result["v"] - v)) < 1e-6
    # Not trivially close: at the end the oscillation is still a thousand times the tolerance.
    assert np.max(np.abs(result["x"][-100:])) > 1e-3

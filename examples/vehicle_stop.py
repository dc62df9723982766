#!/usr/bin/env python3
"""The corner braking a quarter vehicle (docs/model.md §8), run from BrakeCornerVehicle.ssp in
fmpy: prints the regime table (`brake-corner regimes` on the corner's step outputs), the
vehicle speed and the stopping distance.

    cargo run --release -p fmu                 # writes target/fmu/BrakeCornerVehicle.ssp
    python examples/vehicle_stop.py [--h 2^-11] [--csv FILE]

fmpy's simulate_ssp steps both FMUs at once (Jacobi) and ignores the SSP's parameter
bindings: they are passed as its `parameter_set` (the corner's inertia_ratio that makes its
flywheel the wheel, and input_extrapolation = 1 for both FMUs). A result row holds the
connectors after the step that starts at the row's time.
"""

import argparse
import csv
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

ROOT = Path(__file__).resolve().parents[1]
SSP = ROOT / "target" / "fmu" / "BrakeCornerVehicle.ssp"
CLI = ROOT / "target" / "release" / "brake-corner"
STEP_COLUMNS = ["T_norm_max", "T_norm_min", "omega1", "impacts_step", "contact_pos_step", "free_step"]


def ssp_parameters(ssp):
    """The SSP's own parameter bindings as fmpy's `parameter_set`."""
    return ParameterSet(parameters=[
        Parameter(name=f"{c.name}.{p.name}", type=p.type, value=p.value)
        for c in read_ssd(str(ssp)).system.elements
        for b in c.parameterBindings for s in b.parameterValues for p in s.parameters])


def step(text):
    return 2.0 ** int(text[2:]) if text.startswith("2^") else float(text)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--h", type=step, default=2.0**-11, help="communication step [s] (2^-11 by default)")
    ap.add_argument("--stop-time", type=float, default=21.0)
    ap.add_argument("--csv", type=Path, help="also keep the step outputs here")
    a = ap.parse_args(argv)
    if not SSP.exists():
        sys.exit(f"{SSP} is missing: cargo run --release -p fmu")

    result = simulate_ssp(str(SSP), stop_time=a.stop_time, step_size=a.h, parameter_set=ssp_parameters(SSP))
    time = result["time"] + a.h
    omega1, v, x = result["corner.omega1"], result["vehicle.v"], result["vehicle.x"]

    path = a.csv or Path(tempfile.mkdtemp()) / "steps.csv"
    with open(path, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(["time"] + STEP_COLUMNS)
        out.writerows(zip(time.tolist(), *[np.asarray(result[f"corner.{c}"], dtype=float).tolist() for c in STEP_COLUMNS]))
    table = subprocess.run([str(CLI), "regimes", str(path)], check=True, capture_output=True, text=True).stdout

    print(f"BrakeCornerVehicle.ssp in fmpy, h = {a.h:g} s\n")
    print(table)
    stopped = np.flatnonzero(omega1 <= 0.0)
    for t in (5.0, 10.0, 15.0):
        print(f"v({t:g} s) = {np.interp(t, time, v):.3f} m/s")
    if stopped.size:
        k = stopped[0]
        print(f"rotor standstill at {time[k]:.4f} s: v = {v[k]:.3f} m/s, stopping distance {x[k]:.2f} m")
    else:
        print(f"no standstill by {a.stop_time:g} s: v = {v[-1]:.3f} m/s, {x[-1]:.2f} m travelled")
    return 0


if __name__ == "__main__":
    sys.exit(main())

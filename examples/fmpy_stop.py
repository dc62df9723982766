"""BrakeCorner.fmu from Python with fmpy: the paper's stop, then a vehicle-style pressure input.

    .venv/bin/python examples/fmpy_stop.py [path/to/BrakeCorner.fmu]
"""

import sys

import numpy as np
from fmpy import simulate_fmu

fmu = sys.argv[1] if len(sys.argv) > 1 else "target/fmu/BrakeCorner.fmu"

# The default experiment is the paper's stop (0-21 s). fmpy thins its output to <= 1000 points
# unless told otherwise: ask for every 2^-11 s to resolve the 23 Hz resonance.
stop = simulate_fmu(fmu, output_interval=2**-11, output=["T_norm", "omega1", "delta", "contact", "events"])
at_rest = np.argmax(stop["omega1"] <= 0)
print(f"standstill at t = {stop['time'][at_rest]:.4f} s after {stop['events'][at_rest]} contact switches")
print(f"peak T/Tr = {stop['T_norm'].max():.2f}")

# Co-simulation: the brake is released at 5 s and the vehicle drives the wheel from 6 s on.
signals = np.array(
    [(0.0, 1.7e5, 0.0), (5.0, 1.7e5, 0.0), (5.0, 0.0, 0.0), (6.0, 0.0, 0.0), (6.0, 0.0, 30.0), (8.0, 0.0, 30.0)],
    dtype=[("time", np.float64), ("p_r", np.float64), ("T_ext", np.float64)],
)
drive = simulate_fmu(fmu, stop_time=8.0, output_interval=0.01, input=signals, output=["omega1", "Tf", "T"])
for t in (4.99, 5.99, 8.0):
    i = np.argmin(abs(drive["time"] - t))
    print(f"t = {drive['time'][i]:.2f} s: {drive['omega1'][i] * 30 / np.pi:7.1f} rev/min, friction {drive['Tf'][i]:6.2f} N.m")

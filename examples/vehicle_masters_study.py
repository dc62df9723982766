#!/usr/bin/env python3
"""The coupling error of BrakeCornerVehicle against the communication step (docs/model.md §8):
the three open masters (fmpy, libcosim, ecos: Jacobi, both FMUs extrapolating their inputs)
and a Gauss–Seidel loop over the same two FMUs (the corner first, then the vehicle with the
corner's new ω2; no extrapolation), at h = 2⁻¹³, 2⁻¹¹, 2⁻⁹, 2⁻⁷ and 1e-2 s, against the
monolithic reference (tests/python/vehicle_reference.py).

Per run: T̄pp error per regime from the step outputs T_norm_max/min over the reference's
windows (docs/model.md §6a), the standstill, and where the coupling failed; per master the
largest step within 2 % in every regime. For Gauss–Seidel, also the regime table that
`brake-corner regimes` reads from the step outputs alone. The tests check 2⁻¹¹ s only
(tests/python/test_vehicle_masters.py); this is the study. A few minutes.

    cargo run --release -p fmu && cargo build --release --bin brake-corner
    python examples/vehicle_masters_study.py [--master fmpy|libcosim|ecos|gs ...] [--h 2^-9 ...]
"""

import argparse
import csv
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "python"))
import test_vehicle_masters as masters  # noqa: E402  (the README's snippets)
import vehicle_reference as vr  # noqa: E402

STEPS = {"2^-13": 2.0**-13, "2^-11": 2.0**-11, "2^-9": 2.0**-9, "2^-7": 2.0**-7, "1e-2": 1e-2}
WITHIN = 0.02
STOP = 21.0


def gauss_seidel_run(h, stop):
    """The corner steps first; the vehicle then steps with the corner's new ω2."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    params = {p.name: p.value for p in masters.ssp_parameters(masters.SSP).parameters}
    slaves = {}
    for name, file in (("corner", "BrakeCorner.fmu"), ("vehicle", "QuarterVehicle.fmu")):
        path = str(masters.FMU_DIR / file)
        md = read_model_description(path)
        s = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName=name)
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        vr_of = {v.name: v.valueReference for v in md.modelVariables}
        slaves[name] = (s, vr_of)
    corner, cv = slaves["corner"]
    vehicle, vv = slaves["vehicle"]
    corner.setReal([cv["inertia_ratio"]], [float(params["corner.inertia_ratio"])])
    for s, _ in slaves.values():
        s.enterInitializationMode()
        s.exitInitializationMode()
    reals = ["T_norm", "omega1", "omega2", "T_norm_max", "T_norm_min"]
    rows, torque = [], vehicle.getReal([vv["T_wheel"]])[0]
    for k in range(round(stop / h)):
        corner.setReal([cv["T_ext"]], [torque])
        corner.doStep(k * h, h)
        values = corner.getReal([cv[n] for n in reals])
        vehicle.setReal([vv["omega_w"]], [values[2]])
        vehicle.doStep(k * h, h)
        torque, v = vehicle.getReal([vv["T_wheel"], vv["v"]])
        counts = [corner.getInteger([cv["impacts_step"]])[0]] + [float(b) for b in
                                                                 corner.getBoolean([cv["contact_pos_step"], cv["free_step"]])]
        rows.append([(k + 1) * h] + values + [v] + counts)
    for s, _ in slaves.values():
        s.terminate()
        s.freeInstance()
    return dict(zip(["time"] + reals + ["v"] + masters.STEP_COUNTS, np.array(rows).T))


RUNNERS = {
    "fmpy": lambda h: masters.fmpy_run(masters.SSP, h, STOP),
    "libcosim": lambda h: masters.libcosim_run(masters.SSP, h, STOP),
    "ecos": lambda h: masters.ecos_run(masters.SSP, h, STOP),
    "gs": lambda h: gauss_seidel_run(h, STOP),
}
TITLES = {
    "fmpy": "fmpy.ssp (Jacobi, extrapolated inputs; connections start at 0)",
    "libcosim": "libcosim from the SSP (Jacobi, extrapolated inputs; integer-nanosecond clock)",
    "ecos": "ecos (Jacobi, extrapolated inputs)",
    "gs": "Gauss-Seidel over the FMUs (corner first; inputs held)",
}


def step_table(run):
    """`brake-corner regimes` on the step outputs alone."""
    columns = ["time", "T_norm_max", "T_norm_min", "omega1"] + masters.STEP_COUNTS
    path = Path(tempfile.mkdtemp()) / "steps.csv"
    with open(path, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(columns)
        out.writerows(zip(*[np.asarray(run[c], dtype=float).tolist() for c in columns]))
    cli = ROOT / "target" / "release" / "brake-corner"
    return json.loads(subprocess.run([str(cli), "regimes", "--json", str(path)], check=True, capture_output=True,
                                     text=True).stdout)


def study(master, steps, reference):
    expected = np.array([r["t_norm_pp"] for r in masters.reference_regimes(reference)])
    print(f"\n{TITLES[master]}")
    print(f"{'h':<7} {'standstill [s]':>22} {'T̄pp error per regime [%] (full, single, double, full)':>58}")
    largest, broken = None, False
    for label, h in sorted(steps.items(), key=lambda s: s[1]):
        wall = time.perf_counter()
        try:
            run = RUNNERS[master](h)
            failure = None
        except Exception as e:  # a master that gives up reports it its own way
            run, failure = None, f"{type(e).__name__}: {str(e).splitlines()[0][:80]}"
        wall = time.perf_counter() - wall
        if run is None or len(run["time"]) == 0:
            print(f"{label:<7} failed ({failure}) [{wall:.1f} s]")
            broken = True
            continue
        stopped = np.flatnonzero(run["omega1"] <= 0.0)
        standstill = run["time"][stopped[0]] if stopped.size else None
        reached = run["time"][-1] >= min(STOP, reference["stop_time"]) - 1e-9
        errors = masters.pp_per_regime(run, reference, low="T_norm_min", high="T_norm_max") / expected - 1.0 \
            if reached and standstill and standstill > masters.reference_regimes(reference)[-1]["t_start"] else None
        stop = "none" if standstill is None else f"{standstill:9.4f} ({1e3 * (standstill - reference['stop_time']):+7.1f} ms)"
        pp = "-" if errors is None else "".join(f"{100 * e:+9.2f}" for e in errors)
        ok = errors is not None and np.all(np.abs(errors) < WITHIN)
        broken |= not ok
        if not broken:
            largest = label
        note = "" if errors is not None else "  unstable: false standstill or failed run"
        print(f"{label:<7} {stop:>22} {pp:>58}  [{wall:.1f} s]{note}")
        if master == "gs" and errors is not None:
            table = step_table(run)
            rows = [r for r in table["rows"] if not r["startup"]]
            own = [r["t_norm_pp"] for r in rows]
            same = len(own) == len(expected)
            worst = max(abs(a / b - 1) for a, b in zip(own, expected)) if same else None
            print(f"        regime table of the step outputs: {', '.join(f'{v:.3f}' for v in own)}"
                  + (f" (worst {100 * worst:+.2f} %)" if same else " (other regimes)"))
    print(f"largest step within {100 * WITHIN:.0f} % in every regime (from the smallest up): {largest or 'none'}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--master", action="append", choices=list(RUNNERS))
    ap.add_argument("--h", action="append", choices=list(STEPS))
    a = ap.parse_args(argv)
    reference = vr.summary(vr.run_coupled())
    regimes = " / ".join(f"{r['t_norm_pp']:.3f}" for r in masters.reference_regimes(reference))
    print(f"reference: standstill {reference['stop_time']:.4f} s, T̄pp {regimes}")
    for master in a.master or list(RUNNERS):
        study(master, {k: STEPS[k] for k in (a.h or STEPS)}, reference)
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""The coupling error of the corner with a vehicle that holds its input, against the
communication step (docs/model.md §8): the three open masters (fmpy.ssp, libcosim from the SSP,
ecos: all Jacobi) and a Gauss–Seidel loop over the same FMUs (the corner first, then the vehicle
with the corner's new plain ω2), for both vehicles (QuarterVehicle, BrushVehicle), at
h = 2⁻¹³ … 2⁻⁷ and 1e-2 s, against the monolithic references (tests/python/vehicle_reference.py).

Corner-side methods (the vehicle's input_extrapolation stays 0: a partner that does nothing):
  defaults       coupling 0, input_extrapolation 0
  extrapolation  input_extrapolation 1 (T_ext at the midpoint of its linear extrapolation)
  coupling       coupling 1, what the SSP binds (the corner's predictive flange)
and, for comparison, `both` (both FMUs extrapolating: the project's cooperating vehicle).

Per run: the worst T̄pp error over the regimes, read by the regime table on T_norm, omega1 and
delta sampled at the communication points against the reference's table sampled at the same
rate, and the standstill (the first sample with omega1 <= 0). The tests check 2⁻¹¹ s only
(tests/python/test_vehicle_masters.py); this is the study. Several minutes (fmpy's loop is
Python).

    cargo run --release -p fmu
    python examples/vehicle_masters_study.py [--master fmpy|libcosim|ecos|gs ...] [--h 2^-9 ...]
        [--method coupling ...] [--vehicle QuarterVehicle|BrushVehicle ...]
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "python"))
import test_vehicle_masters as masters  # noqa: E402  (the README's snippets)
import vehicle_reference as vr  # noqa: E402

STEPS = {"2^-13": 2.0**-13, "2^-11": 2.0**-11, "2^-10": 2.0**-10, "2^-9": 2.0**-9, "2^-7": 2.0**-7, "1e-2": 1e-2}
STOP = 21.0
# method: the Integer parameters (corner and vehicle) that differ from the FMUs' defaults
METHODS = {
    "defaults": {},
    "extrapolation": {"corner.input_extrapolation": 1},
    "coupling": {"corner.coupling": 1},
    "both": {"corner.input_extrapolation": 1, "vehicle.input_extrapolation": 1},
}


def parameters(ssp, method):
    """The SSP's inertia_ratio binding and the method's Integer parameters (the SSP's own
    coupling binding replaced)."""
    from fmpy.ssp.ssd import Parameter, ParameterSet

    bound = [p for p in masters.ssp_parameters(ssp).parameters if p.name == "corner.inertia_ratio"]
    return ParameterSet(parameters=bound + [Parameter(name=n, type="Integer", value=str(v))
                                            for n, v in METHODS[method].items()])


def fmpy_run(ssp, h, method):
    from fmpy.ssp.simulation import simulate_ssp

    result = simulate_ssp(str(ssp), stop_time=STOP, step_size=h, parameter_set=parameters(ssp, method))
    return {"time": result["time"] + h, **{n: result[f"corner.{n}"] for n in ("T_norm", "omega1", "delta")}}


def libcosim_run(ssp, h, method):
    """libcosim applies the SSP's bindings; the method's values are set as initial values."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(str(ssp), step_size=round(h * 1e9))
    index = {s.name.decode(): s.index for s in execution.slave_infos()}
    variables = {name: {v.name.decode(): v.reference for v in execution.slave_variables(i)} for name, i in index.items()}
    settings = {"corner.coupling": 0, **METHODS[method]}
    for name, value in settings.items():
        slave, variable = name.split(".")
        execution.integer_initial_value(index[slave], variables[slave][variable], value)
    steps = round(STOP / h)
    observer = CosimObserver.create_time_series(buffer_size=steps + 10)
    execution.add_observer(observer)
    for n in ("T_norm", "omega1", "delta"):
        observer.start_time_series(index["corner"], variables["corner"][n], CosimVariableType.REAL)
    execution.simulate_until(round(STOP * 1e9))
    out = {}
    for n in ("T_norm", "omega1", "delta"):
        times, _, values = observer.time_series_real_samples(index["corner"], variables["corner"][n], from_step=1,
                                                             sample_count=steps + 5)
        out[n], out["time"] = np.array(values), np.array(times) * 1e-9
    return out


def ecos_run(ssp, h, method):
    """ecos with the SSP's set `coupled` (values set before init do not outlast it)."""
    from ecospy import EcosSimulation

    sim = EcosSimulation(ssp_path=str(ssp), step_size=h)
    sim.init(parameter_set="coupled")
    names = [f"corner::{n}" for n in ("T_norm", "omega1", "delta")]
    rows = [[sim.step()] + [sim.get_real(n) for n in names] for _ in range(round(STOP / h))]
    sim.terminate()
    return dict(zip(["time", "T_norm", "omega1", "delta"], np.array(rows).T))


def gs_run(system, h, method):
    ssp, _, vehicle_fmu, _ = masters.SYSTEMS[system]
    params = {p.name: p.value for p in masters.ssp_parameters(ssp).parameters}
    return masters.gauss_seidel_run(vehicle_fmu, h, STOP, params)


RUNNERS = {"fmpy": fmpy_run, "libcosim": libcosim_run, "ecos": ecos_run}


def cell(run, reference):
    errors, stop = masters.table_errors(run, reference)
    off = "" if stop is None else f"{1e3 * (stop - reference['stop_time']):+.0f} ms"
    if stop is not None and stop < reference["stop_time"] - 0.5:
        return f"false standstill {stop:.1f} s"
    if errors is None:
        return f"regimes lost; {off or 'no standstill'}"
    return f"{100 * max(abs(e) for e in errors):.2f} %; {off or 'no standstill'}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--master", action="append", choices=list(RUNNERS) + ["gs"])
    ap.add_argument("--h", action="append", choices=list(STEPS))
    ap.add_argument("--method", action="append", choices=list(METHODS))
    ap.add_argument("--vehicle", action="append", choices=list(masters.SYSTEMS))
    a = ap.parse_args(argv)
    steps = {k: STEPS[k] for k in (a.h or STEPS)}
    for system in a.vehicle or masters.SYSTEMS:
        ssp, _, _, vehicle = masters.SYSTEMS[system]
        run = vr.run_coupled(vehicle=vehicle)
        references = {label: vr.summary(run, 1.0 / h) for label, h in steps.items()}
        print(f"\n{system}: reference standstill {run.stop_time:.4f} s; cells: worst T̄pp error per regime, "
              "standstill error")
        print("| master | method | " + " | ".join(steps) + " |")
        print("|---|---|" + "---|" * len(steps))
        for master in a.master or list(RUNNERS) + ["gs"]:
            # ecos applies the SSP's set `coupled` over any value set before init: its method only.
            methods = ["-"] if master == "gs" else ["coupling"] if master == "ecos" else a.method or list(METHODS)
            for method in methods:
                cells = []
                for label, h in steps.items():
                    wall = time.perf_counter()
                    try:
                        out = gs_run(system, h, method) if master == "gs" else RUNNERS[master](ssp, h, method)
                        text = cell(out, references[label])
                    except Exception as e:  # a master that gives up reports it its own way
                        text = f"failed ({type(e).__name__})"
                    cells.append(text)
                    print(f"  {master} {method} {label}: {text} [{time.perf_counter() - wall:.1f} s]", file=sys.stderr)
                print(f"| {master} | {method} | " + " | ".join(cells) + " |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

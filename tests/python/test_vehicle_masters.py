"""BrakeCornerVehicle.ssp (and its OSP system structure) in the three open masters at
h = 2⁻¹¹ s, against the monolithic reference (tests/python/vehicle_reference.py,
docs/model.md §8): fmpy (fmpy.ssp.simulate_ssp), libcosim (libcosimpy, from the SSP and from
the OSP folder) and ecos (ecospy). All three step both FMUs at once (Jacobi); the FMUs
extrapolate their inputs over the step (input_extrapolation = 1, bound by the SSP).

- every regime's T̄pp within 2 % of the reference's (read over the reference's windows,
  docs/model.md §6a), the standstill within 5 ms, v within 1e-3 m/s;
- the masters within 1e-3 of each other in every regime's T̄pp, read from the step outputs
  T_norm_max/min (samples at the communication points alone differ more: fmpy's zero start of
  the connections shifts the run by a few ms, and a peak then falls elsewhere between samples);
- the regime table of the step outputs (`brake-corner regimes`) is the reference's.

The functions `fmpy_run`, `libcosim_run` and `ecos_run` are the README's snippets (docs/model.md §8
"In a vehicle co-simulation"). About 25 s in all."""

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import vehicle_reference as vr  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
FMU_DIR = ROOT / "target" / "fmu"
SSP = FMU_DIR / "BrakeCornerVehicle.ssp"
OSP = FMU_DIR / "osp"
H = 2.0**-11
STOP = 21.0
CORNER = ["T_norm", "omega1", "omega2", "delta", "T_norm_max", "T_norm_min"]
# The step outputs that are counts and flags (fmpy records every connector).
STEP_COUNTS = ["impacts_step", "contact_pos_step", "free_step"]
VEHICLE = ["v", "x", "Fx"]
PP_LIMIT = 0.02
AGREEMENT = 1e-3


# ---- the README's snippets ------------------------------------------------------------------


def ssp_parameters(ssp):
    """The SSP's own parameter bindings as fmpy's `parameter_set` (simulate_ssp ignores them)."""
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

    return ParameterSet(parameters=[
        Parameter(name=f"{c.name}.{p.name}", type=p.type, value=p.value)
        for c in read_ssd(str(ssp)).system.elements
        for b in c.parameterBindings for s in b.parameterValues for p in s.parameters])


def fmpy_run(ssp, h, stop):
    from fmpy.ssp.simulation import simulate_ssp

    result = simulate_ssp(str(ssp), stop_time=stop, step_size=h, parameter_set=ssp_parameters(ssp))
    # A row holds the connectors after the step that starts at its time.
    return {"time": result["time"] + h, **{n: result[f"corner.{n}"] for n in CORNER + STEP_COUNTS},
            **{n: result[f"vehicle.{n}"] for n in VEHICLE}}


def libcosim_run(config, h, stop):
    """`config`: the .ssp, or the OSP folder (its BaseStepSize, 2⁻¹¹ s, is the step: h must be it)."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    if str(config).endswith(".ssp"):
        execution = CosimExecution.from_ssp_file(str(config), step_size=round(h * 1e9))  # integer ns
    else:
        execution = CosimExecution.from_osp_config_file(str(config))
    steps = round(stop / h)
    # The time-series observer keeps 10 000 samples unless told more.
    observer = CosimObserver.create_time_series(buffer_size=steps + 10)
    execution.add_observer(observer)
    index = {s.name.decode(): s.index for s in execution.slave_infos()}
    wanted = [("corner", n) for n in CORNER] + [("vehicle", n) for n in VEHICLE]
    refs = {}
    for slave, name in wanted:
        variables = {v.name.decode(): v.reference for v in execution.slave_variables(index[slave])}
        refs[name] = (index[slave], variables[name])
        observer.start_time_series(*refs[name], CosimVariableType.REAL)
    execution.simulate_until(round(stop * 1e9))  # integer nanoseconds
    out = {}
    for name, (slave, ref) in refs.items():
        times, _, values = observer.time_series_real_samples(slave, ref, from_step=1, sample_count=steps + 5)
        out[name], out["time"] = np.array(values), np.array(times) * 1e-9
    return out


def ecos_run(ssp, h, stop):
    from ecospy import EcosSimulation

    sim = EcosSimulation(ssp_path=str(ssp), step_size=h)
    sim.init(parameter_set="coupled")  # ecos applies a parameter set only when it is named
    names = [f"corner::{n}" for n in CORNER] + [f"vehicle::{n}" for n in VEHICLE]
    rows = [[sim.step()] + [sim.get_real(n) for n in names] for _ in range(round(stop / h))]
    sim.terminate()
    return dict(zip(["time"] + CORNER + VEHICLE, np.array(rows).T))


# ---- the checks -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def systems():
    """The FMUs and the systems, rebuilt if their sources changed."""
    subprocess.run(["cargo", "run", "--release", "-q", "-p", "fmu"], cwd=ROOT, check=True, capture_output=True)
    assert SSP.exists() and (OSP / "OspSystemStructure.xml").exists()


@pytest.fixture(scope="module")
def reference():
    return vr.summary(vr.run_coupled())


RUNS = {
    "fmpy": lambda: fmpy_run(SSP, H, STOP),
    "libcosim (SSP)": lambda: libcosim_run(SSP, H, STOP),
    "libcosim (OSP)": lambda: libcosim_run(OSP, H, STOP),
    "ecos": lambda: ecos_run(SSP, H, STOP),
}


@pytest.fixture(scope="module")
def runs(systems):
    return {name: run() for name, run in RUNS.items()}


def reference_regimes(reference):
    return [r for r in reference["regime_table"]["rows"] if not r["startup"]]


def reading_window(row):
    """docs/model.md §6a: all of an impact regime, the core of a full-contact one."""
    t0, t1 = row["t_start"], row["t_end"]
    if row["kind"] != "full contact":
        return t0, t1
    if t1 - t0 - 2 * vr.CORE_MARGIN >= vr.SHORT_CORE:
        return t0 + vr.CORE_MARGIN, t1 - vr.CORE_MARGIN
    middle = (t0 + t1) / 2
    return middle - vr.SHORT_CORE / 2, middle + vr.SHORT_CORE / 2


def pp_per_regime(run, reference, low="T_norm", high="T_norm"):
    """T̄pp over each reference window: from the samples, or from the step outputs."""
    values = []
    for row in reference_regimes(reference):
        w0, w1 = reading_window(row)
        inside = (run["time"] >= w0) & (run["time"] <= w1)
        values.append(run[high][inside].max() - run[low][inside].min())
    return np.array(values)


def test_every_master_is_within_2_percent_of_the_reference_per_regime(runs, reference):
    expected = np.array([r["t_norm_pp"] for r in reference_regimes(reference)])
    for name, run in runs.items():
        for how in ({}, {"low": "T_norm_min", "high": "T_norm_max"}):
            errors = pp_per_regime(run, reference, **how) / expected - 1.0
            assert np.all(np.abs(errors) < PP_LIMIT), f"{name} {how}: {np.round(100 * errors, 2)} %"
        stopped = run["time"][np.argmax(run["omega1"] <= 0.0)]
        assert np.any(run["omega1"] <= 0.0) and stopped == pytest.approx(reference["stop_time"], abs=5e-3), name
        v = np.interp(reference["speed_times"], run["time"], run["v"])
        assert np.max(np.abs(v - reference["v"])) < 1e-3, name


def test_the_masters_agree_within_1e_3_per_regime_on_the_step_outputs(runs, reference):
    pp = {name: pp_per_regime(run, reference, low="T_norm_min", high="T_norm_max") for name, run in runs.items()}
    ecos = pp["ecos"]
    for name, values in pp.items():
        assert np.all(np.abs(values / ecos - 1.0) < AGREEMENT), f"{name} against ecos: {values / ecos - 1.0}"
    # libcosim reads the same files either way.
    assert np.array_equal(pp["libcosim (SSP)"], pp["libcosim (OSP)"])


def test_the_extremes_of_a_step_hold_its_samples(runs):
    for name, run in runs.items():
        assert np.all(run["T_norm_max"] >= run["T_norm"]) and np.all(run["T_norm_min"] <= run["T_norm"]), name
        # Coarser than the shaft mode's peaks: the samples alone miss some of their height.
        assert np.max(run["T_norm_max"] - run["T_norm"]) > 1e-3, name


def test_the_regime_table_of_the_step_outputs_is_the_references(runs, reference, tmp_path):
    # `brake-corner regimes` on the step outputs fmpy recorded (flags as 0/1).
    from fmu_helpers import built_cli

    run = runs["fmpy"]
    columns = ["time", "T_norm_max", "T_norm_min", "omega1"] + STEP_COUNTS
    path = tmp_path / "steps.csv"
    with open(path, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(columns)
        out.writerows(zip(*[np.asarray(run[c], dtype=float).tolist() for c in columns]))
    table = json.loads(subprocess.run([str(built_cli()), "regimes", "--json", str(path)], check=True,
                                      capture_output=True, text=True).stdout)
    rows = [r for r in table["rows"] if not r["startup"]]
    expected = reference_regimes(reference)
    assert [r["kind"] for r in rows] == [{"full contact": "full-contact", "single-sided": "single-sided",
                                           "double-sided": "double-sided"}[r["kind"]] for r in expected]
    for row, ref in zip(rows, expected):
        assert row["t_norm_pp"] == pytest.approx(ref["t_norm_pp"], rel=PP_LIMIT), (row, ref)
        assert abs(row["impacts"] - ref["impacts"]) <= 2, (row, ref)


def test_the_vehicle_stop_example_prints_the_stop(systems, reference):
    out = subprocess.run([sys.executable, str(ROOT / "examples" / "vehicle_stop.py")], check=True,
                         capture_output=True, text=True).stdout
    assert "double-sided impacts" in out and "single-sided impacts" in out
    for t, v in zip(reference["speed_times"], reference["v"]):
        assert float(out.split(f"v({t:g} s) = ")[1].split()[0]) == pytest.approx(v, abs=1e-2), out
    distance = float(out.split("stopping distance ")[1].split()[0])
    assert distance == pytest.approx(reference["x_stop"], abs=0.05)

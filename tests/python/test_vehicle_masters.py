"""BrakeCornerVehicle.ssp and BrakeCornerBrushVehicle.ssp (and their OSP system structures) in
the three open masters at h = 2⁻¹¹ s, against the monolithic references
(tests/python/vehicle_reference.py, docs/model.md §8): fmpy (fmpy.ssp.simulate_ssp), libcosim
(libcosimpy, from the SSP and from the OSP folder) and ecos (ecospy). All three step both FMUs
at once (Jacobi); the vehicle holds its input, the corner makes the coupling right on its own
(coupling = 1, bound by the SSP: it sends omega2_pred and holds T_ext at its extrapolated mean).

- every regime's T̄pp within 1 % of the reference's, both read by the regime table on T_norm,
  omega1 and delta sampled at the communication points (the reference at the same rate), and
  the standstill no further off than Gauss–Seidel's (within one step), for both vehicles;
- Gauss–Seidel over the same FMUs (the corner first, plain omega2, coupling off) within 1 %;
- a master loop that passes output derivatives to input derivatives both ways at 2⁻¹⁰ s at
  least halves the error of the same loop without them;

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
# The second vehicle (a brush tire, another mass): the same corner side, another partner.
BRUSH_SSP = FMU_DIR / "BrakeCornerBrushVehicle.ssp"
BRUSH_OSP = FMU_DIR / "osp-brush"
# system: (SSP, OSP folder, vehicle FMU, the reference's vehicle)
SYSTEMS = {"QuarterVehicle": (SSP, OSP, "QuarterVehicle.fmu", "magic-formula"),
           "BrushVehicle": (BRUSH_SSP, BRUSH_OSP, "BrushVehicle.fmu", "brush")}
H = 2.0**-11
STOP = 21.0
CORNER = ["T_norm", "omega1", "omega2", "delta", "T_norm_max", "T_norm_min"]
# The step outputs that are counts and flags (fmpy records every connector).
STEP_COUNTS = ["impacts_step", "contact_pos_step", "free_step"]
VEHICLE = ["v", "x", "Fx"]
PP_LIMIT = 0.02
# The regime table at the communication points against the reference's at the same rate.
TABLE_LIMIT = 0.01
AGREEMENT = 1e-3


# ---- the README's snippets ------------------------------------------------------------------


def ssp_parameters(ssp):
    """The SSP's own parameter bindings as fmpy's `parameter_set` (simulate_ssp ignores them)."""
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

    return ParameterSet(parameters=[
        Parameter(name=f"{c.name}.{p.name}", type=p.type, value=p.value)
        for c in read_ssd(str(ssp)).system.elements
        for b in c.parameterBindings for s in b.parameterValues for p in s.parameters])


def fmpy_run(ssp, h, stop, zero_start=False):
    """fmpy's own loop (simulate_ssp). It starts every connection at 0, so that the vehicle sees
    omega_w = 0 in the first step (a slip kick); unless `zero_start`, the connections start from
    the FMUs' outputs after initialization instead, as the other masters do."""
    import fmpy.ssp.simulation as fmpy_ssp
    from fmpy.ssp.simulation import simulate_ssp

    instantiate = fmpy_ssp.instantiate_fmu

    def instantiate_and_connect(component, *args, **kwargs):
        instantiate(component, *args, **kwargs)
        for connector in component.connectors:
            if connector.kind == "output":
                connector.value = fmpy_ssp.get_value(component, connector.name)
        for start, end in fmpy_ssp.get_connections(component.parent):
            end.value = start.value

    if not zero_start:
        fmpy_ssp.instantiate_fmu = instantiate_and_connect
    try:
        result = simulate_ssp(str(ssp), stop_time=stop, step_size=h, parameter_set=ssp_parameters(ssp))
    finally:
        fmpy_ssp.instantiate_fmu = instantiate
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


def started_slaves(vehicle_fmu, params):
    """The corner and a vehicle as fmpy slaves past initialization, with their value references;
    of the SSP's bindings `params` only inertia_ratio applies (coupling and extrapolation off)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    slaves = {}
    for name, file in (("corner", "BrakeCorner.fmu"), ("vehicle", vehicle_fmu)):
        path = str(FMU_DIR / file)
        md = read_model_description(path)
        s = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName=name)
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        slaves[name] = (s, {v.name: v.valueReference for v in md.modelVariables})
    corner, cv = slaves["corner"]
    vehicle, vv = slaves["vehicle"]
    corner.setReal([cv["inertia_ratio"]], [float(params["corner.inertia_ratio"])])
    for s, _ in slaves.values():
        s.enterInitializationMode()
        s.exitInitializationMode()
    return slaves


def gauss_seidel_run(vehicle_fmu, h, stop, params):
    """The corner steps first; the vehicle then steps with the corner's new plain omega2.
    `params`: the SSP's bindings; only inertia_ratio applies (coupling and extrapolation off)."""
    slaves = started_slaves(vehicle_fmu, params)
    corner, cv = slaves["corner"]
    vehicle, vv = slaves["vehicle"]
    reals = ["T_norm", "omega1", "omega2", "delta", "T_norm_max", "T_norm_min"]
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
    return dict(zip(["time"] + reals + ["v"] + STEP_COUNTS, np.array(rows).T))


DERIVATIVE_LOOP_OUTPUTS = ["T_norm", "omega1", "delta", "T_norm_max", "T_norm_min"]


def derivative_loop(vehicle_fmu, h, stop, params, derivatives):
    """A Jacobi loop of its own over the corner (coupling off, plain omega2) and a vehicle:
    with `derivatives`, each FMU's output derivatives (orders 1 and 2, fmi2GetRealOutputDerivatives)
    go with the value to the other's input (fmi2SetRealInputDerivatives), as the standard means."""
    slaves = started_slaves(vehicle_fmu, params)
    corner, cv = slaves["corner"]
    vehicle, vv = slaves["vehicle"]
    links = [((corner, cv["omega2"]), (vehicle, vv["omega_w"])), ((vehicle, vv["T_wheel"]), (corner, cv["T_ext"]))]
    rows = []
    for k in range(round(stop / h)):
        sent = []
        for (source, out), (target, into) in links:
            value = source.getReal([out])[0]
            rates = source.getRealOutputDerivatives([out, out], [1, 2]) if derivatives else None
            sent.append((target, into, value, rates))
        for target, into, value, rates in sent:
            target.setReal([into], [value])
            if rates is not None:
                target.setRealInputDerivatives([into, into], [1, 2], list(rates))
        corner.doStep(k * h, h)
        vehicle.doStep(k * h, h)
        rows.append([(k + 1) * h] + corner.getReal([cv[n] for n in DERIVATIVE_LOOP_OUTPUTS]))
        if rows[-1][2] <= 0.0:
            break
    for s, _ in slaves.values():
        s.terminate()
        s.freeInstance()
    return dict(zip(["time"] + DERIVATIVE_LOOP_OUTPUTS, np.array(rows).T))


def table_errors(run, reference):
    """T̄pp per regime of the regime table on the samples, against the reference's table sampled
    at the same rate (None: other regimes), and the standstill (the first sample with omega1 <= 0)."""
    b = vr.quarter_vehicle()[0].b
    table = vr.regime_table(run["time"], run["T_norm"], run["omega1"], run["delta"], b)
    errors = vr.pp_errors(table, reference["regime_table"])
    stopped = np.flatnonzero(np.asarray(run["omega1"]) <= 0.0)
    return errors, (float(run["time"][stopped[0]]) if stopped.size else None)


# ---- the checks -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def systems():
    """The FMUs and the systems, rebuilt if their sources changed."""
    subprocess.run(["cargo", "run", "--release", "-q", "-p", "fmu"], cwd=ROOT, check=True, capture_output=True)
    assert SSP.exists() and (OSP / "OspSystemStructure.xml").exists()


@pytest.fixture(scope="module")
def reference():
    return vr.summary(vr.run_coupled())


@pytest.fixture(scope="module")
def references():
    """Both vehicles' references, their regime tables from samples at 1/H."""
    return {name: vr.summary(vr.run_coupled(vehicle=system[3]), 1.0 / H) for name, system in SYSTEMS.items()}


RUNS = {
    "fmpy": lambda: fmpy_run(SSP, H, STOP),
    "libcosim (SSP)": lambda: libcosim_run(SSP, H, STOP),
    "libcosim (OSP)": lambda: libcosim_run(OSP, H, STOP),
    "ecos": lambda: ecos_run(SSP, H, STOP),
}


@pytest.fixture(scope="module")
def runs(systems):
    return {name: run() for name, run in RUNS.items()}


@pytest.fixture(scope="module")
def system_runs(systems, runs):
    """Every master on both systems, and Gauss–Seidel over the same FMUs."""
    out = {("QuarterVehicle", name): run for name, run in runs.items()}
    ssp, osp, _, _ = SYSTEMS["BrushVehicle"]
    out.update({("BrushVehicle", "fmpy"): fmpy_run(ssp, H, STOP), ("BrushVehicle", "libcosim (SSP)"):
                libcosim_run(ssp, H, STOP), ("BrushVehicle", "libcosim (OSP)"): libcosim_run(osp, H, STOP),
                ("BrushVehicle", "ecos"): ecos_run(ssp, H, STOP)})
    for name, (ssp, _, vehicle_fmu, _) in SYSTEMS.items():
        params = {p.name: p.value for p in ssp_parameters(ssp).parameters}
        out[(name, "Gauss-Seidel")] = gauss_seidel_run(vehicle_fmu, H, STOP, params)
    return out


def test_every_master_with_either_vehicle_is_within_1_percent_at_the_communication_points(system_runs,
                                                                                            references):
    for system in SYSTEMS:
        _, gs_stop = table_errors(system_runs[(system, "Gauss-Seidel")], references[system])
        gs_off = abs(gs_stop - references[system]["stop_time"])
        for (name, master), run in system_runs.items():
            if name != system:
                continue
            errors, stop = table_errors(run, references[system])
            assert errors is not None, f"{system} {master}: other regimes than the reference's"
            assert np.all(np.abs(errors) < TABLE_LIMIT), f"{system} {master}: {np.round(100 * np.array(errors), 2)} %"
            # The standstill is read on the communication points: one step is its resolution.
            assert stop is not None and abs(stop - references[system]["stop_time"]) <= gs_off + H, (system, master)


def test_a_loop_exchanging_derivatives_halves_the_error_of_holding(systems):
    h = 2.0**-10
    ssp, _, vehicle_fmu, vehicle = SYSTEMS["BrushVehicle"]
    params = {p.name: p.value for p in ssp_parameters(ssp).parameters}
    reference = vr.summary(vr.run_coupled(vehicle=vehicle), 1.0 / h)
    worst = {}
    for derivatives in (False, True):
        errors, _ = table_errors(derivative_loop(vehicle_fmu, h, STOP, params, derivatives), reference)
        assert errors is not None, f"derivatives {derivatives}: other regimes than the reference's"
        worst[derivatives] = max(abs(e) for e in errors)
    assert worst[True] <= 0.5 * worst[False], worst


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

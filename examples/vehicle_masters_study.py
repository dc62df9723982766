#!/usr/bin/env python3
"""The coupling error of the corner with a vehicle that holds its input, against the
communication step (docs/model.md §8): the three open masters (fmpy.ssp, libcosim from the SSP
and from the OSP folder, ecos: all Jacobi), a Gauss–Seidel loop over the same FMUs (the corner
first, then the vehicle with the corner's new plain ω2) and a Jacobi loop that passes the FMI 2.0
output derivatives to the input derivatives, for both vehicles (QuarterVehicle, BrushVehicle),
at h = 2⁻¹³ … 2⁻⁷ and 1e-2 s, against the monolithic references (tests/python/vehicle_reference.py).

Corner-side methods, each given to every master the way it takes parameters: a copy of the SSP
whose ParameterSet `coupled` binds the method's values (fmpy reads it as its parameter_set,
libcosim applies the bindings, ecos applies the named set) and a copy of the OSP folder with
the method's InitialValues and the step as BaseStepSize. The vehicle's input_extrapolation
stays 0 (a partner that does nothing) except in `both`:
  defaults       coupling 0, input_extrapolation 0 (T_ext held over the step)
  extrapolation  coupling 0, input_extrapolation 1 (T_ext at the midpoint of its linear extrapolation)
  coupling       coupling 1, what the shipped SSP binds (the corner's implicit port coupling)
  both           coupling 0, both FMUs' input_extrapolation 1 (the project's cooperating vehicle)

Per run: the worst T̄pp error over the regimes, read by the regime table on T_norm, omega1 and
delta sampled at the communication points against the reference's table sampled at the same
rate, and the standstill (the first sample with omega1 <= 0) against the reference's. fmpy's
loop starts the connections from the FMUs' outputs after initialization, as the other masters
do (tests/python/test_vehicle_masters.py). The tests check 2⁻¹¹ s (and the derivative loop at
2⁻¹⁰ s); this is the study: about half an hour (fmpy's and the derivative loop are Python).

    cargo run --release -p fmu
    python examples/vehicle_masters_study.py [--master fmpy|libcosim-ssp|libcosim-osp|ecos|gs|derivatives ...]
        [--h 2^-9 ...] [--method coupling ...] [--vehicle QuarterVehicle|BrushVehicle ...]
"""

import argparse
import re
import shutil
import sys
import time
import zipfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "python"))
import test_vehicle_masters as masters  # noqa: E402  (the README's snippets)
import vehicle_reference as vr  # noqa: E402

STEPS = {"2^-13": 2.0**-13, "2^-11": 2.0**-11, "2^-10": 2.0**-10, "2^-9": 2.0**-9, "2^-8": 2.0**-8,
         "2^-7": 2.0**-7, "1e-2": 1e-2}
STOP = 21.0
WORK = ROOT / "target" / "coupling" / "study"
# method: the Integer parameters of the corner and of the vehicle
METHODS = {
    "defaults": ({"coupling": 0}, {}),
    "extrapolation": ({"coupling": 0, "input_extrapolation": 1}, {}),
    "coupling": ({"coupling": 1}, {}),
    "both": ({"coupling": 0, "input_extrapolation": 1}, {"input_extrapolation": 1}),
}


def integer_parameters(values):
    return "".join(f'<ssv:Parameter name="{n}"><ssv:Integer value="{v}"/></ssv:Parameter>' for n, v in values.items())


def ssp_variant(ssp, method):
    """A copy of the SSP whose corner binds inertia_ratio and the method's values, and whose
    vehicle binds the method's vehicle values (if any)."""
    corner, vehicle = METHODS[method]
    out = WORK / f"{ssp.stem}-{method}.ssp"
    with zipfile.ZipFile(ssp) as z:
        files = {i: z.read(i) for i in z.namelist()}
    ssd = files["SystemStructure.ssd"].decode()
    ssd, n = re.subn(r'<ssv:Parameter name="coupling">.*?</ssv:Parameter>', integer_parameters(corner), ssd)
    assert n == 1, f"{ssp}: the corner's coupling binding not found"
    if vehicle:
        binding = ('<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>'
                   '<ssv:ParameterSet version="1.0" name="coupled"><ssv:Parameters>'
                   f'{integer_parameters(vehicle)}</ssv:Parameters></ssv:ParameterSet>'
                   '</ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>')
        head, sep, tail = ssd.partition('<ssd:Component name="vehicle"')
        tail = tail.replace("</ssd:Connectors>", "</ssd:Connectors>" + binding, 1)
        ssd = head + sep + tail
    files["SystemStructure.ssd"] = ssd.encode()
    WORK.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in files.items():
            z.writestr(name, data)
    return out


def osp_variant(osp, method, h):
    """A copy of the OSP folder beside it (its sources are ../X.fmu) with the method's initial
    values and h as BaseStepSize."""
    corner, vehicle = METHODS[method]
    out = osp.parent / f"{osp.name}-study-{method}-{h!r}"
    shutil.rmtree(out, ignore_errors=True)
    shutil.copytree(osp, out)
    config = out / "OspSystemStructure.xml"
    text = config.read_text()
    text = re.sub(r"<BaseStepSize>.*?</BaseStepSize>", f"<BaseStepSize>{h!r}</BaseStepSize>", text)

    def values(d):
        return "".join(f'<InitialValue variable="{n}"><Integer value="{v}"/></InitialValue>' for n, v in d.items())

    text, n = re.subn(r'<InitialValue variable="coupling">.*?</InitialValue>', values(corner), text)
    assert n == 1, f"{config}: the corner's coupling value not found"
    if vehicle:
        head, sep, tail = text.partition('<Simulator name="vehicle"')
        tail = tail.replace(">", "><InitialValues>" + values(vehicle) + "</InitialValues>", 1)
        text = head + sep + tail
    config.write_text(text)
    return out


def run(master, system, method, h):
    ssp, osp, vehicle_fmu, _ = masters.SYSTEMS[system]
    if master == "fmpy":
        return masters.fmpy_run(ssp_variant(ssp, method), h, STOP)
    if master == "libcosim-ssp":
        return masters.libcosim_run(ssp_variant(ssp, method), h, STOP)
    if master == "libcosim-osp":
        folder = osp_variant(osp, method, h)
        try:
            return masters.libcosim_run(folder, h, STOP)
        finally:
            shutil.rmtree(folder, ignore_errors=True)
    if master == "ecos":
        return masters.ecos_run(ssp_variant(ssp, method), h, STOP)
    params = {p.name: p.value for p in masters.ssp_parameters(ssp).parameters}
    if master == "gs":
        return masters.gauss_seidel_run(vehicle_fmu, h, STOP, params)
    return masters.derivative_loop(vehicle_fmu, h, STOP, params, derivatives=method == "exchanged")


MASTERS = ["fmpy", "libcosim-ssp", "libcosim-osp", "ecos", "gs", "derivatives"]
# The loops of their own have their own methods (coupling and extrapolation off in both).
LOOP_METHODS = {"gs": ["corner first"], "derivatives": ["held", "exchanged"]}


def cell(out, reference, step_outputs):
    if step_outputs:
        return step_output_cell(out, reference)
    errors, stop = masters.table_errors(out, reference)
    off = "" if stop is None else f"{1e3 * (stop - reference['stop_time']):+.0f} ms"
    if stop is not None and stop < reference["stop_time"] - 0.5:
        return f"false standstill {stop:.1f} s"
    if errors is None:
        return f"regimes lost; {off or 'no standstill'}"
    return f"{100 * max(abs(e) for e in errors):.2f} %; {off or 'no standstill'}"


def step_output_cell(out, reference):
    """T̄pp from the step outputs T_norm_max/min over the reference's regime windows
    (docs/model.md §6a) against the reference's T̄pp, and the standstill."""
    stopped = np.flatnonzero(np.asarray(out["omega1"]) <= 0.0)
    stop = float(out["time"][stopped[0]]) if stopped.size else None
    if stop is not None and stop < reference["stop_time"] - 0.5:
        return f"false standstill {stop:.1f} s"
    expected = np.array([r["t_norm_pp"] for r in masters.reference_regimes(reference)])
    errors = masters.pp_per_regime(out, reference, low="T_norm_min", high="T_norm_max") / expected - 1.0
    off = "no standstill" if stop is None else f"{1e3 * (stop - reference['stop_time']):+.0f} ms"
    return f"{100 * np.max(np.abs(errors)):.2f} %; {off}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--master", action="append", choices=MASTERS)
    ap.add_argument("--h", action="append", choices=list(STEPS))
    ap.add_argument("--method", action="append", choices=list(METHODS))
    ap.add_argument("--vehicle", action="append", choices=list(masters.SYSTEMS))
    ap.add_argument("--step-outputs", action="store_true",
                    help="read T̄pp from the step outputs T_norm_max/min over the reference's regime windows "
                         "(the samples miss no peak), not from the regime table at the communication points")
    a = ap.parse_args(argv)
    steps = {k: STEPS[k] for k in (a.h or STEPS)}
    for system in a.vehicle or masters.SYSTEMS:
        reference_run = vr.run_coupled(vehicle=masters.SYSTEMS[system][3])
        # The step outputs are read over the reference's own windows (its default rate).
        references = {label: vr.summary(reference_run) if a.step_outputs else vr.summary(reference_run, 1.0 / h)
                      for label, h in steps.items()}
        print(f"\n{system}: reference standstill {reference_run.stop_time:.4f} s; cells: worst T̄pp error "
              "over the regimes, standstill error")
        print("| master | method | " + " | ".join(steps) + " |")
        print("|---|---|" + "---|" * len(steps), flush=True)
        for master in a.master or MASTERS:
            for method in LOOP_METHODS.get(master) or a.method or list(METHODS):
                cells = []
                for label, h in steps.items():
                    wall = time.perf_counter()
                    try:
                        text = cell(run(master, system, method, h), references[label], a.step_outputs)
                    except Exception as e:  # a master that gives up reports it its own way
                        text = f"failed ({type(e).__name__}: {e})"[:80]
                    cells.append(text)
                    print(f"  {system} {master} {method} {label}: {text} [{time.perf_counter() - wall:.1f} s]",
                          file=sys.stderr, flush=True)
                print(f"| {master} | {method} | " + " | ".join(cells) + " |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

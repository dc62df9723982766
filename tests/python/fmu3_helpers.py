"""Shared by the FMI 3.0 tests: the FMI 3.0 archive (built on demand with the FMI 2.0 one),
the default experiment through fmpy in each mode, a low-level fmpy slave that records the log,
and the paper's stop facts the tests hold the events to.

Run as a script, it continues a serialized FMI 3.0 state in this fresh process:
    python fmu3_helpers.py continue STATE_FILE T0 STEPS OUT_FILE.npy step|event
"""

import json
import subprocess
import sys

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave

from fmu_helpers import CLI, OUTPUTS, ROOT, built_cli, built_fmu, stale

FMU3 = ROOT / "target" / "fmu" / "fmi3" / "BrakeCorner.fmu"
H = 2.0 ** -11  # the default experiment's stepSize
STOP = 21.0
B = 0.006981317007977318  # the backlash half-width b [rad], the XML's start value
SWITCHES_TO_STANDSTILL = 225  # contact switches up to the rotor's standstill (docs/model.md §5)


def built_fmu3():
    """The FMI 3.0 archive: `cargo run --release -p fmu` writes both archives."""
    if stale(FMU3):
        subprocess.run(["cargo", "run", "--release", "-p", "fmu"], cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    return FMU3


def default_experiment(fmu, output=OUTPUTS, **mode):
    """The default experiment on the 2^-11 s grid, the state's outputs recorded."""
    return simulate_fmu(str(fmu), output_interval=H, output=output, **mode)


def fmi2_result():
    return default_experiment(built_fmu())


def on_grid(result):
    """The rows at the communication points k*h (the last row at each, after any event)."""
    t = result["time"]
    k = np.rint(t / H)
    grid = t == k * H
    # Where the master read twice at one instant (event mode), the row after the update.
    keep = grid & np.append(t[1:] != t[:-1], True)
    return result[keep]


def regime_table(result, tmp_path, name):
    """`brake-corner regimes` of the rows up to the rotor's standstill (docs/model.md §6a)."""
    standstill = int(np.argmax(result["omega1"] <= 0.0))
    csv = tmp_path / f"{name}.csv"
    columns = [result["time"]] + [result[n].astype(float) for n in OUTPUTS]
    np.savetxt(csv, np.column_stack(columns)[: standstill + 1], delimiter=",", header=",".join(["time"] + OUTPUTS),
               comments="", fmt="%.17g")
    out = subprocess.run([str(built_cli()), "regimes", str(csv), "--json"], check=True, capture_output=True,
                         text=True).stdout
    return json.loads(out)


def value_references():
    md = read_model_description(str(built_fmu3()))
    return {v.name: v.valueReference for v in md.modelVariables}


def call_status(function, *args):
    """The fmi3Status of an fmpy call (fmpy raises on statuses above warning)."""
    try:
        function(*args)
        return 0
    except FMICallException as e:
        return e.status


class Slave3:
    """An fmpy FMI 3.0 slave of the archive with its log recorded: `messages` holds
    (status, category, text)."""

    _unzipped = {}

    def __init__(self, event_mode_used=False, early_return_allowed=False, intermediate_update=None, logging_on=False):
        if not self._unzipped:
            self._unzipped["dir"] = extract(str(built_fmu3()))
            self._unzipped["md"] = read_model_description(str(built_fmu3()))
        md = self._unzipped["md"]
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.messages = []

        def log(_env, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=self._unzipped["dir"],
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName="fmu3-test")
        self.fmu.instantiate(loggingOn=logging_on, eventModeUsed=event_mode_used,
                             earlyReturnAllowed=early_return_allowed, logMessage=log,
                             intermediateUpdate=intermediate_update)

    def start(self, stop_time=STOP):
        self.fmu.enterInitializationMode(startTime=0.0, stopTime=stop_time)
        self.fmu.exitInitializationMode()

    def outputs(self):
        """The outputs in the order of OUTPUTS, as floats."""
        f = self.fmu
        reals = [n for n in OUTPUTS if n not in ("contact", "events", "stuck")]
        values = dict(zip(reals, f.getFloat64([self.vr[n] for n in reals])))
        values.update(zip(("contact", "events"), f.getInt32([self.vr["contact"], self.vr["events"]])))
        values["stuck"] = f.getBoolean([self.vr["stuck"]])[0]
        return np.array([float(values[n]) for n in OUTPUTS])

    def errors(self):
        return [m for m in self.messages if m[0] >= 3]

    def free(self):
        self.fmu.freeInstance()


def step_on(slave, t0, steps, in_event_mode=False):
    """From t0 (an FMU state's time, in Event Mode if `in_event_mode`) over `steps` steps to the
    next points of the 2^-11 s grid, handling every event the FMU asks for: the outputs after
    the update (in Event Mode) and after each step."""
    f, rows, t = slave.fmu, [], t0
    if in_event_mode:
        f.updateDiscreteStates()
        f.enterStepMode()
        rows.append(slave.outputs())
    for _ in range(steps):
        needed, _, _, t = f.doStep(t, (np.floor(t / H) + 1) * H - t)
        if needed:
            f.enterEventMode()
            f.updateDiscreteStates()
            f.enterStepMode()
        rows.append(slave.outputs())
    return np.array(rows)


def continue_from(state_file, t0, steps, mode):
    """Deserializes a state in a fresh instance (of the Event Mode kind if `mode` is "event")
    and steps on as `step_on`."""
    event_mode = mode == "event"
    slave = Slave3(event_mode_used=event_mode, early_return_allowed=event_mode)
    state = slave.fmu.deserializeFMUState(open(state_file, "rb").read())
    slave.fmu.setFMUState(state)
    rows = step_on(slave, t0, steps, in_event_mode=event_mode)
    slave.free()
    return rows


if __name__ == "__main__" and sys.argv[1:2] == ["continue"]:
    state_file, t0, steps, out, mode = sys.argv[2:7]
    np.save(out, continue_from(state_file, float(t0), int(steps), mode))

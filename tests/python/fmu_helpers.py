"""Shared by the FMU tests: where the FMU and the command line are (built on demand), a
low-level fmpy slave that records the FMU's log, and stepping loops driven by integer
counters (t = k*h never drifts).

Run as a script, it continues a serialized FMU state in this fresh process:
    python fmu_helpers.py continue STATE_FILE H FIRST_STEP STEPS OUT_FILE.npy
"""

import os
import pathlib
import subprocess
import sys
from contextlib import contextmanager
from ctypes import byref

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.logging import addLoggerProxy

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU = ROOT / "target" / "fmu" / "BrakeCorner.fmu"
CLI = ROOT / "target" / "release" / "brake-corner"

# Output names in the order of brake_corner::sim::OUTPUT_NAMES (the CSV columns).
OUTPUTS = ["T", "T_norm", "theta1", "omega1", "theta2", "omega2", "delta", "contact", "events", "Tf", "p", "dtv", "stuck"]

FMI_OK, FMI_WARNING, FMI_DISCARD, FMI_ERROR = 0, 1, 2, 3


def python():
    """The interpreter for fresh processes: BRAKE_PYTHON, else the repository's .venv."""
    return os.environ.get("BRAKE_PYTHON", str(ROOT / ".venv" / "bin" / "python"))


def _cargo(*args):
    subprocess.run(["cargo", *args], cwd=ROOT, check=True, stdout=subprocess.DEVNULL)


# What the FMUs and the command line are built from: a built file older than any of these is stale.
SOURCES = ["src", "data", "fmu", "fmu-adapter", "fmi-export", "vehicle-fmu", "modelDescription.xml", "Cargo.toml", "Cargo.lock"]


def stale(built):
    """Whether `built` is missing or older than a source file it is built from."""
    if not built.exists():
        return True
    built_at = built.stat().st_mtime
    for source in (ROOT / name for name in SOURCES):
        files = [source] if source.is_file() else (f for f in source.rglob("*") if f.is_file())
        if any(f.stat().st_mtime > built_at for f in files):
            return True
    return False


def built_fmu():
    """The packaged FMU (cargo run --release -p fmu when it is missing or stale)."""
    if stale(FMU):
        _cargo("run", "--release", "-p", "fmu")
    return FMU


def built_cli():
    if stale(CLI):
        _cargo("build", "--release", "--bin", "brake-corner")
    return CLI


_unzipped = {}


def unzipped():
    """The FMU extracted once per process, with its model description."""
    if not _unzipped:
        path = built_fmu()
        _unzipped["dir"] = extract(str(path))
        _unzipped["md"] = read_model_description(str(path))
    return _unzipped["dir"], _unzipped["md"]


def value_references():
    _, md = unzipped()
    return {v.name: v.valueReference for v in md.modelVariables}


def call_status(function, *args):
    """The fmi2Status of an fmpy call (fmpy raises on statuses above warning)."""
    try:
        function(*args)
        return FMI_OK
    except FMICallException as e:
        return e.status


class Slave:
    """One FMU instance through fmpy's low-level FMU2Slave, with its log kept in `messages`."""

    def __init__(self, name="brake", logging_on=False):
        unzipdir, md = unzipped()
        self.md = md
        self.vr = value_references()
        self.messages = []  # (status, category, message)
        self.fmu = FMU2Slave(
            guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name
        )
        self._logger = fmi2CallbackLoggerTYPE(self._log)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        # The proxy formats the variadic message in C; Python sees the formatted text.
        addLoggerProxy(byref(self.callbacks))
        self.fmu.instantiate(callbacks=self.callbacks, loggingOn=logging_on)
        self.c = self.fmu.component

    def _log(self, env, instance, status, category, message):
        self.messages.append((status, category.decode(), message.decode()))

    def raw(self, function, *args):
        """Calls an FMI function directly and returns its status (no exception)."""
        return self.fmu._functions[function](*args)

    def logged(self, needle):
        return any(needle in m for _, _, m in self.messages)

    def start(self, stop_time=None, **start_values):
        self.fmu.setupExperiment(startTime=0.0, stopTime=stop_time)
        for name, value in start_values.items():
            self.fmu.setReal([self.vr[name]], [value])
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        return self

    def outputs(self):
        """All outputs as floats, in OUTPUTS order."""
        real = [n for n in OUTPUTS if n not in ("contact", "events", "stuck")]
        values = dict(zip(real, self.fmu.getReal([self.vr[n] for n in real])))
        values.update(zip(["contact", "events"], self.fmu.getInteger([self.vr["contact"], self.vr["events"]])))
        values["stuck"] = self.fmu.getBoolean([self.vr["stuck"]])[0]
        return [float(values[n]) for n in OUTPUTS]

    def run_step(self, t, h):
        """One doStep from t; the outputs after it."""
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        return self.outputs()

    def run(self, h, steps, sample_every, first_step=0):
        """doSteps k = first_step .. first_step+steps-1 of size h at t = k*h; the outputs after
        every `sample_every`-th step, as rows [time, outputs...]."""
        rows = []
        for k in range(first_step, first_step + steps):
            self.fmu.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
            if (k + 1) % sample_every == 0:
                rows.append([(k + 1) * h] + self.outputs())
        return np.array(rows)

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


@contextmanager
def slave(name="brake", logging_on=False):
    s = Slave(name, logging_on)
    try:
        yield s
    finally:
        s.fmu.fmi2FreeInstance(s.c)
        s.fmu.freeLibrary()


def continue_serialized(state_file, h, first_step, steps, out_file):
    """In a fresh process: a new instance, the serialized state set, `steps` more steps."""
    with slave("fresh") as s:
        state = s.fmu.deSerializeFMUstate(pathlib.Path(state_file).read_bytes())
        s.fmu.setFMUstate(state)
        s.fmu.freeFMUstate(state)
        rows = s.run(h, steps, 1, first_step=first_step)
    np.save(out_file, rows)


if __name__ == "__main__":
    if len(sys.argv) == 7 and sys.argv[1] == "continue":
        _, _, state_file, h, first, steps, out = sys.argv
        continue_serialized(state_file, float(h), int(first), int(steps), out)
    else:
        sys.exit(__doc__)

"""QuarterVehicle.fmu (package vehicle-fmu, docs/model.md §8) on its own through fmpy: it
passes fmpy's validation, bad calls return fmi2Error with a logged reason and change nothing
(the FMI layer's behaviour, as for BrakeCorner.fmu: the same phase table is held against it),
results do not depend on the communication step while ω_w is held, states continue bit for
bit, and input extrapolation is a parameter that is off by default."""

import math
import pathlib
import subprocess
from ctypes import byref, c_char_p, c_double, c_int, c_void_p

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.logging import addLoggerProxy
from fmpy.validation import validate_fmu

from fmu_helpers import FMI_DISCARD, FMI_ERROR, FMI_OK
from test_fmu_robustness import ALLOWED, NO_INSTANCE, default_arguments, real_array, rejected, vr_array

ROOT = pathlib.Path(__file__).resolve().parents[2]
VEHICLE = ROOT / "target" / "fmu" / "QuarterVehicle.fmu"
OUTPUTS = ["T_wheel", "v", "kappa", "Fx", "x"]
H = 2.0**-11


@pytest.fixture(scope="module")
def fmu():
    """QuarterVehicle.fmu, rebuilt with the others by `cargo run -p fmu` if its sources changed."""
    subprocess.run(["cargo", "run", "--release", "-q", "-p", "fmu"], cwd=ROOT, check=True, capture_output=True)
    return str(VEHICLE)


class Vehicle:
    """One instance through fmpy's FMU2Slave, its log kept in `messages` (what `rejected` reads)."""

    def __init__(self, path, name="vehicle"):
        self.md = read_model_description(path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.messages = []
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=extract(path), modelIdentifier="QuarterVehicle",
                             instanceName=name)
        self._logger = fmi2CallbackLoggerTYPE(lambda env, inst, status, cat, msg: self.messages.append(
            (status, cat.decode(), msg.decode())))
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        addLoggerProxy(byref(self.callbacks))
        self.fmu.instantiate(callbacks=self.callbacks)
        self.c = self.fmu.component

    def raw(self, function, *args):
        return self.fmu._functions[function](*args)

    def start(self, stop_time=None, integers=None, **reals):
        self.fmu.setupExperiment(startTime=0.0, stopTime=stop_time)
        for name, value in reals.items():
            self.fmu.setReal([self.vr[name]], [value])
        for name, value in (integers or {}).items():
            self.fmu.setInteger([self.vr[name]], [value])
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        return self

    def outputs(self):
        return self.fmu.getReal([self.vr[n] for n in OUTPUTS])

    def run(self, h, steps, omega, first_step=0):
        """doSteps of size h with ω_w = omega(t) set before each; the outputs after each."""
        rows = []
        for k in range(first_step, first_step + steps):
            self.fmu.setReal([self.vr["omega_w"]], [omega(k * h)])
            self.fmu.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
            rows.append(self.outputs())
        return np.array(rows)

    def close(self):
        self.fmu.freeInstance()
        self.fmu.freeLibrary()


@pytest.fixture
def vehicle(fmu):
    v = Vehicle(fmu)
    yield v
    v.close()


def braking(t):
    """A wheel 3 % slower than the road from 2⁻⁷ s on."""
    return 109.95574287564276 * (1.0 if t < 2.0**-7 else 0.97)


def test_passes_fmpys_validation_and_declares_section_8s_variables(fmu):
    assert validate_fmu(fmu) == []
    md = read_model_description(fmu, validate=True)
    by_name = {v.name: v for v in md.modelVariables}
    assert by_name["omega_w"].causality == "input"
    assert [u.variable.name for u in md.outputs] == OUTPUTS
    for name in ["r_w", "m", "B", "C", "D", "sigma", "g", "v0", "c_low", "v_low", "input_extrapolation"]:
        assert by_name[name].causality == "parameter", name
    assert float(by_name["c_low"].start) == 0.0, "low-speed damping is off by default"
    assert int(by_name["input_extrapolation"].start) == 0, "input extrapolation is off by default"


def test_free_rolling_from_the_start_values(fmu):
    result = simulate_fmu(fmu, stop_time=1.0, output_interval=0.25, output=OUTPUTS)
    assert np.all(result["kappa"] == 0.0) and np.all(result["T_wheel"] == 0.0)
    assert result["v"][-1] == pytest.approx(0.3 * 109.95574287564276, rel=1e-12)


def test_every_function_in_a_wrong_phase_is_refused(vehicle):
    functions = {n: f for n, f in vehicle.fmu._functions.items() if n.startswith("fmi2") and n not in NO_INSTANCE}
    assert len(functions) == 31

    def refuse_all(phase):
        for name in sorted(set(functions) - set(ALLOWED[phase])):
            rejected(vehicle, name, *default_arguments(functions[name], vehicle.c), needle="illegal call sequence")

    refuse_all("instantiated")
    vehicle.start()
    refuse_all("stepComplete")
    vehicle.run(H, 2, braking)
    vehicle.fmu.terminate()
    refuse_all("terminated")


def test_bad_values_are_refused_and_change_nothing(vehicle):
    rejected(vehicle, "fmi2SetReal", vehicle.c, vr_array(vehicle.vr["sigma"]), 1, real_array(-0.3), needle="sigma")
    rejected(vehicle, "fmi2SetInteger", vehicle.c, vr_array(vehicle.vr["input_extrapolation"]), 1, (c_int * 1)(2),
             needle="input_extrapolation")
    vehicle.start()
    for bad in (math.nan, math.inf):
        rejected(vehicle, "fmi2SetReal", vehicle.c, vr_array(vehicle.vr["omega_w"]), 1, real_array(bad),
                 needle="not a finite number")
    rejected(vehicle, "fmi2SetReal", vehicle.c, vr_array(vehicle.vr["m"]), 1, real_array(100.0),
             needle="only before fmi2ExitInitializationMode")
    rejected(vehicle, "fmi2SetReal", vehicle.c, vr_array(vehicle.vr["Fx"]), 1, real_array(1.0), needle="cannot be set")
    rejected(vehicle, "fmi2GetReal", vehicle.c, vr_array(999), 1, real_array(0.0), needle="unknown value reference")
    rejected(vehicle, "fmi2GetReal", vehicle.c, None, 1, real_array(0.0), needle="vr[] is NULL")
    assert vehicle.fmu.getReal([vehicle.vr["omega_w"], vehicle.vr["m"]]) == [109.95574287564276, pytest.approx(172.586, abs=1e-3)]
    rejected(vehicle, "fmi2DoStep", vehicle.c, 0.5, H, 1, needle="does not continue the last step")
    rejected(vehicle, "fmi2DoStep", vehicle.c, 0.0, -H, 1, needle="must be a finite number > 0")
    vehicle.run(H, 4, braking)


def test_a_step_the_vehicle_cannot_finish_is_discarded(vehicle):
    # A relaxation length of 1e-12 m makes the slip's time constant ≈ 3e-14 s: the explicit
    # integrator gives up at its work limit instead of never returning.
    vehicle.start(sigma=1e-12)
    vehicle.fmu.setReal([vehicle.vr["omega_w"]], [50.0])
    assert vehicle.raw("fmi2DoStep", vehicle.c, 0.0, 0.1, 1) == FMI_DISCARD
    assert any(st == FMI_DISCARD for st, _, _ in vehicle.messages)
    terminated = c_int()
    assert vehicle.raw("fmi2GetBooleanStatus", vehicle.c, 3, byref(terminated)) == FMI_OK and terminated.value == 1


def test_held_input_results_do_not_depend_on_the_communication_step(fmu):
    runs = {}
    for label, h in (("coarse", 2.0**-7), ("fine", 2.0**-10)):
        v = Vehicle(fmu, label)
        v.start()
        runs[label] = v.run(h, round(0.5 / h), braking)
        v.close()
    assert np.array_equal(runs["coarse"], runs["fine"][7::8])


def test_extrapolation_changes_the_held_input_only_when_asked(fmu):
    ramp = lambda t: 110.0 - 40.0 * t  # noqa: E731
    rows = {}
    for code in (0, 1):
        v = Vehicle(fmu, f"extrapolation-{code}")
        v.start(integers={"input_extrapolation": code})
        rows[code] = v.run(2.0**-7, 64, ramp)
        v.close()
    fine = Vehicle(fmu, "reference")
    fine.start()
    reference = fine.run(2.0**-13, 64 * 64, ramp)[63::64]
    fine.close()
    # T_wheel at the end: held, the vehicle lags the ramp by half a step; extrapolated it does not.
    error = {code: abs(rows[code][-1, 0] - reference[-1, 0]) for code in rows}
    assert error[1] < 0.3 * error[0], error


def test_a_state_continues_bit_identically_in_the_same_and_a_serialized_copy(vehicle):
    vehicle.start(integers={"input_extrapolation": 1})
    vehicle.run(H, 100, braking)
    state = vehicle.fmu.getFMUstate()
    expected = vehicle.run(H, 50, braking, first_step=100)
    vehicle.fmu.setFMUstate(state)
    assert np.array_equal(vehicle.run(H, 50, braking, first_step=100), expected)
    data = vehicle.fmu.serializeFMUstate(state)
    vehicle.fmu.freeFMUstate(state)
    copy = vehicle.fmu.deSerializeFMUstate(data)
    vehicle.fmu.setFMUstate(copy)
    assert np.array_equal(vehicle.run(H, 50, braking, first_step=100), expected)
    damaged = bytearray(data)
    damaged[len(damaged) // 2] ^= 1
    handle = c_void_p()
    buffer = (c_char_p)(bytes(damaged))
    assert vehicle.raw("fmi2DeSerializeFMUstate", vehicle.c, buffer, len(damaged), byref(handle)) == FMI_ERROR
    assert handle.value is None


def test_reset_gives_a_fresh_instance(vehicle):
    vehicle.start()
    first = vehicle.run(H, 64, braking)
    vehicle.fmu.reset()
    vehicle.start()
    assert np.array_equal(vehicle.run(H, 64, braking), first)
    real = c_double()
    assert vehicle.raw("fmi2GetRealStatus", vehicle.c, 2, byref(real)) == FMI_OK and real.value == 64 * H

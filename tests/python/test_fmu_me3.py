"""FMI 3.0 Model Exchange in the FMI 3.0 archive (docs/model-exchange.md): the same face as FMI
2.0's over the FMI 3.0 state machine, through fmpy (CVode and Euler) and through fmi-sim's
model-exchange command (its forward Euler) for one second."""

import csv
import subprocess

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from fmu3_helpers import SWITCHES_TO_STANDSTILL, built_fmu3
from fmu_helpers import OUTPUTS, built_fmu
from test_fmu3_fmisim import archive, fmi_sim  # noqa: F401 (archive is a fixture)

EULER_STEP = 1e-5


def model_exchange(fmu, **options):
    settings = dict(fmi_type="ModelExchange", relative_tolerance=1e-9, output_interval=2.0**-11, output=OUTPUTS)
    return simulate_fmu(str(fmu), **{**settings, **options})


def euler(fmu):
    # fmpy's Euler, like fmi-sim's, takes one step per output interval.
    return model_exchange(fmu, solver="Euler", step_size=EULER_STEP, output_interval=EULER_STEP, stop_time=1.0,
                          record_events=False)


def test_the_fmi3_archive_declares_model_exchange_and_validates():
    assert validate_fmu(str(built_fmu3())) == []
    md = read_model_description(str(built_fmu3()))
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == "BrakeCorner"
    assert md.numberOfEventIndicators == 6 and md.numberOfContinuousStates == 4
    assert [d.variable.derivative.name for d in md.derivatives] == ["theta1", "delta", "omega1", "omega2"]


def test_cvode_through_fmi3_is_cvode_through_fmi2():
    ours, fmi2 = model_exchange(built_fmu3()), model_exchange(built_fmu())
    for name in OUTPUTS:
        assert np.array_equal(ours[name], fmi2[name]), name
    at_rest = np.flatnonzero(ours["stuck"])[0]
    assert ours["events"][at_rest] == SWITCHES_TO_STANDSTILL


def fmi_sim_rows(archive, tmp_path):
    """fmi-sim's rows after event handling (it also prints the row before each event's)."""
    out = tmp_path / "me.csv"
    subprocess.run([str(fmi_sim()), "--model", str(archive), "-o", str(out), "model-exchange", "--step",
                    repr(EULER_STEP), "--output-interval", repr(EULER_STEP), "-n", "0", "-f", "1"],
                   check=True, capture_output=True)
    with open(out) as f:
        header, *body = list(csv.reader(f))
    values = np.array([[1.0 if v == "true" else 0.0 if v == "false" else float(v) for v in row] for row in body])
    last_of_each_time = np.r_[np.diff(values[:, 0]) != 0, True]
    return header, values[last_of_each_time]


def test_fmi_sim_model_exchange_runs_the_first_second_as_fmpy_does(archive, tmp_path):  # noqa: F811
    header, rows = fmi_sim_rows(archive, tmp_path)
    reference = euler(built_fmu3())
    assert np.array_equal(rows[:, 0], reference["time"])
    # Two importers, the same forward Euler: the same numbers, bit for bit, events included.
    for name in OUTPUTS:
        assert np.array_equal(rows[:, header.index(name)], reference[name].astype(float)), name
    assert reference["events"][-1] >= 9
    assert np.array_equal(euler(built_fmu())["omega1"], reference["omega1"]), "FMI 3.0 Euler is FMI 2.0 Euler"


def test_the_event_indicators_are_readable_as_the_variables_fmi3_makes_them():
    from ctypes import c_double

    from fmpy import extract
    from fmpy.fmi3 import FMU3Model

    md = read_model_description(str(built_fmu3()))
    fmu = FMU3Model(guid=md.guid, unzipDirectory=extract(str(built_fmu3())),
                    modelIdentifier=md.modelExchange.modelIdentifier, instanceName="me3")
    fmu.instantiate()
    try:
        fmu.enterInitializationMode(startTime=0.0)
        fmu.exitInitializationMode()
        fmu.updateDiscreteStates()
        # Event Mode: where the phase table allows the counts (and Instantiated).
        assert (fmu.getNumberOfContinuousStates(), fmu.getNumberOfEventIndicators()) == (4, 6)
        fmu.enterContinuousTimeMode()
        z = (c_double * 6)()
        fmu.getEventIndicators(z, 6)
        vrs = [v.valueReference for v in md.modelVariables if v.name.startswith("eventIndicator[")]
        assert vrs == list(range(4097, 4103))
        assert fmu.getFloat64(vrs) == list(z)
        assert all(value > 0 for value in z), "the start is inside its mode"
    finally:
        fmu.terminate()
        fmu.freeInstance()

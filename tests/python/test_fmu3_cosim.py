"""The FMI 3.0 archive through fmpy's simulate_fmu: valid, described by the same variables as
the FMI 2.0 archive, bit-identical to it with nothing set; with early return a return at every
contact switch and at the stick, with Event Mode the contact switching in
fmi3UpdateDiscreteStates (docs/fmi3.md)."""

import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from fmu3_helpers import (B, FMU3, H, OUTPUTS, STOP, SWITCHES_TO_STANDSTILL, Slave3, built_fmu3, default_experiment,
                          fmi2_result, on_grid, regime_table)
from fmu_helpers import built_fmu


@pytest.fixture(scope="module")
def plain():
    return fmi2_result()


@pytest.fixture(scope="module")
def early():
    return default_experiment(built_fmu3(), early_return_allowed=True)


@pytest.fixture(scope="module")
def event_mode():
    return default_experiment(built_fmu3(), early_return_allowed=True, use_event_mode=True)


def off_grid(result):
    return result[result["time"] != np.rint(result["time"] / H) * H]


def test_validate_fmu_finds_no_problems():
    assert validate_fmu(str(built_fmu3())) == []


def test_one_table_describes_both_archives():
    md2, md3 = read_model_description(str(built_fmu())), read_model_description(str(FMU3))
    assert md3.fmiVersion == "3.0" and md3.instantiationToken == md2.guid
    kinds = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
    variables3 = {v.name: v for v in md3.modelVariables}
    assert variables3.pop("time").causality == "independent"
    # Model Exchange's event indicators, which FMI 3.0 makes variables (docs/model-exchange.md).
    for k in range(1, md2.numberOfEventIndicators + 1):
        assert variables3.pop(f"eventIndicator[{k}]").causality == "local"
    assert list(variables3) == [v.name for v in md2.modelVariables]
    for v2 in md2.modelVariables:
        v3 = variables3[v2.name]
        same = ("valueReference", "description", "causality", "variability", "start")
        assert [getattr(v3, a) for a in same] == [getattr(v2, a) for a in same], v2.name
        # FMI 3.0: the unit and display unit through the declared type (docs/fmi3.md).
        assert v3.unit is None and v3.displayUnit is None, v2.name
        declared = v3.declaredType
        units3 = (declared.unit, declared.displayUnit) if declared is not None else (None, None)
        assert units3 == (v2.unit, v2.displayUnit), v2.name
        assert v3.type == kinds[v2.type], v2.name
    assert [u.variable.name for u in md3.outputs] == [u.variable.name for u in md2.outputs]
    assert [u.variable.name for u in md3.initialUnknowns] == [u.variable.name for u in md2.initialUnknowns]
    e2, e3 = md2.defaultExperiment, md3.defaultExperiment
    assert (e3.startTime, e3.stopTime, e3.tolerance, e3.stepSize) == (e2.startTime, e2.stopTime, e2.tolerance, e2.stepSize)
    cs = md3.coSimulation
    assert cs.modelIdentifier == "BrakeCorner"
    assert cs.mightReturnEarlyFromDoStep and cs.hasEventMode and cs.providesIntermediateUpdate
    assert cs.canReturnEarlyAfterIntermediateUpdate and cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert cs.canHandleVariableCommunicationStepSize
    # fmi3GetOutputDerivatives up to FMI 2.0's order; T_ext's intermediate values only continuous.
    assert cs.maxOutputDerivativeOrder == md2.coSimulation.maxOutputDerivativeOrder == 2
    with zipfile.ZipFile(FMU3) as archive:
        text = archive.read("modelDescription.xml").decode()
    assert 'recommendedIntermediateInputSmoothness="0"' in text and cs.recommendedIntermediateInputSmoothness == 0


def test_with_nothing_set_the_outputs_are_the_fmi2_archives_bit_for_bit(plain):
    result = default_experiment(built_fmu3())
    assert result.shape == plain.shape
    for name in ("time", *OUTPUTS):
        assert np.array_equal(result[name], plain[name]), name


def contact_events(result):
    """The rows where the contact-switch counter moved (early return without Event Mode reads
    the outputs after the FMU handled the event)."""
    moved = np.diff(result["events"]) != 0
    return result[1:][moved]


def test_early_return_at_every_contact_switch_and_at_the_stick(early, plain):
    returns = off_grid(early)
    times = returns["time"]
    # No return at the same instant twice: a master that continues would loop.
    assert np.all(np.diff(early["time"]) > 0)
    switches = contact_events(early)
    assert np.all(np.isin(switches["time"], times)), "every contact switch is a return, none falls between"
    standstill = plain["time"][np.argmax(plain["stuck"])]
    by_standstill = switches[switches["time"] <= standstill]
    assert len(by_standstill) == SWITCHES_TO_STANDSTILL
    assert np.max(np.abs(np.abs(switches["delta"]) - B)) < 1e-12
    sticks = returns[returns["stuck"] & ~np.roll(early["stuck"], 1)[np.isin(early["time"], times)]]
    assert len(sticks) == 1 and standstill - H < sticks["time"][0] <= standstill
    # The other returns are the flywheel's stops (its speed reaches zero).
    others = returns[~np.isin(returns["time"], np.concatenate([switches["time"], sticks["time"]]))]
    assert np.all(others["omega2"] == 0.0)


def test_early_return_keeps_the_grid_rows_and_the_regime_table(early, plain, tmp_path):
    grid = on_grid(early)
    for name in ("time", *OUTPUTS):
        assert np.array_equal(grid[name], plain[name]), name
    from_fmi3, from_fmi2 = regime_table(grid, tmp_path, "fmi3"), regime_table(plain, tmp_path, "fmi2")
    assert from_fmi3 == from_fmi2 and from_fmi3["matches_paper"]


def test_event_mode_switches_the_contact_in_update_discrete_states(event_mode, plain):
    returns = off_grid(event_mode)
    # fmpy reads the outputs after fmi3DoStep returned eventHandlingNeeded and again after
    # fmi3UpdateDiscreteStates: two rows per event.
    before, after = returns[0::2], returns[1::2]
    assert np.array_equal(before["time"], after["time"])
    switched = before["events"] != after["events"]
    standstill = plain["time"][np.argmax(plain["stuck"])]
    assert np.sum(switched & (before["time"] <= standstill)) == SWITCHES_TO_STANDSTILL
    assert np.all(before["contact"][switched] != after["contact"][switched])
    assert np.max(np.abs(np.abs(after["delta"][switched]) - B)) < 1e-12
    # The stick too happens in the update.
    assert np.sum(~before["stuck"] & after["stuck"]) == 1
    grid = on_grid(event_mode)
    for name in OUTPUTS:
        scale = max(np.max(np.abs(plain[name].astype(float))), 1.0)
        assert np.max(np.abs(grid[name].astype(float) - plain[name].astype(float))) <= 1e-9 * scale, name


def test_event_mode_without_early_return_asks_for_it_at_the_end_of_the_step(plain, early):
    """Without early return an event cannot end a step: the FMU handles it, steps on to the end
    and asks for Event Mode there (the FMI guide's reading); the update then has nothing left
    to switch. The importer's own events at a communication point change nothing either."""
    result = default_experiment(built_fmu3(), use_event_mode=True)
    grid = on_grid(result)
    for name in ("time", *OUTPUTS):
        assert np.array_equal(grid[name], plain[name]), name
    event_times = off_grid(early)["time"]
    slave = Slave3(event_mode_used=True)
    slave.start()
    slave.fmu.updateDiscreteStates()
    slave.fmu.enterStepMode()
    rows = []
    steps = int(6.0 / H)
    for k in range(steps):
        needed, terminate, early_return, last = slave.fmu.doStep(k * H, H)
        inside = np.any((event_times > k * H) & (event_times < (k + 1) * H))
        assert (needed, terminate, early_return, last) == (inside, False, False, (k + 1) * H), k
        if needed or k % 256 == 0:
            slave.fmu.enterEventMode()
            before = slave.outputs()
            assert slave.fmu.updateDiscreteStates()[0] is False
            assert np.array_equal(slave.outputs(), before), "nothing left to switch"
            slave.fmu.enterStepMode()
        rows.append(slave.outputs())
    slave.free()
    expected = np.column_stack([plain[n].astype(float) for n in OUTPUTS])[1:steps + 1]
    assert np.array_equal(np.array(rows), expected)
    assert slave.errors() == []


def test_a_step_to_the_stop_time_from_an_early_return_ends_there():
    slave = Slave3(early_return_allowed=True)
    slave.start(stop_time=0.5)
    t, returns = 0.0, 0
    while t < 0.5:
        _, _, early, t_new = slave.fmu.doStep(t, 0.5 - t)
        assert t_new > t and early == (t_new < 0.5)
        t, returns = t_new, returns + early
    assert t == 0.5 and returns > 0
    slave.free()


def test_the_step_outputs_count_every_impact_with_early_return():
    """impacts_step counts the entries into contact of each step; an early-returning step ends
    at its impact and counts it (the switch the FMU applies there belongs to it)."""
    names = ["impacts_step", "T_norm_max", "T_norm_min", "T_norm"]
    plain = default_experiment(built_fmu3(), output=names)
    early = default_experiment(built_fmu3(), early_return_allowed=True, output=names)
    assert np.sum(early["impacts_step"]) == np.sum(plain["impacts_step"]) > SWITCHES_TO_STANDSTILL / 3
    assert np.all(early["T_norm_max"] >= early["T_norm"]) and np.all(early["T_norm_min"] <= early["T_norm"])

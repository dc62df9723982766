"""What fmusim (the Modelica Reference-FMUs' importer, which cannot run in CI: its source is on
no registry) does to an FMU, done here through fmpy's low-level classes: after initialization
in Co-Simulation it reads every variable of every type once — FMI 3.0's `time` and the event
indicators included — and with --record-intermediate-values it lists every output as
requiredIntermediateVariables and reads them all inside the intermediate-update callback
(docs/fmi3.md, "What every importer may read")."""

import os
import re
from ctypes import c_double
from xml.etree import ElementTree

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Model, FMU3Slave

from fmu_helpers import built_fmu
from fmu3_helpers import B, H, built_fmu3

KINDS2 = {"Real": "getReal", "Integer": "getInteger", "Boolean": "getBoolean"}
KINDS3 = {"Float64": "getFloat64", "Int32": "getInt32", "Boolean": "getBoolean"}


def by_type(variables):
    out = {}
    for v in variables:
        out.setdefault(v.type, []).append(v.valueReference)
    return out


@pytest.fixture(scope="module")
def fmi3():
    path = str(built_fmu3())
    return extract(path), read_model_description(path)


def slave3(fmi3, **instantiate):
    unzipped, md = fmi3
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="reads")
    fmu.instantiate(**instantiate)
    return fmu


def test_fmi2_cs_every_variable_of_every_type_is_readable_after_initialization():
    path = str(built_fmu())
    md = read_model_description(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="reads")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0, stopTime=21.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    kinds = by_type(md.modelVariables)
    assert set(kinds) == set(KINDS2)
    for kind, refs in kinds.items():
        values = getattr(fmu, KINDS2[kind])(refs)
        assert len(values) == len(refs), kind
    fmu.terminate()
    fmu.freeInstance()


def test_fmi3_cs_every_variable_of_every_type_is_readable_after_initialization(fmi3):
    _, md = fmi3
    fmu = slave3(fmi3)
    fmu.enterInitializationMode(startTime=0.0, stopTime=21.0)
    fmu.exitInitializationMode()
    kinds = by_type(md.modelVariables)
    assert set(kinds) == set(KINDS3)
    names = [v.name for v in md.modelVariables if v.type == "Float64"]
    assert "time" in names and "eventIndicator[1]" in names
    values = {kind: getattr(fmu, KINDS3[kind])(refs) for kind, refs in kinds.items()}
    floats = dict(zip(names, values["Float64"]))
    assert floats["time"] == 0.0
    # In CS the event indicators are the event functions' current values: those an ME
    # instance of the same archive shows at the same start.
    me = FMU3Model(guid=md.guid, unzipDirectory=fmi3[0], modelIdentifier=md.modelExchange.modelIdentifier,
                   instanceName="reads-me")
    me.instantiate()
    me.enterInitializationMode(startTime=0.0, stopTime=21.0)
    me.exitInitializationMode()
    n = md.numberOfEventIndicators
    assert n == 6
    z = (c_double * n)()
    me.getEventIndicators(z, n)
    indicator_names = [f"eventIndicator[{k}]" for k in range(1, n + 1)]
    at_start = [floats[name] for name in indicator_names]
    assert at_start == list(z)
    # … and they move with the corner: after a step they are the new state's.
    fmu.doStep(0.0, 0.25)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    assert list(fmu.getFloat64([vr[name] for name in indicator_names])) != at_start
    me.freeInstance()
    fmu.terminate()
    fmu.freeInstance()


def outputs_by_type(md):
    return by_type([v for v in md.modelVariables if v.causality == "output"])


def marked_in_xml(fmi3):
    """The variables with intermediateUpdate = "true" (fmpy does not read the attribute)."""
    root = ElementTree.parse(os.path.join(fmi3[0], "modelDescription.xml")).getroot()
    return {e.get("name") for e in root.find("ModelVariables") if e.get("intermediateUpdate") == "true"}


def test_the_continuous_outputs_and_t_ext_are_marked_intermediate_update(fmi3):
    _, md = fmi3
    marked = marked_in_xml(fmi3)
    continuous = {v.name for v in md.modelVariables
                  if v.causality == "output" and v.type == "Float64" and v.variability == "continuous"}
    # … and the input a master may set in the callback.
    assert marked == continuous | {"T_ext"} and "T" in marked and "omega1" in marked
    assert not {"contact", "events", "stuck", "impacts_step"} & marked


class ReadingCallback:
    """fmusim's --record-intermediate-values: every output read in the callback, by type."""

    def __init__(self, md):
        self.kinds = outputs_by_type(md)
        self.names = {k: [v.name for v in md.modelVariables if v.causality == "output" and v.type == k]
                      for k in self.kinds}
        self.rows, self.flags, self.failures = [], [], []
        self.fmu = None

    def __call__(self, _env, time, set_requested, get_allowed, step_finished, can_return_early, requested, _t):
        self.flags.append((set_requested, get_allowed, step_finished))
        row = {"time": time}
        for kind, refs in self.kinds.items():
            try:
                row.update(zip(self.names[kind], getattr(self.fmu, KINDS3[kind])(refs)))
            except Exception as e:  # an fmi3Error: recorded, the test fails on it
                self.failures.append((time, kind, str(e)))
        self.rows.append(row)
        requested[0] = False


def test_in_the_callback_every_output_reads_the_values_at_the_intermediate_instant(fmi3):
    _, md = fmi3
    messages = []
    callback = ReadingCallback(md)
    refs = [r for refs in callback.kinds.values() for r in refs]
    fmu = slave3(fmi3, intermediateUpdate=callback, requiredIntermediateVariables=refs,
                 logMessage=lambda _e, status, category, message: messages.append((status, message.decode())))
    callback.fmu = fmu
    # The Int32/Boolean outputs cannot be marked: accepted with a warning that names them —
    # exactly the outputs the XML does not mark (the layer's rule is the generator's).
    warnings = [m for s, m in messages if s == 1]
    assert len(warnings) == 1
    unmarked = {v.name for v in md.modelVariables if v.causality == "output"} - marked_in_xml(fmi3)
    assert set(re.findall(r"`(\w+)`", warnings[0])) == unmarked
    assert {"contact", "events", "stuck", "impacts_step", "free_step"} <= unmarked
    fmu.enterInitializationMode(startTime=0.0, stopTime=21.0)
    fmu.exitInitializationMode()
    window = 21.0  # the default experiment: every event of the stop
    for k in range(int(window / H)):
        fmu.doStep(k * H, H)
    assert not callback.failures, callback.failures[:3]
    assert len(callback.rows) >= 225
    assert {f for f in callback.flags} == {(False, True, True)}

    # The same events through early return in Event Mode: the outputs read there before the
    # update are the values at the event instant, which the callback must have seen.
    early = slave3(fmi3, eventModeUsed=True, earlyReturnAllowed=True)
    early.enterInitializationMode(startTime=0.0, stopTime=21.0)
    early.exitInitializationMode()
    early.updateDiscreteStates()  # with eventModeUsed initialization ends in Event Mode
    early.enterStepMode()
    seen, t, k = [], 0.0, 0
    floats = callback.names["Float64"]
    while t < window:
        target = (k + 1) * H
        needed, _, is_early, t = early.doStep(t, target - t)
        if is_early:
            values = dict(zip(floats, early.getFloat64(callback.kinds["Float64"])))
            values.update(zip(callback.names["Int32"], early.getInt32(callback.kinds["Int32"])))
            seen.append((t, values))
        if needed:
            early.enterEventMode()
            early.updateDiscreteStates()
            early.enterStepMode()
        if t == target:
            k += 1
    assert [round(r["time"], 15) for r in callback.rows] == [round(t, 15) for t, _ in seen][: len(callback.rows)]
    continuous = [n for n in floats if n not in ("T_norm_max", "T_norm_min")]
    for row, (t, values) in zip(callback.rows, seen):
        for name in continuous + ["contact", "events"]:
            assert row[name] == values[name], (t, name)
    # Most events are contact switches: |delta| = b at their instant.
    switches = [r for r in callback.rows if abs(abs(r["delta"]) - B) < 1e-12]
    assert len(switches) > 5
    early.freeInstance()
    fmu.freeInstance()


def test_an_unknown_value_reference_in_required_intermediate_variables_is_refused(fmi3):
    messages = []
    with pytest.raises(Exception, match="Failed to instantiate"):
        slave3(fmi3, intermediateUpdate=lambda *_: None, requiredIntermediateVariables=[100, 9999],
               logMessage=lambda _e, status, category, message: messages.append((status, message.decode())))
    assert any(s == 3 and "unknown value reference 9999" in m for s, m in messages), messages


@pytest.mark.parametrize("input_extrapolation", [0, 1])
def test_a_listed_intermediate_input_set_in_the_callback_acts_from_the_event_on(fmi3, input_extrapolation):
    """T_ext is marked intermediateUpdate: listed, the callback is asked for it and may set it;
    the rest of the step runs with it held as set, as if the master had returned early at the
    event and set it there with the inputs held (`input_extrapolation` = 0): an intermediate
    value replaces the corner's own extrapolation (docs/model.md §8)."""
    _, md = fmi3
    vr = {v.name: v.valueReference for v in md.modelVariables}
    reads = [vr[n] for n in ("T", "omega1", "omega2", "delta", "theta1")]
    seen = []

    def callback(_env, time, set_requested, get_allowed, *_):
        if not seen:
            seen.append((time, set_requested))
            fmu.setFloat64([vr["T_ext"]], [50.0])

    fmu = slave3(fmi3, intermediateUpdate=callback, requiredIntermediateVariables=[vr["T_ext"]])
    fmu.setInt32([vr["input_extrapolation"]], [input_extrapolation])
    fmu.enterInitializationMode(startTime=0.0, stopTime=21.0)
    fmu.exitInitializationMode()
    k = 0
    while not seen:
        fmu.doStep(k * H, H)
        k += 1
    event_time, set_requested = seen[0]
    assert set_requested
    assert fmu.getFloat64([vr["T_ext"]]) == [50.0]
    after = fmu.getFloat64(reads)

    early = slave3(fmi3, earlyReturnAllowed=True)
    early.enterInitializationMode(startTime=0.0, stopTime=21.0)
    early.exitInitializationMode()
    t = 0.0
    while True:
        _, _, is_early, t = early.doStep(t, (np.floor(t / H) + 1) * H - t)
        if is_early:
            break
    assert t == event_time
    early.setFloat64([vr["T_ext"]], [50.0])
    early.doStep(t, k * H - t)
    assert early.getFloat64(reads) == after
    early.freeInstance()
    fmu.freeInstance()


@pytest.mark.parametrize("input_extrapolation, coupling", [(0, 0), (1, 0), (0, 1)])
def test_a_callback_that_sets_nothing_changes_nothing(fmi3, input_extrapolation, coupling):
    """The pieces of a step that stops at events for the callback are one communication step:
    with T_ext changing every step and the corner's own extrapolation or predictive coupling on,
    the outputs (`omega2_pred` included) are those of the run without a callback, bit for bit."""
    _, md = fmi3
    vr = {v.name: v.valueReference for v in md.modelVariables}
    reads = [vr[n] for n in ("T", "omega1", "omega2", "delta", "theta2", "omega2_pred", "T_norm_max")]
    calls = []

    def run(**instantiate):
        fmu = slave3(fmi3, **instantiate)
        fmu.setInt32([vr["input_extrapolation"], vr["coupling"]], [input_extrapolation, coupling])
        fmu.enterInitializationMode(startTime=0.0, stopTime=21.0)
        fmu.exitInitializationMode()
        rows = []
        for k in range(1024):
            fmu.setFloat64([vr["T_ext"]], [30.0 * np.sin(40.0 * k * H)])
            fmu.doStep(k * H, H)
            rows.append(fmu.getFloat64(reads))
        fmu.freeInstance()
        return np.array(rows)

    plain = run()
    called = run(intermediateUpdate=lambda _env, time, *_: calls.append(time),
                 requiredIntermediateVariables=[vr["T_ext"]])
    assert len(calls) > 5, "contact switches in the window"
    assert np.array_equal(called, plain)


def test_in_the_callback_an_unlisted_variable_and_any_set_are_refused(fmi3):
    _, md = fmi3
    vr = {v.name: v.valueReference for v in md.modelVariables}
    statuses = []

    def callback(_env, time, set_requested, get_allowed, *_):
        for call in (lambda: fmu.getFloat64([vr["T"]]), lambda: fmu.getFloat64([vr["omega2"]]),
                     lambda: fmu.setFloat64([vr["T_ext"]], [1.0])):
            try:
                call()
                statuses.append(0)
            except Exception:
                statuses.append(3)

    messages = []
    fmu = slave3(fmi3, intermediateUpdate=callback, requiredIntermediateVariables=[vr["T"]],
                 logMessage=lambda _e, status, category, message: messages.append((status, message.decode())))
    fmu.enterInitializationMode(startTime=0.0, stopTime=21.0)
    fmu.exitInitializationMode()
    fmu.doStep(0.0, 0.5)
    assert statuses and statuses[:3] == [0, 3, 3]
    assert any("not listed in requiredIntermediateVariables" in m for s, m in messages if s == 3)
    assert any("intermediateVariableSetRequested = false" in m for s, m in messages if s == 3)
    fmu.freeInstance()

"""The intermediate-update callback through fmpy's instantiate_fmu(intermediate_update=…)
(simulate_fmu passes none): the FMU calls it at every event with canReturnEarly, returns early
where it asks (at the time it asks), and steps on through the event where it does not."""

from ctypes import c_double

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi3 import fmi3IntermediateUpdateCallback
from fmpy.simulation import instantiate_fmu

from fmu3_helpers import H, OUTPUTS, Slave3, built_fmu3, call_status, default_experiment, fmi2_result

WINDOW = 4.0  # s: some 40 contact switches of the stop's first regimes
STEPS = int(WINDOW / H)


@pytest.fixture(scope="module")
def plain():
    return fmi2_result()


@pytest.fixture(scope="module")
def event_times():
    """Where an early-returning step stops: every event of the window."""
    result = default_experiment(built_fmu3(), early_return_allowed=True, stop_time=WINDOW)
    t = result["time"]
    return t[t != np.rint(t / H) * H]


class Recorder:
    """A callback that records each call and may ask to return early `delay` after the event."""

    def __init__(self, delay=None):
        self.calls, self.delay = [], delay

    def __call__(self, _env, time, set_requested, get_allowed, step_finished, can_return_early, requested, return_time):
        self.calls.append((time, set_requested, get_allowed, step_finished, can_return_early))
        if self.delay is not None and can_return_early:
            requested[0] = True
            return_time[0] = c_double(time + self.delay).value


def fmpy_instance(callback, early_return_allowed):
    path = str(built_fmu3())
    md = read_model_description(path)
    fmu = instantiate_fmu(extract(path), md, fmi_type="CoSimulation", early_return_allowed=early_return_allowed,
                          intermediate_update=callback)
    fmu.enterInitializationMode(startTime=0.0, stopTime=WINDOW)
    fmu.exitInitializationMode()
    return fmu


def run(callback, early_return_allowed):
    """The window on the 2^-11 s grid, continuing from every early return: (return times,
    the rows on the grid)."""
    fmu = fmpy_instance(callback, early_return_allowed)
    vr = {v.name: v.valueReference for v in read_model_description(str(built_fmu3())).modelVariables}
    returns, rows, t, k = [], [], 0.0, 0
    while k < STEPS:
        _, _, early, t = fmu.doStep(t, (k + 1) * H - t)
        if early:
            returns.append(t)
            continue
        k += 1
        rows.append(fmu.getFloat64([vr[n] for n in OUTPUTS if n not in ("contact", "events", "stuck")]))
    fmu.terminate()
    fmu.freeInstance()
    return np.array(returns), np.array(rows)


def plain_rows(plain):
    reals = [n for n in OUTPUTS if n not in ("contact", "events", "stuck")]
    return np.column_stack([plain[n] for n in reals])[1:STEPS + 1]


def test_the_callback_is_called_at_every_event_and_the_step_goes_on_without_a_request(plain, event_times):
    callback = Recorder()
    returns, rows = run(fmi3IntermediateUpdateCallback(callback), early_return_allowed=True)
    assert len(returns) == 0, "no request, no early return"
    times = np.array([c[0] for c in callback.calls])
    assert np.array_equal(times, event_times), "one call per event, at the event"
    # (intermediateVariableSetRequested, …GetAllowed, intermediateStepFinished, canReturnEarly)
    assert {c[1:] for c in callback.calls} == {(False, True, True, True)}
    assert np.array_equal(rows, plain_rows(plain)), "stepping on through the events changes nothing"


def requested_returns(call_times, delay):
    """Where the FMU returns for requests `delay` after each event: at the request, unless it
    reaches the step's end (then the step ends normally) or an earlier request still stands."""
    returns, pending = [], None
    for t in call_times:
        if pending is not None and t < pending:
            continue
        end = np.ceil(t / H) * H
        pending = t + delay if t + delay < end else None
        if pending is not None:
            returns.append(pending)
    return np.array(returns)


def test_an_early_return_the_callback_requests_happens_at_the_requested_time(event_times):
    delay = H / 4
    callback = Recorder(delay)
    returns, _ = run(fmi3IntermediateUpdateCallback(callback), early_return_allowed=True)
    times = np.array([c[0] for c in callback.calls])
    assert len(returns) > len(event_times) / 2
    assert np.array_equal(returns, requested_returns(times, delay))
    # An FMU that ignored the callback would return at the events themselves.
    assert not np.any(np.isin(returns, event_times))


def test_a_request_at_the_event_returns_there(event_times):
    callback = Recorder(0.0)
    returns, _ = run(fmi3IntermediateUpdateCallback(callback), early_return_allowed=True)
    assert np.array_equal(returns, event_times)


def test_without_early_return_the_callback_cannot_end_a_step(plain, event_times):
    callback = Recorder(0.0)
    returns, rows = run(fmi3IntermediateUpdateCallback(callback), early_return_allowed=False)
    assert len(returns) == 0
    assert {c[4] for c in callback.calls} == {False}, "canReturnEarly = false"
    assert np.array_equal(np.array([c[0] for c in callback.calls]), event_times)
    assert np.array_equal(rows, plain_rows(plain))


def test_in_intermediate_update_mode_unlisted_variables_are_not_readable():
    """No variable is listed in requiredIntermediateVariables: a get inside the callback is
    refused and logged, and the step goes on (tests/python/test_fmu_importer_reads.py reads
    the listed ones)."""
    statuses = []

    def callback(_env, *_):
        statuses.append(call_status(slave.fmu.getFloat64, [slave.vr["T"]]))

    slave = Slave3(early_return_allowed=True, intermediate_update=fmi3IntermediateUpdateCallback(callback))
    slave.start()
    _, _, early, t = slave.fmu.doStep(0.0, 0.5)
    assert not early and t == 0.5
    assert statuses and set(statuses) == {3}
    assert any("IntermediateUpdateMode" in m[2] for m in slave.errors())
    slave.free()

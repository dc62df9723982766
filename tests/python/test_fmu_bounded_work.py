"""Bounded work per call (docs/fmi3.md, "Bounded work"): a long step completes where the corner
comes to rest (O(1) at rest), and a step that needs more integration steps than the budget of
one call ends there — FMI 2.0 with fmi2Discard, fmi2Terminated and fmi2LastSuccessfulTime, FMI
3.0 by an early return where allowed and otherwise by fmi3Discard with the step taken back.
Bad-call tests, not timings: each call must return (the fuzzer's child processes time out)."""

import math

import pytest
from fmpy.fmi2 import fmi2LastSuccessfulTime, fmi2Terminated

from fmu_helpers import FMI_DISCARD, FMI_OK, call_status, slave, value_references
from fmu3_helpers import Slave3

BUDGET_NAME = "MAX_STEPS_PER_CALL"


def started(s, **parameters):
    """An FMI 2.0 slave initialized with these parameters and no stop time."""
    vr = value_references()
    f = s.fmu
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    for name, value in parameters.items():
        f.setReal([vr[name]], [value])
    f.exitInitializationMode()
    return vr


@pytest.mark.parametrize("h", [1e6, 1e12])
def test_fmi2_a_step_of_any_length_from_the_start_completes_at_rest(h):
    with slave() as s:
        vr = started(s)
        f = s.fmu
        assert call_status(f.doStep, 0.0, h) == FMI_OK
        omega1, omega2, delta = f.getReal([vr["omega1"], vr["omega2"], vr["delta"]])
        assert (omega1, omega2) == (0.0, 0.0) and abs(delta) < 0.007
        assert f.getBoolean([vr["stuck"]]) == [True]
        assert f.getInteger([vr["events"]])[0] >= 225
        # The instance goes on, at rest.
        assert call_status(f.doStep, h, 1.0) == FMI_OK
        assert f.getReal([vr["omega1"], vr["omega2"], vr["delta"]]) == [omega1, omega2, delta]


def test_fmi2_a_step_beyond_the_budget_is_discarded_at_the_time_reached():
    # No friction: the rotor never sticks, the corner never rests: a step of 1e6 s in motion.
    with slave() as s:
        vr = started(s, mu=0.0)
        f = s.fmu
        assert call_status(f.doStep, 0.0, 1e6) == FMI_DISCARD
        reached = f.getRealStatus(fmi2LastSuccessfulTime)
        assert 0.0 < reached < 1e6
        assert f.getBooleanStatus(fmi2Terminated)
        assert f.getInteger([vr["events"]])[0] > 0  # the outputs there stay readable
        discards = [m for st, _, m in s.messages if st == FMI_DISCARD]
        assert discards and BUDGET_NAME in discards[-1], discards


def test_fmi2_a_stiff_parameter_set_is_discarded_within_the_budget():
    with slave() as s:
        vr = started(s, inertia_ratio=1e-9)
        f = s.fmu
        assert call_status(f.doStep, 0.0, 1.0) == FMI_DISCARD
        assert 0.0 < f.getRealStatus(fmi2LastSuccessfulTime) < 1.0
        assert BUDGET_NAME in [m for st, _, m in s.messages if st == FMI_DISCARD][-1]
        f.getReal([vr["T"], vr["omega1"]])  # the outputs there stay readable


def fmi3_started(early_return_allowed, clearance_model=1, **parameters):
    s = Slave3(early_return_allowed=early_return_allowed)
    s.fmu.enterInitializationMode(startTime=0.0)
    s.fmu.setInt32([s.vr["clearance_model"]], [clearance_model])
    for name, value in parameters.items():
        s.fmu.setFloat64([s.vr[name]], [value])
    s.fmu.exitInitializationMode()
    return s


@pytest.mark.parametrize("early_return_allowed", [False, True])
def test_fmi3_a_step_of_any_length_completes_at_rest(early_return_allowed):
    s = fmi3_started(early_return_allowed)
    f, t = s.fmu, 0.0
    for _ in range(400):  # with early return: one return per event of the stop
        _, _, early, t = f.doStep(t, 1e12 - t)
        if not early:
            break
    assert t == 1e12
    assert f.getFloat64([s.vr["omega1"], s.vr["omega2"]]) == [0.0, 0.0]
    s.free()


def test_fmi3_beyond_the_budget_an_early_return_where_allowed():
    # A flywheel 10⁹ times lighter than the rotor on a shaft without backlash: stiff, and no
    # contact event to return at first.
    s = fmi3_started(True, clearance_model=3, inertia_ratio=1e-9)
    _, _, early, reached = s.fmu.doStep(0.0, 1.0)
    assert early and 0.0 < reached < 1.0
    assert s.fmu.getFloat64([4096]) == [reached]
    warnings = [m for st, _, m in s.messages if st == 1]
    assert warnings and BUDGET_NAME in warnings[-1] and "returned early" in warnings[-1], warnings
    # The master goes on from there, a call at a time.
    _, _, early, later = s.fmu.doStep(reached, 1.0 - reached)
    assert later > reached
    s.free()


def test_fmi3_beyond_the_budget_without_early_return_the_step_is_taken_back():
    s = fmi3_started(False, mu=0.0)
    before = s.fmu.getFloat64([s.vr["theta1"], 4096])
    assert call_status(s.fmu.doStep, 0.0, 1e6) == FMI_DISCARD
    # fmi3Discard: the FMU is in the same state as before the call (FMI 3.0.2 §2.2.3).
    assert s.fmu.getFloat64([s.vr["theta1"], 4096]) == before
    assert any(BUDGET_NAME in m for st, _, m in s.messages if st == FMI_DISCARD)
    # A shorter step goes on.
    assert s.fmu.doStep(0.0, 1.0)[3] == 1.0
    s.free()


def test_fmi3_a_step_taken_back_leaves_the_coupling_as_it_was():
    # coupling = 1 keeps a history of T_ext and of what it sent; a discarded step is not received.
    h, steps, discard_at = 2.0**-11, 40, 20

    def run(discard):
        # `coupling` is fixed: set in Initialization Mode.
        s, sent = Slave3(early_return_allowed=False), []
        f = s.fmu
        f.enterInitializationMode(startTime=0.0)
        f.setInt32([s.vr["coupling"]], [1])
        f.setFloat64([s.vr["mu"]], [0.0])
        f.exitInitializationMode()
        for k in range(steps):
            t = k * h
            f.setFloat64([s.vr["T_ext"]], [20.0 + 5.0 * math.sin(100.0 * t)])
            if discard and k == discard_at:
                assert call_status(f.doStep, t, 1e6) == FMI_DISCARD
            assert f.doStep(t, h)[3] == pytest.approx(t + h, abs=1e-12)
            sent.append(f.getFloat64([s.vr["omega2_pred"], s.vr["omega2"]]))
        s.free()
        return sent

    assert run(discard=True) == run(discard=False)



def range_corners():
    """(name, value): each Real parameter just inside both ends of its range (the XML's
    min/max; 10⁶ times its start value where it has no max)."""
    from fmpy import read_model_description

    from fmu_helpers import built_fmu

    corners = []
    for v in read_model_description(str(built_fmu())).modelVariables:
        if v.causality != "parameter" or v.type != "Real" or v.min is None:
            continue
        low, start = float(v.min), float(v.start)
        high = float(v.max) if v.max is not None else 1e6 * max(abs(start), 1.0)
        nudge = 1e-9 * max(abs(high), 1.0)
        corners += [(v.name, low + 1e-9 * max(abs(low), 1e-300) if low == 0 else low), (v.name, high - nudge)]
    return corners


def test_fmi2_a_1_s_step_at_the_corners_of_every_range_returns_completed_or_discarded():
    corners = range_corners()
    assert len(corners) >= 56
    for name, value in corners:
        with slave() as s:
            vr = value_references()
            f = s.fmu
            f.setupExperiment(startTime=0.0)
            f.enterInitializationMode()
            assert call_status(f.setReal, [vr[name]], [value]) == FMI_OK, (name, value)
            if call_status(f.exitInitializationMode) != FMI_OK:
                # A combination the checks across parameters refuse, with the reason.
                assert any("must stay below" in m for _, _, m in s.messages), (name, value, s.messages[-1:])
                continue
            status = call_status(f.doStep, 0.0, 1.0)
            assert status in (FMI_OK, FMI_DISCARD), (name, value, status, s.messages[-1:])
            if status == FMI_DISCARD:
                assert f.getBooleanStatus(fmi2Terminated)

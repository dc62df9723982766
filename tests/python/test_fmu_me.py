"""FMI 2.0 Model Exchange of BrakeCorner.fmu against its Co-Simulation (docs/model-exchange.md):
fmpy integrates the corner itself, with CVode (its event location) or with forward Euler, and
the results are held against the engine's own run behind the Co-Simulation interface."""

import json
import re
import subprocess

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from fmu_helpers import OUTPUTS, built_cli, built_fmu

GRID = 2.0**-11  # the default experiment's stepSize
CVODE_RTOL = 1e-9
# The short free-flight excursions a sign check at step ends misses (docs/model.md §2).
SHORT_EXCURSIONS = [6.018, 7.0765]


def model_exchange(**options):
    settings = dict(fmi_type="ModelExchange", relative_tolerance=CVODE_RTOL, output_interval=GRID, output=OUTPUTS)
    return simulate_fmu(str(built_fmu()), **{**settings, **options})


@pytest.fixture(scope="module")
def co_simulation():
    """The default experiment through Co-Simulation, with the engine's located switches."""
    switches = []

    def logger(_env, _instance, _status, category, message):
        text = message.decode()
        if category == b"logEvents" and "Contact" in text:
            switches.append(float(re.match(r"t = ([0-9.]+) s", text).group(1)))

    result = simulate_fmu(str(built_fmu()), output_interval=GRID, output=OUTPUTS, debug_logging=True, logger=logger)
    return result, np.array(switches)


@pytest.fixture(scope="module")
def cvode():
    """The default experiment through Model Exchange and CVode, on the grid."""
    return model_exchange(record_events=False)


@pytest.fixture(scope="module")
def cvode_events():
    """The same, recorded also at every event (just before the switch)."""
    return model_exchange(record_events=True)


def regimes(result, path):
    columns = ["time", "T_norm", "omega1", "delta"]
    np.savetxt(path, np.column_stack([result[c] for c in columns]), delimiter=",", header=",".join(columns), comments="")
    out = subprocess.run([str(built_cli()), "regimes", str(path), "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)["rows"]


def standstill(result):
    """The first sample with the rotor held."""
    at_rest = np.flatnonzero(result["stuck"])
    return result["time"][at_rest[0]], result["events"][at_rest[0]]


def switch_times(result):
    """Where the contact-switch counter steps up (recorded at events: the instant itself)."""
    steps = np.flatnonzero(np.diff(result["events"]) > 0)
    return result["time"][steps + 1]


def test_one_description_declares_both_interfaces_and_validates():
    assert validate_fmu(str(built_fmu())) == []
    md = read_model_description(str(built_fmu()))
    assert md.coSimulation.modelIdentifier == md.modelExchange.modelIdentifier == "BrakeCorner"
    assert md.numberOfEventIndicators == 6
    states = [d.variable.derivative.name for d in md.derivatives]
    assert states == ["theta1", "delta", "omega1", "omega2"], "the engine's state, in its order"


def test_cvode_reproduces_the_regime_table_within_one_percent_and_the_standstill_within_a_millisecond(
    co_simulation, cvode, tmp_path
):
    cs, _ = co_simulation
    table_cs, table_me = regimes(cs, tmp_path / "cs.csv"), regimes(cvode, tmp_path / "me.csv")
    assert [r["kind"] for r in table_me] == [r["kind"] for r in table_cs]
    for ours, theirs in zip(table_me, table_cs):
        assert ours["t_norm_pp"] == pytest.approx(theirs["t_norm_pp"], rel=0.01), ours
        assert ours["impacts"] == theirs["impacts"], ours
    (t_cs, _), (t_me, _) = standstill(cs), standstill(cvode)
    assert abs(t_me - t_cs) < 1e-3


def test_cvode_locates_every_contact_switch_of_the_engine(co_simulation, cvode_events):
    cs, engine_switches = co_simulation
    ours = switch_times(cvode_events)
    _, at_standstill = standstill(cs)
    assert standstill(cvode_events)[1] == at_standstill
    assert len(ours) == len(engine_switches) == cs["events"][-1]
    # Each at the engine's instant (the worst of the 230 is 0.3 µs off), the short excursions
    # included: CVode's root finding sees the indicator's sign change inside a step.
    assert np.max(np.abs(ours - engine_switches)) < 1e-6
    for near in SHORT_EXCURSIONS:
        assert np.sum(np.abs(ours - near) < 2e-3) >= 2, f"the excursion at {near} s and its return"


def euler(h, stop_time):
    # fmpy's Euler takes one step per output interval.
    return model_exchange(solver="Euler", step_size=h, output_interval=h, stop_time=stop_time, record_events=False)


def relative_errors(result, reference, names):
    """max |result − reference| / max |reference| per output, on the reference's samples."""
    every = int(round((reference["time"][1] - reference["time"][0]) / (result["time"][1] - result["time"][0])))
    sampled = result[::every][: len(reference)]
    assert np.allclose(sampled["time"], reference["time"])
    return {n: np.max(np.abs(sampled[n] - reference[n])) / np.max(np.abs(reference[n])) for n in names}


CONTINUOUS = ["T", "T_norm", "theta1", "omega1", "theta2", "omega2", "delta", "Tf", "p", "dtv"]


def test_forward_euler_converges_to_the_engine_at_first_order():
    reference = simulate_fmu(str(built_fmu()), stop_time=0.25, output_interval=1e-4, output=OUTPUTS)
    coarse = relative_errors(euler(1e-5, 0.25), reference, ["T", "omega1", "delta"])
    fine = relative_errors(euler(5e-6, 0.25), reference, ["T", "omega1", "delta"])
    for name in coarse:
        assert 1.8 < coarse[name] / fine[name] < 2.2, (name, coarse[name], fine[name])


def test_forward_euler_at_1e_5_over_the_first_second():
    """At h = 1e-5 s forward Euler is off by up to 2.4 % of the torque's scale (the shaft mode's
    phase error, first order in h): the numbers of docs/model-exchange.md. The contact sequence
    is the engine's up to the step the switch falls into."""
    reference = simulate_fmu(str(built_fmu()), stop_time=1.0, output_interval=1e-3, output=OUTPUTS)
    result = euler(1e-5, 1.0)
    errors = relative_errors(result, reference, CONTINUOUS)
    assert max(errors.values()) < 3e-2, errors
    assert errors["theta1"] < 1e-4 and errors["omega2"] < 1e-4, errors
    assert abs(int(result["events"][-1]) - int(reference["events"][-1])) <= 2


def test_an_input_step_acts_as_in_co_simulation():
    """p_r 1.7e5 → 0.5e5 Pa at 1 s: fmpy applies it at an input event; the difference to
    Co-Simulation is CVode's (2e-5 of T's scale at rtol 1e-9, 6e-7 at 1e-11)."""
    signal = np.array([(0.0, 1.7e5), (1.0, 1.7e5), (1.0, 0.5e5), (3.0, 0.5e5)], dtype=[("time", float), ("p_r", float)])
    cs = simulate_fmu(str(built_fmu()), stop_time=3.0, output_interval=GRID, output=OUTPUTS, input=signal)
    me = model_exchange(stop_time=3.0, input=signal, relative_tolerance=1e-11, record_events=False)
    # At the input's instant fmpy records Co-Simulation before the step, Model Exchange after the
    # event: p (which feeds through) differs there by the step itself.
    away = cs["time"] != 1.0
    for name in ["T", "omega1", "omega2", "delta", "p"]:
        assert np.max(np.abs(me[name] - cs[name])[away]) < 2e-6 * np.max(np.abs(cs[name])), name
    assert np.array_equal(me["events"], cs["events"]) and np.array_equal(me["contact"], cs["contact"])

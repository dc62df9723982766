"""fit(): `brake-corner fit` on arrays (docs/model.md §8b); simulate(params=...) takes its record."""

import json

import numpy as np
import pytest

import brakecorner

TRUTH_X2 = 3.2315742653906e-06 * 1.2


@pytest.fixture(scope="module")
def rig():
    """The engine's stop with X[2] moved +20 %, T with 1 % of Tr of noise, θ1 from 4096 counts."""
    stop = brakecorner.simulate(**{"X[2]": TRUTH_X2})
    tr = stop["T"][1000] / stop["T_norm"][1000]
    noise = np.random.default_rng(1).normal(0.0, 0.01 * tr, stop.time.size)
    count = 2 * np.pi / 4096
    return stop.time, stop["T"] + noise, np.floor(stop["theta1"] / count) * count


def test_fit_recovers_x2_and_its_record_runs_again(rig, tmp_path):
    time, torque, theta1 = rig
    record = brakecorner.fit(
        time, torque, theta1, free="X[2]", speed_is="theta1", particles=6, swarm_iterations=4, polish_iterations=12
    )
    value = record["free"]["X[2]"]["value"]
    assert abs(value / TRUTH_X2 - 1) < 0.03, value
    lo, hi = record["free"]["X[2]"]["ci"]
    assert lo < value < hi
    assert record["parameters"]["X[2]"] == value
    # simulate(params=record) is simulate with every parameter set; a FITTED.json path too.
    by_record = brakecorner.simulate(params=record, stop_time=0.5)
    path = tmp_path / "FITTED.json"
    path.write_text(json.dumps(record))
    by_file = brakecorner.simulate(params=str(path), stop_time=0.5)
    by_names = brakecorner.simulate(params=record["parameters"], stop_time=0.5)
    assert np.array_equal(by_record.T, by_names.T) and np.array_equal(by_file.T, by_names.T)


def test_bad_input_is_a_value_error(rig):
    time, torque, theta1 = rig
    with pytest.raises(ValueError, match="no_such"):
        brakecorner.fit(time, torque, theta1, free="no_such", speed_is="theta1")
    with pytest.raises(ValueError, match="speed_is"):
        brakecorner.fit(time, torque, theta1, free="b", speed_is="rpm")
    bad = torque.copy()
    bad[7] = np.nan
    with pytest.raises(ValueError, match="row 7"):
        brakecorner.fit(time, bad, theta1, free="b", speed_is="theta1")

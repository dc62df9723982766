"""regimes() and order_tracks() on any arrays: the CLI's `regimes` and `analyze` bit for bit,
on an fmpy result of the packaged FMU and on simulate()'s samples."""

import json

import fmpy
import numpy as np
import pytest

import brakecorner
from conftest import read_csv, run_cli, same_bits, write_csv

RATE = 2048.0


@pytest.fixture(scope="module")
def fmpy_stop(tmp_path_factory):
    """The paper's stop through fmpy on the packaged FMU at 2^-11 s steps, also as CSV."""
    result = fmpy.simulate_fmu(
        str(brakecorner.fmu_path()),
        stop_time=20.5,
        output_interval=1 / RATE,
        output=["T_norm", "omega1", "delta"],
    )
    columns = {name: np.asarray(result[name], dtype=np.float64) for name in ("time", "T_norm", "omega1", "delta")}
    path = tmp_path_factory.mktemp("fmpy") / "fmpy.csv"
    write_csv(path, columns)
    return columns, path


def test_regimes_of_an_fmpy_result_are_the_clis_table(fmpy_stop):
    columns, path = fmpy_stop
    table = brakecorner.regimes(columns["time"], columns["T_norm"], columns["omega1"], columns["delta"])
    expected = json.loads(run_cli("regimes", path, "--json"))
    assert list(table) == expected["rows"]
    assert (table.matches_paper, table.t_end, table.contact_switches) == (
        expected["matches_paper"],
        expected["t_end"],
        expected["contact_switches"],
    )
    # The FMU's stop is the engine's: the same regimes as simulate()'s own table.
    assert [row["kind"] for row in table] == [row["kind"] for row in brakecorner.simulate().regimes]
    assert table.to_pandas().shape[0] == len(table)


def test_regimes_take_the_clearance_and_reject_bad_arrays(fmpy_stop, tmp_path):
    columns, path = fmpy_stop
    signals = [columns[n] for n in ("time", "T_norm", "omega1", "delta")]
    wide = brakecorner.regimes(*signals, b=0.02)
    assert list(wide) == json.loads(run_cli("regimes", path, "--json", "--b", "0.02"))["rows"]
    with pytest.raises(ValueError):
        brakecorner.regimes(signals[0][:10], *signals[1:])
    with pytest.raises(ValueError, match="delta"):
        brakecorner.regimes(*signals[:3], np.ones((2, 2)))


@pytest.fixture(scope="module")
def stop_csv(tmp_path_factory):
    path = tmp_path_factory.mktemp("stop") / "stop.csv"
    run_cli("simulate", "--csv", path)
    return path


@pytest.mark.parametrize(
    "keywords, cli_args",
    [
        ({}, []),
        ({"orders": 3, "bandwidth": 8.0, "window": 2048}, ["--orders", "3", "--bandwidth", "8", "--window", "2048"]),
        ({"bandwidth": "10%"}, ["--bandwidth", "10%"]),
        ({"method": "vkf"}, ["--method", "vkf"]),
        ({"method": "angle", "orders": 4}, ["--method", "angle", "--orders", "4"]),
    ],
)
def test_order_tracks_equal_analyze(stop_csv, tmp_path, keywords, cli_args):
    samples = read_csv(stop_csv)
    tracks = brakecorner.order_tracks(samples["T_norm"], samples["omega1"], RATE, **keywords)
    out = tmp_path / "tracks.csv"
    run_cli("analyze", stop_csv, "--csv", out, "--phases", *cli_args)
    expected = read_csv(out)
    frame = tracks.to_pandas()
    assert list(frame.columns) == list(expected)
    for name in expected:
        assert same_bits(frame[name].to_numpy(), expected[name]), name


def test_order_tracks_of_simulate_and_of_fmpy_agree(fmpy_stop):
    columns, _ = fmpy_stop
    direct = brakecorner.simulate()
    ours = brakecorner.order_tracks(direct.T_norm, direct.omega1, RATE)
    theirs = brakecorner.order_tracks(columns["T_norm"], columns["omega1"], RATE)
    frames = min(len(ours.time), len(theirs.time))
    assert frames > 300
    assert np.allclose(ours.amplitude[:, :frames], theirs.amplitude[:, :frames], rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize(
    "keywords, names",
    [
        ({"orders": 0}, "orders"),
        ({"orders": 10**9}, "orders"),
        ({"bandwidth": -1.0}, "bandwidth"),
        ({"bandwidth": "x%"}, "bandwidth"),
        ({"method": "wavelet"}, "method"),
        ({"method": "angle", "bandwidth": 3.0}, "bandwidth"),
        ({"window": 1}, "window"),
        ({"window": 30000}, "window"),
    ],
)
def test_bad_order_options_are_value_errors(keywords, names):
    signal = np.sin(np.arange(20000) / 10.0)
    with pytest.raises(ValueError) as error:
        brakecorner.order_tracks(signal, np.full_like(signal, 100.0), RATE, **keywords)
    assert names in str(error.value)

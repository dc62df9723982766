"""simulate(): the CLI's stop bit for bit, inputs that change, errors as exceptions, the GIL
released, params() and the FMUs of the package."""

import subprocess
import sys
import threading
import time

import fmpy
import numpy as np
import pytest

import brakecorner
from conftest import read_csv, run_cli, same_bits


def cli_stop(tmp_path, *args):
    out = tmp_path / "cli.csv"
    run_cli("simulate", "--csv", out, *args)
    return read_csv(out)


@pytest.mark.parametrize(
    "keywords, params, cli_args",
    [
        ({}, None, []),
        (
            {"b": 0.004, "p_r": 2.1e5, "stop_time": 3.0, "rate": 1000.0},
            {"X[2]": 5e-6, "phi[3]": 0.4},
            [
                "--set",
                "b=0.004",
                "--set",
                "p_r=210000",
                "--set",
                "X[2]=5e-6",
                "--set",
                "phi[3]=0.4",
                "--stop-time",
                "3",
                "--rate",
                "1000",
            ],
        ),
        ({"rtol": 1e-7, "T_ext": 1.5}, None, ["--rtol", "1e-7", "--set", "T_ext=1.5"]),
    ],
)
def test_simulate_equals_the_cli_on_every_column_bit_for_bit(tmp_path, keywords, params, cli_args):
    result = brakecorner.simulate(params=params, **keywords)
    expected = cli_stop(tmp_path, *cli_args)
    assert list(result.columns) == list(expected) == list(brakecorner.COLUMNS)
    for name in expected:
        assert same_bits(result[name], expected[name]), name
    assert result.T_norm is result["T_norm"]


def test_the_summary_and_the_table_are_the_clis(tmp_path):
    import json

    result = brakecorner.simulate()
    summary = json.loads(run_cli("simulate", "--json"))
    assert result.standstill_time == summary["standstill_time"]
    assert result.contact_switches == summary["contact_switches"] == 225
    assert list(result.regimes) == summary["table"]["rows"]
    assert result.regimes.matches_paper == summary["table"]["matches_paper"]
    frame = result.regimes.to_pandas()
    assert list(frame["kind"]) == [row["kind"] for row in summary["table"]["rows"]]
    assert result.to_pandas().shape == (len(result.time), len(brakecorner.COLUMNS))


def test_a_pressure_schedule_is_piecewise_constant_and_event_exact():
    # Released at 5 s: the run is the steady one's up to the sample at 5 s (the state is
    # continuous), the friction torque is gone from that sample on, the pressure decays.
    result = brakecorner.simulate(stop_time=6.0, inputs={"p_r": ([5.0], [0.0])})
    steady = brakecorner.simulate(stop_time=6.0)
    at_release = int(5.0 * 2048)
    assert same_bits(result.T_norm[: at_release + 1], steady.T_norm[: at_release + 1])
    assert not same_bits(result.T_norm[at_release + 1 :], steady.T_norm[at_release + 1 :])
    assert np.all(result.Tf[at_release:] == 0.0) and np.all(steady.Tf[at_release:] != 0.0)
    assert result.p[-1] < 0.1 * steady.p[-1]
    assert result.standstill_time is None


@pytest.mark.parametrize(
    "call, names",
    [
        (lambda: brakecorner.simulate(b=-1.0), "`b`"),
        (lambda: brakecorner.simulate(params={"X[9]": 1.0}), "`X[9]`"),
        (lambda: brakecorner.simulate(no_such=1.0), "`no_such`"),
        (lambda: brakecorner.simulate(mu="a lot"), "`mu`"),
        (lambda: brakecorner.simulate(p_r=-5.0), "p_r"),
        (lambda: brakecorner.simulate(b=0.004, params={"b": 0.005}), "`b`"),
        (lambda: brakecorner.simulate(rtol=0.5), "rtol"),
        (lambda: brakecorner.simulate(rate=0.0), "rate"),
        (lambda: brakecorner.simulate(rate=1e13), "rate"),
        (lambda: brakecorner.simulate(stop_time=-1.0), "stop_time"),
        (lambda: brakecorner.simulate(inputs={"p_r": ([1.0, 0.5], [0.0, 1.0])}), "p_r"),
        (lambda: brakecorner.simulate(inputs={"p_r": ([1.0], [-1.0])}), "p_r"),
        (lambda: brakecorner.simulate(inputs={"omega1": ([1.0], [1.0])}), "omega1"),
    ],
)
def test_bad_input_is_a_value_error_naming_it(call, names):
    with pytest.raises(ValueError, match=None) as error:
        call()
    assert names in str(error.value)


def test_the_calls_of_two_threads_overlap():
    # With the GIL held through a call, the other thread could not even enter its own; this
    # holds however loaded the machine is.
    spans = {}

    def timed(name):
        started = time.perf_counter()
        brakecorner.simulate()
        spans[name] = (started, time.perf_counter())

    workers = [threading.Thread(target=timed, args=(n,)) for n in "ab"]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join()
    (a0, a1), (b0, b1) = spans["a"], spans["b"]
    overlap = min(a1, b1) - max(a0, b0)
    assert overlap > 0.5 * min(a1 - a0, b1 - b0), spans


def three_calls():
    for _ in range(3):
        brakecorner.simulate()


def threads_wall(count):
    workers = [threading.Thread(target=three_calls) for _ in range(count)]
    started = time.perf_counter()
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join()
    return time.perf_counter() - started


def processes_wall(count):
    """The same calls in `count` processes started together (no GIL between them)."""
    start_at = time.time() + 0.6  # after both have imported the package
    code = (
        "import time, brakecorner\n"
        f"while time.time() < {start_at}: time.sleep(0.001)\n"
        "started = time.perf_counter()\n"
        "for _ in range(3): brakecorner.simulate()\n"
        "print(time.perf_counter() - started)\n"
    )
    runs = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True) for _ in range(count)]
    return max(float(run.communicate()[0]) for run in runs)


def test_two_threads_scale_as_two_processes_do():
    # Threads that hold no GIL run stops as two processes do: with a core free for each both
    # take ≈ 1x one's time, on a busy machine both ≈ 2x. A held GIL makes the threads 2x
    # whatever the processes manage, so their ratio to the processes' is ≈ 2 with a core free
    # (and can never be well under it). Each ratio is measured between two process runs; the
    # best of three attempts counts.
    ratios = []
    for _ in range(3):
        before = processes_wall(2) / processes_wall(1)
        threads = min(threads_wall(2) for _ in range(2)) / min(threads_wall(1) for _ in range(2))
        after = processes_wall(2) / processes_wall(1)
        ratios.append((threads, min(before, after)))
    threads, processes = min(ratios, key=lambda r: r[0] / r[1])
    assert threads / processes < 1.25, ratios


def test_params_lists_every_name_with_values_units_and_descriptions():
    table = {p.name: p for p in brakecorner.params()}
    listed = run_cli("params").splitlines()
    assert list(table) == [line.split(" = ")[0] for line in listed]
    assert table["b"].unit == "rad" and table["b"].value == pytest.approx(0.4 * np.pi / 180)
    assert table["X[2]"].unit == "m" and "order 2" in table["X[2]"].description
    assert table["p_r"].causality == "input" and table["p_r"].unit == "Pa"
    for p in table.values():
        assert repr(p.value) == repr(float(listed[list(table).index(p.name)].split(" = ")[1].split(" ")[0]))


def test_the_packaged_fmus_run_in_fmpy():
    for version in (2, 3):
        path = brakecorner.fmu_path(fmi_version=version)
        assert path.is_file() and path.parent.name in ("fmu", "fmi3")
        result = fmpy.simulate_fmu(str(path), stop_time=0.25, output_interval=2.0**-11, output=["T_norm", "omega1"])
        assert len(result) == 513 and np.all(np.isfinite(result["T_norm"]))
    with pytest.raises(ValueError, match="fmi_version"):
        brakecorner.fmu_path(fmi_version=1)

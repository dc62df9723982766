"""brakecorner.sweep on a 2-worker LocalCluster: the rows of `brake-corner sweep` bit for bit,
`python -m brakecorner sweep` writing its very file, bad designs refused before any stop, and a
worker killed mid-task: every row exactly once, the task run again as the scheduler shows."""

import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pandas
import pytest
from distributed import Client, LocalCluster

import brakecorner
from brakecorner import _native
from brakecorner._sweep import results_frame
from conftest import run_cli, same_bits

LHS = """design = "latin-hypercube"
stops = {stops}
seed = 14
[parameters]
b = {{ min = 0.0035, max = 0.014 }}
p_r = {{ min = 1.2e5, max = 2.2e5 }}
"X[2]" = {{ min = 0.0, max = 6.5e-6 }}
"X[3]" = {{ min = 0.0, max = 3.0e-6 }}
"""


def lhs(directory, stops):
    path = directory / f"lhs{stops}.toml"
    path.write_text(LHS.format(stops=stops))
    return path


def cluster():
    return LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0")


@pytest.fixture(scope="module")
def client():
    with cluster() as local, Client(local) as client:
        yield client


@pytest.fixture(scope="module")
def lhs200(tmp_path_factory):
    """The 200-stop design and `brake-corner sweep`'s results of it."""
    directory = tmp_path_factory.mktemp("lhs200")
    design = lhs(directory, 200)
    out = directory / "cli.csv"
    run_cli("sweep", design, "--out", out)
    return design, out


def test_the_dask_sweep_returns_the_rows_of_the_cli_sweep(client, lhs200):
    design, cli_out = lhs200
    frame = brakecorner.sweep(design, client)
    lines = cli_out.read_text().splitlines(keepends=True)
    expected = results_frame(lines[0].rstrip("\n").split(","), lines[1:])
    assert list(frame.columns) == list(expected.columns)
    assert list(frame["row"]) == list(range(200))
    for name in frame.columns:
        if not pandas.api.types.is_numeric_dtype(frame[name]):
            assert list(frame[name]) == list(expected[name]), name
        else:
            assert same_bits(frame[name].to_numpy(dtype=float), expected[name].to_numpy(dtype=float)), name
    assert (frame["error"] == "").all() and frame["regime_count"].min() >= 2


def test_python_m_brakecorner_sweep_writes_the_clis_file(client, lhs200, tmp_path):
    design, cli_out = lhs200
    out = tmp_path / "dask.csv"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "brakecorner",
            "sweep",
            str(design),
            "--scheduler",
            client.scheduler.address,
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    assert "200 stops" in done.stdout
    assert out.read_bytes() == cli_out.read_bytes()


def test_a_dataframe_design_and_a_stop_that_fails_as_a_row(client):
    design = pandas.DataFrame({"b": [0.004, 0.008, 0.012], "p_r": [1.5e5, 1.8e5, 2.1e5]})
    short = brakecorner.sweep(design, client, stop_time=1.0, part_size=2)
    assert list(short["row"]) == [0, 1, 2]
    assert list(short["b"]) == list(design["b"]) and list(short["p_r"]) == list(design["p_r"])
    assert all(error == "no standstill by t = 1 s" for error in short["error"])
    assert short["standstill_time"].isna().all() and (short["contact_switches"] > 0).all()


def test_without_a_client_the_sweep_starts_and_closes_a_local_cluster():
    design = pandas.DataFrame({"b": [0.004, 0.008]})
    frame = brakecorner.sweep(design, stop_time=1.0)
    assert list(frame["row"]) == [0, 1] and list(frame["error"]) == ["no standstill by t = 1 s"] * 2


class NoCluster:
    """A client that fails any use: a design must be refused before the cluster is asked."""

    def __getattr__(self, name):
        raise AssertionError(f"the cluster was used ({name}) before the design was checked")


@pytest.mark.parametrize(
    "design, names",
    [
        (pandas.DataFrame({"b": [0.004, -1.0]}), ["row 1", "`b`"]),
        (pandas.DataFrame({"b": [0.004], "no_such": [1.0]}), ["no_such"]),
        (pandas.DataFrame({"p_r": [1e5, 2e5, -3.0]}), ["row 2", "p_r"]),
    ],
)
def test_a_bad_design_is_refused_before_any_stop(design, names):
    with pytest.raises(ValueError) as error:
        brakecorner.sweep(design, NoCluster())
    assert all(name in str(error.value) for name in names), str(error.value)


def test_a_missing_design_file_is_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError):
        brakecorner.sweep(tmp_path / "nowhere.csv", NoCluster())


def executing(dask_worker):
    """The keys a worker is running now (run on every worker by client.run)."""
    return [str(task.key) for task in dask_worker.state.executing]


def test_a_worker_killed_mid_task_loses_no_row_and_the_task_runs_again(tmp_path):
    stops, part = 600, 30
    design = lhs(tmp_path, stops)
    with cluster() as local, Client(local) as client:
        outcome = {}
        running = threading.Thread(
            target=lambda: outcome.update(frame=brakecorner.sweep(design, client, part_size=part, progress=False))
        )
        running.start()
        pids = client.run(os.getpid)
        victim = None
        deadline = time.monotonic() + 120
        while victim is None and time.monotonic() < deadline:
            for worker, keys in client.run(executing).items():
                if keys:
                    victim = (worker, keys[0])
                    break
            time.sleep(0.2)
        assert victim is not None, "no task started"
        worker, key = victim
        os.kill(pids[worker], signal.SIGKILL)
        running.join(timeout=300)
        assert not running.is_alive()
        story = client.run_on_scheduler(lambda dask_scheduler: [list(t[:3]) for t in dask_scheduler.story(key)])
    frame = outcome["frame"]
    # Every row exactly once, in design order.
    assert list(frame["row"]) == list(range(stops))
    # The scheduler put the killed task to a worker twice: it ran again.
    assert sum(1 for _, _, finish in story if finish == "processing") >= 2, story
    # And the rerun's rows are that part's rows as the engine gives them here.
    first = int(key.rsplit("-", 1)[1])
    columns, rows = _native.load_design(str(design))
    lines = _native.run_part(columns, rows[first : first + part], first, 60.0, 2)
    header = _native.check_design(str(design), columns, rows)
    again = results_frame(header, lines)
    ours = frame.iloc[first : first + part].reset_index(drop=True)
    for name in ("row", "standstill_time", "contact_switches", "order2_peak", "regime0_Tpp"):
        assert same_bits(ours[name].to_numpy(dtype=float), again[name].to_numpy(dtype=float)), name


def test_the_command_refuses_a_bad_design_before_it_writes(tmp_path):
    design = tmp_path / "bad.csv"
    design.write_text("b,p_r\n0.004,1.5e5\n0.005,-2\n")
    out = tmp_path / "out.csv"
    done = subprocess.run(
        [sys.executable, "-m", "brakecorner", "sweep", str(design), "--out", str(out)], capture_output=True, text=True
    )
    assert done.returncode == 1
    assert "row 1" in done.stderr and "p_r" in done.stderr, done.stderr
    assert not out.exists()

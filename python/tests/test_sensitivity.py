"""A Sobol design on a 2-worker LocalCluster: `python -m brakecorner sweep` writes the CLI's very
file, and brakecorner.sensitivity of the Dask sweep's DataFrame gives `brake-corner sensitivity
--json`'s numbers; results that do not match the design and other designs are refused."""

import json
import math
import subprocess
import sys

import pytest
from distributed import Client, LocalCluster

import brakecorner
from conftest import run_cli

SOBOL = """design = "sobol"
base = 4
seed = 8
second_order = true
[parameters]
Omega0 = 60.0
b = { min = 0.004, max = 0.012 }
p_r = { min = 1.4e5, max = 2.0e5 }
"""


@pytest.fixture(scope="module")
def sobol_run(tmp_path_factory):
    """The design, the CLI's results of it and the Dask sweep's file and DataFrame."""
    directory = tmp_path_factory.mktemp("sobol")
    design = directory / "sobol.toml"
    design.write_text(SOBOL)
    cli_out = directory / "cli.csv"
    run_cli("sweep", design, "--out", cli_out)
    dask_out = directory / "dask.csv"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as local:
        with Client(local) as client:
            command = [sys.executable, "-m", "brakecorner", "sweep", str(design), "--scheduler"]
            done = subprocess.run(
                command + [client.scheduler.address, "--out", str(dask_out)], capture_output=True, text=True
            )
            assert done.returncode == 0, done.stderr
            frame = brakecorner.sweep(design, client, part_size=5)
    return design, cli_out, dask_out, frame


def test_the_dask_sweep_of_a_sobol_design_writes_the_clis_file(sobol_run):
    design, cli_out, dask_out, frame = sobol_run
    assert dask_out.read_bytes() == cli_out.read_bytes()
    assert list(frame["row"]) == list(range(4 * 6))


def test_sensitivity_of_the_dask_frame_is_the_clis(sobol_run):
    design, cli_out, _, frame = sobol_run
    outputs = ["standstill_time", "T_norm_abs_max", "contact_switches"]
    expected = json.loads(run_cli("sensitivity", cli_out, "--design", design, "--outputs", ",".join(outputs), "--json"))
    indices, s2 = brakecorner.sensitivity(frame, design, outputs=outputs)
    assert list(indices.columns) == ["output", "parameter", "S1", "S1_conf", "ST", "ST_conf"]
    assert list(s2.columns) == ["output", "parameter_1", "parameter_2", "S2", "S2_conf"]
    assert len(indices) == 3 * 2 and len(s2) == 3
    for output in expected["outputs"]:
        name = output["output"]
        assert indices.attrs["outputs"][name]["base_points_used"] == output["base_points_used"] == 4
        for index in output["indices"]:
            row = indices[(indices["output"] == name) & (indices["parameter"] == index["parameter"])].iloc[0]
            for key in ("S1", "S1_conf", "ST", "ST_conf"):
                assert row[key] == index[key], (name, index["parameter"], key)
        pair = output["S2"][0]
        row = s2[s2["output"] == name].iloc[0]
        assert [row["parameter_1"], row["parameter_2"]] == pair["parameters"] == ["b", "p_r"]
        assert row["S2"] == pair["S2"] and row["S2_conf"] == pair["S2_conf"]
    # From the results file, the same.
    again, _ = brakecorner.sensitivity(cli_out, design, outputs=outputs)
    assert again.equals(indices)


def test_results_that_do_not_match_the_design_are_refused(sobol_run, tmp_path):
    design, cli_out, _, frame = sobol_run
    changed = frame.copy()
    changed.loc[5, "b"] = changed.loc[5, "b"] * (1 + 1e-12)
    with pytest.raises(ValueError, match="row 5 has b ="):
        brakecorner.sensitivity(changed, design)
    with pytest.raises(ValueError, match="no output column `noise`"):
        brakecorner.sensitivity(frame, design, outputs=["noise"])
    grid = tmp_path / "grid.toml"
    grid.write_text('design = "grid"\n[parameters]\nb = [0.004, 0.012]\n')
    with pytest.raises(ValueError, match="not a Sobol design"):
        brakecorner.sensitivity(frame, grid)
    assert math.isfinite(brakecorner.sensitivity(frame, design, outputs=["T_norm_abs_max"])[0]["S1"].iloc[0])


def test_a_default_output_without_values_is_skipped_and_a_named_one_refused(sobol_run):
    design, _, _, frame = sobol_run
    empty = frame.copy()
    empty["order2_peak"] = math.nan
    indices, _ = brakecorner.sensitivity(empty, design)
    assert "order2_peak" not in set(indices["output"]) and "standstill_time" in set(indices["output"])
    assert "without a value" in indices.attrs["skipped"]["order2_peak"]
    assert brakecorner.sensitivity(frame, design)[0].attrs["skipped"] == {}
    with pytest.raises(ValueError, match="`order2_peak`"):
        brakecorner.sensitivity(empty, design, outputs=["order2_peak"])

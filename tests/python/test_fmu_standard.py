"""The FMU as an importer sees it: fmpy validates it and simulates the default experiment,
which is the paper's stop: its regime table equals that of `brake-corner simulate`, and it
counts 225 contact switches up to the rotor's standstill."""

import json
import subprocess

import numpy as np
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from fmu_helpers import OUTPUTS, built_cli, built_fmu


def test_validate_fmu_finds_no_problems():
    assert validate_fmu(str(built_fmu())) == []


def default_experiment():
    # fmpy coarsens its output interval to at most 1000 points: ask for the experiment's
    # stepSize (2^-11 s) itself, the resolution the 23 Hz resonance needs.
    return simulate_fmu(str(built_fmu()), output_interval=2.0**-11)


def regimes(args):
    out = subprocess.run([str(built_cli()), *args, "--json"], check=True, capture_output=True, text=True).stdout
    data = json.loads(out)
    # simulate wraps the table with run statistics; regimes prints the table alone.
    return data.get("table", data)


def test_default_experiment_is_the_paper_stop(tmp_path):
    result = default_experiment()
    t = result["time"]
    assert t[0] == 0.0 and t[-1] == 21.0 and np.all(np.diff(t) == 2.0**-11)
    # The stop ends at the first sample where the rotor stands.
    standstill = int(np.argmax(result["omega1"] <= 0.0))
    assert standstill > 0 and result["stuck"][standstill]
    assert result["events"][standstill] == 225
    assert abs(t[standstill] - 20.197) < 2e-3

    csv = tmp_path / "fmpy.csv"
    columns = [t] + [result[n].astype(float) for n in OUTPUTS]
    np.savetxt(csv, np.column_stack(columns)[: standstill + 1], delimiter=",", header=",".join(["time"] + OUTPUTS),
               comments="", fmt="%.17g")
    from_fmu = regimes(["regimes", str(csv)])
    from_cli = regimes(["simulate"])
    rows_fmu, rows_cli = from_fmu["rows"], from_cli["rows"]
    assert [r["kind"] for r in rows_fmu] == [r["kind"] for r in rows_cli]
    for a, b in zip(rows_fmu, rows_cli):
        assert abs(a["t_norm_pp"] - b["t_norm_pp"]) <= 1e-3 * abs(b["t_norm_pp"]), (a, b)
        assert a["impacts"] == b["impacts"]
    assert from_fmu["matches_paper"] and from_cli["matches_paper"]

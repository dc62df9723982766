"""The Rust rig stop against the independent scipy reference (scipy_stop.py) in its strict mode
(a hand-driven DOP853 whose dense output is searched inside every step, so that it sees the
short contact excursions an event check at step ends steps over): the same 225 contact
switches, the same standstill, every regime's T̄pp within 0.5 %. Strict mode takes about 5 s.
Measured once (this test's run): standstill within 6e-8 s, T̄pp within 5e-7."""

import json
import subprocess
from pathlib import Path

import pytest

from fmu_helpers import built_cli, python

SCIPY_STOP = Path(__file__).resolve().parent / "scipy_stop.py"
# scipy_stop.py's CSV columns under the names `brake-corner regimes` reads.
RENAMED = {"t_s": "time", "omega1_rad_s": "omega1", "omega2_rad_s": "omega2", "delta_rad": "delta"}


def json_of(*command):
    return json.loads(subprocess.run([str(c) for c in command], check=True, capture_output=True, text=True).stdout)


def test_the_rust_stop_is_the_strict_scipy_stop(tmp_path):
    samples = tmp_path / "scipy.csv"
    scipy = json_of(python(), SCIPY_STOP, "--mode", "strict", "--json", "--csv", samples)
    header, body = samples.read_text().split("\n", 1)
    renamed = tmp_path / "scipy_named.csv"
    renamed.write_text(",".join(RENAMED.get(c, c) for c in header.split(",")) + "\n" + body)
    scipy_table = json_of(built_cli(), "regimes", renamed, "--json")
    rust = json_of(built_cli(), "simulate", "--json")

    assert scipy["mode"] == "strict"
    assert rust["contact_switches"] == scipy["events"] == 225
    assert rust["standstill_time"] == pytest.approx(scipy["stop_time"], abs=1e-4)
    ours, theirs = rust["table"]["rows"], scipy_table["rows"]
    assert [r["kind"] for r in ours] == [r["kind"] for r in theirs]
    for i, (a, b) in enumerate(zip(ours, theirs)):
        assert a["t_norm_pp"] == pytest.approx(b["t_norm_pp"], rel=5e-3), f"regime {i} ({a['kind']})"

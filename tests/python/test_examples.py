"""The README's fmpy example runs and says what the README says it says."""

import subprocess
import sys

from fmu_helpers import ROOT, built_fmu


def test_fmpy_example_runs_the_stop_and_the_pressure_release():
    out = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "fmpy_stop.py"), str(built_fmu())],
        check=True, capture_output=True, text=True, cwd=ROOT,
    ).stdout
    assert "after 225 contact switches" in out
    released = [line for line in out.splitlines() if line.startswith("t = ") and "friction" in line]
    assert len(released) == 3
    assert released[1].endswith("friction   0.00 N.m") and released[2].endswith("friction   0.00 N.m")

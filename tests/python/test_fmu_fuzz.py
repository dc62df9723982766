"""The call-sequence fuzzer (fmu_fuzz.py) over the CS and ME faces of both archives: each
random sequence runs in a child process with a timeout; none may crash, hang or return
fmiFatal. CI runs a fixed seed and a modest count; FUZZ_SEQUENCES=N runs more (the report of
issue 21 names the larger run)."""

import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from fmu_helpers import built_fmu, python
from fmu3_helpers import built_fmu3

HERE = Path(__file__).resolve().parent
SEQUENCES = int(os.environ.get("FUZZ_SEQUENCES", "12"))
FIRST_SEED = int(os.environ.get("FUZZ_SEED", "2112"))
LENGTH = 40
# Every call returns within its work budget (about 0.5 s, docs/fmi3.md); a sequence of 40 calls
# far within this.
TIMEOUT = 60.0


def run_one(version, interface, seed):
    try:
        done = subprocess.run([python(), str(HERE / "fmu_fuzz.py"), version, interface, str(seed), str(LENGTH)],
                              cwd=HERE, capture_output=True, text=True, timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        return seed, "hang", f"no exit within {TIMEOUT} s"
    if done.returncode == 10:
        return seed, "fatal", done.stderr[-2000:]
    if done.returncode != 0:
        return seed, f"exit {done.returncode}", done.stderr[-2000:]
    return seed, "ok", ""


@pytest.mark.parametrize("version,interface", [("fmi2", "cs"), ("fmi2", "me"), ("fmi3", "cs"), ("fmi3", "me")])
def test_random_call_sequences_neither_crash_hang_nor_return_fatal(version, interface):
    built_fmu(), built_fmu3()
    seeds = range(FIRST_SEED, FIRST_SEED + SEQUENCES)
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(lambda s: run_one(version, interface, s), seeds))
    bad = [r for r in results if r[1] != "ok"]
    assert not bad, "\n".join(f"seed {s}: {what}\n{why}" for s, what, why in bad[:3]) + (
        f"\nrerun one: FUZZ_VERBOSE=1 {sys.executable} tests/python/fmu_fuzz.py {version} {interface} SEED {LENGTH}")

#!/usr/bin/env python3
"""Benchmark of the Python package (python/, README "From Python"), all in this one run:

* the paper's stop (to standstill, 2048 samples/s) through ``brakecorner.simulate`` (also two
  at once from two threads), through
  fmpy on the packaged FMU at 2^-11 s steps, and through the scipy baseline
  (tests/python/scipy_stop.py, its integration only), with the ratios;
* sweep throughput (stops/s) of a grid of about 200 stops (--stops) over b, p_r, X[2], X[3]
  on a LocalCluster of 1 and of 2 single-threaded Dask workers.

    python benches/python_package.py [--stops N] [--repeat N]

Needs brakecorner[dask], fmpy and scipy installed (scripts/test.sh's fresh venv, or .venv after
`pip install ./python`).
"""

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import fmpy

import brakecorner

ROOT = Path(__file__).resolve().parents[1]
RATE = 2048.0


def grid_design(stops):
    """A grid over b, p_r, X[2] and X[3] of about `stops` stops (the sweep benchmark's axes)."""
    import itertools

    import numpy as np
    import pandas

    per_axis = max(2, round(stops**0.25))
    axes = {
        "b": np.linspace(0.0035, 0.014, per_axis),
        "p_r": np.linspace(1.2e5, 2.2e5, per_axis),
        "X[2]": np.linspace(0.0, 6.5e-6, per_axis),
        "X[3]": np.linspace(0.0, 3.0e-6, per_axis),
    }
    return pandas.DataFrame(list(itertools.product(*axes.values())), columns=list(axes))


def best_of(repeat, run):
    """The shortest wall time of `repeat` calls of run() (the machine may be shared)."""
    walls = []
    for _ in range(repeat):
        started = time.perf_counter()
        run()
        walls.append(time.perf_counter() - started)
    return min(walls)


def two_threads(run):
    import threading

    workers = [threading.Thread(target=run) for _ in range(2)]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join()


def scipy_wall():
    script = ROOT / "tests" / "python" / "scipy_stop.py"
    done = subprocess.run([sys.executable, str(script), "--json"], capture_output=True, text=True, check=True)
    line = next(line for line in reversed(done.stdout.splitlines()) if line.lstrip().startswith("{"))
    return json.loads(line)["wall_s"]


def sweep_rate(design, workers):
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=workers, threads_per_worker=1, dashboard_address=":0") as cluster, Client(
        cluster
    ) as client:
        brakecorner.sweep(design, client, progress=False)  # warm: workers import the package
        started = time.perf_counter()
        frame = brakecorner.sweep(design, client, progress=False)
        return len(frame) / (time.perf_counter() - started)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stops", type=int, default=200, help="about this many stops in the sweep")
    parser.add_argument("--repeat", type=int, default=5, help="runs of brakecorner.simulate, best taken")
    args = parser.parse_args()

    stop = brakecorner.simulate()
    engine = best_of(args.repeat, brakecorner.simulate)
    fmu = best_of(
        1,
        lambda: fmpy.simulate_fmu(
            str(brakecorner.fmu_path()), stop_time=stop.standstill_time, output_interval=1 / RATE, output=["T_norm"]
        ),
    )
    scipy = scipy_wall()
    threads = best_of(args.repeat, lambda: two_threads(brakecorner.simulate))
    print(f"one stop (to standstill at {stop.standstill_time:.4f} s, {len(stop.time)} samples):")
    print(f"  brakecorner.simulate   {engine * 1e3:9.1f} ms   {stop.standstill_time / engine:7.0f}x real time")
    print(f"  fmpy, FMU, 2^-11 s     {fmu * 1e3:9.1f} ms   {fmu / engine:7.0f}x brakecorner.simulate's time")
    print(f"  two threads at once    {threads * 1e3:9.1f} ms   {threads / engine:7.2f}x one call's time (GIL released)")
    print(f"  scipy baseline         {scipy * 1e3:9.1f} ms   {scipy / engine:7.0f}x brakecorner.simulate's time")

    design = grid_design(args.stops)
    one, two = sweep_rate(design, 1), sweep_rate(design, 2)
    print(f"sweep of a {len(design)}-stop grid over b, p_r, X[2], X[3] on Dask:")
    print(f"  1 worker               {one:9.1f} stops/s")
    print(f"  2 workers              {two:9.1f} stops/s   {two / one:.2f}x")


if __name__ == "__main__":
    main()

"""Sweeps on a Dask cluster: the design's rows in parts, each part one task that runs its stops
through the native sweep (`brake-corner sweep`'s stops and result lines) on the worker's
threads; the results in design order."""

from __future__ import annotations

import csv
import io
import math
import os
import sys
import time
import uuid
from typing import Any, Callable, Dict, List, NamedTuple, Optional, Sequence, Tuple

from . import _native

#: Default stop cap [s], as `brake-corner sweep --stop-time`.
STOP_TIME = 60.0

#: Columns of the results that hold text; every other one is a number.
_TEXT_COLUMNS = ("error",) + tuple(f"regime{k}_kind" for k in range(10))


def _design(design: Any) -> Tuple[str, List[str], List[List[float]]]:
    """(source, columns, rows) of a DataFrame or of a design file (CSV or TOML)."""
    if isinstance(design, (str, os.PathLike)):
        path = os.fspath(design)
        if not os.path.isfile(path):
            raise FileNotFoundError(f"{path}: no such design file")
        columns, rows = _native.load_design(path)
        return path, columns, rows
    if hasattr(design, "columns") and hasattr(design, "to_numpy"):
        columns = [str(c) for c in design.columns]
        try:
            rows = design.to_numpy(dtype=float).tolist()
        except (TypeError, ValueError) as bad:
            raise ValueError(f"design: every column must be numeric ({bad})") from None
        return "DataFrame", columns, rows
    raise TypeError(f"design: expected a pandas DataFrame or a path, got {type(design).__name__}")


def _run_part(columns: List[str], rows: List[List[float]], first_row: int, stop_time: float) -> List[str]:
    """One task: the stops of a part of the design on as many threads as the worker has."""
    try:
        from distributed import get_worker

        threads = get_worker().state.nthreads
    except (ImportError, ValueError, AttributeError):
        threads = os.cpu_count() or 1
    return _native.run_part(columns, rows, first_row, stop_time, threads)


def _part_size(stops: int, threads: int) -> int:
    # About four parts per thread: small enough that the last parts end together and a lost
    # worker costs little, large enough that a task's overhead (ms) is small against its stops.
    return max(1, math.ceil(stops / (4 * max(1, threads))))


class _Bar:
    """A one-line progress bar on stderr, with rate and ETA; silent when stderr is no terminal."""

    def __init__(self, total: int, enabled: Optional[bool] = None):
        self.total = total
        self.done = 0
        self.started = time.monotonic()
        self.enabled = sys.stderr.isatty() if enabled is None else enabled

    def add(self, stops: int) -> None:
        self.done += stops
        if not self.enabled:
            return
        elapsed = max(time.monotonic() - self.started, 1e-9)
        rate = self.done / elapsed
        eta = (self.total - self.done) / rate if rate > 0 else float("inf")
        filled = int(30 * self.done / max(self.total, 1))
        sys.stderr.write(
            f"\r[{'#' * filled}{'.' * (30 - filled)}] {self.done}/{self.total} stops {rate:.1f}/s ETA {eta:.0f} s "
        )
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")


def sweep(
    design: Any,
    client: Any = None,
    *,
    stop_time: float = STOP_TIME,
    part_size: Optional[int] = None,
    progress: Optional[bool] = None,
    on_part: Optional[Callable[[List[str]], None]] = None,
) -> Any:
    """Runs every stop of ``design`` on a Dask cluster; returns the results as a DataFrame in
    design order with `brake-corner sweep`'s columns (``row``, the design's columns, ``error``,
    ``standstill_time``, …, ``regime9_Tpp``), the numbers those of `brake-corner sweep` bit for
    bit.

    ``design``: a DataFrame (one column per parameter or input of `brake-corner params`, one row
    per stop) or the path of a CSV or TOML design. The design is checked whole before any stop
    runs (a ValueError names the row and the column). ``client``: a ``distributed.Client``;
    without one a ``LocalCluster`` on this machine runs the sweep (one single-threaded worker
    process per core) and is closed after it. The rows go out in parts of ``part_size`` stops
    (default: about four parts per worker thread), each a task that runs on a worker's own
    threads; a task lost with its worker is run again by the scheduler. ``on_part`` is called
    with the result lines of each part, in design order, as soon as the parts before it are in
    (the CLI writes them so). A stop that fails is a row with its ``error``.
    """
    return run_checked(check(design, stop_time), client, part_size=part_size, progress=progress, on_part=on_part)


class Checked(NamedTuple):
    """A design checked as a whole, ready to run: its rows, the stop cap, the results' header."""

    columns: List[str]
    rows: List[List[float]]
    stop_time: float
    header: List[str]


def check(design: Any, stop_time: float = STOP_TIME) -> Checked:
    """Reads and checks a design (see `sweep`) before anything runs."""
    if not (isinstance(stop_time, (int, float)) and math.isfinite(stop_time) and stop_time > 0):
        raise ValueError(f"stop_time: must be a positive number (got {stop_time!r})")
    source, columns, rows = _design(design)
    return Checked(columns, rows, float(stop_time), _native.check_design(source, columns, rows))


def run_checked(
    checked: Checked,
    client: Any = None,
    *,
    part_size: Optional[int] = None,
    progress: Optional[bool] = None,
    on_part: Optional[Callable[[List[str]], None]] = None,
) -> Any:
    """`sweep` of a design `check` has read."""
    columns, rows, stop_time, header = checked
    own_cluster = None
    if client is None:
        from distributed import Client, LocalCluster

        own_cluster = LocalCluster(threads_per_worker=1, dashboard_address=":0")
        client = Client(own_cluster)
    try:
        lines = _run_on(client, columns, rows, stop_time, part_size, _Bar(len(rows), progress), on_part)
    finally:
        if own_cluster is not None:
            client.close()
            own_cluster.close()
    return results_frame(header, lines)


def _run_on(
    client: Any,
    columns: List[str],
    rows: List[List[float]],
    stop_time: float,
    part_size: Optional[int],
    bar: _Bar,
    on_part: Optional[Callable[[List[str]], None]],
) -> List[str]:
    from distributed import as_completed

    threads = sum(client.nthreads().values()) or 1
    size = part_size or _part_size(len(rows), threads)
    starts = range(0, len(rows), size)
    token = uuid.uuid4().hex[:12]
    futures = {
        client.submit(
            _run_part, columns, rows[start : start + size], start, stop_time, key=f"brakecorner-part-{token}-{start}"
        ): index
        for index, start in enumerate(starts)
    }
    parts: Dict[int, List[str]] = {}
    next_part = 0
    try:
        for future, part in as_completed(futures, with_results=True):
            parts[futures[future]] = part
            bar.add(len(part))
            while next_part in parts and on_part is not None:
                on_part(parts[next_part])
                next_part += 1
    finally:
        bar.close()
    return [line for index in range(len(starts)) for line in parts[index]]


def results_frame(header: Sequence[str], lines: Sequence[str]) -> Any:
    """A DataFrame of result lines (`brake-corner sweep`'s CSV): ``row`` as integers, ``error``
    and the regimes' kinds as text ("" where empty), every other column as float64 parsed by
    float() (correctly rounded, so the number the line was written from) with NaN where empty."""
    import pandas

    records = list(csv.reader(io.StringIO("".join(lines))))
    columns: Dict[str, Any] = {}
    for index, name in enumerate(header):
        fields = [record[index] for record in records]
        if name == "row":
            columns[name] = pandas.array([int(f) for f in fields], dtype="int64")
        elif name in _TEXT_COLUMNS:
            columns[name] = pandas.array(fields, dtype=object)
        else:
            columns[name] = pandas.array([float(f) if f else math.nan for f in fields], dtype="float64")
    return pandas.DataFrame(columns)

"""Sobol indices of a Sobol design's results: `brake-corner sensitivity`'s estimators and
bootstrap (the native crate's), as DataFrames."""

from __future__ import annotations

import csv
import io
import json
import math
import os
from typing import Any, Optional, Sequence, Tuple

from . import _native

#: Bootstrap resamples, as `brake-corner sensitivity --bootstrap`.
BOOTSTRAP = 1000


def _csv_text(results: Any) -> Tuple[str, str]:
    """(CSV text, source) of a results DataFrame (floats as repr(): the very numbers) or file."""
    if isinstance(results, (str, os.PathLike)):
        path = os.fspath(results)
        with open(path, newline="") as file:
            return file.read(), path
    if not (hasattr(results, "columns") and hasattr(results, "itertuples")):
        raise TypeError(f"results: expected a pandas DataFrame or a path, got {type(results).__name__}")
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow([str(c) for c in results.columns])

    def field(value: Any) -> str:
        if isinstance(value, float):
            return "" if math.isnan(value) else repr(value)
        return "" if value is None else str(value)

    for row in results.itertuples(index=False, name=None):
        writer.writerow([field(v.item() if hasattr(v, "item") else v) for v in row])
    return out.getvalue(), "results"


def sensitivity(
    results: Any,
    design: Any,
    *,
    outputs: Optional[Sequence[str]] = None,
    bootstrap: int = BOOTSTRAP,
) -> Tuple[Any, Any]:
    """The Sobol indices of ``results`` (``brakecorner.sweep``'s DataFrame, or a results CSV of
    `brake-corner sweep` or any evaluator: ``row``, the design's columns and output columns) of
    the Sobol design ``design`` (the TOML path, ``design = "sobol"``), as `brake-corner
    sensitivity --json` computes them: SALib's estimators, 95 % bootstrap half-widths from the
    design's seed.

    Returns ``(indices, s2)``: ``indices`` has the columns output, parameter, S1, S1_conf, ST,
    ST_conf (a ``*_conf`` is NaN where the output does not vary); ``s2`` has output,
    parameter_1, parameter_2, S2, S2_conf (empty without second order). ``indices.attrs
    ["outputs"]`` holds per output ``base_points_used``, ``base_points_left_out`` (base points
    with a failed row or no value) and ``zero_variance``. ``outputs`` defaults to
    standstill_time, order2_peak, T_norm_abs_max and double_Tpp; a default output with no value
    in any base point is skipped and named in ``indices.attrs["skipped"]`` (output → reason),
    an output named in ``outputs`` without one raises a ValueError. A ValueError names results
    that do not match the design, a missing output or a design that is not a Sobol design.
    """
    import pandas

    if not isinstance(design, (str, os.PathLike)):
        raise TypeError(f"design: expected the path of a Sobol design (TOML), got {type(design).__name__}")
    if not os.path.isfile(os.fspath(design)):
        raise FileNotFoundError(f"{os.fspath(design)}: no such design file")
    if not (isinstance(bootstrap, int) and bootstrap >= 2):
        raise ValueError(f"bootstrap: at least 2 resamples (got {bootstrap!r})")
    text, source = _csv_text(results)
    names = None if outputs is None else [str(o) for o in outputs]
    report = json.loads(_native.sensitivity(text, source, os.fspath(design), names, bootstrap))

    def number(value: Optional[float]) -> float:
        return math.nan if value is None else float(value)

    indices = pandas.DataFrame(
        [
            (out["output"], i["parameter"], i["S1"], number(i["S1_conf"]), i["ST"], number(i["ST_conf"]))
            for out in report["outputs"]
            for i in out["indices"]
        ],
        columns=["output", "parameter", "S1", "S1_conf", "ST", "ST_conf"],
    )
    s2 = pandas.DataFrame(
        [
            (out["output"], p["parameters"][0], p["parameters"][1], p["S2"], number(p["S2_conf"]))
            for out in report["outputs"]
            for p in out["S2"]
        ],
        columns=["output", "parameter_1", "parameter_2", "S2", "S2_conf"],
    )
    indices.attrs["outputs"] = {
        out["output"]: {key: out[key] for key in ("base_points_used", "base_points_left_out", "zero_variance")}
        for out in report["outputs"]
    }
    indices.attrs["skipped"] = {s["output"]: s["reason"] for s in report.get("skipped", [])}
    indices.attrs["design"] = report["design"]
    return indices, s2

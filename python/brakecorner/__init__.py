"""BrakeCorner from Python: the brake-corner judder engine (Sen, Dreyer & Singh 2012) itself.

- ``simulate(...)``: one stop, as `brake-corner simulate --csv` runs it (numpy arrays).
- ``regimes(...)`` and ``order_tracks(...)``: the regime table and the order tracks of any
  sampled stop (a rig's measurement, an fmpy result).
- ``fit(time, torque, speed, free=..., set=...)``: the model calibrated to a rig's measured
  stop (`brake-corner fit`); returns the FITTED record, which ``simulate(params=...)`` takes.
- ``params()``: every parameter and input with its value, unit and description.
- ``fmu_path()``: the FMUs shipped in the package, for fmpy and other FMI importers.
- ``sweep(design, client=None)``: a sweep's stops on a Dask cluster (needs ``brakecorner[dask]``).
- ``sensitivity(results, design)``: the Sobol indices of a Sobol design's results (DataFrames).
"""

from ._engine import (
    COLUMNS,
    OrderTracks,
    Parameter,
    RegimeTable,
    Result,
    fit,
    fmu_path,
    order_tracks,
    params,
    regimes,
    simulate,
)
from ._sensitivity import sensitivity
from ._sweep import sweep

__all__ = [
    "COLUMNS",
    "OrderTracks",
    "Parameter",
    "RegimeTable",
    "Result",
    "fit",
    "fmu_path",
    "order_tracks",
    "params",
    "regimes",
    "sensitivity",
    "simulate",
    "sweep",
]

"""One stop, the regime table and the order tracks of any signal, the parameters and the FMUs."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any, Dict, List, Mapping, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native

ArrayLike = Union[Sequence[float], np.ndarray]

#: The columns of a result, as `brake-corner simulate --csv` writes them.
COLUMNS: Tuple[str, ...] = ("time", *_native.OUTPUT_NAMES)


def _pandas() -> Any:
    try:
        import pandas
    except ImportError as missing:
        raise ImportError("to_pandas() needs pandas: pip install 'brakecorner[pandas]'") from missing
    return pandas


class RegimeTable(list):
    """The regime table (docs/model.md §6a): one record (a dict) per regime, as
    `brake-corner regimes --json` gives its ``rows``; ``matches_paper``, ``t_end`` and
    ``contact_switches`` as there."""

    def __init__(self, table: Mapping[str, Any]):
        super().__init__(table["rows"])
        self.matches_paper: bool = table["matches_paper"]
        self.t_end: float = table["t_end"]
        self.contact_switches: int = table["contact_switches"]

    def to_pandas(self) -> Any:
        """The records as a DataFrame (one row per regime); needs pandas."""
        return _pandas().DataFrame.from_records(list(self))


class Result:
    """One stop: ``time`` and every output (``result.T_norm``, ``result["delta"]``) as numpy
    arrays, the standstill time (``None`` if the rotor did not stand still), the contact switches
    and the regime table."""

    def __init__(self, raw: Mapping[str, Any]):
        import json

        self.columns: Dict[str, np.ndarray] = dict(raw["columns"])
        self.standstill_time: Optional[float] = raw["standstill_time"]
        self.contact_switches: int = raw["contact_switches"]
        self.steps: int = raw["steps"]
        self.rhs_evals: int = raw["rhs_evals"]
        self.regimes = RegimeTable(json.loads(raw["regime_table"]))

    @property
    def time(self) -> np.ndarray:
        return self.columns["time"]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def __getattr__(self, name: str) -> np.ndarray:
        columns = self.__dict__.get("columns", {})
        if name in columns:
            return columns[name]
        raise AttributeError(f"{type(self).__name__} has no attribute or output {name!r}")

    def __repr__(self) -> str:
        return (
            f"<brakecorner.Result: {len(self.time)} samples, standstill_time={self.standstill_time}, "
            f"contact_switches={self.contact_switches}, {len(self.regimes)} regimes>"
        )

    def to_pandas(self) -> Any:
        """The samples as a DataFrame with the columns of `brake-corner simulate --csv`."""
        return _pandas().DataFrame(self.columns)


def _number(name: str, value: Any) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ValueError(f"parameter `{name}`: {value!r} is not a number") from None


def simulate(
    *,
    stop_time: Optional[float] = None,
    rate: float = 2048.0,
    rtol: float = 1e-9,
    params: Optional[Mapping[str, float]] = None,
    inputs: Optional[Mapping[str, Tuple[ArrayLike, ArrayLike]]] = None,
    **scalars: float,
) -> Result:
    """One stop of the engine, as `brake-corner simulate --csv` runs it.

    Parameters are the paper's unless set: as keywords (``b=0.006``) or, for any name of
    `brake-corner params` (also ``"X[2]"``), in ``params`` — a mapping, a FITTED record
    (``fit()``'s result: its ``"parameters"``) or the path of a JSON file of either, as
    `brake-corner simulate --params FILE` reads it. ``p_r`` and ``T_ext`` are inputs
    and may be set the same way. ``inputs={"p_r": (times, values)}`` changes an input during the
    stop: piecewise constant, ``values[i]`` from ``times[i]`` on (each change is an event the
    engine restarts at); before ``times[0]`` the input has its set (or default) value. The stop
    runs to the rotor's standstill (at most 120 s) unless ``stop_time`` is given; it is sampled
    at ``rate`` per second. The GIL is released while the engine runs.
    """
    named = _parameter_set(params)
    for name in scalars:
        if name in named:
            raise ValueError(f"parameter `{name}`: given both as a keyword and in params")
    named.update(scalars)
    settings = [(str(name), _number(str(name), value)) for name, value in named.items()]
    schedules = []
    for name, schedule in (inputs or {}).items():
        try:
            times, values = schedule
        except (TypeError, ValueError):
            raise ValueError(f"inputs[{name!r}]: expected a pair (times, values)") from None
        schedules.append(
            (
                str(name),
                _signal(f"inputs[{name!r}] times", times).tolist(),
                _signal(f"inputs[{name!r}] values", values).tolist(),
            )
        )
    if stop_time is not None:
        stop_time = _number("stop_time", stop_time)
    return Result(_native.simulate(settings, schedules, stop_time, _number("rate", rate), _number("rtol", rtol)))


def _parameter_set(params: Any) -> Dict[str, Any]:
    """A parameter mapping from a mapping, a FITTED record or a JSON file of either."""
    if params is None:
        return {}
    if isinstance(params, (str, os.PathLike)):
        with open(params) as file:
            params = json.load(file)
    if isinstance(params, Mapping) and isinstance(params.get("parameters"), Mapping):
        params = params["parameters"]
    if not isinstance(params, Mapping):
        raise ValueError("params: expected a mapping of names to values, a FITTED record or a JSON file")
    return dict(params)


def fit(
    time: ArrayLike,
    torque: ArrayLike,
    speed: ArrayLike,
    free: Union[str, Sequence[str]],
    set: Optional[Mapping[str, float]] = None,
    *,
    torque_is: str = "T",
    speed_is: str = "omega1",
    seed: int = 1,
    particles: int = 0,
    swarm_iterations: int = 22,
    polish_iterations: int = 100,
) -> Dict[str, Any]:
    """`brake-corner fit` on arrays: the model calibrated to a measured stop.

    ``time`` [s] uniform; ``torque`` the shaft torque T [N·m] (``torque_is="T_norm"``: T/Tr);
    ``speed`` ω1 [rad/s] (``speed_is="theta1"``: the unwrapped rotor angle [rad]). ``free`` is
    `--free`'s list (``"b,X[2]"`` or ``["b", "X[2]=1e-6:5e-6"]``), ``set`` the start's
    parameters and inputs (as ``simulate``'s ``params``). Returns the FITTED record (the dict
    of FITTED.json); ``simulate(params=record)`` runs the fitted stop. The GIL is released
    while the stops run.
    """
    free_lists = [free] if isinstance(free, str) else [str(f) for f in free]
    settings = [(str(name), _number(str(name), value)) for name, value in _parameter_set(set).items()]
    return json.loads(
        _native.fit(
            _signal("time", time),
            _signal("torque", torque),
            _signal("speed", speed),
            str(torque_is),
            str(speed_is),
            free_lists,
            settings,
            int(seed),
            int(particles),
            int(swarm_iterations),
            int(polish_iterations),
        )
    )


def _signal(what: str, values: ArrayLike) -> np.ndarray:
    """`values` as a contiguous one-dimensional float64 array; a ValueError names `what`."""
    try:
        array = np.ascontiguousarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{what}: not an array of numbers") from None
    if array.ndim != 1:
        raise ValueError(f"{what}: expected a one-dimensional array (got shape {array.shape})")
    return array


def regimes(
    time: ArrayLike, T_norm: ArrayLike, omega1: ArrayLike, delta: ArrayLike, *, b: Optional[float] = None
) -> RegimeTable:
    """The regime table (docs/model.md §6a) of any sampled stop — a rig's measurement, an fmpy
    result — exactly as `brake-corner regimes` computes it; ``b`` is the clearance [rad] the
    contact is judged with (default: the paper's)."""
    import json

    arrays = [_signal(n, v) for n, v in (("time", time), ("T_norm", T_norm), ("omega1", omega1), ("delta", delta))]
    return RegimeTable(json.loads(_native.regimes(*arrays, None if b is None else _number("b", b))))


class OrderTracks(NamedTuple):
    """Order tracks: frame times [s], frame speeds [rev/min], and per order n = 1…N its
    amplitude (signal units) and phase against sin(n·θ1) [rad] as rows of 2-D arrays."""

    time: np.ndarray
    rpm: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray

    def to_pandas(self) -> Any:
        """`brake-corner analyze --csv --phases`'s columns: time, rpm, order1…, phase1…."""
        columns: Dict[str, np.ndarray] = {"time": self.time, "rpm": self.rpm}
        columns.update({f"order{n + 1}": track for n, track in enumerate(self.amplitude)})
        columns.update({f"phase{n + 1}": track for n, track in enumerate(self.phase)})
        return _pandas().DataFrame(columns)


def order_tracks(
    signal: ArrayLike,
    speed: ArrayLike,
    rate: float,
    orders: int = 5,
    bandwidth: Union[float, str, None] = None,
    window: int = 4096,
    method: str = "stft",
    hop: Optional[int] = None,
) -> OrderTracks:
    """The order tracks of `brake-corner analyze` (docs/model.md §6) of a signal sampled at
    ``rate`` per second from t = 0 against the rotor speed ``speed`` [rad/s].

    ``method``: "stft" (bands in a short-time FFT, the paper's), "vkf" (Vold–Kalman) or
    "angle" (the signal resampled to rotor angle). ``bandwidth``: W Hz, or ``"W%"`` of the
    order's frequency; ``None`` is analyze's default (stft 5 Hz, vkf 2 Hz). ``window`` and
    ``hop`` (default analyze's) are the STFT's frame and hop in samples (vkf: hop = samples
    between rows).
    """
    hz = percent = None
    if isinstance(bandwidth, str) and bandwidth.strip().endswith("%"):
        percent = _number("bandwidth", bandwidth.strip()[:-1])
    elif bandwidth is not None:
        hz = _number("bandwidth", bandwidth)
    for name, width in (("bandwidth", hz), ("bandwidth", percent)):
        if width is not None and not (math.isfinite(width) and width > 0):
            raise ValueError(f"{name}: must be a positive number (got {bandwidth!r})")
    for name, count in (("orders", orders), ("window", window), ("hop", hop)):
        if count is not None and (not isinstance(count, (int, np.integer)) or count < 0):
            raise ValueError(f"{name}: must be a whole number >= 0 (got {count!r})")
    raw = _native.order_tracks_of(
        _signal("signal", signal),
        _signal("speed", speed),
        _number("rate", rate),
        int(orders),
        hz,
        percent,
        int(window),
        hop,
        str(method),
    )
    return OrderTracks(raw["time"], raw["rpm"], np.array(raw["amplitude"]), np.array(raw["phase"]))


class Parameter(NamedTuple):
    """A parameter or input of the engine: the paper's value, its unit and description (those
    of the engine's parameter table, which the FMU's model description repeats), and its
    causality ("parameter" or "input")."""

    name: str
    value: float
    unit: str
    description: str
    causality: str


def params() -> List[Parameter]:
    """Every name `simulate()` accepts (`brake-corner params`), with the paper's values."""
    return [Parameter(*row) for row in _native.parameter_table()]


_FMU_DIR = Path(__file__).resolve().parent / "fmu"
_FMU_ARCHIVES = {2: _FMU_DIR / "BrakeCorner.fmu", 3: _FMU_DIR / "fmi3" / "BrakeCorner.fmu"}


def fmu_path(fmi_version: int = 2) -> Path:
    """BrakeCorner.fmu as shipped in the package: the FMI 2.0 Co-Simulation archive, or with
    ``fmi_version=3`` the FMI 3.0 one (``fmpy.simulate_fmu(str(fmu_path()))`` runs it)."""
    if fmi_version not in _FMU_ARCHIVES:
        raise ValueError(f"fmi_version: {fmi_version!r} is not 2 or 3")
    path = _FMU_ARCHIVES[fmi_version]
    if not path.is_file():
        raise FileNotFoundError(
            f"{path}: this build of brakecorner has no FMI {fmi_version} FMU"
            " (build the wheel after `cargo run --release -p fmu`)"
        )
    return path

"""Type stubs of the extension module brakecorner._native (python/src/lib.rs); the package's
public functions in brakecorner/__init__.py wrap these."""

from os import PathLike
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

OUTPUT_NAMES: List[str]

def simulate(
    settings: List[Tuple[str, float]],
    schedules: List[Tuple[str, List[float], List[float]]],
    stop_time: Optional[float],
    rate: float,
    rtol: float,
) -> Dict[str, Any]: ...
def regimes(
    time: npt.NDArray[np.float64],
    t_norm: npt.NDArray[np.float64],
    omega1: npt.NDArray[np.float64],
    delta: npt.NDArray[np.float64],
    b: Optional[float],
) -> str: ...
def order_tracks_of(
    signal: npt.NDArray[np.float64],
    speed: npt.NDArray[np.float64],
    rate: float,
    orders: int,
    bandwidth_hz: Optional[float],
    bandwidth_percent: Optional[float],
    window: int,
    hop: Optional[int],
    method: str,
) -> Dict[str, Any]: ...
def paper_values() -> List[Tuple[str, float]]: ...
def model_description() -> str: ...
def load_design(path: Union[str, PathLike[str]]) -> Tuple[List[str], List[List[float]]]: ...
def check_design(source: str, columns: List[str], rows: List[List[float]]) -> List[str]: ...
def run_part(
    columns: List[str], rows: List[List[float]], first_row: int, stop_time: float, threads: int
) -> List[str]: ...
def sensitivity(
    results: str, source: str, design: Union[str, PathLike[str]], outputs: Optional[List[str]], bootstrap: int
) -> str: ...

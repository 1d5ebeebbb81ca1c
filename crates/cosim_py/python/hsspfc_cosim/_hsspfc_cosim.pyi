"""Types of the Rust extension module (crates/cosim_py/src/lib.rs); use the wrapper
functions of `hsspfc_cosim` rather than these."""

from typing import Any, Callable, Dict, Mapping, Optional, Tuple

import numpy as np
import numpy.typing as npt

__version__: str

Signals = Dict[str, npt.NDArray[np.float64]]
Stats = Dict[str, float]
#: column -> (unit, description)
Meta = Dict[str, Tuple[str, str]]

def run(
    description: str,
    parameters: Optional[Mapping[str, Any]] = None,
    stop: Optional[float] = None,
    progress: Optional[Callable[[float], Any]] = None,
) -> Tuple[Signals, Stats, Meta]: ...
def run_text(
    text: str,
    base: str,
    parameters: Optional[Mapping[str, Any]] = None,
    stop: Optional[float] = None,
    progress: Optional[Callable[[float], Any]] = None,
) -> Tuple[Signals, Stats, Meta]: ...
def toml_of(description: Mapping[str, Any]) -> str: ...

class Simulator:
    def __init__(self, description: str) -> None: ...
    def run(
        self,
        parameters: Optional[Mapping[str, Any]] = None,
        stop: Optional[float] = None,
        progress: Optional[Callable[[float], Any]] = None,
    ) -> Tuple[Signals, Stats, Meta]: ...

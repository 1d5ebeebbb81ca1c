"""The project's Rust co-simulation master (crates/cosim) in-process.

    import hsspfc_cosim
    r = hsspfc_cosim.run("examples/omib.toml", {"grid.K_Pe": 2.0}, stop=5.0)
    r.signals["time"], r.signals["grid.delta"]      # numpy float64 arrays
    r.stats["wall_time"]                             # s

The values are bit-for-bit those of `target/release/cosim run` on the same
description (its CSV writes every float in a form that parses back exactly).
The interpreter is released while the FMUs are loaded and stepped.

Each run extracts the FMU archives into a new folder under the temporary
directory (TMPDIR, else /tmp) and removes it at the end; on a disk mounted with
online discard that removal waits for the device (tens of ms a run), so point
TMPDIR at a RAM-backed folder such as /dev/shm for many short runs.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Dict, Mapping, Optional, Union

import numpy as np

from ._hsspfc_cosim import __version__
from ._hsspfc_cosim import run as _run
from ._hsspfc_cosim import Simulator as _Simulator

__all__ = ["run", "Simulator", "Result", "__version__"]

ParameterValue = Union[float, int, bool, str]


@dataclass(frozen=True)
class Result:
    """One run's record and statistics.

    signals: column name ("time" [s], then "<fmu>.<variable>" in the
        description's [record] order) -> 1-D float64 array, one value at start
        and one after every communication step; Booleans as 0.0/1.0. The arrays
        are column views of one (steps + 1) x (signals + 1) array that took the
        master's table over without a copy (np.ascontiguousarray for a
        contiguous copy of one).
    stats: "steps" (communication steps), "do_steps" (fmi2DoStep calls),
        "wall_time" [s] (initialization and stepping), "real_time_factor"
        [1] (simulated / wall time), "simulated_time" [s].
    """

    signals: Dict[str, np.ndarray]
    stats: Dict[str, float]


def run(
    description: Union[str, "os.PathLike[str]"],
    parameters: Optional[Mapping[str, ParameterValue]] = None,
    stop: Optional[float] = None,
) -> Result:
    """Run a TOML description file (crates/cosim's format) in this process.

    parameters: "<fmu>.<parameter>" -> value, overriding (or adding to) the
        description's [fmu.parameters]; an int is accepted for a Real.
    stop: simulated stop time [s] instead of [experiment] stop; must be a
        whole number of steps after start.
    The description's [experiment] output is not written.
    Raises ValueError listing every problem of the description or of the
    overrides, RuntimeError if the co-simulation fails.
    """
    signals, stats = _run(os.fspath(description), dict(parameters) if parameters else None,
                          None if stop is None else float(stop))
    return Result(signals=signals, stats=stats)


class Simulator:
    """A description read once and its FMUs kept loaded between runs.

        sim = hsspfc_cosim.Simulator("study.toml")
        for v in (5.0, 7.0, 9.0):
            r = sim.run({"wind.V_hub": v}, stop=600.0)

    Each run gives what `run(description, parameters, stop)` gives, bit for bit: the
    FMUs are reset (fmi2Reset restores their start values) and the run's parameters set
    again. Validation, extraction and loading happen once, not per run. A failed run
    drops the loaded FMUs; the next run loads them again. One thread at a time per
    Simulator (a concurrent call raises RuntimeError); the description's FMU archives
    must not change while it lives.
    """

    def __init__(self, description: Union[str, "os.PathLike[str]"]):
        self._simulator = _Simulator(os.fspath(description))

    def run(self, parameters: Optional[Mapping[str, ParameterValue]] = None,
            stop: Optional[float] = None) -> Result:
        signals, stats = self._simulator.run(dict(parameters) if parameters else None,
                                             None if stop is None else float(stop))
        return Result(signals=signals, stats=stats)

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
from ._hsspfc_cosim import Stepper as _Stepper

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

    Stepping (for an external engine: a grid simulator, a HELICS federate, a loop of
    your own) on the same description, with the semantics of `run`:

        sim.initialize({"wind.V_hub": 9.0}, stop=60.0)   # parameters, stop as for run
        while sim.time < 60.0:
            sim.set("wt.v", 8.5)          # hold an input (connected or free) at a value
            sim.step(0.01)                # one communication step
            p = sim.get("wt.P_e")         # any variable, "<fmu>.<variable>"
        sim.step_until(60.0)              # steps of the description's size
        signals = sim.terminate()         # the [record] rows since initialize()

    Stepping a whole experiment with the description's step records bit for bit what
    `run` records. A value `set` is held until `release(name)` or `terminate()`: a
    connected input stops taking its connection's value, a free one is set before each
    of its FMU's steps; this equals a connection from a constant source declared before
    that FMU (set before `initialize()`, it is also applied in initialization mode).
    Errors name the variable and the FMU (ValueError for a name, an input or a value
    the FMU does not have; RuntimeError for a call out of order or a failed FMU). The
    stepping FMUs are loaded separately from those of `run`.
    """

    def __init__(self, description: Union[str, "os.PathLike[str]"]):
        self._description = os.fspath(description)
        self._simulator = _Simulator(self._description)
        self._stepper: Optional[_Stepper] = None

    def _stepping(self) -> _Stepper:
        if self._stepper is None:
            self._stepper = _Stepper(self._description)
        return self._stepper

    def initialize(self, parameters: Optional[Mapping[str, ParameterValue]] = None,
                   stop: Optional[float] = None) -> None:
        """Start a stepped run: parameters and stop as for `run` (a run being stepped
        is terminated first)."""
        self._stepping().initialize(dict(parameters) if parameters else None,
                                    None if stop is None else float(stop))

    def set(self, name: str, value: ParameterValue) -> None:
        """Hold the input "<fmu>.<variable>" at `value` from the next step on."""
        self._stepping().set(name, value)

    def release(self, name: str) -> None:
        """A held connected input takes its connection's value again."""
        self._stepping().release(name)

    def get(self, name: str) -> ParameterValue:
        """The current value of any variable "<fmu>.<variable>" (or "time")."""
        return self._stepping().get(name)

    def step(self, h: Optional[float] = None) -> None:
        """One communication step of `h` seconds (default: the description's step)."""
        s = self._stepping()
        s.step(s.step_size if h is None else float(h))

    def step_until(self, t: float) -> None:
        """Steps of the description's size until time `t` (the last one shorter if `t`
        is off that grid)."""
        self._stepping().step_until(float(t))

    @property
    def time(self) -> Optional[float]:
        """The current communication point [s] of the stepped run; None before initialize()."""
        return self._stepping().time

    @property
    def step_size(self) -> float:
        """The description's communication step [s]."""
        return self._stepping().step_size

    def signals(self) -> Dict[str, np.ndarray]:
        """The [record] rows of the stepped run so far (a copy)."""
        return self._stepping().signals()

    def terminate(self) -> Dict[str, np.ndarray]:
        """End the stepped run (fmi2Terminate); returns its recorded signals."""
        return self._stepping().terminate()

    def run(self, parameters: Optional[Mapping[str, ParameterValue]] = None,
            stop: Optional[float] = None) -> Result:
        signals, stats = self._simulator.run(dict(parameters) if parameters else None,
                                             None if stop is None else float(stop))
        return Result(signals=signals, stats=stats)

"""The project's Rust co-simulation master (crates/cosim) in-process.

A description is a path to a TOML file (crates/cosim's format, e.g. the
repository's ``examples/wind_turbine_grid.toml``), TOML text, or a dict of the
same tables:

>>> import hsspfc_cosim
>>> gain = {
...     "experiment": {"stop": 0.05, "step": 0.01},
...     "fmu": [{"name": "g", "path": "target/fmu/Gain.fmu", "parameters": {"k": 3.0}}],
...     "record": {"signals": ["g.y"]},
... }
>>> r = hsspfc_cosim.run(gain, base=REPOSITORY)
>>> r.signals["time"]                       # numpy float64 arrays
array([0.  , 0.01, 0.02, 0.03, 0.04, 0.05])
>>> r.units["time"], r.descriptions["time"]
('s', 'simulated time')
>>> r.stats["steps"]
5

The values are bit-for-bit those of ``target/release/cosim run`` on the same
description (its CSV writes every float in a form that parses back exactly).
The interpreter is released while the FMUs are loaded and stepped; it is taken
back every 0.1 s to run Python's signal handlers (Ctrl-C stops a run within a
macro step) and to call the optional ``progress`` callback. The FMUs' log
messages go to the ``logging`` module (loggers ``hsspfc_cosim.fmu.<instance>``),
and a failed run's exception quotes their warnings and errors.

Each run extracts the FMU archives into a new folder under the temporary
directory (TMPDIR, else /tmp) and removes it at the end; on a disk mounted with
online discard that removal waits for the device (tens of ms a run), so point
TMPDIR at a RAM-backed folder such as /dev/shm for many short runs.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, Mapping, Optional, Tuple, Union

import numpy as np

from ._hsspfc_cosim import __version__
from ._hsspfc_cosim import run as _run
from ._hsspfc_cosim import run_text as _run_text
from ._hsspfc_cosim import toml_of as _toml_of
from ._hsspfc_cosim import Simulator as _Simulator
from ._hsspfc_cosim import Stepper as _Stepper

__all__ = ["run", "Simulator", "Result", "Description", "__version__"]

ParameterValue = Union[float, int, bool, str, np.generic, np.ndarray]
Description = Union[str, "os.PathLike[str]", Mapping[str, Any]]
Progress = Callable[[float], Any]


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
    units, descriptions: column name -> the unit and the description the FMU
        declares for it ("" where it declares none).
    """

    signals: Dict[str, np.ndarray]
    stats: Dict[str, float]
    units: Dict[str, str] = field(default_factory=dict)
    descriptions: Dict[str, str] = field(default_factory=dict)

    def to_pandas(self):
        """The signals as a pandas DataFrame indexed by time [s]; each column's unit
        and description are in ``df.attrs["units"]`` and ``df.attrs["descriptions"]``.
        Needs pandas (not a dependency of this package)."""
        import pandas as pd

        columns = {k: v for k, v in self.signals.items() if k != "time"}
        df = pd.DataFrame(columns, index=pd.Index(self.signals["time"], name="time"))
        df.attrs["units"] = dict(self.units)
        df.attrs["descriptions"] = dict(self.descriptions)
        return df


def _result(signals, stats, meta) -> Result:
    return Result(signals=signals, stats=stats, units={k: u for k, (u, _) in meta.items()},
                  descriptions={k: d for k, (_, d) in meta.items()})


def _with_rows(e: BaseException) -> BaseException:
    """An exception from a run, with the rows computed so far as ``e.result``."""
    signals = getattr(e, "signals", None)
    if signals is not None:
        e.result = _result(signals, {}, getattr(e, "meta", {}))
    return e


def _is_text(description: str) -> bool:
    return "\n" in description or description.lstrip().startswith("[")


def run(
    description: Description,
    parameters: Optional[Mapping[str, ParameterValue]] = None,
    stop: Optional[float] = None,
    *,
    progress: Optional[Progress] = None,
    base: Union[str, "os.PathLike[str]", None] = None,
) -> Result:
    """Run a description in this process.

    description: a path (str or os.PathLike) to a TOML description file; a str
        holding TOML text (any str with a line break, or starting with "[");
        or a dict of its tables (``{"experiment": {...}, "fmu": [{...}],
        "connection": [...], "record": {...}}``). Relative paths in text or a
        dict are relative to `base` (default: the working folder); in a file,
        to the file's folder.
    parameters: "<fmu>.<parameter>" -> value, overriding (or adding to) the
        description's [fmu.parameters]; an int is accepted for a Real (of any
        size), numpy scalars and 0-d arrays as their Python values.
    stop: simulated stop time [s] instead of [experiment] stop; must be a
        whole number of steps after start.
    progress: called with the fraction done (0 to 1) about every 0.1 s and at
        the end; an exception it raises stops the run.
    The description's [experiment] output is not written.

    Raises ValueError listing every problem of the description or of the
    overrides, RuntimeError if the co-simulation fails (its text quotes the
    FMUs' warnings and errors). A failed, interrupted (KeyboardInterrupt) or
    stopped run's exception carries the rows computed so far as ``.result``.
    """
    params = dict(parameters) if parameters else None
    stop = None if stop is None else float(stop)
    try:
        if isinstance(description, Mapping):
            text = _toml_of(dict(description))
            out = _run_text(text, os.fspath(base or os.getcwd()), params, stop, progress)
        elif isinstance(description, str) and _is_text(description):
            out = _run_text(description, os.fspath(base or os.getcwd()), params, stop, progress)
        else:
            out = _run(os.fspath(description), params, stop, progress)
    except BaseException as e:
        raise _with_rows(e)
    return _result(*out)


class Simulator:
    """A description file read once and its FMUs kept loaded between runs.

    >>> import hsspfc_cosim
    >>> sim = hsspfc_cosim.Simulator(GAIN_TOML)     # a Gain FMU's description file
    >>> [float(sim.run({"g.k": k}).signals["g.y"][-1]) for k in (1.0, 2.0)]
    [1.0, 2.0]

    Each run gives what `run(description, parameters, stop)` gives, bit for bit: the
    FMUs are reset (fmi2Reset restores their start values) and the run's parameters set
    again. Validation, extraction and loading happen once, not per run. A failed run
    drops the loaded FMUs; the next run loads them again. One thread at a time per
    Simulator (a concurrent call raises RuntimeError). Before each run the FMU
    archives are checked (file, size, modification time) to be those its plan was
    read from: one replaced on disk raises RuntimeError (create a new Simulator).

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
            stop: Optional[float] = None, *, progress: Optional[Progress] = None) -> Result:
        try:
            out = self._simulator.run(dict(parameters) if parameters else None,
                                      None if stop is None else float(stop), progress)
        except BaseException as e:
            raise _with_rows(e)
        return _result(*out)

"""What a dask worker runs: one scenario in-process through hsspfc_cosim.

The FMUs and the description travel with the tasks (a `Bundle`, scattered once
to every worker), so a worker needs only this package and hsspfc_cosim, not
the repository: it unpacks them once per build into its temporary folder.
"""

from __future__ import annotations

import os
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Mapping, Tuple

from .metrics import row_metrics
from .spec import Scenario


#: Changes whenever what a bundle holds for the same build changes (2: stored archives).
BUNDLE_FORMAT = 2


@dataclass(frozen=True)
class Bundle:
    """The build's FMU files (name -> bytes) and the description text beside them."""

    digest: str
    files: Mapping[str, bytes]
    description: str


def unpack(bundle: Bundle) -> Path:
    """The description file of `bundle` on this machine, written once per build and
    process-safely (a folder filled under a temporary name, then renamed)."""
    folder = Path(tempfile.gettempdir()) / f"hsspfc-sweep-{bundle.digest}-{BUNDLE_FORMAT}"
    description = folder / "description.toml"
    if description.exists():
        return description
    staging = Path(tempfile.mkdtemp(prefix=f".hsspfc-sweep-{bundle.digest}-"))
    for name, data in bundle.files.items():
        (staging / name).write_bytes(data)
    (staging / "description.toml").write_text(bundle.description)
    try:
        os.rename(staging, folder)
    except OSError:  # another worker process on this machine was first
        for p in staging.iterdir():
            p.unlink()
        staging.rmdir()
    return description


#: A RAM-backed folder for the archives each run extracts, where the machine has one.
MEMORY_TEMP = Path("/dev/shm")


def prefer_memory_temp() -> None:
    """Let each run extract its FMU archives into RAM (/dev/shm) unless TMPDIR is set.

    Every run unpacks the four archives into a temporary folder and removes it at the end.
    On a disk mounted with online discard (common on cloud VMs) removing those files
    waits for the device, about 50 ms a run here; in tmpfs it costs about 1 ms.
    """
    if "TMPDIR" not in os.environ and MEMORY_TEMP.is_dir() and os.access(MEMORY_TEMP, os.W_OK):
        os.environ["TMPDIR"] = str(MEMORY_TEMP)


_SIMULATORS: Dict[Tuple[str, int], Any] = {}


def simulator(description: Path):
    """This thread's hsspfc_cosim.Simulator of a build's description: its FMUs are loaded
    by the first scenario a worker thread runs and reset for every later one (a
    Simulator serves one thread at a time)."""
    import hsspfc_cosim

    key = (str(description), threading.get_ident())
    if key not in _SIMULATORS:
        _SIMULATORS[key] = hsspfc_cosim.Simulator(description)
    return _SIMULATORS[key]


def run_scenario(scenario: Scenario, parameters: Mapping[str, Any], build: str,
                 p_base: float, beta_max: float, bundle: Bundle) -> Dict[str, Any]:
    """One row of runs.parquet: the scenario's inputs, its key, the metrics of its
    run, and wall times [s] (`wall_time` of the whole task, `sim_wall_time` of the
    co-simulation alone)."""
    started = time.perf_counter()
    description = unpack(bundle)
    prefer_memory_temp()
    result = simulator(description).run(dict(parameters), stop=scenario.duration)
    row = {"key": scenario.key(build), "build": build, **scenario.inputs()}
    row.update(row_metrics(result.signals, scenario.transient, p_base, beta_max))
    row["sim_wall_time"] = float(result.stats["wall_time"])
    row["wall_time"] = time.perf_counter() - started
    return row

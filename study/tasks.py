"""What a dask worker runs: one scenario in-process through hsspfc_cosim.

The FMUs and the description travel with the tasks (a `Bundle`, scattered once
to every worker), so a worker needs only this package and hsspfc_cosim, not
the repository: it unpacks them once per bundle into a private temporary folder
(mkdtemp, mode 0700), removed with the Simulators when the process exits.
"""

from __future__ import annotations

import atexit
import hashlib
import os
import shutil
import stat
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Tuple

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
    #: A SHA-256 of everything that shapes a run from this bundle (computed once): the
    #: format, the description text (step, duration, wiring), every file's name and bytes.
    key: str = field(init=False, default="")

    def __post_init__(self):
        h = hashlib.sha256(f"{BUNDLE_FORMAT}\0{self.digest}\0".encode())
        h.update(self.description.encode("utf-8"))
        for name in sorted(self.files):
            data = self.files[name]
            h.update(f"\0{name}\0{len(data)}\0".encode())
            h.update(data)
        object.__setattr__(self, "key", h.hexdigest())


#: This process's unpacked bundles: bundle key -> (its private folder, made by mkdtemp
#: with mode 0700 so that no other local user can plant or change what the workers load;
#: the identity of each file written there, checked before every reuse).
_UNPACKED: Dict[str, Tuple[Path, Dict[str, Tuple[int, int, int, int]]]] = {}
_UNPACK_LOCK = threading.Lock()


def _identity(path: Path) -> Tuple[int, int, int, int]:
    st = os.lstat(path)
    return (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns)


def _intact(folder: Path, identities: Mapping[str, Tuple[int, int, int, int]]) -> bool:
    """Whether `folder` still holds the files as written (device, inode, size, mtime)."""
    try:
        st = os.lstat(folder)
        if st.st_uid != os.getuid() or st.st_mode & 0o077:
            return False
        return all(_identity(folder / name) == ident for name, ident in identities.items())
    except OSError:
        return False


def unpack(bundle: Bundle) -> Path:
    """The description file of `bundle` on this machine, written once per bundle and
    process into a private temporary folder (`tempfile.mkdtemp`: unpredictable name,
    mode 0700). It is never looked up by name in a shared folder: a folder another user
    planted is never used, and one bundle's files are never taken for another's. The
    folders are removed when the process exits (see `cleanup`)."""
    with _UNPACK_LOCK:
        known = _UNPACKED.pop(bundle.key, None)
        if known is not None and _intact(*known):
            _UNPACKED[bundle.key] = known
            return known[0] / "description.toml"
        if known is not None:  # changed under us: forget it and its Simulators
            _forget(known[0])
        if not _UNPACKED:
            remove_stale_bundles()
            atexit.register(cleanup)
        folder = Path(tempfile.mkdtemp(prefix=BUNDLE_PREFIX))
        files = {**bundle.files, "description.toml": bundle.description.encode("utf-8")}
        for name, data in files.items():
            with open(folder / name, "xb") as f:
                f.write(data)
        (folder / OWNER).write_text(f"{os.getpid()}\n")
        _UNPACKED[bundle.key] = (folder, {name: _identity(folder / name) for name in files})
        return folder / "description.toml"


BUNDLE_PREFIX = "hsspfc-sweep-"
#: The file naming the process that unpacked a bundle folder.
OWNER = "owner.pid"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_bundles(folder: Optional[Path] = None) -> List[Path]:
    """Remove the bundle folders of this user's processes that died without cleaning up
    (a SIGKILLed worker): those in the temporary folder whose owner.pid names no live
    process. Returns the folders removed."""
    removed = []
    for d in Path(folder or tempfile.gettempdir()).glob(BUNDLE_PREFIX + "*"):
        try:
            st = os.lstat(d)
            if not stat.S_ISDIR(st.st_mode) or st.st_uid != os.getuid():
                continue
            pid = int((d / OWNER).read_text())
        except (OSError, ValueError):
            continue
        if pid != os.getpid() and not _alive(pid):
            shutil.rmtree(d, ignore_errors=True)
            removed.append(d)
    return removed


def _forget(folder: Path) -> None:
    """Drop the Simulators of `folder`'s description and remove the folder."""
    for key in [k for k in _SIMULATORS if Path(k[0]).parent == folder]:
        del _SIMULATORS[key]
    shutil.rmtree(folder, ignore_errors=True)


def cleanup() -> None:
    """Drop this process's Simulators (each removes its extracted FMUs) and remove its
    unpacked bundles. Registered with atexit by the first `unpack`; a sweep also runs it
    on every worker at its end."""
    _SIMULATORS.clear()
    with _UNPACK_LOCK:
        for folder, _ in list(_UNPACKED.values()):
            shutil.rmtree(folder, ignore_errors=True)
        _UNPACKED.clear()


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

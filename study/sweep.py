"""Run a study's scenario grid on dask.distributed and keep the rows in runs.parquet.

- `LocalCluster` with one single-threaded worker process per core by default;
  any running scheduler with `scheduler="tcp://host:port"` (this package is
  uploaded to its workers, which need numpy and hsspfc_cosim installed).
- One task per scenario, `retries=2`; a worker that dies costs only its task,
  which the scheduler runs again elsewhere.
- Resumable: a scenario whose key (hash of its inputs and of the FMU build) is in
  runs.parquet already is not run again.
- runs.parquet is only ever replaced whole (temporary file, then rename), at
  checkpoints while the sweep runs and at its end.
- Every row carries the schema version `ROW_SCHEMA` of its columns; a resume runs
  again, and says so, the scenarios whose rows are of another schema.
- One sweep at a time per output folder: a second one is refused (`SweepError`)
  while the first holds `.sweep.lock`; temporaries of an earlier, killed sweep
  are removed under the lock.
- The embedded LocalCluster speaks TLS with certificates made for it
  (`Security.temporary()`): no other local process can connect to its scheduler
  and run code in the sweep. For an external scheduler, pass its `security`
  (`distributed.Security(tls_ca_file=..., tls_client_cert=..., tls_client_key=...)`,
  the CLI's --tls-* options).
"""

from __future__ import annotations

import io
import logging
import math
import os
import sys
import time
import zipfile
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional

import pyarrow as pa
import pyarrow.parquet as pq

from . import system
from .spec import Scenario, Study, scenarios
from .tasks import Bundle, run_scenario

ROOT = Path(__file__).resolve().parent.parent
RUNS = "runs.parquet"
LOCK = ".sweep.lock"
#: The version of a row's columns: raised whenever a column is added, dropped or changes
#: meaning. Rows of another version are not resumed from (1: the rows before it existed).
ROW_SCHEMA = 2


class SweepError(RuntimeError):
    """A sweep that cannot start: its output folder, its options or its lock."""


@dataclass
class Failure:
    scenario: Scenario
    error: str

    def __str__(self) -> str:
        s = self.scenario
        return f"law {s.law!r}, V_hub {s.v_hub} m/s, seed #{s.seed_index} ({s.seed}): {self.error}"


@dataclass
class Report:
    """What one sweep did. Times in s."""

    total: int
    skipped: int
    ran: int
    failures: List[Failure] = field(default_factory=list)
    skipped_laws: List[str] = field(default_factory=list)
    wall_time: float = 0.0
    #: from the first task submitted to the last result (no cluster start, build or scatter)
    compute_time: float = 0.0
    workers: int = 0
    rows: List[Dict[str, Any]] = field(default_factory=list)

    def summary(self) -> str:
        lines = [f"{self.total} scenarios: {self.ran} run, {self.skipped} already in {RUNS}, "
                 f"{len(self.failures)} failed; {self.wall_time:.1f} s on {self.workers} workers"]
        if self.skipped_laws:
            lines.append("laws this build does not offer (skipped): " + ", ".join(self.skipped_laws))
        if self.failures:
            lines.append("failures:")
            order = sorted(self.failures, key=lambda f: (f.scenario.law, f.scenario.v_hub, f.scenario.seed_index))
            lines += [f"  {f}" for f in order]
        return "\n".join(lines)


def read_rows(path: Path) -> List[Dict[str, Any]]:
    """The rows of a runs.parquet (none if it does not exist)."""
    if path.is_dir():
        raise SweepError(f"{path}: is a folder, not a runs file")
    return pq.read_table(path).to_pylist() if path.exists() else []


def current_rows(rows: List[Dict[str, Any]]):
    """The rows of this schema, and the number of the others (dropped: run again)."""
    ok = [r for r in rows if r.get("schema") == ROW_SCHEMA]
    return ok, len(rows) - len(ok)


class OutputLock:
    """An exclusive lock on an output folder (`flock` on its `.sweep.lock`, held while a
    sweep runs, released by the kernel if the process dies). Under it, temporaries that
    an earlier, killed sweep left are removed."""

    def __init__(self, out_dir: Path):
        self.path = Path(out_dir) / LOCK
        self.file = None

    def __enter__(self):
        import fcntl

        out = self.path.parent
        if out.exists() and not out.is_dir():
            raise SweepError(f"{out}: the output folder is a file")
        out.mkdir(parents=True, exist_ok=True)
        f = open(self.path, "a+")
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            f.seek(0)
            holder = f.read().strip() or "another process"
            f.close()
            raise SweepError(f"{out}: another sweep ({holder}) is writing to this folder; "
                             f"wait for it or choose another --out") from None
        f.seek(0)
        f.truncate()
        f.write(f"pid {os.getpid()}\n")
        f.flush()
        self.file = f
        for stale in out.glob(f".{RUNS}.*.tmp"):
            stale.unlink(missing_ok=True)
        return self

    def __exit__(self, *exc):
        if self.file is not None:
            self.file.close()  # closing releases the lock; the file stays (no unlink race)
            self.file = None


def write_rows(path: Path, rows: List[Dict[str, Any]]) -> None:
    """Write all rows to `path` through a temporary file and a rename."""
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = sorted(rows, key=lambda r: (r["study"], r["law"], r["v_hub"], r["seed_index"], r["key"]))
    if path.is_dir():
        raise SweepError(f"{path}: is a folder, not a runs file")
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    pq.write_table(pa.Table.from_pylist(rows), tmp)
    os.replace(tmp, path)


def stored(fmu: bytes) -> bytes:
    """The same FMU archive with every entry stored, not deflated: each run extracts the
    archives anew, and inflating them was half of loading (about 10 ms a run here)."""
    out = io.BytesIO()
    with zipfile.ZipFile(io.BytesIO(fmu)) as src, zipfile.ZipFile(out, "w", zipfile.ZIP_STORED) as dst:
        for info in src.infolist():
            copy = zipfile.ZipInfo(info.filename, info.date_time)
            copy.external_attr = info.external_attr
            dst.writestr(copy, src.read(info), compress_type=zipfile.ZIP_STORED)
    return out.getvalue()


def make_bundle(build: system.Build, study: Study) -> Bundle:
    """What the workers get: the build's FMUs (uncompressed) and the description."""
    files = {name: stored(data) for name, data in build.files.items()}
    text = system.description_text(build, study.step, study.duration)
    return Bundle(build.digest, files, text)


def package_zip() -> bytes:
    """This package as a zip, for `Client.upload_file` to a remote cluster's workers."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for p in sorted(Path(__file__).parent.glob("*.py")):
            z.write(p, f"study/{p.name}")
    return buf.getvalue()


def upload_package(client) -> None:
    """Upload this package to the cluster's workers, from a private temporary folder (a
    predictable path in a shared /tmp could be replaced by another user before upload)."""
    import tempfile

    with tempfile.TemporaryDirectory(prefix="hsspfc-upload-") as tmp:
        path = Path(tmp) / f"hsspfc_study_{os.getpid()}.zip"
        path.write_bytes(package_zip())
        client.upload_file(str(path), load=True)  # load: puts the zip on sys.path


def offered_laws(study: Study, build: system.Build):
    """The study's laws the built PowerFlowController accepts, and the names of the others."""
    low, high = build.laws
    ok = [x for x in study.laws if low <= x.law <= high]
    return ok, [x.name for x in study.laws if not low <= x.law <= high]


def local_cluster(workers: Optional[int]):
    """A LocalCluster of single-threaded worker processes, one per core by default, on
    127.0.0.1 over TLS with certificates made for it (`Security.temporary()`): a client
    needs the cluster's `security` to connect (`Client(cluster)` has it)."""
    from dask.distributed import LocalCluster
    from distributed.security import Security

    n = check_workers(workers) or os.cpu_count() or 1
    return LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                        protocol="tls://", security=Security.temporary(),
                        dashboard_address=None, silence_logs=logging.ERROR)


#: The largest recorded table one run may have: the master's own limit (crates/cosim,
#: MAX_TABLE_BYTES), checked before any scenario runs.
MAX_TABLE_BYTES = 4 * 1024 ** 3


def check_table(study: Study, build: system.Build) -> None:
    """Refuse a study whose every scenario the master would refuse for its table size."""
    rows = round(study.duration / study.step) + 1
    size = rows * (1 + len(system.recorded_signals(build))) * 8
    if size > MAX_TABLE_BYTES:
        raise SweepError(f"{study.source or study.name}: [run] duration: {study.duration} s in steps of "
                         f"{study.step} s records {size / 1024 ** 3:.1f} GiB a scenario, more than the master "
                         f"keeps (MAX_TABLE_BYTES = 4 GiB); shorten the duration or lengthen the step")


def check_workers(workers: Optional[int]) -> Optional[int]:
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise SweepError(f"workers must be a positive integer, got {workers!r}")
    return workers


def check_checkpoint(seconds: float) -> float:
    if isinstance(seconds, bool) or not isinstance(seconds, (int, float)) or \
            not (math.isfinite(seconds) and seconds >= 0):
        raise SweepError(f"the checkpoint interval must be a finite number of seconds >= 0, got {seconds!r}")
    return float(seconds)


def run_sweep(study: Study, out_dir: Path, fmu_dir: Path = ROOT / "target" / "fmu", *,
              scheduler: Optional[str] = None, client=None, workers: Optional[int] = None,
              progress: bool = True, checkpoint_seconds: float = 5.0,
              on_result: Optional[Callable[[Dict[str, Any]], None]] = None,
              select: Optional[Callable[[Scenario], bool]] = None, security=None) -> Report:
    """Run every scenario of `study` not yet in out_dir/runs.parquet.

    client: an existing dask Client (then `scheduler` and `workers` are ignored);
    otherwise one to `scheduler` (with `security`, a distributed.Security, for a TLS
    scheduler), or to a new LocalCluster of `workers` processes (TLS, its own
    certificates).
    on_result: called with each new row as it arrives (tests use it to interrupt).
    select: only the scenarios of the grid for which it is true (the benchmark's subset).
    Raises SweepError when another sweep writes to `out_dir`, when `out_dir` is a file
    or its runs.parquet a folder, or for options out of range.
    """
    check_workers(workers)
    check_checkpoint(checkpoint_seconds)
    with OutputLock(Path(out_dir)):
        return _sweep(study, Path(out_dir), Path(fmu_dir), scheduler, client, workers, progress,
                      checkpoint_seconds, on_result, select, security)


def _sweep(study, out_dir, fmu_dir, scheduler, client, workers, progress, checkpoint_seconds,
           on_result, select, security) -> Report:
    from dask.distributed import Client

    from .tasks import cleanup

    started = time.perf_counter()
    build = system.load_build(Path(fmu_dir))
    check_table(study, build)
    laws, skipped_laws = offered_laws(study, build)
    if skipped_laws:
        print(f"sweep: warning: the built PowerFlowController offers laws {build.laws[0]}-{build.laws[1]}; "
              f"skipping {', '.join(skipped_laws)}", file=sys.stderr)
    grid = [s for s in scenarios(replace(study, laws=tuple(laws))) if select is None or select(s)]
    path = Path(out_dir) / RUNS
    rows, other_schema = current_rows(read_rows(path))
    if other_schema:
        print(f"sweep: {other_schema} row(s) of {path} are of another row schema than "
              f"{ROW_SCHEMA}: dropped, their scenarios run again", file=sys.stderr)
    done = {r["key"] for r in rows}
    todo = [s for s in grid if s.key(build.digest) not in done]
    report = Report(total=len(grid), skipped=len(grid) - len(todo), ran=0, skipped_laws=skipped_laws)

    if not todo:
        report.rows = [r for r in rows if r["key"] in {s.key(build.digest) for s in grid}]
        report.wall_time = time.perf_counter() - started
        return report
    own_cluster = None
    own_client = client is None
    if own_client:
        if scheduler:
            client = Client(scheduler, security=security) if security is not None else Client(scheduler)
            upload_package(client)
        else:
            own_cluster = local_cluster(workers)
            client = Client(own_cluster)
    try:
        report.workers = len(client.scheduler_info(n_workers=-1)["workers"])
        _run_on(client, study, build, todo, report, rows, path, progress, checkpoint_seconds, on_result)
    finally:
        try:  # the workers' unpacked bundles and Simulators (their extracted FMUs)
            client.run(cleanup)
        except Exception as e:  # a worker gone or a closed cluster: its atexit does it
            print(f"sweep: warning: cleaning the workers failed: {e}", file=sys.stderr)
        if own_client:
            client.close()
        if own_cluster is not None:
            own_cluster.close()
    keys = {s.key(build.digest) for s in grid}
    report.rows = [r for r in current_rows(read_rows(path))[0] if r["key"] in keys]
    report.wall_time = time.perf_counter() - started
    return report


def _run_on(client, study, build, todo, report, rows, path, progress, checkpoint_seconds, on_result):
    from dask.distributed import as_completed

    bundle = client.scatter(make_bundle(build, study), broadcast=True, hash=False)
    p_base = build.start("wt", "P_base")
    beta_max = build.start("pfc", "beta_max") if build.has("pfc", "beta_max") else math.nan
    futures = {}
    submitted = time.perf_counter()
    for s in todo:
        f = client.submit(run_scenario, s, system.overrides(build, s), build.digest, p_base, beta_max,
                          bundle, key=f"scenario-{s.key(build.digest)}", retries=2, pure=False)
        futures[f] = s
    bar = _progress_bar(len(todo), progress)
    new_rows: List[Dict[str, Any]] = []
    last_write = time.monotonic()
    try:
        for f in as_completed(futures):
            if f.status == "finished":
                row = {**f.result(), "schema": ROW_SCHEMA}
                new_rows.append(row)
                report.ran += 1
                if on_result is not None:
                    on_result(row)
            else:
                report.failures.append(Failure(futures[f], _error_text(f)))
            bar.update(1)
            if time.monotonic() - last_write >= checkpoint_seconds:
                write_rows(path, rows + new_rows)
                last_write = time.monotonic()
    finally:
        report.compute_time = time.perf_counter() - submitted
        bar.close()
        if new_rows:
            write_rows(path, rows + new_rows)
    return new_rows


def _error_text(future) -> str:
    try:
        e = future.exception()
    except Exception as err:  # a cancelled future
        e = err
    return f"{type(e).__name__}: {e}".strip().replace("\n", " | ")[:500]


def _progress_bar(total: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, unit="run", desc="sweep", disable=not enabled, file=sys.stderr,
                dynamic_ncols=True, mininterval=0.5)

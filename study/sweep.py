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
    return pq.read_table(path).to_pylist() if path.exists() else []


def write_rows(path: Path, rows: List[Dict[str, Any]]) -> None:
    """Write all rows to `path` through a temporary file and a rename."""
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = sorted(rows, key=lambda r: (r["study"], r["law"], r["v_hub"], r["seed_index"], r["key"]))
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
    path = Path(os.environ.get("TMPDIR", "/tmp")) / f"hsspfc_study_{os.getpid()}.zip"
    path.write_bytes(package_zip())
    try:
        client.upload_file(str(path), load=True)  # load: puts the zip on sys.path
    finally:
        path.unlink()


def offered_laws(study: Study, build: system.Build):
    """The study's laws the built PowerFlowController accepts, and the names of the others."""
    low, high = build.laws
    ok = [x for x in study.laws if low <= x.law <= high]
    return ok, [x.name for x in study.laws if not low <= x.law <= high]


def local_cluster(workers: Optional[int]):
    """A LocalCluster of single-threaded worker processes, one per core by default."""
    from dask.distributed import LocalCluster

    n = workers or os.cpu_count() or 1
    return LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                        dashboard_address=None, silence_logs=logging.ERROR)


def run_sweep(study: Study, out_dir: Path, fmu_dir: Path = ROOT / "target" / "fmu", *,
              scheduler: Optional[str] = None, client=None, workers: Optional[int] = None,
              progress: bool = True, checkpoint_seconds: float = 5.0,
              on_result: Optional[Callable[[Dict[str, Any]], None]] = None,
              select: Optional[Callable[[Scenario], bool]] = None) -> Report:
    """Run every scenario of `study` not yet in out_dir/runs.parquet.

    client: an existing dask Client (then `scheduler` and `workers` are ignored);
    otherwise one to `scheduler`, or to a new LocalCluster of `workers` processes.
    on_result: called with each new row as it arrives (tests use it to interrupt).
    select: only the scenarios of the grid for which it is true (the benchmark's subset).
    """
    from dask.distributed import Client

    started = time.perf_counter()
    build = system.load_build(Path(fmu_dir))
    laws, skipped_laws = offered_laws(study, build)
    if skipped_laws:
        print(f"sweep: warning: the built PowerFlowController offers laws {build.laws[0]}-{build.laws[1]}; "
              f"skipping {', '.join(skipped_laws)}", file=sys.stderr)
    grid = [s for s in scenarios(replace(study, laws=tuple(laws))) if select is None or select(s)]
    path = Path(out_dir) / RUNS
    rows = read_rows(path)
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
            client = Client(scheduler)
            upload_package(client)
        else:
            own_cluster = local_cluster(workers)
            client = Client(own_cluster)
    try:
        report.workers = len(client.scheduler_info(n_workers=-1)["workers"])
        _run_on(client, study, build, todo, report, rows, path, progress, checkpoint_seconds, on_result)
    finally:
        if own_client:
            client.close()
        if own_cluster is not None:
            own_cluster.close()
    keys = {s.key(build.digest) for s in grid}
    report.rows = [r for r in read_rows(path) if r["key"] in keys]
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
                row = f.result()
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

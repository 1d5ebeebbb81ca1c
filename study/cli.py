"""Command line: `python -m study sweep [...]` and `python -m study bench [...]`."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import math

from .spec import StudyError, load_study
from .sweep import ROOT, SweepError


def positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}")
    return n


def seconds(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number of seconds, got {text!r}") from None
    if not (math.isfinite(x) and x >= 0):
        raise argparse.ArgumentTypeError(f"must be a finite number of seconds >= 0, got {text!r}")
    return x

DEFAULT_STUDY = ROOT / "study" / "dlc12.toml"
DEFAULT_OUT = ROOT / "results" / "sweep"


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m study", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("sweep", help="run a study on dask and write runs.parquet, aep.md and figures")
    s.add_argument("--study", type=Path, default=DEFAULT_STUDY, help="study file (default study/dlc12.toml)")
    s.add_argument("--quick", action="store_true", help="the study's [quick] subset (out: <out>/quick)")
    s.add_argument("--scheduler", help="address of a running dask scheduler, e.g. tcp://10.0.0.5:8786")
    s.add_argument("--workers", type=positive_int, help="LocalCluster worker processes (default: one per core)")
    s.add_argument("--out", type=Path, help="output folder (default results/sweep, --quick: results/sweep/quick)")
    s.add_argument("--fmu-dir", type=Path, default=ROOT / "target" / "fmu")
    s.add_argument("--checkpoint-seconds", type=seconds, default=5.0,
                   help="how often runs.parquet is rewritten while the sweep runs")
    s.add_argument("--tls-ca-file", type=Path, help="--scheduler over TLS: the CA certificate")
    s.add_argument("--tls-cert", type=Path, help="--scheduler over TLS: this client's certificate")
    s.add_argument("--tls-key", type=Path, help="--scheduler over TLS: this client's private key")
    s.add_argument("--no-progress", action="store_true")
    b = sub.add_parser("bench", help="scenarios/s with 1 and 2 workers, overheads, the cosim binary")
    b.add_argument("--study", type=Path, default=DEFAULT_STUDY)
    b.add_argument("--out", type=Path, default=DEFAULT_OUT / "bench")
    b.add_argument("--fmu-dir", type=Path, default=ROOT / "target" / "fmu")
    b.add_argument("--scenarios", type=positive_int, default=24, help="scenarios per measurement")
    return p


def sweep_command(args) -> int:
    from . import aep
    from .sweep import run_sweep

    study = load_study(args.study, quick=args.quick)
    out = args.out or (DEFAULT_OUT / "quick" if args.quick else DEFAULT_OUT)
    security = None
    tls = (args.tls_ca_file, args.tls_cert, args.tls_key)
    if any(tls):
        if not all(tls) or not args.scheduler:
            raise SweepError("--tls-ca-file, --tls-cert and --tls-key go together, with --scheduler")
        from distributed.security import Security

        security = Security(tls_ca_file=str(args.tls_ca_file), tls_client_cert=str(args.tls_cert),
                            tls_client_key=str(args.tls_key), require_encryption=True)
    report = run_sweep(study, out, args.fmu_dir, scheduler=args.scheduler, workers=args.workers,
                       progress=not args.no_progress, checkpoint_seconds=args.checkpoint_seconds,
                       security=security)
    print(report.summary())
    if report.rows:
        note = ""
        if report.ran == report.total:
            note = (f"This sweep ran all {report.total} scenarios in {report.wall_time:.0f} s "
                    f"on {report.workers} workers.")
        written = aep.write_report(study, report.rows, out, note)
        print(f"sweep: wrote {out / 'runs.parquet'}, {written}")
    return 1 if report.failures else 0


def bench_command(args) -> int:
    from .bench import run_bench

    print(run_bench(load_study(args.study), args.out, args.fmu_dir, args.scenarios))
    return 0


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    try:
        return {"sweep": sweep_command, "bench": bench_command}[args.command](args)
    except (StudyError, SweepError, FileNotFoundError) as e:
        print(f"study: error: {e}", file=sys.stderr)
        return 2

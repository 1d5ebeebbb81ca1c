"""`cargo xtask sweep --bench`: what a sweep costs, measured on this machine.

On the same N scenarios of the study (its full duration, the first seeds of
bins spread over the wind range, every law):

1. the package in a serial loop: per-run overhead of hsspfc_cosim.run
   (validation, loading the FMUs, handing back arrays) against the co-simulation
   itself (initialization and stepping, the run's own `wall_time`), and the same
   through one hsspfc_cosim.Simulator (FMUs loaded once, reset for each run);
2. the sweep on a LocalCluster of 1 and of 2 workers: scenarios/s and the
   scaling, and dask's per-task overhead (worker-seconds per scenario beyond
   the task's own wall time);
3. the same scenarios as a serial loop of the `cosim` binary (one description
   file and one CSV per scenario, read back with numpy), the way a script
   without the package would do it.

Writes bench.md and bench.json in the output folder.
"""

from __future__ import annotations

import json
import os
import subprocess
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any, Dict, List

import numpy as np
import tomli_w

from . import system
from .metrics import row_metrics
from .spec import Scenario, Study, scenarios
from .sweep import ROOT, local_cluster, make_bundle, offered_laws, run_sweep
from .tasks import prefer_memory_temp, unpack


def bench_scenarios(study: Study, build: system.Build, n: int) -> List[Scenario]:
    """n scenarios of the study spread over laws and bins (seed index 0 first)."""
    laws, _ = offered_laws(study, build)
    grid = scenarios(replace(study, laws=tuple(laws)))
    grid.sort(key=lambda s: (s.seed_index, s.v_hub, s.law))
    step = max(1, len(grid) // n) if len(grid) > n else 1
    return grid[::step][:n]


def package_loop(build: system.Build, study: Study, chosen: List[Scenario],
                 reuse: bool = False) -> Dict[str, float]:
    """Serial runs of each scenario: total, co-simulation and overhead times [s].
    `reuse`: through one hsspfc_cosim.Simulator, whose FMUs stay loaded and are reset
    for each run (what the sweep's tasks do), else hsspfc_cosim.run per scenario."""
    import hsspfc_cosim

    description = unpack(make_bundle(build, study))
    prefer_memory_temp()  # as the sweep's tasks do
    if reuse:
        run = hsspfc_cosim.Simulator(description).run
    else:
        def run(parameters, stop):
            return hsspfc_cosim.run(description, parameters, stop=stop)
    total, sim, validate, load, free = [], [], [], [], []
    for s in chosen:
        t = time.perf_counter()
        r = run(system.overrides(build, s), stop=s.duration)
        total.append(time.perf_counter() - t)
        sim.append(r.stats["wall_time"])
        validate.append(r.stats["validate_time"])
        load.append(r.stats["load_time"])
        free.append(r.stats["free_time"])
    total, sim = np.array(total), np.array(sim)
    return {
        "runs": len(chosen),
        "run_total_s": float(total.mean()),
        "cosimulation_s": float(sim.mean()),
        "validate_s": float(np.mean(validate)),
        "load_s": float(np.mean(load)),
        "free_s": float(np.mean(free)),
        "overhead_s": float((total - sim).mean()),
        "overhead_fraction": float((total - sim).sum() / sim.sum()),
        "scenarios_per_s": float(len(chosen) / total.sum()),
    }


def cluster_sweep(build: system.Build, study: Study, chosen: List[Scenario], workers: int) -> Dict[str, float]:
    """The chosen scenarios as a sweep on a fresh LocalCluster of `workers` processes
    (cluster start-up not counted)."""
    from dask.distributed import Client

    keep = {s.key(build.digest) for s in chosen}
    with tempfile.TemporaryDirectory() as out, local_cluster(workers) as cluster, Client(cluster) as client:
        client.run(lambda: __import__("hsspfc_cosim"))  # import once per worker, outside the timing
        t = time.perf_counter()
        report = run_sweep(study, Path(out), build.fmu_dir, client=client, progress=False,
                           checkpoint_seconds=1e9, select=lambda s: s.key(build.digest) in keep)
        elapsed = time.perf_counter() - t
    rows = [r for r in report.rows if r["key"] in keep]
    if not rows:
        raise RuntimeError("the FMUs changed while the benchmark ran (another bundle?): run it again")
    task = float(np.mean([r["wall_time"] for r in rows]))
    return {
        "workers": workers,
        "scenarios": len(rows),
        "elapsed_s": elapsed,
        "compute_s": report.compute_time,
        "scenarios_per_s": len(rows) / elapsed,
        "scenarios_per_s_compute": len(rows) / report.compute_time,
        "task_wall_s": task,
        "dask_overhead_per_task_s": report.compute_time * workers / len(rows) - task,
        "fixed_s": elapsed - report.compute_time,
    }


def binary_loop(build: system.Build, study: Study, chosen: List[Scenario]) -> Dict[str, float]:
    """Serial loop of `target/release/cosim run`: a description with the scenario's
    parameters and a CSV per scenario, read back and reduced to the same row."""
    cosim = ROOT / "target" / "release" / "cosim"
    if not cosim.exists():
        raise FileNotFoundError(f"{cosim} is missing: cargo build --release -p cosim")
    p_base = build.start("wt", "P_base")
    fmu_dir = unpack(make_bundle(build, study)).parent  # the bytes the other measurements run
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, s in enumerate(chosen):
            t = time.perf_counter()
            desc = system.description(build, s.step, s.duration)
            params = system.overrides(build, s)
            for f in desc["fmu"]:
                f["path"] = str(fmu_dir / f["path"])
                f["parameters"] = {**f.get("parameters", {}),
                                   **{k.split(".", 1)[1]: v for k, v in params.items()
                                      if k.split(".", 1)[0] == f["name"]}}
            desc["experiment"]["output"] = f"run{i}.csv"
            path = Path(tmp) / f"run{i}.toml"
            path.write_text(tomli_w.dumps(desc))
            subprocess.run([str(cosim), "run", "--quiet", str(path)], check=True)
            data = np.genfromtxt(Path(tmp) / f"run{i}.csv", delimiter=",", names=True, deletechars="")
            row_metrics({n: data[n] for n in data.dtype.names}, s.transient, p_base)
            times.append(time.perf_counter() - t)
    return {"runs": len(chosen), "run_total_s": float(np.mean(times)),
            "scenarios_per_s": float(len(chosen) / np.sum(times))}


def run_bench(study: Study, out: Path, fmu_dir: Path, n: int = 24) -> str:
    build = system.load_build(Path(fmu_dir))
    chosen = bench_scenarios(study, build, n)
    result: Dict[str, Any] = {"study": study.name, "duration_s": study.duration, "build": build.digest,
                              "cores": os.cpu_count(), "load_average_before": os.getloadavg()}
    result["package"] = package_loop(build, study, chosen)
    result["package_reused"] = package_loop(build, study, chosen, reuse=True)
    result["dask"] = [cluster_sweep(build, study, chosen, w) for w in (1, 2)]
    result["binary"] = binary_loop(build, study, chosen)
    result["load_average_after"] = os.getloadavg()
    d1, d2 = result["dask"]
    result["scaling_2_over_1"] = d2["scenarios_per_s"] / d1["scenarios_per_s"]
    result["scaling_2_over_1_compute"] = d2["scenarios_per_s_compute"] / d1["scenarios_per_s_compute"]
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench.json").write_text(json.dumps(result, indent=2) + "\n")
    text = bench_markdown(result, len(chosen))
    (out / "bench.md").write_text(text)
    return text


def bench_markdown(r: Dict[str, Any], n: int) -> str:
    p, b = r["package"], r["binary"]
    lines = [
        f"# Sweep benchmark: {n} scenarios of `{r['study']}`, {r['duration_s']:g} s each",
        "",
        "Written by `cargo xtask sweep --bench` (study/bench.py) on this machine "
        f"({r['cores']} cores; load average {r['load_average_before'][0]:.1f} before, "
        f"{r['load_average_after'][0]:.1f} after: other jobs share the cores).",
        "",
        "| how | scenarios/s, whole sweep | scenarios/s, tasks only |",
        "|---|---|---|",
        f"| package, serial loop in one process (`hsspfc_cosim.run`) | {p['scenarios_per_s']:.2f} | |",
        f"| package, serial loop through one `Simulator` | {r['package_reused']['scenarios_per_s']:.2f} | |",
    ]
    for d in r["dask"]:
        lines.append(f"| dask LocalCluster, {d['workers']} worker(s) | {d['scenarios_per_s']:.2f} | "
                     f"{d['scenarios_per_s_compute']:.2f} |")
    lines += [
        f"| `cosim` binary, serial loop (description + CSV per run) | {b['scenarios_per_s']:.2f} | |",
        "",
        f"- scaling from 1 to 2 workers: **{r['scaling_2_over_1']:.2f}x** for the whole sweep, "
        f"**{r['scaling_2_over_1_compute']:.2f}x** from the first task to the last result "
        "(the second figure leaves out the cluster start and the once-per-sweep costs); a task itself took "
        f"{r['dask'][1]['task_wall_s'] / r['dask'][0]['task_wall_s']:.2f}x as long with 2 workers as with 1 "
        "(above 1: the two cores were not both free for them)",
        f"- package per-run overhead: {1e3 * p['overhead_s']:.1f} ms against {1e3 * p['cosimulation_s']:.1f} ms of "
        f"co-simulation (initialization and stepping), **{100 * p['overhead_fraction']:.1f} %**; of it validation "
        f"{1e3 * p['validate_s']:.1f} ms and loading the four FMUs (archive extraction, library load, "
        f"instantiation) {1e3 * p['load_s']:.1f} ms, freeing them (instances, libraries, extracted folders) "
        f"{1e3 * p['free_s']:.1f} ms, the rest the arrays and the call",
        f"- through one `hsspfc_cosim.Simulator` (FMUs loaded once and reset for each run, what the "
        f"sweep's tasks do): **{100 * r['package_reused']['overhead_fraction']:.1f} %**, "
        f"{1e3 * r['package_reused']['overhead_s']:.1f} ms against "
        f"{1e3 * r['package_reused']['cosimulation_s']:.1f} ms",
    ]
    for d in r["dask"]:
        lines.append(f"- dask with {d['workers']} worker(s): {1e3 * d['dask_overhead_per_task_s']:.1f} ms of "
                     f"overhead per task (worker-seconds from the first submission to the last result, "
                     f"beyond the tasks' own wall time) against a task of {1e3 * d['task_wall_s']:.1f} ms "
                     f"(run and metrics); once per sweep {d['fixed_s']:.2f} s (the build's hash, the FMUs "
                     f"repacked and sent to the workers, runs.parquet)")
    return "\n".join(lines) + "\n"

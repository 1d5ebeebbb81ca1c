"""The Rust master as a Python package (hsspfc_cosim) and the study sweep on dask.

- the package's signals are bit-for-bit the `cosim` binary's CSV;
- a toy study gives the same rows on a LocalCluster and on a scheduler with two
  workers started here on 127.0.0.1 (which get the study package by upload);
- an interrupted sweep resumes with only the missing scenarios;
- a worker killed mid-sweep costs nothing but a rerun of its task;
- AEP and the gain's confidence interval against a hand computation;
- study files with mistakes are refused with the file and the key.
"""

import math
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import tomli_w

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
FMU_DIR = ROOT / "target" / "fmu"
COSIM = ROOT / "target" / "release" / "cosim"

hsspfc_cosim = pytest.importorskip("hsspfc_cosim", reason="cargo xtask test installs crates/cosim_py")
pytest.importorskip("distributed")

from study import aep, system  # noqa: E402
from study.spec import StudyError, load_study, parse_study, scenarios  # noqa: E402
from study.sweep import LOCK, RUNS, local_cluster, read_rows, run_sweep  # noqa: E402

#: Columns that measure the machine, not the scenario.
TIMING = {"wall_time", "sim_wall_time"}

pytestmark = pytest.mark.skipif(
    not all((FMU_DIR / f"{m}.fmu").exists() for m in system.FMUS.values()),
    reason="the FMUs are not built (cargo xtask bundle)")


def toy_study(**changes):
    """Two bins x two seeds x two laws x 20 s: a sweep of eight short runs."""
    data = {
        "study": {"name": "toy", "seed": 7},
        "wind": {"v_in": 6.0, "v_out": 10.0, "bin_width": 4.0, "seeds_per_bin": 2, "turbulence_class": "B"},
        "run": {"duration": 20.0, "transient": 5.0, "step": 0.01},
        "law": [{"name": "ISC", "law": 1}, {"name": "HSSPFC", "law": 2}],
        "aep": {"reference": "HSSPFC", "classes": {"I": 10.0, "III": 7.5}},
    }
    for table, values in changes.items():
        data[table] = {**data[table], **values} if isinstance(values, dict) else values
    return data


@pytest.fixture(scope="module")
def study():
    return parse_study(toy_study(), "<toy>")


def without_timing(rows):
    return [{k: v for k, v in r.items() if k not in TIMING} for r in rows]


def same_rows(a, b):
    """Equal rows, NaN equal to NaN (a metric the build does not record)."""
    a, b = without_timing(a), without_timing(b)
    assert [r["key"] for r in a] == [r["key"] for r in b]
    for ra, rb in zip(a, b):
        for k in ra:
            x, y = ra[k], rb[k]
            assert (x == y) or (isinstance(x, float) and math.isnan(x) and math.isnan(y)), (k, x, y)


@pytest.fixture(scope="module")
def reference(study, tmp_path_factory):
    """The toy study on a LocalCluster of two workers."""
    out = tmp_path_factory.mktemp("local")
    report = run_sweep(study, out, FMU_DIR, workers=2, progress=False)
    assert not report.failures, report.summary()
    assert report.ran == report.total == 8
    return report.rows


# --- the package -----------------------------------------------------------------------

def test_package_signals_are_the_binarys_csv_bit_for_bit(tmp_path, study):
    build = system.load_build(FMU_DIR)
    s = scenarios(study)[3]
    params = system.overrides(build, s)
    desc = system.description(build, 0.01, 15.0)
    for f in desc["fmu"]:
        f["path"] = str(FMU_DIR / f["path"])
    (tmp_path / "plain.toml").write_text(tomli_w.dumps(desc))
    for f in desc["fmu"]:
        f["parameters"] = {**f.get("parameters", {}),
                           **{k.split(".")[1]: v for k, v in params.items() if k.startswith(f["name"] + ".")}}
    desc["experiment"]["output"] = "run.csv"
    (tmp_path / "baked.toml").write_text(tomli_w.dumps(desc))
    subprocess.run([str(COSIM), "run", "--quiet", str(tmp_path / "baked.toml")], check=True)
    header = (tmp_path / "run.csv").read_text().splitlines()[0].split(",")
    csv = np.loadtxt(tmp_path / "run.csv", delimiter=",", skiprows=1)

    result = hsspfc_cosim.run(tmp_path / "plain.toml", params, stop=15.0)
    assert list(result.signals) == header
    for j, name in enumerate(header):
        got = result.signals[name]
        assert got.dtype == np.float64
        assert np.array_equal(got.view(np.uint64), csv[:, j].view(np.uint64)), name
    assert result.stats["steps"] == 1500
    assert result.stats["do_steps"] == 1500 * 4
    assert 0 < result.stats["wall_time"] and result.stats["real_time_factor"] > 1


def test_a_simulator_reused_over_scenarios_gives_each_run_bit_for_bit(tmp_path, study):
    """One Simulator (FMUs loaded once, fmi2Reset between runs) over scenarios of other
    winds, seeds and laws, back to the first: each equals a fresh hsspfc_cosim.run."""
    build = system.load_build(FMU_DIR)
    desc = system.description(build, 0.01, 15.0)
    for f in desc["fmu"]:
        f["path"] = str(FMU_DIR / f["path"])
    (tmp_path / "plain.toml").write_text(tomli_w.dumps(desc))
    chosen = scenarios(study)
    chosen = chosen[:3] + chosen[:1]
    sim = hsspfc_cosim.Simulator(tmp_path / "plain.toml")
    loads = []
    for s in chosen:
        params = system.overrides(build, s)
        fresh = hsspfc_cosim.run(tmp_path / "plain.toml", params, stop=15.0)
        reused = sim.run(params, stop=15.0)
        assert list(reused.signals) == list(fresh.signals)
        for name, x in fresh.signals.items():
            assert np.array_equal(x.view(np.uint64), reused.signals[name].view(np.uint64)), (s, name)
        loads.append(reused.stats["load_time"])
    # The FMUs were loaded by the first run only.
    assert max(loads[1:]) < 0.2 * loads[0], loads
    # A mistake in the overrides is refused, and the simulator still runs afterwards.
    with pytest.raises(ValueError):
        sim.run({"nosuch.x": 1.0})
    assert np.array_equal(sim.run(system.overrides(build, chosen[0]), stop=15.0).signals["time"],
                          fresh.signals["time"])


def test_package_reports_every_problem_of_the_overrides(tmp_path):
    build = system.load_build(FMU_DIR)
    desc = system.description(build, 0.01, 10.0)
    for f in desc["fmu"]:
        f["path"] = str(FMU_DIR / f["path"])
    (tmp_path / "d.toml").write_text(tomli_w.dumps(desc))
    with pytest.raises(ValueError) as e:
        hsspfc_cosim.run(tmp_path / "d.toml", {"wind.V_hb": 8.0, "pfc.law": 1.5, "grid.P_e": 1.0}, stop=10.005)
    msg = str(e.value)
    assert "4 problem(s)" in msg
    assert 'override "wind.V_hb"' in msg and '"V_hub"' in msg
    assert 'override "pfc.law"' in msg and "Integer" in msg
    assert 'override "grid.P_e"' in msg and "not a settable parameter" in msg
    assert "override stop" in msg
    with pytest.raises(TypeError):
        hsspfc_cosim.run(tmp_path / "d.toml", {"wind.V_hub": [8.0]})


def test_package_releases_the_interpreter_while_stepping(tmp_path):
    """A Python thread keeps running while another thread is inside run()."""
    import threading

    build = system.load_build(FMU_DIR)
    desc = system.description(build, 0.01, 120.0)
    for f in desc["fmu"]:
        f["path"] = str(FMU_DIR / f["path"])
    (tmp_path / "d.toml").write_text(tomli_w.dumps(desc))
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=tick)
    t.start()
    started = time.perf_counter()
    r = hsspfc_cosim.run(tmp_path / "d.toml")
    ended = time.perf_counter()
    done.set()
    t.join()
    inside = [x for x in ticks if started < x < ended]
    assert r.stats["wall_time"] > 0.02
    assert len(inside) >= 5, "the ticking thread was blocked during run()"


# --- the sweep -------------------------------------------------------------------------

def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for_workers(address, n, timeout=60):
    from dask.distributed import Client

    with Client(address, timeout=timeout) as c:
        c.wait_for_workers(n, timeout=timeout)


def test_scheduler_with_two_workers_gives_the_local_rows(study, reference, tmp_path):
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--port", str(port), "--no-dashboard"], cwd=tmp_path, env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for i in range(2):
            # No PYTHONPATH and another folder: the workers get `study` by upload.
            wdir = tmp_path / f"w{i}"
            wdir.mkdir()
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
                 "--no-dashboard", "--local-directory", str(wdir)], cwd=wdir, env=env,
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        wait_for_workers(address, 2)
        report = run_sweep(study, tmp_path / "out", FMU_DIR, scheduler=address, progress=False)
        assert not report.failures, report.summary()
        assert report.workers == 2
        same_rows(report.rows, reference)
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


def test_interrupted_sweep_resumes_with_the_missing_scenarios(study, reference, tmp_path):
    seen = []

    def interrupt_after_three(row):
        seen.append(row)
        if len(seen) == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(study, tmp_path, FMU_DIR, workers=1, progress=False, checkpoint_seconds=0.0,
                  on_result=interrupt_after_three)
    kept = read_rows(tmp_path / RUNS)
    assert len(kept) == 3
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([RUNS, LOCK]), "a temporary file was left behind"

    report = run_sweep(study, tmp_path, FMU_DIR, workers=2, progress=False)
    assert (report.skipped, report.ran) == (3, 5)
    same_rows(report.rows, reference)
    again = run_sweep(study, tmp_path, FMU_DIR, progress=False)
    assert (again.skipped, again.ran) == (8, 0)


def test_a_changed_build_is_not_resumed_from(study, reference, tmp_path):
    """The key hashes the FMU bytes: rows of another build are not taken for this one's."""
    build = system.load_build(FMU_DIR)
    s = scenarios(study)[0]
    assert s.key(build.digest) != s.key("another-build")
    assert s.key(build.digest) in {r["key"] for r in reference}


def test_a_worker_killed_mid_sweep_costs_only_its_task(tmp_path):
    from dask.distributed import Client

    longer = parse_study(toy_study(run={"duration": 120.0, "transient": 5.0, "step": 0.01}), "<toy-long>")
    with local_cluster(2) as cluster, Client(cluster) as client:
        pids = client.run(os.getpid)
        victim = sorted(pids.values())[0]
        killed = []

        def kill_one_worker(row):
            if not killed:
                os.kill(victim, signal.SIGKILL)
                killed.append(victim)

        report = run_sweep(longer, tmp_path, FMU_DIR, client=client, progress=False, on_result=kill_one_worker)
        assert killed
        assert not report.failures, report.summary()
        assert report.ran == report.total == 8
        client.wait_for_workers(2, timeout=60)  # the nanny started a new worker
    rows = read_rows(tmp_path / RUNS)
    assert len(rows) == 8 and len({r["key"] for r in rows}) == 8
    # A lone rerun of one scenario gives the very row the sweep recorded.
    alone = run_sweep(parse_study(toy_study(run={"duration": 120.0, "transient": 5.0, "step": 0.01},
                                            law=[{"name": "ISC", "law": 1}],
                                            aep={"reference": "ISC"}), "<toy-long>"),
                      tmp_path / "alone", FMU_DIR, workers=1, progress=False)
    by_key = {r["key"]: r for r in rows}
    same_rows(alone.rows, [by_key[r["key"]] for r in alone.rows])


# --- the answer ------------------------------------------------------------------------

def test_aep_and_its_confidence_interval_against_a_hand_computation(tmp_path):
    study = parse_study(toy_study(), "<toy>")  # bins 6 and 10 m/s, width 4 m/s
    power = {  # (law, V_hub, seed index) -> mean P_e [W]
        ("ISC", 6.0, 0): 100e3, ("ISC", 6.0, 1): 120e3, ("ISC", 10.0, 0): 400e3, ("ISC", 10.0, 1): 440e3,
        ("HSSPFC", 6.0, 0): 105e3, ("HSSPFC", 6.0, 1): 121e3, ("HSSPFC", 10.0, 0): 410e3,
        ("HSSPFC", 10.0, 1): 440e3,
    }
    nan = float("nan")
    rows = [dict(law=law, v_hub=v, seed_index=k, p_e_mean=p, storage_energy_range_kwh=1.0 + k,
                 upfc_peak_delivery=0.1, upfc_peak_absorption=0.2, static_margin_min=0.9,
                 synchronism_lost=False, wall_time=0.1, time_saturated=0.0,
                 **{c: nan for c in ("time_at_torque_max", "time_at_power_limit", "time_at_torque_rate_limit",
                                     "time_at_pitch_rate_limit", "time_at_pitch_max", "time_zero_power")})
            for (law, v, k), p in power.items()]

    def prob(lo, hi, v_ave):  # Rayleigh, by hand
        return math.exp(-math.pi / 4 * (lo / v_ave) ** 2) - math.exp(-math.pi / 4 * (hi / v_ave) ** 2)

    def aep_mwh(p6, p10, v_ave):
        return 8760 * (p6 * prob(4, 8, v_ave) + p10 * prob(8, 12, v_ave)) / 1e6

    r = aep.Rows(rows, study)
    isc_class_i = aep_mwh(110e3, 420e3, 10.0)
    assert r.aep("ISC", 10.0) == pytest.approx(isc_class_i, rel=1e-12)
    g = [aep_mwh(105e3, 410e3, 7.5) / aep_mwh(100e3, 400e3, 7.5) - 1,
         aep_mwh(121e3, 440e3, 7.5) / aep_mwh(120e3, 440e3, 7.5) - 1]
    mean, half = r.aep_gain("HSSPFC", "ISC", 7.5)
    assert mean == pytest.approx((g[0] + g[1]) / 2, rel=1e-12)
    # Student t, 1 degree of freedom, 97.5 %: 12.7062; s/sqrt(2) = |g0 - g1| / 2
    assert half == pytest.approx(12.7062047 * abs(g[0] - g[1]) / 2, rel=1e-6)

    aep.write_report(study, rows, tmp_path)
    table = (tmp_path / "aep_by_class.csv").read_text().splitlines()
    assert table[0].startswith("law,iec_class,v_ave_m_s,aep_mwh")
    isc_i = next(line for line in table if line.startswith("ISC,I,"))
    assert float(isc_i.split(",")[3]) == pytest.approx(isc_class_i, rel=1e-9)
    for name in ("aep.md", "power_curve.png", "power_curve.csv", "gain_vs_wind.png", "gain_vs_wind.csv",
                 "storage_distribution.png", "storage_distribution.csv"):
        assert (tmp_path / name).stat().st_size > 0, name
    md = (tmp_path / "aep.md").read_text()
    assert f"| ISC | {isc_class_i:,.1f} |" in md


@pytest.mark.parametrize("change, message", [
    (dict(wind={"seeds_per_bin": 0}), "[wind] seeds_per_bin: must be positive"),
    (dict(wind={"turbulence_class": "D"}), "[wind] turbulence_class: must be one of A, B, C"),
    (dict(wind={"bin_width": 3.0}), "[wind] bin_width: 10.0 - 6.0 m/s is not a whole number of bins"),
    (dict(run={"duration": 20.0, "transient": 25.0, "step": 0.01}), "[run] transient: must lie in [0, duration"),
    (dict(run={"duration": 20.0, "transient": 5.0, "step": 0.03}), "[run] step: duration 20.0 s is not a whole"),
    (dict(aep={"reference": "PID"}), "[aep] reference: 'PID' is not a [[law]] name"),
    (dict(law=[{"name": "ISC", "law": 1}, {"name": "ISC", "law": 2}]), "[[law] #2] name: duplicate"),
    (dict(law=[{"name": "ISC", "law": "one"}]), "[[law] #1] law: must be int"),
    (dict(study={"name": "toy", "seed": 7, "colour": "red"}), "[study] colour: unknown key"),
])
def test_study_file_mistakes_are_refused_with_file_and_key(change, message):
    with pytest.raises(StudyError) as e:
        parse_study(toy_study(**change), "study/bad.toml")
    assert str(e.value).startswith("study/bad.toml: ")
    assert message in str(e.value)


def test_the_default_study_is_dlc12():
    s = load_study(ROOT / "study" / "dlc12.toml")
    assert s.v_hub == tuple(float(v) for v in range(3, 26))
    assert s.seeds_per_bin == 6 and s.i_ref in (0.16, 0.14)
    assert {x.name for x in s.laws} >= {"ISC", "HSSPFC", "HSSPFC non-adaptive"}
    q = load_study(ROOT / "study" / "dlc12.toml", quick=True)
    assert len(scenarios(q)) * q.duration <= 8 * 60


def test_failures_are_summarized_with_their_scenario_and_not_kept(tmp_path):
    """A scenario the FMUs refuse (a negative time constant) fails after its retries;
    the others are kept, and the summary names the failed ones."""
    study = parse_study(toy_study(law=[{"name": "ISC", "law": 1},
                                       {"name": "broken", "law": 2, "parameters": {"tau_v": -1.0}}],
                                  aep={"reference": "ISC"}), "<toy-broken>")
    report = run_sweep(study, tmp_path, FMU_DIR, workers=2, progress=False)
    assert report.ran == 4 and len(report.failures) == 4
    assert all(f.scenario.law == "broken" for f in report.failures)
    summary = report.summary()
    assert "4 failed" in summary
    assert "law 'broken', V_hub 6.0 m/s, seed #0" in summary and "RuntimeError" in summary
    assert {r["law"] for r in read_rows(tmp_path / RUNS)} == {"ISC"}
    again = run_sweep(study, tmp_path, FMU_DIR, workers=1, progress=False)
    assert (again.skipped, again.ran, len(again.failures)) == (4, 0, 4)


def test_quick_table_mistakes_are_refused():
    with pytest.raises(StudyError, match=r"\[quick\] laws: 'PID' is not a \[\[law\]\] name"):
        parse_study({**toy_study(), "quick": {"laws": ["PID"]}}, "study/bad.toml", quick=True)
    with pytest.raises(StudyError, match=r"\[quick\] seeds_per_bin: must be positive"):
        parse_study({**toy_study(), "quick": {"seeds_per_bin": 0}}, "study/bad.toml", quick=True)
    with pytest.raises(StudyError, match="--quick needs a \\[quick\\] table"):
        parse_study(toy_study(), "study/bad.toml", quick=True)

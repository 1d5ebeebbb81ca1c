"""Hardening, round three (issue 23): the sweep and the Python package never give wrong
rows, lose rows, hang or leak.

Each test is named after the case it covers and fails on the code before the fix:
- the sweep's bundle cache is keyed on what shapes a run, private (mkdtemp, 0700) and
  never taken from a folder planted by name;
- rows carry a schema version, and a resume runs rows of another schema again;
- one sweep per output folder; an earlier sweep's stale temporaries are removed;
- the embedded cluster speaks TLS: a client without its credentials is refused;
- study files: only regular files, size-capped, UTF-8 with a line number; the grid size
  and the run length are refused up front; the CLI's options are checked;
- extraction folders are removed at the end of a sweep.
"""

import math
import os
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
FMU_DIR = ROOT / "target" / "fmu"

from study import cli, system, tasks  # noqa: E402
from study.spec import MAX_SCENARIOS, StudyError, load_study, parse_study  # noqa: E402

needs_fmus = pytest.mark.skipif(
    not all((FMU_DIR / f"{m}.fmu").exists() for m in system.FMUS.values()),
    reason="the FMUs are not built (cargo xtask bundle)")


def toy_study(**changes):
    """One law, one bin, one seed, 10 s: a sweep of one short run."""
    data = {
        "study": {"name": "toy3", "seed": 7},
        "wind": {"v_in": 8.0, "v_out": 8.0, "bin_width": 1.0, "seeds_per_bin": 1, "turbulence_class": "B"},
        "run": {"duration": 10.0, "transient": 2.0, "step": 0.01},
        "law": [{"name": "ISC", "law": 1}],
        "aep": {"reference": "ISC", "classes": {"I": 10.0}},
    }
    for table, values in changes.items():
        data[table] = {**data[table], **values} if isinstance(values, dict) else values
    return data


def toml_text(data) -> str:
    import tomli_w

    return tomli_w.dumps(data)


# --- 1 and 6: the bundle cache -----------------------------------------------------------
def test_bundles_of_one_build_with_other_descriptions_are_unpacked_apart():
    """Case 1: a study at another step (same FMUs) must not reuse the first description."""
    a = tasks.Bundle("samebuild", {"X.fmu": b"fmu bytes"}, "# step 0.01\n")
    b = tasks.Bundle("samebuild", {"X.fmu": b"fmu bytes"}, "# step 0.05\n")
    try:
        da, db = tasks.unpack(a), tasks.unpack(b)
        assert da != db
        assert da.read_text() == a.description and db.read_text() == b.description
        assert tasks.unpack(a) == da  # reused while intact
    finally:
        tasks.cleanup()


def test_a_folder_planted_under_the_old_predictable_name_is_not_used():
    """Case 6: another user's `hsspfc-sweep-<digest>-<format>` folder is ignored; the
    bundle goes to a private folder (mode 0700, unpredictable name)."""
    bundle = tasks.Bundle("planted0digest", {"X.fmu": b"the real FMU"}, "# real\n")
    planted = Path(tempfile.gettempdir()) / f"hsspfc-sweep-{bundle.digest}-{tasks.BUNDLE_FORMAT}"
    planted.mkdir(exist_ok=True)
    (planted / "description.toml").write_text("# planted\n")
    try:
        d = tasks.unpack(bundle)
        assert d.parent != planted and d.read_text() == "# real\n"
        assert (d.parent / "X.fmu").read_bytes() == b"the real FMU"
        assert d.parent.stat().st_mode & 0o777 == 0o700
    finally:
        tasks.cleanup()
        (planted / "description.toml").unlink()
        planted.rmdir()


def test_a_changed_unpacked_file_is_unpacked_again():
    bundle = tasks.Bundle("changeddigest", {"X.fmu": b"original"}, "# d\n")
    try:
        d = tasks.unpack(bundle)
        (d.parent / "X.fmu").write_bytes(b"tampered")
        again = tasks.unpack(bundle)
        assert (again.parent / "X.fmu").read_bytes() == b"original"
        assert not d.parent.exists() or d.parent == again.parent
    finally:
        tasks.cleanup()
    assert not again.parent.exists(), "cleanup leaves the unpacked folder"


def test_bundle_folders_of_dead_workers_are_removed(tmp_path):
    """Case 11: a SIGKILLed worker's unpacked bundle goes with the next unpack."""
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f"{tasks.BUNDLE_PREFIX}stale"
    stale.mkdir(mode=0o700)
    (stale / tasks.OWNER).write_text(f"{dead.pid}\n")
    alive = tmp_path / f"{tasks.BUNDLE_PREFIX}alive"
    alive.mkdir(mode=0o700)
    (alive / tasks.OWNER).write_text(f"{os.getppid()}\n")
    assert tasks.remove_stale_bundles(tmp_path) == [stale]
    assert not stale.exists() and alive.exists()


# --- 3, 4, 11: rows, the output folder, leftovers ----------------------------------------
@needs_fmus
def test_rows_carry_a_schema_and_older_rows_are_run_again(tmp_path, capfd):
    import pyarrow as pa
    import pyarrow.parquet as pq

    from study.sweep import ROW_SCHEMA, RUNS, read_rows, run_sweep

    study = parse_study(toy_study(), "<toy3>")
    first = run_sweep(study, tmp_path, FMU_DIR, workers=1, progress=False)
    assert first.ran == 1 and first.rows[0]["schema"] == ROW_SCHEMA
    # The same row as a sweep before the schema column wrote it: it must not be resumed.
    old = [{k: v for k, v in r.items() if k != "schema"} for r in read_rows(tmp_path / RUNS)]
    pq.write_table(pa.Table.from_pylist(old), tmp_path / RUNS)
    capfd.readouterr()
    again = run_sweep(study, tmp_path, FMU_DIR, workers=1, progress=False)
    assert (again.skipped, again.ran) == (0, 1)
    assert "of another row schema" in capfd.readouterr().err
    rows = read_rows(tmp_path / RUNS)
    assert len(rows) == 1 and rows[0]["schema"] == ROW_SCHEMA


def test_a_second_sweep_into_the_same_folder_is_refused(tmp_path):
    """Case 4: while one sweep holds the output folder, another is refused by name."""
    from study.sweep import SweepError, OutputLock, run_sweep

    study = parse_study(toy_study(), "<toy3>")
    with OutputLock(tmp_path):
        with pytest.raises(SweepError, match="another sweep .pid %d. is writing to this folder" % os.getpid()):
            run_sweep(study, tmp_path, FMU_DIR, workers=1, progress=False)
    with OutputLock(tmp_path):  # released: a later sweep gets it
        pass


def test_stale_temporaries_of_a_killed_sweep_are_removed(tmp_path):
    from study.sweep import OutputLock, RUNS

    stale = tmp_path / f".{RUNS}.4242.tmp"
    stale.write_bytes(b"half a parquet file")
    with OutputLock(tmp_path):
        assert not stale.exists()


@needs_fmus
def test_a_sweep_leaves_no_extraction_or_bundle_folder(tmp_path, monkeypatch):
    """Case 11: the workers' Simulators (extracted FMUs) and unpacked bundles go at the end."""
    from study.sweep import run_sweep

    temp = tmp_path / "tmp"
    temp.mkdir()
    monkeypatch.setenv("TMPDIR", str(temp))  # the worker processes inherit it
    study = parse_study(toy_study(wind={"seeds_per_bin": 2}), "<toy3>")
    report = run_sweep(study, tmp_path / "out", FMU_DIR, workers=2, progress=False)
    assert report.ran == 2, report.summary()
    assert sorted(p.name for p in temp.iterdir()) == []


# --- 6b: TLS ---------------------------------------------------------------------------------
def test_the_embedded_cluster_refuses_a_client_without_credentials():
    from dask.distributed import Client

    from study.sweep import local_cluster

    with local_cluster(1) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tls://127.0.0.1:"), address
        with Client(cluster, timeout="20s") as client:  # the cluster's own credentials
            assert client.submit(sum, [1, 2]).result() == 3
        for plain in (address, "tcp://" + address.split("://", 1)[1]):
            with pytest.raises((OSError, TypeError, ValueError)):
                Client(plain, timeout="3s")


# --- 10 and 12: study files and options ------------------------------------------------------
def test_a_huge_grid_is_refused_before_it_is_built():
    with pytest.raises(StudyError, match=f"more than a study may have .MAX_SCENARIOS = {MAX_SCENARIOS}"):
        parse_study(toy_study(wind={"seeds_per_bin": 10 ** 9}), "study/big.toml")
    with pytest.raises(StudyError, match="bins, more than a study may have"):
        parse_study(toy_study(wind={"v_in": 3.0, "v_out": 25.0, "bin_width": 1.1e-5}), "study/big.toml")


@pytest.mark.parametrize("quick, message", [
    ({"duration": math.inf}, r"\[quick\] duration: must be positive, got inf"),
    ({"duration": -1.0}, r"\[quick\] duration: must be positive"),
    ({"v_hub": [math.nan]}, r"\[quick\] v_hub: must be a list of"),
])
def test_quick_durations_and_speeds_out_of_range_are_named(quick, message):
    with pytest.raises(StudyError, match=message):
        parse_study({**toy_study(), "quick": quick}, "study/q.toml", quick=True)


def test_a_duration_every_scenario_would_fail_on_is_refused_up_front():
    with pytest.raises(StudyError, match=r"\[run\] duration: .* more than the master runs .MAX_STEPS"):
        parse_study(toy_study(run={"duration": 1e8, "transient": 1.0, "step": 0.01}), "study/long.toml")


@needs_fmus
def test_a_run_too_long_to_record_is_refused_before_the_cluster_starts(tmp_path):
    from study.sweep import SweepError, run_sweep

    study = parse_study(toy_study(run={"duration": 5e6, "transient": 1.0, "step": 0.01}), "study/long.toml")
    with pytest.raises(SweepError, match="MAX_TABLE_BYTES"):
        run_sweep(study, tmp_path, FMU_DIR, workers=1, progress=False)


def test_a_study_file_that_is_not_utf8_is_named_with_its_line(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(toml_text(toy_study()).replace("toy3", "toy\xe9").encode("latin-1"))
    line = 1 + path.read_bytes().split(b"\xe9")[0].count(b"\n")
    with pytest.raises(StudyError, match=f"line {line}: the study file is not UTF-8 .byte 0xe9"):
        load_study(path)


def test_a_fifo_or_a_device_as_study_file_is_refused_without_blocking(tmp_path):
    """Case 7/8 for study files: in a child, so that a hang fails the test, not the suite."""
    fifo = tmp_path / "study.fifo"
    os.mkfifo(fifo)
    code = textwrap.dedent(f"""
        import sys; sys.path.insert(0, {str(ROOT)!r})
        from study.spec import StudyError, load_study
        for path in ({str(fifo)!r}, "/dev/zero"):
            try:
                load_study(path)
            except StudyError as e:
                print(e)
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=30)
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines() == [f"{fifo}: the study file is not a regular file",
                                       "/dev/zero: the study file is not a regular file"]


def test_an_oversized_study_file_is_refused(tmp_path):
    path = tmp_path / "big.toml"
    with open(path, "wb") as f:
        f.truncate(17 * 1024 * 1024)
    with pytest.raises(StudyError, match="more than 16777216"):
        load_study(path)


@pytest.mark.parametrize("option", [
    ["--checkpoint-seconds", "nan"], ["--checkpoint-seconds", "inf"], ["--checkpoint-seconds", "-1"],
    ["--workers", "-1"], ["--workers", "0"],
])
def test_sweep_options_out_of_range_are_refused_by_name(option, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["sweep", *option])
    assert e.value.code == 2
    assert f"argument {option[0]}: must be" in capsys.readouterr().err


def test_the_library_refuses_the_same_options(tmp_path):
    from study.sweep import SweepError, run_sweep

    study = parse_study(toy_study(), "<toy3>")
    for kwargs in ({"checkpoint_seconds": math.nan}, {"checkpoint_seconds": -1.0}, {"workers": -1}):
        with pytest.raises(SweepError):
            run_sweep(study, tmp_path, FMU_DIR, progress=False, **kwargs)


@needs_fmus
def test_an_out_that_is_a_file_or_a_runs_file_that_is_a_folder_is_named(tmp_path, capsys):
    study_file = tmp_path / "s.toml"
    study_file.write_text(toml_text(toy_study()))
    afile = tmp_path / "afile"
    afile.write_text("")
    assert cli.main(["sweep", "--study", str(study_file), "--out", str(afile), "--no-progress"]) == 2
    assert f"study: error: {afile}: the output folder is a file" in capsys.readouterr().err
    out = tmp_path / "out"
    (out / "runs.parquet").mkdir(parents=True)
    assert cli.main(["sweep", "--study", str(study_file), "--out", str(out), "--no-progress"]) == 2
    assert f"study: error: {out / 'runs.parquet'}: is a folder, not a runs file" in capsys.readouterr().err


# --- the Python package: 2, 7-9, 13, 14 and the scripting API of issue 22 -------------------
hsspfc_cosim = pytest.importorskip("hsspfc_cosim", reason="cargo xtask test installs crates/cosim_py")


def gain_description(path="target/fmu/Gain.fmu", **experiment):
    return {
        "experiment": {"stop": 0.05, "step": 0.01, **experiment},
        "fmu": [{"name": "g", "path": str(path)}],
        "record": {"signals": ["g.y"]},
    }


def wind_description(stop=1.0, **parameters):
    return {
        "experiment": {"stop": stop, "step": 0.01},
        "fmu": [{"name": "wind", "path": str(FMU_DIR / "TurbulentWind.fmu"), "parameters": parameters},
                {"name": "g", "path": str(FMU_DIR / "Gain.fmu")}],
        "connection": [{"from": "wind.v", "to": "g.u", "gain": 1.0}],
        "record": {"signals": ["wind.v", "g.y"]},
    }


@needs_fmus
def test_the_fmus_reason_is_in_the_exception_and_in_logging(caplog):
    """Case 14 (and issue 22, 3): the FMU's own message, not only the status."""
    import logging

    with caplog.at_level(logging.INFO, logger="hsspfc_cosim"):
        with pytest.raises(RuntimeError) as e:
            hsspfc_cosim.run(wind_description(), {"wind.V_hub": -1.0})
    text = str(e.value)
    assert "fmi2Set* (parameter)" in text and "fmi2Error" in text
    assert "wind: [logStatusError] fmi2SetReal: V_hub = -1 is below its minimum 0 m/s" in text
    records = [r for r in caplog.records if r.name == "hsspfc_cosim.fmu.wind"]
    assert records and records[0].levelno == logging.ERROR
    assert "V_hub = -1 is below its minimum 0 m/s" in records[0].getMessage()


@needs_fmus
def test_numpy_scalars_and_0d_arrays_are_accepted_as_overrides():
    """Case 13: np.int64, np.float32, np.bool_, 0-d arrays as their Python values."""
    import numpy as np

    plain = hsspfc_cosim.run(wind_description(), {"wind.V_hub": 8.0, "wind.seed": 3, "g.k": 0.5})
    numpy = hsspfc_cosim.run(wind_description(), {"wind.V_hub": np.float32(8.0), "wind.seed": np.int64(3),
                                                  "g.k": np.array(0.5)})
    for k in plain.signals:
        assert np.array_equal(plain.signals[k], numpy.signals[k]), k
    with pytest.raises(TypeError, match="must be a scalar, not a numpy array of shape"):
        hsspfc_cosim.run(wind_description(), {"g.k": np.array([0.5, 1.0])})
    b = np.bool_(True)
    grid = {"experiment": {"stop": 0.02, "step": 0.01},
            "fmu": [{"name": "grid", "path": str(FMU_DIR / "OmibUpfc.fmu")}],
            "record": {"signals": ["grid.delta"]}}
    assert hsspfc_cosim.run(grid, {"grid.feedforward": b}).stats["steps"] == 2


@needs_fmus
def test_a_large_int_is_a_real_for_a_real_parameter_and_named_for_an_integer():
    r = hsspfc_cosim.run(gain_description(FMU_DIR / "Gain.fmu"), {"g.k": 2 ** 31})
    assert r.signals["g.y"][-1] == 2.0 ** 31  # u starts at 1
    with pytest.raises(ValueError, match=r'override "wind.seed": 2147483648 does not fit the Integer parameter'):
        hsspfc_cosim.run(wind_description(), {"wind.seed": 2 ** 31})


@needs_fmus
def test_a_surrogate_escaped_string_is_refused_by_name():
    bad = b"caf\xe9".decode("utf-8", "surrogateescape")
    with pytest.raises(ValueError, match='parameter "wind.wind_file": the string is not valid Unicode'):
        hsspfc_cosim.run(wind_description(), {"wind.wind_file": bad})
    with pytest.raises(ValueError, match="a parameter name: the string is not valid Unicode"):
        hsspfc_cosim.run(wind_description(), {bad: 1.0})


@needs_fmus
def test_a_simulator_refuses_an_fmu_replaced_on_disk(tmp_path):
    """Case 2: another FMU under the same name must not run with the old plan."""
    import shutil

    fmu = tmp_path / "X.fmu"
    shutil.copy(FMU_DIR / "Gain.fmu", fmu)
    desc = tmp_path / "d.toml"
    desc.write_text(toml_text(gain_description("X.fmu")))
    sim = hsspfc_cosim.Simulator(desc)
    assert sim.run({"g.k": 3.0}).signals["g.y"][-1] == 3.0
    shutil.copy(FMU_DIR / "FirstOrderLag.fmu", tmp_path / "other.fmu")
    os.replace(tmp_path / "other.fmu", fmu)
    with pytest.raises(RuntimeError, match="X.fmu: the FMU changed on disk since this Simulator read"):
        sim.run({"g.k": 3.0})
    # A new Simulator reads the new FMU's description (which has no gain k).
    with pytest.raises(ValueError, match='FMU "g" has no variable "k"'):
        hsspfc_cosim.Simulator(desc).run({"g.k": 3.0})


def long_coupled_run():
    """The coupled example for 60,000 s, recording one signal: many seconds of stepping."""
    from study.spec import tomllib  # tomllib, or tomli before Python 3.11

    data = tomllib.loads((ROOT / "examples" / "wind_turbine_grid.toml").read_text())
    data["experiment"]["stop"] = 60000.0
    for f in data["fmu"]:
        f["path"] = str((ROOT / "examples" / f["path"]).resolve())
        if f["name"] == "wind":
            f["parameters"]["T_record"] = 60000.0
    data["record"] = {"signals": ["grid.delta"]}
    return data


@needs_fmus
@pytest.mark.parametrize("reused", [False, True])
def test_ctrl_c_stops_a_run_and_the_rows_so_far_come_back(reused, tmp_path):
    """Case 9: SIGINT while the FMUs step stops the run within a macro step (checked
    every 0.1 s), not when it ends; the exception carries the rows computed so far."""
    import signal
    import threading

    import numpy as np

    data = long_coupled_run()
    steps = round(data["experiment"]["stop"] / data["experiment"]["step"])
    timer = threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT))
    if reused:
        desc = tmp_path / "long.toml"
        desc.write_text(toml_text(data))
        sim = hsspfc_cosim.Simulator(desc)
        call = sim.run
    else:
        call = lambda: hsspfc_cosim.run(data)  # noqa: E731
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt) as e:
            call()
    finally:
        timer.cancel()
    rows = e.value.result.signals
    n = len(rows["time"])
    assert 0 < n < steps + 1, f"{n} rows of {steps + 1}: the run was not interrupted"
    assert np.all(np.diff(rows["time"]) > 0) and np.isfinite(rows["grid.delta"]).all()
    assert e.value.result.units["grid.delta"] == "rad"


@needs_fmus
def test_the_progress_callback_sees_the_run_and_can_stop_it():
    seen = []
    hsspfc_cosim.run(long_coupled_run(), stop=600.0, progress=seen.append)
    assert seen[-1] == 1.0 and seen == sorted(seen) and all(0.0 <= f <= 1.0 for f in seen)

    class Enough(Exception):
        pass

    def stop_early(fraction):
        if fraction > 0:
            raise Enough(fraction)

    with pytest.raises(Enough) as e:
        hsspfc_cosim.run(long_coupled_run(), progress=stop_early)
    assert 1 < len(e.value.result.signals["time"]) < 6_000_001


@needs_fmus
def test_descriptions_from_a_path_a_toml_string_and_a_dict_agree(tmp_path):
    import numpy as np

    data = wind_description(stop=2.0, V_hub=9.0)
    path = tmp_path / "d.toml"
    path.write_text(toml_text(data))
    by_path = hsspfc_cosim.run(path)
    by_text = hsspfc_cosim.run(toml_text(data))
    by_dict = hsspfc_cosim.run(data)
    for r in (by_text, by_dict):
        assert r.signals.keys() == by_path.signals.keys()
        for k in r.signals:
            assert np.array_equal(r.signals[k], by_path.signals[k]), k
    # Relative paths of text and dicts are relative to `base`.
    rel = gain_description("Gain.fmu")
    assert hsspfc_cosim.run(rel, base=FMU_DIR).stats["steps"] == 5
    with pytest.raises(ValueError, match="Gain.fmu"):
        hsspfc_cosim.run(rel, base=tmp_path)
    with pytest.raises(TypeError, match=r"description.fmu\[0\].path: a description value must be"):
        hsspfc_cosim.run({**rel, "fmu": [{"name": "g", "path": object()}]})


@needs_fmus
def test_results_carry_units_and_descriptions_and_go_to_pandas():
    r = hsspfc_cosim.run(wind_description())
    assert r.units == {"time": "s", "wind.v": "m/s", "g.y": "1"}
    assert r.descriptions["g.y"] == "Output k u" and r.descriptions["time"] == "simulated time"
    pd = pytest.importorskip("pandas")
    df = r.to_pandas()
    assert list(df.columns) == ["wind.v", "g.y"] and df.index.name == "time"
    assert len(df) == 101 and df.attrs["units"]["wind.v"] == "m/s"
    assert isinstance(df, pd.DataFrame)


@needs_fmus
def test_the_package_docstring_examples_run():
    import doctest
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        gain = Path(tmp) / "gain.toml"
        gain.write_text(toml_text(gain_description(FMU_DIR / "Gain.fmu")))
        failures, tried = doctest.testmod(hsspfc_cosim, extraglobs={"REPOSITORY": ROOT, "GAIN_TOML": gain},
                                          optionflags=doctest.NORMALIZE_WHITESPACE)
    assert tried >= 5 and failures == 0


def test_the_package_ships_its_types():
    folder = Path(hsspfc_cosim.__file__).parent
    assert (folder / "py.typed").exists() and (folder / "_hsspfc_cosim.pyi").exists()
    assert "examples/omib.toml" not in (hsspfc_cosim.__doc__ or "")


def test_a_fifo_or_a_device_as_description_is_refused_without_blocking(tmp_path):
    """Cases 7 and 8 from Python: in a child, so that a hang fails the test, not the suite."""
    fifo = tmp_path / "d.toml"
    os.mkfifo(fifo)
    code = textwrap.dedent(f"""
        import hsspfc_cosim
        for path in ({str(fifo)!r}, "/dev/zero"):
            try:
                hsspfc_cosim.run(path)
            except ValueError as e:
                print(str(e).splitlines()[-1].strip())
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=30)
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines() == [f"{fifo}: the description file is not a regular file",
                                       "/dev/zero: the description file is not a regular file"]


def test_paper_descriptions_name_the_fmus_relative_to_their_folder(tmp_path):
    """results/runs/*.toml hold paths relative to the repository, not absolute ones."""
    from study import paper

    master = paper.Master(Path("cosim"), ROOT / "target" / "fmu")
    s = paper.System([("g", "Gain", {})], [], ["g.y"], 0.02, 0.01)
    text = master.description(s, "g.csv", ROOT / "results" / "runs")
    assert 'path = "../../target/fmu/Gain.fmu"' in text and str(ROOT) not in text

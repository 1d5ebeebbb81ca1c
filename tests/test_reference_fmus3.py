"""The Modelica Reference FMUs, built as FMI 3.0 from their source, run in the project's
master (target/release/cosim) to results bit for bit equal to fmpy's.

The source is not part of the project and no package registry ships it: the test runs
when REFERENCE_FMUS_SOURCE names a checkout of modelica/Reference-FMUs at the pinned tag
(REFERENCE_FMUS_TAG below), and is skipped with that instruction otherwise. It builds the
FMUs with CMake (PyPI `cmake`, pinned in tests/requirements.txt) and `-DFMI_VERSION=3`
into a temporary folder, then runs each Co-Simulation FMU over its default experiment
(Roberts, whose default experiment runs to t = 1e8 s, is left out; StateSpace has only
array variables and Clocks only Scheduled Execution, which the master does not exchange
or drive) and compares every scalar Float64 and Int32 output with fmpy's run at the same
communication points.
"""

import csv
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

ROOT = Path(__file__).resolve().parent.parent
COSIM = ROOT / "target" / "release" / "cosim"
REFERENCE_FMUS_TAG = "v0.0.41"
REFERENCE_FMUS_COMMIT = "1258711a41e28b1c25e058abd04f6214beefa3cb"
MODELS = ["BouncingBall", "Dahlquist", "Feedthrough", "Resource", "Stair", "VanDerPol"]


def _source():
    src = os.environ.get("REFERENCE_FMUS_SOURCE")
    if not src:
        pytest.skip(
            "REFERENCE_FMUS_SOURCE is not set: point it to a checkout of "
            f"modelica/Reference-FMUs at tag {REFERENCE_FMUS_TAG} (commit {REFERENCE_FMUS_COMMIT}) "
            "to build its FMUs as FMI 3.0 and compare the master with fmpy"
        )
    src = Path(src)
    if not (src / "CMakeLists.txt").exists() or not (src / "include" / "fmi3Functions.h").exists():
        pytest.fail(f"REFERENCE_FMUS_SOURCE={src} is not a Reference-FMUs source tree (no CMakeLists.txt, include/fmi3Functions.h)")
    if (src / ".git").exists():
        head = subprocess.run(["git", "-C", str(src), "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
        if head != REFERENCE_FMUS_COMMIT:
            pytest.fail(f"REFERENCE_FMUS_SOURCE is at {head}, not {REFERENCE_FMUS_TAG} ({REFERENCE_FMUS_COMMIT})")
    return src


@pytest.fixture(scope="module")
def reference_fmus(tmp_path_factory):
    src = _source()
    cmake = shutil.which("cmake", path=str(Path(sys.executable).parent)) or shutil.which("cmake")
    if cmake is None:
        pytest.fail("no cmake: it comes from tests/requirements.txt (PyPI cmake) into .venv")
    if not COSIM.exists():
        pytest.fail(f"{COSIM} is missing: run `cargo xtask bundle` first")
    build = tmp_path_factory.mktemp("reference-fmus-build")
    subprocess.run([cmake, "-S", str(src), "-B", str(build), "-DFMI_VERSION=3", "-DCMAKE_BUILD_TYPE=Release",
                    "-DCMAKE_C_FLAGS=-Wno-error=stringop-truncation"], check=True, capture_output=True)
    subprocess.run([cmake, "--build", str(build), "-j2"], check=True, capture_output=True)
    return build / "fmus"


@pytest.mark.parametrize("name", MODELS)
def test_the_master_runs_the_fmi3_reference_fmu_as_fmpy_does(name, reference_fmus, tmp_path):
    fmu = reference_fmus / f"{name}.fmu"
    md = read_model_description(str(fmu))
    assert md.fmiVersion == "3.0" and md.coSimulation is not None
    de = md.defaultExperiment
    start = float(de.startTime or 0.0)
    stop = float(de.stopTime or 1.0)
    step = float(de.stepSize) if de.stepSize else (stop - start) / 500
    outputs = [v.name for v in md.modelVariables
               if v.causality == "output" and v.type in ("Float64", "Int32") and not v.dimensions]
    assert outputs, name
    out_csv = tmp_path / f"{name}.csv"
    signals = ", ".join(f'"m.{o}"' for o in outputs)
    desc = tmp_path / f"{name}.toml"
    desc.write_text(
        f'[experiment]\nstart = {start!r}\nstop = {stop!r}\nstep = {step!r}\noutput = "{out_csv}"\n\n'
        f'[[fmu]]\nname = "m"\npath = "{fmu}"\n\n[record]\nsignals = [{signals}]\n'
    )
    proc = subprocess.run([str(COSIM), "run", "--quiet", str(desc)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    rows = list(csv.reader(out_csv.open()))
    assert rows[0] == ["time"] + [f"m.{o}" for o in outputs]
    ours = np.array(rows[1:], dtype=float)
    theirs = simulate_fmu(str(fmu), fmi_type="CoSimulation", start_time=start, stop_time=stop,
                          output_interval=step, output=outputs)
    # Stair asks to terminate before its stop time: both masters end after that step.
    assert len(ours) == len(theirs) > 10, (len(ours), len(theirs))
    assert ours[:, 0].tobytes() == theirs["time"].astype(float).tobytes()
    for k, o in enumerate(outputs):
        assert ours[:, k + 1].tobytes() == theirs[o].astype(float).tobytes(), f"{name}.{o} differs from fmpy"
    # Not a comparison of constants: the dynamic models' outputs move over the run.
    if name in ("BouncingBall", "Dahlquist", "Stair", "VanDerPol"):
        assert all(np.ptp(ours[:, k + 1]) > 0 for k in range(len(outputs))), name

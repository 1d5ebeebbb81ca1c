"""The win64 binaries run for real: the Windows build of the cosim master
(target/wine/cosim.exe, built by `cargo xtask test`) under wine loads each FMU's
binaries/win64 DLL. Its results must equal the Linux master's with the linux64
binaries to rounding (relative 1e-9): every FMU's reference experiment, and the
coupled paper scenario (wind -> controllers -> turbines -> two OMIB+UPFC grids).
"""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from conftest import FMU_DIR, MODELS, ROOT, fmu_path

WINE_DIR = ROOT / "target" / "wine"
COSIM_LINUX = ROOT / "target" / "release" / "cosim"
RTOL = 1e-9  # of each signal's scale


def wine():
    for p in ("/usr/lib/wine/wine64", "/usr/bin/wine64", "/usr/bin/wine"):
        if Path(p).exists():
            return p
    pytest.fail("wine is missing: `cargo xtask test` installs Debian's wine64 (as root)")


def cosim_exe():
    exe = WINE_DIR / "cosim.exe"
    if not exe.exists() or not (WINE_DIR / "bcryptprimitives.dll").exists():
        pytest.fail(f"{exe} or its bcryptprimitives.dll is missing: run `cargo xtask test`")
    return exe


def run_linux(desc):
    p = subprocess.run([str(COSIM_LINUX), "run", "--quiet", str(desc)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr + p.stdout


def run_wine(desc):
    # One wine prefix for all tests (the first start creates it, which takes a while).
    env = dict(os.environ, WINEDEBUG="-all", WINEPREFIX=str(WINE_DIR / "prefix"))
    # A relative description path: wine maps the Unix working folder to a drive.
    p = subprocess.run([wine(), str(cosim_exe()), "run", "--quiet", desc.name],
                       cwd=desc.parent, capture_output=True, text=True, env=env, timeout=900)
    assert p.returncode == 0, f"cosim.exe under wine failed ({p.returncode}):\n{p.stderr}\n{p.stdout}"


def read_csv(path):
    return np.genfromtxt(path, delimiter=",", names=True, deletechars="")


def deviation(x, y):
    """Largest difference relative to the signal's own scale (max |x|): libm's sin, exp,
    pow differ between msvcrt and glibc in the last bit, and a pointwise relative measure
    would blow that up where a signal crosses zero."""
    scale = max(np.max(np.abs(x)), np.max(np.abs(y)))
    return 0.0 if scale == 0 else float(np.max(np.abs(x - y)) / scale)


def assert_same(a, b, what):
    assert a.dtype.names == b.dtype.names, what
    assert a.shape == b.shape, what
    worst = max((deviation(a[n], b[n]), n) for n in a.dtype.names)
    print(f"{what}: largest deviation {worst[0]:.3g} of its scale ({worst[1]})")
    assert worst[0] <= RTOL, f"{what}: {worst[1]} differs by {worst[0]:.3g} of its scale"
    return worst[0]


@pytest.fixture
def work(tmp_path):
    """A folder with copies of the FMUs in fmu/ and the descriptions in runs/: the
    descriptions name the FMUs by relative paths, valid on Linux and under wine."""
    (tmp_path / "fmu").mkdir()
    for model in MODELS:
        (tmp_path / "fmu" / f"{model}.fmu").write_bytes(fmu_path(model).read_bytes())
    (tmp_path / "runs").mkdir()
    return tmp_path


def reference_description(model):
    """The FMU's reference experiment (what `cargo xtask bundle` ran), with a relative path."""
    src = ROOT / "target" / "fmu" / "reference" / model / "reference.toml"
    if not src.exists():
        pytest.fail(f"{src} is missing: run `cargo xtask bundle`")
    text = src.read_text()
    # The bundler runs it on a first archive beside it (never at target/fmu).
    absolute = f'"{src.parent / (model + ".fmu")}"'
    assert absolute in text, f"{src} does not name {absolute}"
    return text.replace(absolute, f'"../fmu/{model}.fmu"')


def run_both(text, tmp_path, stem):
    """A description (one [experiment] output line) run by the Linux master and by the
    Windows one under wine, each writing its own CSV: the two tables by platform."""
    results = {}
    for platform in ("linux", "wine"):
        desc = tmp_path / "runs" / f"{stem}_{platform}.toml"
        out = f"{stem}_{platform}.csv"
        lines = [f'output = "{out}"' if l.startswith("output =") else l for l in text.splitlines()]
        desc.write_text("\n".join(lines) + "\n")
        (run_linux(desc) if platform == "linux" else run_wine(desc))
        results[platform] = read_csv(tmp_path / "runs" / out)
    return results


@pytest.mark.parametrize("model", MODELS)
def test_reference_experiment_under_wine_equals_linux(model, work):
    tmp_path = work
    text = reference_description(model)
    results = run_both(text, tmp_path, model)
    assert results["linux"].shape[0] > 10
    assert_same(results["linux"], results["wine"], f"{model} reference run")
    # ... and both equal the reference results shipped in the archive.
    with zipfile.ZipFile(FMU_DIR / f"{model}.fmu") as z:
        shipped = z.read(f"extra/org.fmi-standard.fmi-ls-ref/{model}_ref.csv").decode()
    (tmp_path / "shipped.csv").write_text(shipped)
    ref = read_csv(tmp_path / "shipped.csv")
    for n in ref.dtype.names:
        wine_column = results["wine"]["time" if n == "time" else "m." + n]
        assert deviation(wine_column, ref[n]) <= RTOL, f"{model}.{n} under wine against the shipped reference"


def test_a_table_from_the_resources_folder_under_wine_equals_linux(work):
    """WindTurbine reading its C_P table from resources/: the FMU turns the master's
    file URI (file:///Z:/... under wine) into a Windows path."""
    tmp_path = work
    text = reference_description("WindTurbine")
    path_line = next(l for l in text.splitlines() if l.startswith("path ="))
    text = text.replace(path_line, path_line + '\n[fmu.parameters]\ncp_table = "Cp_Ct_Cq.CART_analytic.txt"', 1)
    results = run_both(text, tmp_path, "table")
    assert np.ptp(results["linux"]["m.P_aero"]) > 0
    assert_same(results["linux"], results["wine"], "WindTurbine with the table from resources/")
    # The table was read: its interpolated surface differs from the built-in one.
    with zipfile.ZipFile(FMU_DIR / "WindTurbine.fmu") as z:
        (tmp_path / "builtin.csv").write_bytes(z.read("extra/org.fmi-standard.fmi-ls-ref/WindTurbine_ref.csv"))
    builtin = read_csv(tmp_path / "builtin.csv")
    assert deviation(results["wine"]["m.P_aero"], builtin["P_aero"]) > 1e-9


def test_coupled_paper_scenario_under_wine_equals_linux(work):
    tmp_path = work
    sys.path.insert(0, str(ROOT))
    from study import paper

    # Building the system runs the Linux master (the controller's K_opt_used, the wind's first
    # sample); the descriptions written then name the FMUs relative to runs/.
    master = paper.Master(COSIM_LINUX, FMU_DIR)
    consts = master.constants()
    system = paper.paper_system(consts, master.first_wind_sample(1, 7.0, 600.0), 152.5e3, stop=600.0)
    stop, step = system.stop, system.step
    relative = paper.Master(COSIM_LINUX, Path("../fmu"))
    data = {}
    for platform in ("linux", "wine"):
        desc = tmp_path / "runs" / f"paper_{platform}.toml"
        out = f"paper_{platform}.csv"
        desc.write_text(relative.description(system, out))
        (run_linux(desc) if platform == "linux" else run_wine(desc))
        data[platform] = read_csv(tmp_path / "runs" / out)
    assert data["linux"].shape[0] == round(stop / step) + 1
    # The scenario did something: the fault transient and the turbines' power.
    assert np.ptp(data["linux"]["omib2.delta"]) > 0.1
    assert np.mean(data["linux"]["hss_wt.P_e"]) > 1e4
    assert_same(data["linux"], data["wine"], "coupled paper scenario")

"""The distribution without a Rust toolchain (packaging/make_dist.py, `cargo xtask dist`).

* The hsspfc-fmus wheel, built from target/fmu, installs with pip into a clean venv, and an
  fmpy script there simulates WindTurbine from `hsspfc_fmus.path("WindTurbine")` with no
  cargo or rustc on PATH; its result equals the project's own master's run of the same
  archive (an independent importer on the same binary).
* dist/ is assembled whole: every file in SHA256SUMS with its checksum, the licenses, the
  README, and an earlier dist/ replaced, not merged into.
"""

import hashlib
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from conftest import FMU_DIR, ROOT, fmu_path

sys.path.insert(0, str(ROOT / "packaging"))
import make_dist  # noqa: E402

COSIM = ROOT / "target" / "release" / "cosim"

SCRIPT = r"""
import shutil, sys
import fmpy, hsspfc_fmus
assert shutil.which("cargo") is None and shutil.which("rustc") is None, "a Rust toolchain is on PATH"
assert "site-packages" in hsspfc_fmus.__file__, hsspfc_fmus.__file__
p = hsspfc_fmus.path("WindTurbine")
r = fmpy.simulate_fmu(str(p), stop_time=10.0, output_interval=0.01, start_values={"v": 8.0},
                      output=["omega_r", "P_e"])
print(repr(float(r["time"][-1])), repr(float(r["omega_r"][-1])), repr(float(r["P_e"][-1])))
print(" ".join(hsspfc_fmus.names()))
try:
    hsspfc_fmus.path("NoSuchModel")
except KeyError as e:
    print("KeyError", e)
"""


def _clean_env(venv):
    """PATH with the venv and the system's binaries only: no ~/.cargo/bin."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "CARGO_HOME", "RUSTUP_HOME")}
    env["PATH"] = os.pathsep.join([str(venv / "bin"), "/usr/bin", "/bin"])
    return env


def test_the_fmus_wheel_runs_in_fmpy_in_a_clean_venv_without_rust(tmp_path):
    for m in ("WindTurbine", "Gain"):
        fmu_path(m)
    if not COSIM.exists():
        pytest.fail(f"{COSIM} is missing: cargo build --release -p cosim")
    wheel = make_dist.fmus_wheel(tmp_path, sorted(FMU_DIR.glob("*.fmu")))
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
        assert "hsspfc_fmus/data/WindTurbine.fmu" in names
        # RECORD lists every file with its sha256 (pip checks it when installing).
        record = z.read(next(n for n in names if n.endswith("/RECORD"))).decode()
        assert all(n in record for n in names)
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py = venv / "bin" / "python"
    env = _clean_env(venv)
    pip = subprocess.run([str(py), "-m", "pip", "install", "-q", "--disable-pip-version-check",
                          "FMPy==0.3.32", str(wheel)], capture_output=True, text=True, env=env)
    assert pip.returncode == 0, pip.stderr
    run = subprocess.run([str(py), "-c", SCRIPT], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    first, models, missing = run.stdout.strip().splitlines()
    t, omega, power = map(float, first.split())
    assert t == 10.0
    assert set(models.split()) >= {"WindTurbine", "PowerFlowController", "TurbulentWind", "OmibUpfc", "Gain"}
    assert "NoSuchModel" in missing and "WindTurbine" in missing
    # The project's master on the same archive, the same step and wind (v is an input: a
    # one-FMU TOML description gives it no value, so the wheel's run is compared at the
    # input's start value instead).
    run0 = subprocess.run([str(py), "-c", SCRIPT.replace('start_values={"v": 8.0}', "start_values={}")],
                          capture_output=True, text=True, env=env, cwd=tmp_path)
    assert run0.returncode == 0, run0.stderr
    _, omega0, power0 = map(float, run0.stdout.split()[:3])
    out = tmp_path / "wt.csv"
    subprocess.run([str(COSIM), "run", "--quiet", str(fmu_path("WindTurbine")), "--stop", "10",
                    "--step", "0.01", "-o", str(out)], check=True)
    import csv
    last = list(csv.DictReader(out.open()))[-1]
    assert float(last["time"]) == 10.0
    assert omega0 == pytest.approx(float(last["WindTurbine.omega_r"]), rel=1e-9)
    assert power0 == pytest.approx(float(last["WindTurbine.P_e"]), rel=1e-9)
    # A stronger wind (8 m/s instead of the start value's 7) speeds the rotor up.
    assert omega > omega0 and power > power0


def test_dist_is_assembled_whole_with_checksums(tmp_path):
    for m in ("WindTurbine", "Gain"):
        fmu_path(m)
    out = tmp_path / "dist"
    out.mkdir()
    (out / "stale.txt").write_text("from an earlier distribution")
    fake_wheel = tmp_path / "hsspfc_cosim-0.1.0-cp39-abi3-linux_x86_64.whl"
    fake_wheel.write_bytes(b"not really a wheel")
    make_dist.make_dist(out, FMU_DIR, wheels=[fake_wheel])
    files = sorted(p.name for p in out.iterdir())
    assert "stale.txt" not in files, "dist/ was merged into, not replaced"
    for needed in ("WindTurbine.fmu", "OmibUpfc.fmu", "LICENSE-MIT", "LICENSE-APACHE", "README.md", "SHA256SUMS",
                   fake_wheel.name, f"hsspfc_fmus-{make_dist.version()}-py3-none-any.whl"):
        assert needed in files, needed
    sums = dict(reversed(line.split("  ", 1)) for line in (out / "SHA256SUMS").read_text().splitlines())
    assert set(sums) == set(files) - {"SHA256SUMS"}
    for name, digest in sums.items():
        assert hashlib.sha256((out / name).read_bytes()).hexdigest() == digest, name
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".dist.")], "a temporary folder was left"
    readme = (out / "README.md").read_text()
    assert "hsspfc_fmus.path(\"WindTurbine\")" in readme and "linux64" in readme


def test_dist_wheels_install_together_and_run_without_rust(tmp_path):
    """`pip install` of dist/'s wheels for this platform (after `cargo xtask dist`): fmpy
    simulates WindTurbine from the FMU wheel and the master's wheel imports, with no Rust
    toolchain on PATH."""
    from packaging.tags import sys_tags
    from packaging.utils import parse_wheel_filename
    # dist/ also holds the master's Windows and macOS wheels: install those of this platform.
    here = set(sys_tags())
    wheels = [w for w in sorted((ROOT / "dist").glob("*.whl")) if parse_wheel_filename(w.name)[3] & here]
    if not wheels:
        pytest.skip("no dist/*.whl for this platform: run `cargo xtask dist` first")
    assert {parse_wheel_filename(w.name)[0] for w in wheels} == {"hsspfc-fmus", "hsspfc-cosim"}, wheels
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py, env = venv / "bin" / "python", _clean_env(venv)
    pip = subprocess.run([str(py), "-m", "pip", "install", "-q", "--disable-pip-version-check", "FMPy==0.3.32",
                          *map(str, wheels)], capture_output=True, text=True, env=env)
    assert pip.returncode == 0, pip.stderr
    script = SCRIPT + "\nimport hsspfc_cosim\nprint(hsspfc_cosim.__version__)\n"
    run = subprocess.run([str(py), "-c", script], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert run.stdout.split()[0] == "10.0"
    assert run.stdout.strip().splitlines()[-1] == make_dist.version()


def test_the_readme_fmpy_example_runs_and_prints_what_the_readme_says(tmp_path):
    """The quick start's fmpy script, taken from README.md as it stands, run from the
    repository; its output is the line the README quotes."""
    import re
    fmu_path("WindTurbine")
    text = (ROOT / "README.md").read_text()
    start = text.index("**Simulate one in fmpy**")
    code = re.search(r"```python\n(.*?)```", text[start:], re.S).group(1)
    claimed = re.search(r"It prints `([^`]*)`", text[start:]).group(1)
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == claimed

#!/usr/bin/env python3
"""Assemble dist/: the FMUs, the SSP, the wheels, checksums, the licenses and a README.

    python packaging/make_dist.py OUT --fmu-dir target/fmu [--ssp coupled.ssp]
                                  [--wheel hsspfc_cosim-....whl ...]

Run by `cargo xtask dist`, which builds the FMUs, the SSP and the master's wheel
(maturin) first. Writes, besides copies of the given files:

* ``hsspfc_fmus-<version>-py3-none-any.whl``: the package ``hsspfc_fmus`` (packaging/
  hsspfc_fmus/) with every ``.fmu`` (and the SSP) as package data, so that
  ``pip install`` of it and ``hsspfc_fmus.path("WindTurbine")`` give an FMU with no build;
  the wheel is made here with the standard library only (zipfile, RECORD with sha256);
* ``SHA256SUMS`` (``sha256sum -c SHA256SUMS`` checks it), ``LICENSE-MIT``,
  ``LICENSE-APACHE`` and ``README.md``.

The folder is assembled beside OUT and swapped in at the end: OUT holds the old or the new
distribution, never a part of one.
"""

import argparse
import base64
import hashlib
import os
import re
import shutil
import sys
import tempfile
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "packaging" / "hsspfc_fmus"


def version():
    """The workspace version (Cargo.toml [workspace.package])."""
    text = (ROOT / "Cargo.toml").read_text()
    m = re.search(r'\[workspace\.package\][^\[]*?version\s*=\s*"([^"]+)"', text, re.S)
    if not m:
        raise SystemExit("make_dist: no [workspace.package] version in Cargo.toml")
    return m.group(1)


def _record_hash(data):
    return "sha256=" + base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()


def fmus_wheel(out_dir, fmus, ssp=None, ver=None):
    """Write the hsspfc_fmus wheel into out_dir; returns its path."""
    ver = ver or version()
    name = f"hsspfc_fmus-{ver}-py3-none-any.whl"
    dist_info = f"hsspfc_fmus-{ver}.dist-info"
    files = {"hsspfc_fmus/__init__.py": (PACKAGE / "__init__.py").read_text().replace("@VERSION@", ver).encode()}
    files["hsspfc_fmus/py.typed"] = b""
    for f in sorted(fmus, key=lambda p: Path(p).name):
        files[f"hsspfc_fmus/data/{Path(f).name}"] = Path(f).read_bytes()
    if ssp:
        files["hsspfc_fmus/data/coupled.ssp"] = Path(ssp).read_bytes()
    names = ", ".join(Path(f).stem for f in fmus)
    files[f"{dist_info}/METADATA"] = (
        "Metadata-Version: 2.1\n"
        "Name: hsspfc-fmus\n"
        f"Version: {ver}\n"
        "Summary: FMI 2.0 Co-Simulation FMUs of a wind turbine, an adaptive power-flow controller "
        "(HSSPFC) and a one-machine-infinite-bus grid with UPFC, as package data\n"
        "License: MIT OR Apache-2.0\n"
        "Requires-Python: >=3.8\n"
        "Description-Content-Type: text/markdown\n\n"
        f"The FMUs {names}. `hsspfc_fmus.path(\"WindTurbine\")` is the installed .fmu file; "
        "simulate it with fmpy, OMSimulator, libcosim or any FMI 2.0 Co-Simulation importer.\n"
    ).encode()
    files[f"{dist_info}/WHEEL"] = (
        "Wheel-Version: 1.0\nGenerator: hsspfc-fmu packaging/make_dist.py\n"
        "Root-Is-Purelib: true\nTag: py3-none-any\n").encode()
    files[f"{dist_info}/top_level.txt"] = b"hsspfc_fmus\n"
    for lic in ("LICENSE-MIT", "LICENSE-APACHE"):
        files[f"{dist_info}/licenses/{lic}"] = (ROOT / lic).read_bytes()
    record = [f"{n},{_record_hash(d)},{len(d)}" for n, d in files.items()]
    record.append(f"{dist_info}/RECORD,,")
    files[f"{dist_info}/RECORD"] = ("\n".join(record) + "\n").encode()
    target = Path(out_dir) / name
    fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".part", dir=out_dir)
    os.close(fd)
    try:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            for n, d in files.items():
                info = zipfile.ZipInfo(n, date_time=(2020, 1, 1, 0, 0, 0))
                info.external_attr = 0o644 << 16
                info.compress_type = zipfile.ZIP_DEFLATED
                z.writestr(info, d)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return target


README = """# hsspfc-fmu {ver}: the FMUs, the SSP and the Python packages

Built by `cargo xtask dist` from the hsspfc-fmu sources. Nothing here needs a Rust
toolchain or a compiler.

| file | what |
|---|---|
{rows}
| `SHA256SUMS` | checksums: `sha256sum -c SHA256SUMS` |
| `LICENSE-MIT`, `LICENSE-APACHE` | the licenses (MIT OR Apache-2.0, at your option) |

## Use an FMU from Python (fmpy)

    python -m venv venv && . venv/bin/activate
    pip install fmpy hsspfc_fmus-{ver}-py3-none-any.whl

    import fmpy, hsspfc_fmus
    r = fmpy.simulate_fmu(str(hsspfc_fmus.path("WindTurbine")), stop_time=10.0,
                          start_values={{"T_g": 20000.0}})
    print(r["omega_r"][-1])

Or give a `.fmu` file of this folder to any FMI 2.0 Co-Simulation importer. The FMUs
carry binaries for {platforms}.

## Run the coupled system

`coupled.ssp` is TurbulentWind -> PowerFlowController <-> WindTurbine -> OmibUpfc as an
SSP 1.0 archive (fmpy.ssp, libcosim). With the master's wheel of your platform installed
(`pip install hsspfc_cosim-{ver}-cp39-abi3-<platform>.whl`: one wheel for every CPython >= 3.9),
`hsspfc_cosim` runs descriptions in-process. Elsewhere, build it from the sources with a
Rust toolchain: `pip install maturin && maturin build --release -m crates/cosim_py/Cargo.toml`.
"""

WHAT = {
    ".fmu": "FMI 2.0 Co-Simulation FMU",
    ".ssp": "the coupled system as an SSP 1.0 archive (FMUs under resources/)",
}


# The master's wheels by their platform tag (cargo xtask dist builds them).
WHEEL_PLATFORMS = [
    ("win_amd64", "Windows x86_64"),
    ("universal2", "macOS x86_64 and arm64"),
    ("macosx", "macOS"),
    ("linux", "Linux x86_64"),
]


def describe(name):
    if name.startswith("hsspfc_fmus-"):
        return "the FMUs as a Python package: `hsspfc_fmus.path(\"WindTurbine\")`"
    if name.endswith("-fmi3.fmu"):
        return "the same FMU as FMI 3.0 Co-Simulation (binaries under the FMI 3.0 platform tuples)"
    if name.startswith("hsspfc_cosim-"):
        platform = next((label for tag, label in WHEEL_PLATFORMS if tag in name), "")
        return "the Rust co-simulation master as a Python package (`hsspfc_cosim`)" + (
            f", for {platform}" if platform else "")
    return WHAT.get(Path(name).suffix, "")


def platforms_of(fmu):
    with zipfile.ZipFile(fmu) as z:
        return sorted({n.split("/")[1] for n in z.namelist() if n.startswith("binaries/") and n.count("/") >= 2})


def make_dist(out, fmu_dir, ssp=None, wheels=()):
    out = Path(out)
    fmus = sorted(Path(fmu_dir).glob("*.fmu"))
    if not fmus:
        raise SystemExit(f"make_dist: no .fmu files in {fmu_dir} (run `cargo xtask bundle`)")
    out.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".part", dir=out.parent))
    try:
        for f in [*fmus, *([Path(ssp)] if ssp else []), *map(Path, wheels)]:
            shutil.copyfile(f, work / f.name)
        fmus_wheel(work, fmus, ssp)
        for lic in ("LICENSE-MIT", "LICENSE-APACHE"):
            shutil.copyfile(ROOT / lic, work / lic)
        files = sorted(p.name for p in work.iterdir())
        rows = "\n".join(f"| `{n}` | {describe(n)} |" for n in files if not n.startswith("LICENSE"))
        ver = version()
        # The platforms of an FMI 2.0 archive (the FMI 3.0 twins, <Id>-fmi3.fmu, carry the
        # same binaries under the FMI 3.0 platform tuples).
        fmi2 = [f for f in fmus if not f.stem.endswith("-fmi3")] or fmus
        (work / "README.md").write_text(README.format(ver=ver, rows=rows,
                                                      platforms=", ".join(platforms_of(fmi2[0]))))
        sums = [f"{hashlib.sha256((work / n).read_bytes()).hexdigest()}  {n}"
                for n in sorted(p.name for p in work.iterdir())]
        (work / "SHA256SUMS").write_text("\n".join(sums) + "\n")
        os.chmod(work, 0o755)
        old = None
        if out.exists():
            old = out.parent / f".{out.name}.{os.getpid()}.old"
            os.replace(out, old)
        os.replace(work, out)
        if old:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", type=Path)
    ap.add_argument("--fmu-dir", type=Path, default=ROOT / "target" / "fmu")
    ap.add_argument("--ssp", type=Path)
    ap.add_argument("--wheel", type=Path, action="append", default=[])
    a = ap.parse_args()
    out = make_dist(a.out, a.fmu_dir, a.ssp, a.wheel)
    print(f"make_dist: wrote {out}: " + ", ".join(sorted(p.name for p in out.iterdir())))


if __name__ == "__main__":
    sys.exit(main())

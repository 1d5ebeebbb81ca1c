"""The Rust master (target/release/cosim) on FMUs it was not written with, against fmpy.

* Third-party FMUs from PyPI: the `crane-fmu` wheel carries PythonFMU FMUs (DrivingForce,
  HarmonicOscillator6D, MobileCrane, MobileCraneStraight). Their binaries call into
  libpython without linking it, so outside Python libpython is preloaded (LD_PRELOAD) and
  the venv's site-packages is put on PYTHONPATH. Each runs in cosim and in fmpy with the
  same communication step; every recorded output must be identical.
* Variants of the project's own FMUs with optional parts of the FMI 2.0 schema added
  (namespaces, BOM, comments, processing instructions, annotations in variables, vendor
  annotations, unit and type definitions, canHandleMultipleSetPerTimeInstant): fmpy's
  schema validation accepts them, and cosim's check and run accept them with results
  identical to the unmodified FMU and to fmpy's run of the variant.
"""

import csv
import importlib.metadata
import json
import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from conftest import MODELS

ROOT = Path(__file__).resolve().parent.parent
COSIM = ROOT / "target" / "release" / ("cosim.exe" if os.name == "nt" else "cosim")
FMU_DIR = ROOT / "target" / "fmu"

CRANE_FMUS = ["DrivingForce", "HarmonicOscillator6D", "MobileCrane", "MobileCraneStraight"]


def require_cosim():
    if not COSIM.exists():
        pytest.fail(f"{COSIM} is missing: run `cargo build --release -p cosim` (or `cargo xtask bundle`)")


def crane_fmu(name: str) -> Path:
    """An FMU of the installed crane-fmu wheel (it installs them under examples/)."""
    for f in importlib.metadata.files("crane-fmu") or []:
        if str(f).replace("\\", "/") == f"examples/{name}.fmu":
            return Path(f.locate())
    pytest.fail(f"crane-fmu has no examples/{name}.fmu")


def libpython() -> Path:
    lib = Path(sysconfig.get_config_var("LIBDIR") or "") / (sysconfig.get_config_var("INSTSONAME") or "")
    if not lib.is_file():
        pytest.skip(f"no shared libpython ({lib}); PythonFMU FMUs cannot run outside Python here")
    return lib


def toml_string(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def outputs_of(fmu: Path):
    md = read_model_description(str(fmu))
    return md, [v.name for v in md.modelVariables if v.causality == "output" and v.type in ("Real", "Integer", "Boolean")]


def run_cosim(tmp: Path, fmu: Path, stop: float, step: float, signals, env=None, tag="run"):
    """cosim check and run of `fmu` alone: {column: array} of the CSV."""
    out = tmp / f"{tag}.csv"
    desc = tmp / f"{tag}.toml"
    desc.write_text(
        f"[experiment]\nstop = {stop!r}\nstep = {step!r}\noutput = {toml_string(out.name)}\n\n"
        f"[[fmu]]\nname = \"m\"\npath = {toml_string(str(fmu))}\n\n"
        f"[record]\nsignals = [{', '.join(toml_string('m.' + s) for s in signals)}]\n"
    )
    full_env = dict(os.environ, **(env or {}))
    check = subprocess.run([str(COSIM), "check", str(desc)], capture_output=True, text=True, env=full_env)
    assert check.returncode == 0, check.stdout + check.stderr
    run = subprocess.run([str(COSIM), "run", "--quiet", str(desc)], capture_output=True, text=True, env=full_env, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    return {name: data[:, j] for j, name in enumerate(header)}


def run_fmpy_like_cosim(fmu: Path, stop: float, step: float, signals):
    """fmpy's importer making the calls cosim makes: setupExperiment(start 0, stop),
    initialization, then doStep(k h, h); outputs read after every step. {name: array}."""
    md = read_model_description(str(fmu))
    by_name = {v.name: v for v in md.modelVariables}
    unzipdir = extract(str(fmu))
    slave = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="m",
    )
    try:
        slave.instantiate()
        slave.setupExperiment(startTime=0.0, stopTime=stop)
        slave.enterInitializationMode()
        slave.exitInitializationMode()

        def sample():
            row = []
            for s in signals:
                v = by_name[s]
                get = {"Real": slave.getReal, "Integer": slave.getInteger, "Enumeration": slave.getInteger,
                       "Boolean": slave.getBoolean}[v.type]
                row.append(float(get([v.valueReference])[0]))
            return row

        n = round(stop / step)
        rows = [[0.0] + sample()]
        for k in range(n):
            slave.doStep(currentCommunicationPoint=k * step, communicationStepSize=step)
            rows.append([(k + 1) * step] + sample())
        slave.terminate()
        slave.freeInstance()
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)
    data = np.array(rows)
    out = {"time": data[:, 0]}
    out.update({s: data[:, j + 1] for j, s in enumerate(signals)})
    return out


def run_fmpy(fmu: Path, stop: float, step: float, signals):
    """fmpy.simulate_fmu (its communication points are start + k h, its steps their
    differences, so results may differ from a fixed-h master in the last digits)."""
    result = simulate_fmu(
        str(fmu),
        fmi_type="CoSimulation",
        start_time=0.0,
        stop_time=stop,
        output_interval=step,
        output=list(signals),
    )
    return result


def fmpy_in_own_process(tmp: Path, fmu: Path, stop: float, step: float, signals):
    """Both fmpy runs in a fresh Python: PythonFMU FMUs import their own, differing copies of
    the same Python packages (component_model), which cannot share one interpreter."""
    out = tmp / "fmpy.npz"
    args = [sys.executable, __file__, str(fmu), repr(stop), repr(step), json.dumps(signals), str(out)]
    run = subprocess.run(args, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    with np.load(out) as data:
        like_cosim = {"time": data["like_cosim_time"], **{s: data[f"like_cosim:{s}"] for s in signals}}
        simulated = {"time": data["simulated_time"], **{s: data[f"simulated:{s}"] for s in signals}}
    # A stand-in for fmpy's structured array: len() and [name].
    return like_cosim, _Columns(simulated)


class _Columns(dict):
    def __len__(self):
        return len(self["time"])


def assert_identical(cosim, fmpy_result, signals, what):
    """Bit-identical outputs at the same communication points."""
    t = cosim["time"]
    assert len(fmpy_result["time"]) == len(t), f"{what}: {len(fmpy_result['time'])} fmpy rows, {len(t)} cosim rows"
    np.testing.assert_allclose(fmpy_result["time"], t, rtol=0, atol=1e-12, err_msg=what)
    for s in signals:
        a, b = cosim[f"m.{s}"], np.asarray(fmpy_result[s], dtype=float)
        assert np.array_equal(a, b), f"{what}: {s} differs (max |diff| {np.max(np.abs(a - b))})"


def assert_close(cosim, fmpy_result, signals, what):
    """fmpy.simulate_fmu steps by differences of communication points: equal to rounding."""
    assert len(fmpy_result) == len(cosim["time"]), what
    for s in signals:
        a, b = cosim[f"m.{s}"], np.asarray(fmpy_result[s], dtype=float)
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12 * max(1.0, np.max(np.abs(b))), err_msg=f"{what}: {s}")


@pytest.mark.parametrize("name", CRANE_FMUS)
def test_crane_fmu_pythonfmu_in_cosim_identical_to_fmpy(name, tmp_path):
    require_cosim()
    fmu = crane_fmu(name)
    md, signals = outputs_of(fmu)
    assert signals, f"{name} has no outputs"
    step = float(md.defaultExperiment.stepSize or 0.01)
    stop = round(min(float(md.defaultExperiment.stopTime or 1.0), 100 * step), 12)
    env = {
        "LD_PRELOAD": str(libpython()),
        # The embedded interpreter of PythonFMU finds numpy, component_model, ... here.
        "PYTHONPATH": os.pathsep.join([sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]]),
    }
    cosim = run_cosim(tmp_path, fmu, stop, step, signals, env=env, tag=name)
    like_cosim, simulated = fmpy_in_own_process(tmp_path, fmu, stop, step, signals)
    assert_identical(cosim, like_cosim, signals, name)
    assert_close(cosim, simulated, signals, f"{name} (fmpy.simulate_fmu)")
    print(f"{name}: {len(signals)} outputs x {len(cosim['time'])} rows identical in cosim and fmpy")


def test_pythonfmu_without_libpython_is_a_clear_error_not_a_crash(tmp_path):
    require_cosim()
    fmu = crane_fmu("DrivingForce")
    desc = tmp_path / "df.toml"
    desc.write_text(f"[experiment]\nstop = 0.1\nstep = 0.01\n\n[[fmu]]\nname = \"m\"\npath = {toml_string(str(fmu))}\n")
    env = {k: v for k, v in os.environ.items() if k != "LD_PRELOAD"}
    run = subprocess.run([str(COSIM), "run", str(desc)], capture_output=True, text=True, env=env)
    assert run.returncode == 1, run.stdout + run.stderr
    assert "cannot load binaries/" in run.stderr, run.stderr


# Additions to a model description that the FMI 2.0 schema allows (text transformations).
def _add_namespaces(xml):
    return xml.replace(
        "<fmiModelDescription",
        '<fmiModelDescription xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" '
        'xsi:noNamespaceSchemaLocation="http://fmi-standard.org/downloads/fmi2ModelDescription.xsd"',
        1,
    )


def _add_comments_and_bom(xml):
    head, sep, rest = xml.partition("?>")
    xml = head + sep + "\n<!-- generated variant -->\n<?vendor pi?>" + rest
    xml = xml.replace("<ModelVariables>", "<ModelVariables><!-- variables -->", 1)
    return "\ufeff" + xml


def _add_annotations(xml):
    # A variable with its own annotations (the project's strict bounds) gets the tool
    # added to them: a ScalarVariable holds one <Annotations>.
    tool = '<Tool name="org.example"><anything a="1"><b/></anything></Tool>'
    xml = xml.replace("</Annotations></ScalarVariable>", "\0")
    xml = xml.replace("</ScalarVariable>", f"<Annotations>{tool}</Annotations></ScalarVariable>")
    xml = xml.replace("\0", f"{tool}</Annotations></ScalarVariable>")
    return xml.replace("<ScalarVariable ", '<ScalarVariable canHandleMultipleSetPerTimeInstant="true" ')


def _add_vendor_annotations(xml):
    return xml.replace(
        "<ModelVariables>",
        '<VendorAnnotations><Tool name="org.example"><x y="z"/></Tool></VendorAnnotations>\n  <ModelVariables>',
        1,
    )


def _add_units_and_types(xml):
    xml = xml.replace(
        "<UnitDefinitions>",
        '<UnitDefinitions><Unit name="variant_speed"><BaseUnit m="1" s="-1"/>'
        '<DisplayUnit name="km/h" factor="3.6"/></Unit>',
        1,
    )
    types = ('<SimpleType name="variant.Speed">'
             '<Real quantity="Velocity" unit="variant_speed" relativeQuantity="false" nominal="1" unbounded="false"/>'
             '</SimpleType><SimpleType name="variant.Mode"><Enumeration><Item name="a" value="1"/></Enumeration>'
             "</SimpleType>")
    # Into the FMU's own <TypeDefinitions> (its Enumerations) when it has them.
    if "<TypeDefinitions>" in xml:
        return xml.replace("<TypeDefinitions>", "<TypeDefinitions>" + types, 1)
    return xml.replace("</UnitDefinitions>", f"</UnitDefinitions>\n  <TypeDefinitions>{types}</TypeDefinitions>", 1)


VARIANTS = [_add_namespaces, _add_comments_and_bom, _add_annotations, _add_vendor_annotations, _add_units_and_types]


def variant_of(fmu: Path, out: Path) -> Path:
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        for info in src.infolist():
            data = src.read(info.filename)
            if info.filename == "modelDescription.xml":
                xml = data.decode("utf-8")
                for add in VARIANTS:
                    xml = add(xml)
                data = xml.encode("utf-8")
            dst.writestr(info.filename, data)
    return out


@pytest.mark.parametrize("model", MODELS)
def test_schema_variants_accepted_by_fmpy_run_identically_in_cosim(model, tmp_path):
    require_cosim()
    original = FMU_DIR / f"{model}.fmu"
    if not original.exists():
        pytest.fail(f"{original} is missing: run `cargo xtask bundle` first")
    variant = variant_of(original, tmp_path / f"{model}-variant.fmu")
    problems = validate_fmu(str(variant))
    assert problems == [], f"fmpy's validation refuses the variant: {problems}"
    md, signals = outputs_of(original)
    step = float(md.defaultExperiment.stepSize or 0.01)
    stop = round(100 * step, 12)
    base = run_cosim(tmp_path, original, stop, step, signals, tag="original")
    changed = run_cosim(tmp_path, variant, stop, step, signals, tag="variant")
    for column in base:
        assert np.array_equal(base[column], changed[column]), f"{model}: {column} differs in the variant"
    assert_identical(changed, run_fmpy_like_cosim(variant, stop, step, signals), signals, f"{model} variant")
    assert_close(changed, run_fmpy(variant, stop, step, signals), signals, f"{model} variant (fmpy.simulate_fmu)")


if __name__ == "__main__":
    # fmpy_in_own_process: FMU STOP STEP SIGNALS_JSON OUT.npz
    fmu_arg, stop_arg, step_arg, signals_arg, out_arg = sys.argv[1:6]
    signals_list = json.loads(signals_arg)
    stop_value, step_value = float(stop_arg), float(step_arg)
    a = run_fmpy_like_cosim(Path(fmu_arg), stop_value, step_value, signals_list)
    b = run_fmpy(Path(fmu_arg), stop_value, step_value, signals_list)
    arrays = {"like_cosim_time": a["time"], "simulated_time": np.asarray(b["time"], dtype=float)}
    for name in signals_list:
        arrays[f"like_cosim:{name}"] = a[name]
        arrays[f"simulated:{name}"] = np.asarray(b[name], dtype=float)
    np.savez(out_arg, **arrays)

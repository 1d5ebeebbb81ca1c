"""The FMI 3.0 twin of every bundled FMU (target/fmu/<Id>-fmi3.fmu): fmpy validates
it, simulates it to results bit for bit equal to its FMI 2.0 twin's, the archive
carries the same library under the FMI 3.0 platform tuples, FMU states round-trip
through serialization, and the FMI 3.0 misuse battery (tests/misuse3.py) finds
nothing."""

import json
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from conftest import FMU_DIR, MODELS, fmu_path

HERE = Path(__file__).resolve().parent

# FMI 2.0 folder -> the FMI 3.0 platform tuples of the same binaries.
TUPLES = {
    "linux64": [("x86_64-linux", "so")],
    "win64": [("x86_64-windows", "dll")],
    "darwin64": [("x86_64-darwin", "dylib"), ("aarch64-darwin", "dylib")],
}


def fmu3_path(model):
    path = FMU_DIR / f"{model}-fmi3.fmu"
    if not path.exists():
        pytest.fail(f"{path} is missing: run `cargo xtask bundle` (or `cargo xtask test`) first")
    return path


@pytest.fixture(params=MODELS)
def model(request):
    return request.param


def test_validate_fmu_finds_no_problem(model):
    assert validate_fmu(str(fmu3_path(model))) == []


def test_the_fmi3_description_is_the_fmi2_one_in_fmi3_terms(model):
    md2 = read_model_description(str(fmu_path(model)))
    md3 = read_model_description(str(fmu3_path(model)))
    assert (md2.fmiVersion, md3.fmiVersion) == ("2.0", "3.0")
    assert md3.instantiationToken == md2.guid
    assert md3.coSimulation.modelIdentifier == md2.coSimulation.modelIdentifier
    with zipfile.ZipFile(fmu_path(model)) as z2, zipfile.ZipFile(fmu3_path(model)) as z3:
        cs2 = ET.fromstring(z2.read("modelDescription.xml")).find("CoSimulation")
        cs3 = ET.fromstring(z3.read("modelDescription.xml")).find("CoSimulation")
    # FMI 3.0 spells the FMU-state flags with a capital S.
    assert cs3.get("canGetAndSetFMUState") == cs2.get("canGetAndSetFMUstate") == "true"
    assert cs3.get("canSerializeFMUState") == cs2.get("canSerializeFMUstate") == "true"
    assert cs3.get("hasEventMode") == "false"
    types = {"Real": "Float64", "Integer": "Int32", "Enumeration": "Enumeration", "Boolean": "Boolean",
             "String": "String"}
    v3 = {v.name: v for v in md3.modelVariables}
    for v in md2.modelVariables:
        w = v3[v.name]
        assert (w.type, w.valueReference, w.causality, w.variability) == (
            types[v.type], v.valueReference, v.causality, v.variability), v.name
        assert (w.start, w.min, w.max, w.unit, w.description) == (v.start, v.min, v.max, v.unit, v.description), v.name
    # FMI 3.0's one independent variable, after the largest value reference.
    time = v3["time"]
    assert time.causality == "independent" and time.type == "Float64"
    assert time.valueReference == max(v.valueReference for v in md2.modelVariables) + 1
    assert set(v3) == {v.name for v in md2.modelVariables} | {"time"}
    # The same outputs with the same dependencies, by value reference.
    deps2 = {u.variable.name: sorted(d.name for d in u.dependencies or []) for u in md2.outputs}
    deps3 = {u.variable.name: sorted(d.name for d in u.dependencies or []) for u in md3.outputs}
    assert deps3 == deps2
    assert [u.name for u in md3.unitDefinitions] == [u.name for u in md2.unitDefinitions] + (
        [] if "s" in {u.name for u in md2.unitDefinitions} else ["s"])


def test_the_archive_carries_the_same_library_under_the_platform_tuples(model):
    with zipfile.ZipFile(fmu_path(model)) as z2, zipfile.ZipFile(fmu3_path(model)) as z3:
        names2, names3 = set(z2.namelist()), set(z3.namelist())
        folders = {n.split("/")[1] for n in names2 if n.startswith("binaries/")}
        assert "linux64" in folders
        expected = {f"binaries/{t}/{model}.{ext}" for f in folders for t, ext in TUPLES[f]}
        assert {n for n in names3 if n.startswith("binaries/")} == expected
        for f in folders & {"linux64", "win64"}:
            (t, ext), = TUPLES[f]
            assert z3.read(f"binaries/{t}/{model}.{ext}") == z2.read(f"binaries/{f}/{model}.{ext}")
        # resources, reference results and documentation: the same files
        rest2 = {n for n in names2 if not n.startswith("binaries/")}
        rest3 = {n for n in names3 if not n.startswith("binaries/")}
        assert rest2 == rest3
        for n in rest2 - {"modelDescription.xml", "documentation/index.html"}:
            assert z3.read(n) == z2.read(n), n
        doc = z3.read("documentation/index.html").decode()
        assert f"binaries/x86_64-linux/{model}.so" in doc


def test_fmpy_runs_both_twins_to_results_equal_bit_for_bit(model):
    # Every output and calculated parameter, over the default experiment.
    md = read_model_description(str(fmu_path(model)))
    names = [v.name for v in md.modelVariables if v.causality in ("output", "calculatedParameter")]
    r2 = simulate_fmu(str(fmu_path(model)), output=names)
    r3 = simulate_fmu(str(fmu3_path(model)), output=names)
    assert len(r2) > 10 and len(r3) == len(r2)
    assert r3.dtype.names == r2.dtype.names
    for n in r2.dtype.names:
        assert r3[n].tobytes() == r2[n].tobytes(), f"{n} differs between the FMI 2.0 and FMI 3.0 runs"
    # Not a comparison of two empty runs: some output holds a non-zero value.
    assert any(np.any(r2[n] != 0) for n in names)


def test_a_serialized_state_restores_in_a_fresh_instance(model, tmp_path):
    unzipped = extract(str(fmu3_path(model)), unzipdir=str(tmp_path / "u"))
    md = read_model_description(unzipped)
    outputs = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Float64"]
    time_vr = next(v.valueReference for v in md.modelVariables if v.causality == "independent")
    h = float(md.defaultExperiment.stepSize)

    def fresh(name):
        fmu = FMU3Slave(guid=md.instantiationToken, unzipDirectory=unzipped,
                        modelIdentifier=model, instanceName=name)
        fmu.instantiate()
        fmu.enterInitializationMode(startTime=0.0)
        fmu.exitInitializationMode()
        return fmu

    a = fresh("a")
    t = 0.0
    for _ in range(5):
        event, terminate, early, last = a.doStep(t, h)
        assert (event, terminate, early) == (False, False, False)
        assert last == t + h
        t = last
    assert a.getFloat64([time_vr]) == [t]
    data = a.serializeFMUState(a.getFMUState())
    ahead = []
    for _ in range(5):
        a.doStep(t + len(ahead) * h, h)
        ahead.append(a.getFloat64(outputs))
    b = fresh("b")
    b.setFMUState(b.deserializeFMUState(data))
    assert b.getFloat64([time_vr]) == [t]
    replay = []
    for k in range(5):
        b.doStep(t + k * h, h)
        replay.append(b.getFloat64(outputs))
    assert replay == ahead
    for fmu in (a, b):
        fmu.terminate()
        fmu.freeInstance()


def test_the_fmi3_misuse_battery_finds_nothing(model, tmp_path):
    unzipped = extract(str(fmu3_path(model)), unzipdir=str(tmp_path / "u"))
    result = tmp_path / "misuse3.json"
    proc = subprocess.run([sys.executable, str(HERE / "misuse3.py"), model, unzipped, str(result)],
                          capture_output=True, text=True, timeout=300, cwd=HERE)
    assert proc.returncode == 0, (
        f"the FMI 3.0 misuse battery ended with {proc.returncode}:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    data = json.loads(result.read_text())
    print(f"{model}: {data['cases']} FMI 3.0 misuse cases, {len(data['failures'])} failures")
    # Without a parameter value that ends in Error (Gain, FirstOrderLag) the cases in
    # the Error state are not run.
    assert data["cases"] > (350 if data["error_state"] else 300)
    assert not data["failures"], f"{len(data['failures'])} of {data['cases']} cases failed:\n" + "\n".join(
        data["failures"][:40])

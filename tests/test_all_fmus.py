"""Every bundled FMU through fmpy: validation, packaging, reference results
across masters (our Rust master wrote extra/, fmpy reruns it), reset, FMU
state, threads, misuse. New FMUs in target/fmu are picked up automatically."""

import csv
import io
import math
import subprocess
import threading
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from conftest import FMI3_FUNCTIONS, FMU_DIR, Instance, fmu_path, MODELS

FMUS = MODELS
FMI2_CS_FUNCTIONS = 34


@pytest.fixture(params=FMUS)
def model(request):
    return request.param


def test_validate_fmu_finds_no_problem(model):
    assert validate_fmu(str(fmu_path(model))) == []


def test_archive_layout_documentation_and_exports(model, tmp_path):
    with zipfile.ZipFile(fmu_path(model)) as z:
        names = set(z.namelist())
        assert "modelDescription.xml" in names
        assert f"binaries/linux64/{model}.so" in names
        doc = z.read("documentation/index.html").decode()
        ref_dir = "extra/org.fmi-standard.fmi-ls-ref"
        assert f"{ref_dir}/fmi-ls-manifest.xml" in names
        assert f"{ref_dir}/{model}_ref.csv" in names
        z.extract(f"binaries/linux64/{model}.so", tmp_path)
    assert "{{" not in doc, "an unfilled placeholder in the documentation"
    assert "<svg" in doc and "<table" in doc
    out = subprocess.run(
        ["nm", "-D", "--defined-only", str(tmp_path / "binaries" / "linux64" / f"{model}.so")],
        capture_output=True, text=True, check=True,
    ).stdout
    symbols = sorted(line.split()[-1] for line in out.splitlines() if line.strip())
    fmi2 = [s for s in symbols if s.startswith("fmi2")]
    assert len(fmi2) == FMI2_CS_FUNCTIONS, fmi2
    # The same library serves the FMI 3.0 twin: its 75 functions and nothing else.
    assert set(symbols) - set(fmi2) == FMI3_FUNCTIONS, symbols


def reference(model):
    with zipfile.ZipFile(fmu_path(model)) as z:
        text = z.read(f"extra/org.fmi-standard.fmi-ls-ref/{model}_ref.csv").decode()
    rows = list(csv.reader(io.StringIO(text)))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    return header, data


def test_fmpy_reproduces_the_reference_results_of_the_rust_master(model):
    header, data = reference(model)
    names = header[1:]
    t = data[:, 0]
    res = simulate_fmu(
        str(fmu_path(model)), start_time=t[0], stop_time=t[-1], output_interval=t[1] - t[0], output=names,
    )
    # fmpy records the initial point too; align on time
    assert len(res) >= len(t)
    idx = [int(np.argmin(np.abs(res["time"] - tk))) for tk in t]
    for j, n in enumerate(names):
        got = res[n][idx]
        want = data[:, j + 1]
        scale = max(1e-12, float(np.max(np.abs(want))))
        err = float(np.max(np.abs(got - want))) / scale
        # Same FMU, same steps, same held inputs: only the masters differ.
        assert err < 1e-9, f"{n}: relative difference {err}"


def outputs(inst):
    return [v.name for v in inst.md.modelVariables if v.causality == "output" and v.type == "Real"]


def steps(inst, n, h, t0=0.0):
    names = outputs(inst)
    out, t = [], t0
    for _ in range(n):
        inst.fmu.doStep(t, h)
        t += h
        out.append(inst.real(*names))
    return np.array(out, dtype=float), t


def step_size(inst):
    de = inst.md.defaultExperiment
    return float(de.stepSize) if de is not None and de.stepSize else 0.01


def test_reset_and_rerun_is_identical(model, unzipped):
    inst = Instance(model, unzipped(model))
    h = step_size(inst)
    inst.start()
    a, _ = steps(inst, 50, h)
    inst.fmu.reset()
    inst.start()
    b, _ = steps(inst, 50, h)
    assert np.array_equal(a, b)
    inst.free()


def test_fmu_state_serialized_restores_bit_exactly_in_another_instance(model, unzipped):
    inst = Instance(model, unzipped(model))
    h = step_size(inst)
    inst.start()
    _, t = steps(inst, 17, h)
    state = inst.fmu.getFMUstate()
    data = inst.fmu.serializeFMUstate(state)
    a, _ = steps(inst, 40, h, t)
    inst.fmu.setFMUstate(state)
    b, _ = steps(inst, 40, h, t)
    other = Instance(model, unzipped(model), name="other")
    other.start()
    s2 = other.fmu.deSerializeFMUstate(data)
    other.fmu.setFMUstate(s2)
    c, _ = steps(other, 40, h, t)
    assert np.array_equal(a, b) and np.array_equal(a, c)
    for bad in (data[:-1], data[: len(data) // 2], b"\0" * len(data)):
        with pytest.raises(FMICallException):
            inst.fmu.deSerializeFMUstate(bad)
    inst.fmu.freeFMUstate(state)
    other.fmu.freeFMUstate(s2)
    inst.free()
    other.free()


def test_four_threads_with_their_own_instances_agree(model, unzipped):
    results = [None] * 4

    def work(k):
        inst = Instance(model, unzipped(model), name=f"thread{k}")
        inst.start()
        results[k], _ = steps(inst, 200, step_size(inst))
        inst.free()

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    [th.start() for th in threads]
    [th.join() for th in threads]
    for r in results[1:]:
        assert np.array_equal(results[0], r)


def test_illegal_calls_are_refused_with_a_reason(model, unzipped):
    inst = Instance(model, unzipped(model))
    with pytest.raises(FMICallException):
        inst.fmu.doStep(0.0, 0.1)
    with pytest.raises(FMICallException):
        inst.fmu.exitInitializationMode()
    inst.start()
    with pytest.raises(FMICallException):
        inst.fmu.getReal([987654])
    out = outputs(inst)[0]
    with pytest.raises(FMICallException):
        inst.fmu.setReal([inst.vr[out]], [1.0])
    with pytest.raises(FMICallException):
        inst.fmu.doStep(0.0, 0.0)
    with pytest.raises(FMICallException):
        inst.fmu.doStep(1.0, 0.1)
    errors = inst.errors()
    assert len(errors) >= 6 and all(errors), errors
    assert any("Instantiated" in m for m in errors)
    assert any("987654" in m for m in errors)
    inst.free()


def test_a_non_finite_input_is_refused_when_set_and_the_run_goes_on(model, unzipped):
    inst0 = Instance(model, unzipped(model))
    inputs = [v.name for v in inst0.md.modelVariables if v.causality == "input" and v.type == "Real"]
    inst0.free()
    for name in inputs:
        for bad in (math.nan, math.inf, -math.inf):
            inst = Instance(model, unzipped(model))
            h = step_size(inst)
            inst.start()
            steps(inst, 3, h)
            vr = inst.vr[name]
            before = list(inst.fmu.getReal([inst.vr[n] for n in outputs(inst)]))
            held = inst.fmu.getReal([vr])
            with pytest.raises(FMICallException):
                inst.set(**{name: bad})
            assert any(name in m and "modelDescription" in m for m in inst.errors()), (name, inst.errors())
            assert inst.fmu.getReal([vr]) == held, "the refused value was not taken"
            after = list(inst.fmu.getReal([inst.vr[n] for n in outputs(inst)]))
            assert before == after, name
            # The instance is not in Error: the run goes on with the held input.
            inst.fmu.doStep(3 * h, h)
            inst.free()

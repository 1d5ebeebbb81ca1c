"""Hardening of every bundled FMU from Python.

- The API misuse battery (tests/misuse.py): every fmi2 function in every state of the
  CS state machine with valid arguments, null pointers, unknown and wrong-type value
  references, bad steps; fmi2Instantiate misuse; NaN and +-inf into every Real input
  and parameter; then fmi2Reset and a rerun of the reference result. One child process
  per FMU, so that a crash is seen as a crash. The number of cases is printed and
  written to target/hardening/misuse_cases.txt.
- FMU state: get/set/serialize/deserialize at seeded random points continue the
  trajectory bit-exactly; a state serialized here restores in another process.

The memory, thread and long-run checks are in crates/cosim/tests/hardening.rs.
"""

import json
import os
import random
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave

from conftest import FMU_DIR, ROOT, callbacks, fmu_path, MODELS
from state_restore import real_outputs, step, step_size

FMUS = MODELS
HERE = Path(__file__).resolve().parent
OUT = ROOT / "target" / "hardening"
COUNTS = {}
# Failures found by the battery and not fixed yet (prefixes of the failure text);
# they xfail instead of failing. Remove an entry when its FMU is fixed.
KNOWN_ISSUES: dict = {}


@pytest.fixture(params=FMUS)
def model(request):
    return request.param


def test_misuse_battery(model, unzipped, tmp_path):
    foreign = FMUS[(FMUS.index(model) + 1) % len(FMUS)] if len(FMUS) > 1 else None
    result = tmp_path / "misuse.json"
    args = [sys.executable, str(HERE / "misuse.py"), model, unzipped(model), str(result)]
    if foreign:
        args.append(unzipped(foreign))
    proc = subprocess.run(args, capture_output=True, text=True, timeout=300, cwd=HERE)
    assert proc.returncode == 0, (
        f"the misuse battery process ended with {proc.returncode} "
        f"({'killed by signal ' + str(-proc.returncode) if proc.returncode < 0 else 'an exception'}):\n"
        f"{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    )
    data = json.loads(result.read_text())
    COUNTS[model] = data["cases"]
    OUT.mkdir(parents=True, exist_ok=True)
    per_model = OUT / "misuse_cases.json"
    known = json.loads(per_model.read_text()) if per_model.exists() else {}
    known[model] = data["cases"]
    per_model.write_text(json.dumps(known, indent=1, sort_keys=True))
    print(f"{model}: {data['cases']} misuse cases, {len(data['failures'])} failures")
    assert data["cases"] > 300
    known = [f for f in data["failures"] if any(f.startswith(k) for k in KNOWN_ISSUES.get(model, ()))]
    others = [f for f in data["failures"] if f not in known]
    assert not others, f"{len(others)} of {data['cases']} cases failed:\n" + "\n".join(others[:40])
    if known:
        pytest.xfail(f"{len(known)} known issue(s), reported to be fixed: " + "; ".join(known))


def test_misuse_case_count():
    """Runs after the battery (file order): prints and records how many cases ran."""
    if not COUNTS:
        pytest.skip("the misuse battery did not run in this session")
    total = sum(COUNTS.values())
    OUT.mkdir(parents=True, exist_ok=True)
    lines = [f"{m} {n}" for m, n in sorted(COUNTS.items())] + [f"total {total}"]
    (OUT / "misuse_cases.txt").write_text("\n".join(lines) + "\n")
    print(f"misuse battery: {total} cases over {len(COUNTS)} FMUs ({', '.join(lines[:-1])})")
    assert total > 300 * len(COUNTS)


# fmu_export's Snapshot<M> has no #[repr(C)]: its `tag` (checked to refuse another
# model's FMUstate) sits at a model-dependent offset, so the check itself reads outside
# a smaller foreign snapshot. Set to True once Snapshot is #[repr(C)] with `tag` first.
SNAPSHOT_TAG_FIXED = True


@pytest.mark.parametrize("target", FMUS)
def test_foreign_fmu_state_is_refused_without_reading_past_it(target, unzipped):
    """An 8-byte foreign FMUstate (just a tag) right before an inaccessible page, handed
    to fmi2SetFMUstate / SerializedFMUstateSize / FreeFMUstate: refused with fmi2Error
    naming another model; reading past its 8 bytes would kill the child with SIGSEGV."""
    proc = subprocess.run([sys.executable, str(HERE / "misuse.py"), "--cross", unzipped(target)],
                          capture_output=True, text=True, timeout=60, cwd=HERE)
    if proc.returncode < 0 and not SNAPSHOT_TAG_FIXED:
        pytest.xfail(f"known: {target} read past a foreign FMUstate (signal {-proc.returncode})")
    assert proc.returncode == 0, proc.stdout + proc.stderr[-3000:]
    assert "statuses [3, 3, 3]" in proc.stdout and "another model" in proc.stdout, proc.stdout


# --- FMU state -----------------------------------------------------------------------

def slave(model, unzipdir, name):
    md = read_model_description(unzipdir)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=model, instanceName=name)
    fmu.instantiate(callbacks=callbacks())
    return md, fmu


def started(model, unzipdir, name):
    md, fmu = slave(model, unzipdir, name)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    return md, fmu


def bits(rows):
    return np.array(rows, dtype=float).view(np.uint64)


N_STEPS = 300


def reference_run(model, unzipdir):
    md, fmu = started(model, unzipdir, "reference")
    h = step_size(md)
    rows = [step(fmu, md, k, h) for k in range(N_STEPS)]
    fmu.freeInstance()
    return bits(rows)


def test_fmu_state_at_random_points_continues_bit_exactly(model, unzipped):
    """Seeded random checkpoints; at each, one of: get + set after a diverted excursion,
    serialize + deserialize + set after an excursion, deserialize into a second (fresh,
    never initialized) instance. The continued trajectory equals the uninterrupted one."""
    d = unzipped(model)
    ref = reference_run(model, d)
    rng = random.Random(20240613 + sum(map(ord, model)))
    md, fmu = started(model, d, "checkpointed")
    h = step_size(md)
    points = sorted(rng.sample(range(1, N_STEPS - 40), 8))
    k, done = 0, []
    for p in points:
        while k < p:
            assert np.array_equal(bits([step(fmu, md, k, h)])[0], ref[k]), (model, k)
            k += 1
        op = rng.choice(["get/set", "serialize", "other instance"])
        state = fmu.getFMUstate()
        data = fmu.serializeFMUstate(state)
        excursion = rng.randint(1, 30)
        for j in range(excursion):  # a different path, with other inputs
            step(fmu, md, k + j, h, perturbed=True)
        if op == "get/set":
            fmu.setFMUstate(state)
            target = fmu
        elif op == "serialize":
            fmu.freeFMUstate(state)
            state = fmu.deSerializeFMUstate(data)
            fmu.setFMUstate(state)
            target = fmu
        else:
            _, other = slave(model, d, f"other{p}")
            s2 = other.deSerializeFMUstate(data)
            other.setFMUstate(s2)
            other.freeFMUstate(s2)
            target = other
        for j in range(10):
            got = bits([step(target, md, k + j, h)])[0]
            assert np.array_equal(got, ref[k + j]), f"{model}: after {op} at step {k}, step {k + j} differs"
        if target is not fmu:
            target.freeInstance()
            fmu.setFMUstate(state)  # back on the main path
        else:
            fmu.setFMUstate(state)
        fmu.freeFMUstate(state)
        done.append((p, op, excursion))
    while k < N_STEPS:
        assert np.array_equal(bits([step(fmu, md, k, h)])[0], ref[k]), (model, k)
        k += 1
    fmu.freeInstance()
    print(f"{model}: checkpoints (step, operation, excursion) {done}")


def test_fmu_state_serialized_here_restores_in_another_process(model, unzipped, tmp_path):
    d = unzipped(model)
    ref = reference_run(model, d)
    k = random.Random(7 + sum(map(ord, model))).randint(5, N_STEPS // 2)
    md, fmu = started(model, d, "writer")
    h = step_size(md)
    for j in range(k):
        step(fmu, md, j, h)
    state = fmu.getFMUstate()
    (tmp_path / "state.bin").write_bytes(fmu.serializeFMUstate(state))
    fmu.freeFMUstate(state)
    fmu.freeInstance()
    n = N_STEPS - k
    out = tmp_path / "continued.npy"
    proc = subprocess.run(
        [sys.executable, str(HERE / "state_restore.py"), model, d, str(tmp_path / "state.bin"), str(k), str(n), str(out)],
        capture_output=True, text=True, timeout=120, cwd=HERE,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    got = np.load(out).view(np.uint64)
    assert got.shape == ref[k:].shape
    assert np.array_equal(got, ref[k:]), f"{model}: the other process continues differently from step {k}"

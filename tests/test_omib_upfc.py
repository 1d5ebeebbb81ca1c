"""OmibUpfc through fmpy: validation, inputs, reset, FMU state, threads, misuse."""

import math
import threading

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from conftest import Instance, fmu_path

P_MAX = 1.075 * 1.0 / 0.85
DELTA_S = math.asin(1.1 / P_MAX)


def test_validate_fmu_finds_no_problem():
    problems = validate_fmu(str(fmu_path("OmibUpfc")))
    assert problems == []


def test_simulate_with_a_power_step_reaches_the_analytic_steady_state():
    # P_m steps from 1.1 to 1.0 pu at t = 2 s. With the PID feedback the integral
    # action holds delta at delta_s and the storage takes the difference:
    # P_upfc -> P_mref - P_m = 0.1 pu. Without feedback delta -> asin(P_m / P_max).
    signals = np.array([(0.0, 1.1), (2.0, 1.1), (2.0, 1.0), (30.0, 1.0)], dtype=[("time", float), ("P_m", float)])
    res = simulate_fmu(
        str(fmu_path("OmibUpfc")),
        stop_time=30.0,
        output_interval=0.01,
        input=signals,
        start_values={"delta_start": DELTA_S},
        output=["delta", "P_upfc", "P_e", "P_m"],
    )
    before = res[res["time"] < 1.99]
    assert np.all(np.abs(before["delta"] - DELTA_S) < 1e-6)
    assert abs(res["delta"][-1] - DELTA_S) < 1e-4
    assert abs(res["P_upfc"][-1] - 0.1) < 1e-3
    assert abs(res["P_e"][-1] - 1.1) < 1e-3
    # it did move in between: the step is seen by the FMU
    assert np.max(np.abs(res["delta"] - DELTA_S)) > 1e-3

    res0 = simulate_fmu(
        str(fmu_path("OmibUpfc")),
        stop_time=30.0,
        output_interval=0.01,
        input=signals,
        start_values={"delta_start": DELTA_S, "feedback": False},
        output=["delta"],
    )
    assert abs(res0["delta"][-1] - math.asin(1.0 / P_MAX)) < 1e-3


def run_steps(inst, n, h=0.01, t0=0.0, names=("delta", "ddelta", "E_upfc", "H")):
    out = []
    t = t0
    for _ in range(n):
        inst.fmu.doStep(t, h)
        t += h
        out.append(inst.real(*names))
    return np.array(out), t


def test_reset_and_rerun_is_identical(unzipped):
    inst = Instance("OmibUpfc", unzipped("OmibUpfc"))
    inst.start(K_Pe=1.5)
    a, _ = run_steps(inst, 300)
    inst.fmu.reset()
    # after reset the start values are back: K_Pe is 1.0 again
    inst.start(K_Pe=1.5)
    b, _ = run_steps(inst, 300)
    assert np.array_equal(a, b)
    inst.fmu.reset()
    inst.start()
    c, _ = run_steps(inst, 300)
    assert not np.array_equal(a, c), "reset restored the start value of K_Pe, so the run differs"
    inst.free()


def test_state_save_restore_and_serialize_round_trip_bit_exactly(unzipped):
    inst = Instance("OmibUpfc", unzipped("OmibUpfc"))
    inst.start()
    _, t = run_steps(inst, 123)
    state = inst.fmu.getFMUState()
    serialized = inst.fmu.serializeFMUstate(state)
    a, _ = run_steps(inst, 200, t0=t)
    inst.fmu.setFMUState(state)
    b, _ = run_steps(inst, 200, t0=t)
    restored = inst.fmu.deSerializeFMUstate(serialized)
    inst.fmu.setFMUState(restored)
    c, _ = run_steps(inst, 200, t0=t)
    assert np.array_equal(a, b) and np.array_equal(a, c)
    # a state restores in a fresh instance too
    other = Instance("OmibUpfc", unzipped("OmibUpfc"), name="other")
    other.start()
    s2 = other.fmu.deSerializeFMUstate(serialized)
    other.fmu.setFMUState(s2)
    d, _ = run_steps(other, 200, t0=t)
    assert np.array_equal(a, d)
    # corrupted bytes are refused with a reason
    bad = bytearray(serialized)
    bad[len(bad) // 2] ^= 0xFF
    with pytest.raises(FMICallException):
        inst.fmu.deSerializeFMUstate(bytes(bad))
    assert any("refused" in m for m in inst.errors())
    for s in (state, restored, s2):
        (inst if s is not s2 else other).fmu.freeFMUState(s)
    inst.free()
    other.free()


def test_four_threads_with_their_own_instances_agree(unzipped):
    results = [None] * 4

    def work(k):
        inst = Instance("OmibUpfc", unzipped("OmibUpfc"), name=f"thread{k}")
        inst.start(K_De=1.0)
        results[k], _ = run_steps(inst, 2000, h=0.001)
        inst.free()

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    for r in results[1:]:
        assert np.array_equal(results[0], r)


def test_illegal_calls_return_errors_with_a_logged_reason(unzipped):
    inst = Instance("OmibUpfc", unzipped("OmibUpfc"))
    with pytest.raises(FMICallException):
        inst.fmu.doStep(0.0, 0.1)
    assert any("fmi2DoStep" in m and "Instantiated" in m for m in inst.errors())
    inst.start(stop_time=1.0)
    with pytest.raises(FMICallException):
        inst.fmu.setReal([inst.vr["delta"]], [1.0])
    with pytest.raises(FMICallException):
        inst.fmu.getReal([12345])
    assert any("unknown value reference 12345" in m for m in inst.errors())
    with pytest.raises(FMICallException):
        inst.fmu.doStep(0.0, -0.1)
    inst.free()

    inst = Instance("OmibUpfc", unzipped("OmibUpfc"))
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    inst.set(P_mref=1.3)
    with pytest.raises(FMICallException):
        inst.fmu.exitInitializationMode()
    assert any("no equilibrium" in m for m in inst.errors())
    inst.free()


def test_nan_input_is_refused_and_keeps_the_state(unzipped):
    inst = Instance("OmibUpfc", unzipped("OmibUpfc"))
    inst.start()
    run_steps(inst, 10)
    before = inst.real("delta", "ddelta", "P_m")
    with pytest.raises(FMICallException):
        inst.set(P_m=float("nan"))
    assert inst.real("delta", "ddelta", "P_m") == before, "nothing changed"
    assert any("P_m = NaN is not a number" in m for m in inst.errors()), inst.errors()
    inst.free()


def test_wrong_guid_is_refused(unzipped):
    from fmpy.fmi2 import FMU2Slave

    d = unzipped("OmibUpfc")
    fmu = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=d, modelIdentifier="OmibUpfc")
    with pytest.raises(Exception):
        fmu.instantiate()

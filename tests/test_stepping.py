"""The stepping API of hsspfc_cosim.Simulator (initialize, set, get, step, step_until,
time): what an external engine drives. Its promises, checked against run():

- stepping a whole experiment records bit for bit what run() records;
- a value set on an input equals a connection from a constant source;
- errors name the variable and the FMU.
"""

import numpy as np
import pytest
import tomli_w

from conftest import FMU_DIR
from study import coupling

hsspfc_cosim = pytest.importorskip("hsspfc_cosim", reason="cargo xtask test installs crates/cosim_py")

pytestmark = pytest.mark.skipif(
    not all((FMU_DIR / f"{m}.fmu").exists() for m in [*coupling.MODELS.values(), "Gain"]),
    reason="the FMUs are not built (cargo xtask bundle)")

STOP = 20.0


def write(tmp_path, name, desc):
    path = tmp_path / name
    path.write_text(tomli_w.dumps(desc))
    return path


def reference(stop=STOP):
    return coupling.reference_description(fmu_dir=str(FMU_DIR), stop=stop)


def same(a, b, skip=()):
    assert [k for k in a if k not in skip] == [k for k in b if k not in skip]
    for name in a:
        if name in skip:
            continue
        assert np.array_equal(np.asarray(a[name]).view(np.uint64), np.asarray(b[name]).view(np.uint64)), name


def test_stepping_a_whole_run_is_run_bit_for_bit(tmp_path):
    path = write(tmp_path, "ref.toml", reference())
    sim = hsspfc_cosim.Simulator(path)
    ran = sim.run().signals
    assert sim.time is None
    sim.initialize()
    assert sim.time == 0.0
    n = round(STOP / sim.step_size)
    for _ in range(n):
        sim.step(sim.step_size)
    assert sim.time == ran["time"][-1]
    same(ran, sim.terminate())
    # step_until in chunks that end on and off whole seconds, and step() without h.
    sim.initialize()
    for t in (0.5, 3.0, 7.77, 12.0):
        sim.step_until(t)
        assert sim.time == ran["time"][round(t / sim.step_size)]
    sim.step()
    sim.step_until(STOP)
    same(ran, sim.terminate())
    # A second initialize gives the same again (the FMUs are reset), and with parameters.
    other = sim.run({"wind.V_hub": 9.0}, stop=10.0).signals
    sim.initialize({"wind.V_hub": 9.0}, stop=10.0)
    sim.step_until(10.0)
    assert sim.get("wt.omega_r") == other["wt.omega_r"][-1]
    same(other, sim.signals())


def test_get_reads_any_variable_and_the_time(tmp_path):
    sim = hsspfc_cosim.Simulator(write(tmp_path, "ref.toml", reference()))
    sim.initialize()
    sim.step_until(1.0)
    assert sim.get("time") == 1.0
    assert sim.get("pfc.law") == 2                      # an Integer parameter
    assert isinstance(sim.get("grid.feedback"), bool)    # a Boolean parameter
    assert sim.get("wt.P_e") == sim.signals()["wt.P_e"][-1]
    # An input reads what the connection set before the last step: pfc steps before wt,
    # so wt.T_g is pfc.T_g at the end of that step.
    assert sim.get("wt.T_g") == sim.signals()["pfc.T_g"][-1]


def test_a_held_input_equals_a_connection_from_a_constant(tmp_path):
    """The turbine in a constant 8 m/s: (a) wt.v connected from a Gain FMU whose output is
    8, declared first, run(); (b) the reference system (wt.v connected to the wind) with
    wt.v held at 8; (c) wt.v left unconnected and held at 8: the same records."""
    ref = reference()
    const = {"name": "const", "path": str(FMU_DIR / "Gain.fmu"), "parameters": {"k": 8.0}}
    a = reference()
    a["fmu"].insert(0, const)
    a["connection"] = [c for c in a["connection"] if c["to"] != "wt.v"]
    a["connection"].append({"from": "const.y", "to": "wt.v", "gain": 1.0})
    ran = hsspfc_cosim.run(write(tmp_path, "a.toml", a)).signals

    sim = hsspfc_cosim.Simulator(write(tmp_path, "b.toml", ref))
    sim.set("wt.v", 8.0)
    sim.initialize()
    sim.step_until(STOP)
    held = sim.terminate()
    same(ran, held)
    # The wind still reaches the controller: the record is not the unheld one.
    assert not np.array_equal(held["wt.omega_r"], sim.run().signals["wt.omega_r"])

    c = reference()
    c["connection"] = [x for x in c["connection"] if x["to"] != "wt.v"]
    free = hsspfc_cosim.Simulator(write(tmp_path, "c.toml", c))
    free.set("wt.v", 8)                 # an int for a Real input
    free.initialize()
    free.step_until(STOP)
    same(ran, free.terminate())


def test_set_between_steps_and_release(tmp_path):
    """(b) the reference system, wt.v connected to the wind; (c) wt.v unconnected and set
    before every step to the value the connection gives in (b): the same records. Then
    both hold wt.v at 9.5 m/s from t = 5 s: still the same. Released at 10 s, (b)'s
    input takes the wind's value again."""
    ref = reference()
    c = reference()
    c["connection"] = [x for x in c["connection"] if x["to"] != "wt.v"]
    b = hsspfc_cosim.Simulator(write(tmp_path, "b.toml", ref))
    wind = b.run().signals["wind.v"]       # the wind is declared first: wt.v gets wind(t + h)
    free = hsspfc_cosim.Simulator(write(tmp_path, "c.toml", c))
    b.initialize()
    free.set("wt.v", wind[0])              # what the connection gives in initialization
    free.initialize()
    for k in range(500):
        free.set("wt.v", wind[k + 1])
        free.step()
        b.step()
    assert b.time == free.time == 5.0
    for sim in (b, free):
        sim.set("wt.v", 9.5)
        sim.step_until(10.0)
        assert sim.get("wt.v") == 9.5
    same(b.signals(), free.signals())
    b.release("wt.v")
    b.step()
    assert b.get("wt.v") == b.get("wind.v") != 9.5


def test_errors_name_the_variable_and_the_fmu(tmp_path):
    sim = hsspfc_cosim.Simulator(write(tmp_path, "ref.toml", reference()))
    with pytest.raises(RuntimeError, match="not initialized"):
        sim.step()
    with pytest.raises(RuntimeError, match="not initialized"):
        sim.get("wt.P_e")
    with pytest.raises(ValueError, match=r'no FMU "turbine" \(the FMUs: wind, pfc, wt, grid\)'):
        sim.set("turbine.v", 1.0)
    with pytest.raises(ValueError, match=r'FMU "wt" \(WindTurbine\) has no variable "vv" \(did you mean "v"'):
        sim.set("wt.vv", 1.0)
    with pytest.raises(ValueError, match=r'"wt.P_e".*FMU "wt".*not an input \(causality output\)'):
        sim.set("wt.P_e", 1.0)
    with pytest.raises(ValueError, match=r'"pfc.law".*not an input \(causality parameter\).*initialize'):
        sim.set("pfc.law", 1)
    with pytest.raises(ValueError, match=r'input "v" of FMU "wt" is Real'):
        sim.set("wt.v", "fast")
    with pytest.raises(ValueError, match='"<fmu>.<variable>"'):
        sim.set("v", 1.0)
    with pytest.raises(ValueError, match=r'"wt.v" is not held'):
        sim.release("wt.v")
    sim.initialize(stop=1.0)
    with pytest.raises(ValueError, match=r'FMU "grid" \(OmibUpfc\) has no variable "P_x"'):
        sim.get("grid.P_x")
    with pytest.raises(RuntimeError, match="positive and finite"):
        sim.step(-0.01)
    with pytest.raises(RuntimeError, match="positive and finite"):
        sim.step(float("nan"))
    sim.step_until(1.0)
    with pytest.raises(RuntimeError, match="pass the stop time 1"):
        sim.step()
    with pytest.raises(RuntimeError, match="not before the current time"):
        sim.step_until(0.5)
    # A value the FMU refuses (a negative wind) fails the step, naming the FMU.
    sim.initialize()
    sim.set("wt.v", float("nan"))
    with pytest.raises(RuntimeError, match='FMU "wt"'):
        sim.step()
    assert sim.time is None             # the failed run is over; a new one starts cleanly
    sim.initialize()
    sim.step()
    assert sim.time == 0.01

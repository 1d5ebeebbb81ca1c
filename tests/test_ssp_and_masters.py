"""The coupled system (paper Sec. V) as an SSP, run by three masters, and every FMU alone in
libcosim and ecos.

* examples/ssp/make_ssp.py writes the SSP; fmpy.ssp (Jacobi, fixed step) and libcosim
  (fixed-step Jacobi) run it unchanged; the project's Rust master runs the same system from
  TOML (Gauss-Seidel in declaration order wind, pfc, wt, grid).
* The wind has no inputs: every master must give the same samples (to 1e-12, or to the
  communication-time rounding of fmpy.ssp, which accumulates t += h).
* The rest differ by the coupling scheme only: Jacobi feeds every input the source's value
  at t, Gauss-Seidel feeds forward edges (wind->pfc, wind->wt, pfc->wt, wt->grid) the value
  at t + h. A signal s therefore differs by what it changes over a few steps: the
  tolerance is K h max|ds/dt| with K = 5 (three delayed edges in series on the path
  wind -> pfc -> wt -> grid, the feedback loop, and margin; measured K <= 4), and halving h
  must roughly halve the difference (ratio in [1.5, 2.6]): the test that it is the
  scheme and not a bug.
* fmpy.ssp starts every input at 0.0 for the first step (it neither propagates initial
  outputs nor uses start values there): an O(h) pulse whose effect on the rate-limited
  torque actuator takes a few tenths of a second to wash out, so fmpy.ssp is compared on
  t >= 0.5 s. make_ssp binds the inputs' start values to the sources' initial outputs, so
  the FMUs' initial states agree in every master.
"""

import csv
import importlib.util
import io
import math
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from conftest import FMU_DIR, ROOT, fmu_path, MODELS

sys.path.insert(0, str(ROOT))
from study import coupling  # noqa: E402

COSIM = ROOT / "target" / "release" / "cosim"
STOP = 60.0
STEPS = (0.01, 0.005)
# the compared signals (make_ssp connector names); wt.P_e is the turbine's electrical power,
# grid.P_e the power the OMIB delivers to the bus
SIGNALS = ["wind.v", "wt.omega_r", "pfc.T_g", "grid.delta", "wt.P_e", "grid.P_e", "pfc.v_hat"]
K_SCHEME = 5.0
FMPY_SETTLE = 0.5  # s, fmpy.ssp's zero-input first step washes out (see the module docstring)


def load_make_ssp():
    spec = importlib.util.spec_from_file_location("make_ssp", ROOT / "examples" / "ssp" / "make_ssp.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


make_ssp = load_make_ssp()


def require_fmus():
    for _, model, _, _ in make_ssp.COMPONENTS:
        fmu_path(model)


def quiet_libcosim():
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.ERROR)


def rust_description(stop, step, output):
    """The SSP's system for the Rust master: same FMUs, parameters, connections, in the SSP's order."""
    fmus = [(inst, FMU_DIR / f"{model}.fmu", params) for inst, model, params, _ in make_ssp.COMPONENTS]
    desc = coupling.description(fmus, make_ssp.CONNECTIONS, SIGNALS, stop, step, output)
    return coupling.description_text(desc, "tests/test_ssp_and_masters.py")


def run_rust(tmp, step):
    desc = tmp / f"system_{step}.toml"
    out = tmp / f"rust_{step}.csv"
    desc.write_text(rust_description(STOP, step, str(out)))
    p = subprocess.run([str(COSIM), "run", "--quiet", str(desc)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr + p.stdout
    d = np.genfromtxt(out, delimiter=",", names=True, deletechars="")
    # rows at t_k = k h, k = 0..N; compare t_1..t_N
    return {s: d[s][1:] for s in SIGNALS}, d["time"][1:]


def run_fmpy_ssp(ssp, step):
    from fmpy.ssp.simulation import simulate_ssp

    n = int(round(STOP / step))
    r = simulate_ssp(str(ssp), stop_time=STOP, step_size=step, parameter_set=make_ssp.fmpy_parameter_set(ssp))
    # simulate_ssp records each row with the time at the *start* of the step and the values
    # after it, and accumulates time += h (so it may do one extra step): row i = t_{i+1}
    assert len(r) >= n
    res = {s: np.asarray(r[s][:n], dtype=float) for s in SIGNALS}
    res["comm_time_end"] = np.asarray(r["time"][:n]) + step  # the FMUs' t + h, as fmpy computed it
    res["wind.dv_dt"] = np.asarray(r["wind.dv_dt"][:n])
    return res


def run_libcosim(ssp, step):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    quiet_libcosim()
    n = int(round(STOP / step))
    ex = CosimExecution.from_ssp_file(str(ssp), step_size=int(round(step * 1e9)))
    assert ex is not None and ex.num_slaves() == len(make_ssp.COMPONENTS)
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    index = {s.name.decode(): s.index for s in ex.slave_infos()}
    vr = {c: {v.name.decode(): v.reference for v in ex.slave_variables(i)} for c, i in index.items()}
    picks = [(index[s.split(".")[0]], vr[s.split(".")[0]][s.split(".")[1]]) for s in SIGNALS]
    out = np.empty((n, len(SIGNALS)))
    for k in range(n):
        assert ex.step(1)
        for j, (i, ref) in enumerate(picks):
            out[k, j] = obs.last_real_values(i, [ref])[0]
    # integer-nanosecond time: exactly n steps of h
    assert ex.status().current_time == int(round(step * 1e9)) * n
    return {s: out[:, j] for j, s in enumerate(SIGNALS)}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """{h: (rust, fmpy_ssp, libcosim, t)} for both step sizes."""
    require_fmus()
    if not COSIM.exists():
        pytest.fail(f"{COSIM} is missing: run `cargo xtask bundle` first")
    tmp = tmp_path_factory.mktemp("ssp")
    out = {}
    for h in STEPS:
        ssp = make_ssp.write_ssp(tmp / f"system_{h}.ssp", FMU_DIR, stop=STOP, step=h)
        rust, t = run_rust(tmp, h)
        out[h] = (rust, run_fmpy_ssp(ssp, h), run_libcosim(ssp, h), t)
    return out


def test_ssp_archive_is_valid_and_complete(tmp_path):
    require_fmus()
    from fmpy.ssp.ssd import read_ssd  # validates against the SSP 1.0 schema

    ssp = make_ssp.write_ssp(tmp_path / "system.ssp", FMU_DIR)
    with zipfile.ZipFile(ssp) as z:
        names = set(z.namelist())
    assert "SystemStructure.ssd" in names
    assert {f"resources/{m}.fmu" for _, m, _, _ in make_ssp.COMPONENTS} <= names
    system = read_ssd(str(ssp)).system
    assert [c.name for c in system.elements] == [c[0] for c in make_ssp.COMPONENTS]
    for comp in system.elements:
        assert all(c.kind in ("input", "output") for c in comp.connectors)
    params = {p.name: p.value for p in make_ssp.fmpy_parameter_set(ssp).parameters}
    cp_max = float(coupling.repository_variables("PowerFlowController")["C_p_max"]["start"])
    assert cp_max == pytest.approx(0.480011903, abs=1e-9)
    p_base = (0.5 * 1.225 * math.pi * 21.65 ** 2 * cp_max * 7 ** 3 - 400 * (7.7 * 7 / 21.65) ** 2) / 1.1
    assert params["wt.P_base"] == pytest.approx(p_base, rel=1e-15)
    assert params["pfc.law"] == 2 and params["grid.delta_start"] == 1.8
    assert params["grid.feedback"] is True and params["grid.feedforward"] is True


def test_wind_is_the_same_in_every_master(runs):
    for h, (rust, fm, lc, t) in runs.items():
        scale = np.max(np.abs(rust["wind.v"]))
        assert np.max(np.abs(lc["wind.v"] - rust["wind.v"])) < 1e-12 * scale, h
        # fmpy.ssp steps to its accumulated time: its samples are the record at those instants
        dt = fm["comm_time_end"] - t
        pred = rust["wind.v"] + fm["wind.dv_dt"] * dt
        assert np.max(np.abs(fm["wind.v"] - pred)) < 1e-12 * scale, h


def differences(runs, h):
    rust, fm, lc, t = runs[h]
    late = t >= FMPY_SETTLE
    out = {}
    for s in SIGNALS[1:]:
        out[s] = (float(np.max(np.abs(fm[s] - rust[s])[late])), float(np.max(np.abs(lc[s] - rust[s]))),
                  float(np.max(np.abs(fm[s] - lc[s])[late])))
    return out


def test_coupled_system_agrees_within_the_coupling_scheme_error(runs):
    report = []
    for h, (rust, fm, lc, t) in runs.items():
        d = differences(runs, h)
        for s, (df, dl, dfl) in d.items():
            rate = float(np.max(np.abs(np.diff(rust[s])))) / h
            tol = K_SCHEME * h * rate
            report.append(f"h={h} {s}: fmpy.ssp-Rust {df:.3g}, libcosim-Rust {dl:.3g}, fmpy.ssp-libcosim {dfl:.3g}, "
                          f"tol {tol:.3g}")
            assert df <= tol and dl <= tol, report[-1]
    print("\n".join(report))


def test_the_difference_is_first_order_in_the_step(runs):
    h1, h2 = STEPS
    d1, d2 = differences(runs, h1), differences(runs, h2)
    # the turbine and controller signals (the OMIB with feedforward cancels P_m - P_mref:
    # its differences are at most 1e-10 rad; they shrink with h or sit at rounding level)
    for s in ("wt.omega_r", "pfc.T_g", "wt.P_e", "pfc.v_hat"):
        for j, master in ((0, "fmpy.ssp"), (1, "libcosim")):
            ratio = d1[s][j] / d2[s][j]
            assert 1.5 <= ratio <= 2.6, f"{master} {s}: difference {d1[s][j]:.3g} at h={h1}, {d2[s][j]:.3g} at h={h2}"
    for s in ("grid.delta", "grid.P_e"):
        for j in (0, 1):
            rounding = 1e-12  # differences of a few ulps carry no coupling information
            assert d1[s][j] < 1e-6 and (d2[s][j] < d1[s][j] or d1[s][j] < rounding), (s, d1[s], d2[s])


# ---------------------------------------------------------------- every FMU alone

FMUS = MODELS
REF_TOL = 1e-9  # relative to the column's max abs, as test_all_fmus: same FMU, steps, held inputs


def reference(model):
    name = f"extra/org.fmi-standard.fmi-ls-ref/{model}_ref.csv"
    with zipfile.ZipFile(fmu_path(model)) as z:
        if name not in z.namelist():
            pytest.skip(f"{model}.fmu has no reference results ({name}); rebundle it")
        text = z.read(name).decode()
    rows = list(csv.reader(io.StringIO(text)))
    return rows[0][1:], np.array(rows[1:], dtype=float)


def compare_reference(model, names, data, got, time_error=0.0):
    """`time_error`: how far the master's communication points may be from k h (ecos accumulates
    t += h); each column may then be off by that times its rate (twice its largest sampled rate)."""
    for j, n in enumerate(names):
        want = data[:, j + 1]
        scale = max(1e-12, float(np.max(np.abs(want))))
        rate = float(np.max(np.abs(np.diff(want) / np.diff(data[:, 0]))))
        tol = REF_TOL + 2 * rate * time_error / scale
        err = float(np.max(np.abs(got[:, j] - want))) / scale
        assert err < tol, f"{model}.{n}: relative difference {err} (tolerance {tol})"


@pytest.mark.parametrize("model", FMUS)
def test_libcosim_reproduces_the_reference_results(model):
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    quiet_libcosim()
    names, data = reference(model)
    t = data[:, 0]
    h = t[1] - t[0]
    h_ns = int(round(h * 1e9))
    assert abs(h_ns * 1e-9 - h) < 1e-15
    ex = CosimExecution.from_step_size(step_size=h_ns)
    idx = ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_path(model)), instance_name="m"))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    vars_ = {v.name.decode(): v for v in ex.slave_variables(idx)}
    real = [vars_[n].reference for n in names if vars_[n].type == CosimVariableType.REAL.value]
    assert len(real) == len(names), "the reference has non-Real columns"
    got = np.empty((len(t), len(names)))
    got[0] = np.nan
    for k in range(1, len(t)):
        assert ex.step(1)
        got[k] = obs.last_real_values(idx, real)
    # libcosim has no row at the start (its observer sees values after initialization only
    # once a step ran): compare t_1..t_N
    compare_reference(model, names, data[1:], got[1:])


@pytest.mark.parametrize("model", FMUS)
def test_ecos_reproduces_the_reference_results(model):
    from ecospy.EcosSimulation import EcosSimulation
    from ecospy.EcosSimulationStructure import EcosSimulationStructure
    from ecospy.lib import EcosLib

    EcosLib.set_log_level("warn")
    names, data = reference(model)
    t = data[:, 0]
    h = t[1] - t[0]
    got = np.empty((len(t), len(names)))
    with EcosSimulationStructure() as ss:
        ss.add_model("m", str(fmu_path(model)))
        with EcosSimulation(structure=ss, step_size=h) as sim:
            sim.init()
            ids = [f"m::{n}" for n in names]
            got[0] = [sim.get_real(i) for i in ids]
            times = np.empty(len(t))
            times[0] = sim.get_time()
            for k in range(1, len(t)):
                times[k] = sim.step()
                got[k] = [sim.get_real(i) for i in ids]
            sim.terminate()
    # ecos accumulates its time (t += h): its communication points drift by rounding from k h
    time_error = float(np.max(np.abs(times - t)))
    assert time_error < 1e-12 * max(1.0, t[-1]) * len(t)
    compare_reference(model, names, data, got, time_error)


def test_ecos_sets_string_and_integer_parameters(tmp_path):
    """ecos can set String parameters (not every master can): a wind file played back."""
    from ecospy.EcosSimulation import EcosSimulation
    from ecospy.EcosSimulationStructure import EcosSimulationStructure
    from ecospy.lib import EcosLib

    EcosLib.set_log_level("warn")
    wind = tmp_path / "wind.csv"
    wind.write_text("time,speed\n0,5\n10,9\n")
    with EcosSimulationStructure() as ss:
        ss.add_model("w", str(fmu_path("TurbulentWind")))
        ss.add_parameter_set("file", {"w::wind_file": str(wind), "w::seed": 3})
        with EcosSimulation(structure=ss, step_size=0.5) as sim:
            sim.init(parameter_set="file")
            assert sim.get_integer("w::seed") == 3
            sim.step(10)
            assert sim.get_real("w::v") == pytest.approx(7.0, abs=1e-9)
            sim.terminate()

"""The paper's study end to end, shortened to 120 s: the coupled run through the
Rust master shows the paper's qualitative results, and the numbers in the
summary are the ones the recorded runs give."""

import math
import re
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT, fmu_path

sys.path.insert(0, str(ROOT))
from study import coupling  # noqa: E402

STOP = 120.0
TRANSIENT = 30.0


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    for m in ("TurbulentWind", "PowerFlowController", "WindTurbine", "OmibUpfc"):
        fmu_path(m)
    out = tmp_path_factory.mktemp("study")
    subprocess.run(
        [sys.executable, str(ROOT / "examples" / "paper_study.py"), str(out), "--stop", str(STOP),
         "--seeds", "1", "--no-sensitivity", "--fmu-dir", str(fmu_path("PowerFlowController").parent)],
        check=True, capture_output=True, text=True,
    )
    data = np.genfromtxt(out / "runs" / "paper.csv", delimiter=",", names=True, deletechars="")
    return out, data


def test_hsspfc_tracks_the_optimal_speed_more_closely_than_isc(study):
    _, d = study
    m = d["time"] >= TRANSIENT
    omega_opt = 7.7 * d["wind.v"][m] / 21.65
    rms = {c: math.sqrt(np.mean((d[f"{c}_wt.omega_r"][m] - omega_opt) ** 2)) for c in ("isc", "hss")}
    assert rms["hss"] < rms["isc"], rms


def test_feedforward_flattens_the_power_into_the_grid_and_delta_returns(study):
    _, d = study
    late = d["time"] >= TRANSIENT
    ds = d["omib2.delta_s"][0]
    assert abs(ds - math.asin(1.1 / (1.075 / 0.85))) < 1e-12
    p1, p2 = np.std(d["omib1.P_e"][late]), np.std(d["omib2.P_e"][late])
    # with the feedforward the bus sees P_mref exactly; with feedback alone it sees the wind
    assert p2 < 1e-9 and p1 > 1e-3, (p1, p2)
    # from the faulted start delta = 1.8 rad the angle returns to delta_s
    assert d["omib2.delta"][0] == pytest.approx(1.8)
    assert np.max(np.abs(d["omib2.delta"][late] - ds)) < 1e-6
    # the wind moves the machine angle of the feedback-only case, within its stable region
    assert np.all(d["omib1.delta"] < d["omib1.delta_u"]) and not np.any(d["omib1.synchronism_lost"] > 0.5)
    # the storage takes the wind's excess: P_upfc = P_mref - P_m with the feedforward, once settled
    err = np.abs(d["omib2.P_upfc"][late] - (1.1 - d["omib2.P_m"][late]))
    assert np.max(err) < 1e-6


def test_every_number_in_the_summary_comes_from_the_runs(study):
    out, d = study
    text = (out / "summary.md").read_text()
    m = d["time"] >= TRANSIENT
    isc, hss = np.mean(d["isc_wt.P_e"][m]) / 1e3, np.mean(d["hss_wt.P_e"][m]) / 1e3
    assert f"**{100 * (hss / isc - 1):+.2f} %**" in text
    # the per-law table comes from the base run, in which every law sees the same wind
    base = np.genfromtxt(out / "runs" / "base.csv", delimiter=",", names=True, deletechars="")
    mb = base["time"] >= TRANSIENT
    for prefix in ("isc", "hss", "hna", "hlit", "tsr", "kred"):
        p = np.mean(base[f"{prefix}_wt.P_e"][mb]) / 1e3
        zero = base[f"{prefix}_pfc.time_zero_power"][-1] - base[f"{prefix}_pfc.time_zero_power"][mb][0]
        row = next(line for line in text.splitlines() if line.startswith("| ") and f"| {p:.2f} | " in line)
        assert f"| {zero:.2f} |" in row, (prefix, row)
    e = d["omib2.E_upfc"][m]
    assert f"{np.max(e) - np.min(e):.4f} |" in text
    # the P_base of the coupled run is the base case's mean HSSPFC power over P_mref
    p_base = np.mean(base["hss_wt.P_e"][mb]) / 1.1
    assert re.search(rf"P_base = {p_base / 1e3:.2f} kW", text)
    # figures and their signals are written
    for k in range(4, 11):
        assert any(out.glob(f"fig{k}_*.png")) and any(out.glob(f"fig{k}_*.csv"))


def test_every_law_stays_within_its_ratings_and_delivers_without_zero_power_windows(study):
    """Base case (seed 1, 7 m/s): every law below 600 kW (1 % for the torque actuator's lag) and
    the rated speed (10 %); no zero-power time except the paper's literal law; beta is wired."""
    out, _ = study
    base = np.genfromtxt(out / "runs" / "base.csv", delimiter=",", names=True, deletechars="")
    for prefix in ("isc", "hss", "hna", "tsr", "kred"):
        assert np.max(base[f"{prefix}_wt.P_e"]) <= 1.01 * 600e3, prefix
        assert np.max(base[f"{prefix}_wt.omega_r"]) <= 1.1 * 41.7 * math.pi / 30, prefix
        assert base[f"{prefix}_pfc.time_zero_power"][-1] == 0.0, prefix
        assert np.all(base[f"{prefix}_pfc.beta"] >= 0.0)


def test_fig9_bus_power_is_wind_plus_upfc_power(study):
    """Sign convention of Fig. 9: P_upfc > 0 when the storage delivers, so once the swing has settled
    the power into the bus is P_wind + P_upfc (with the feedforward: P_mref)."""
    out, d = study
    f9 = np.genfromtxt(out / "fig9_power_flows.csv", delimiter=",", names=True, deletechars="")
    late = f9["time"] >= TRANSIENT
    err = np.abs(f9["P_bus_2"][late] - f9["P_wind_plus_P_upfc_2"][late])
    assert np.max(err) < 1e-6
    assert np.max(np.abs(f9["P_bus_2"][late] - 1.1)) < 1e-6
    # the opposite sign would leave the fluctuation in twice over
    assert np.std(f9["P_wind"][late] - f9["P_upfc_2"][late]) > 100 * np.std(f9["P_bus_2"][late])


def _rosco_table(path):
    """Pitch [deg], TSR and C_P matrix (rows TSR, columns pitch) of a ROSCO Cp_Ct_Cq file."""
    lines = path.read_text().splitlines()
    beta = np.array(lines[2].split(), float)
    tsr = np.array(lines[4].split(), float)
    i = next(k for k, line in enumerate(lines) if line.startswith("# Power coefficient")) + 2
    cp = np.array([lines[i + r].split() for r in range(len(tsr))], float)
    return beta, tsr, cp


@pytest.mark.parametrize("v", [5.0, 9.0, 12.0, 13.5])
def test_steady_operating_points_through_the_fmus_with_the_rosco_table(tmp_path, v):
    """WindTurbine with the shipped ROSCO-format table (cp_table), constant wind, every law with pitch wired:
    power, speed and pitch at the end of 300 s against the operating point solved here from the table alone
    (cubic spline, bisection): below rated the law's own curve, above rated rated speed and 600 kW with
    the pitch that sheds the rest (table pitch range 0-15 deg, so up to 13.5 m/s)."""
    from scipy.interpolate import RectBivariateSpline

    rho, radius, k_t, p_rated = 1.225, 21.65, 400.0, 600e3
    omega_rated = 41.7 * math.pi / 30
    table = ROOT / "fmus" / "wind_turbine" / "resources" / "Cp_Ct_Cq.CART_analytic.txt"
    beta_deg, tsr, cp = _rosco_table(table)
    spline = RectBivariateSpline(tsr, beta_deg, cp, kx=3, ky=3)
    p_aero = lambda w, b: 0.5 * rho * math.pi * radius ** 2 * float(spline(w * radius / v, b)[0, 0]) * v ** 3

    def bisect(f, lo, hi):
        flo = f(lo)
        assert flo * f(hi) <= 0, (lo, hi)
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            if (f(mid) > 0) == (flo > 0):
                lo = mid
            else:
                hi = mid
        return 0.5 * (lo + hi)

    k_opt = 0.5 * rho * math.pi * radius ** 5 * 0.480011903 / 7.7 ** 3
    curves = {1: k_opt, 2: None, 3: None, 4: 0.95 * k_opt}

    def expected(law):
        k = curves[law]
        w2 = 7.7 * v / radius if k is None else bisect(lambda w: p_aero(w, 0) / w - k * w * w, 0.9 * 7.7 * v / radius,
                                                        3 * 7.7 * v / radius)
        p2 = p_aero(w2, 0) - k_t * w2 ** 2
        if p2 <= p_rated and w2 <= omega_rated:
            return w2, 0.0, p2
        excess = lambda w: p_aero(w, 0) - k_t * w * w - p_rated
        if excess(omega_rated) < 0:
            return bisect(excess, min(w2, omega_rated), omega_rated), 0.0, p_rated
        return omega_rated, bisect(lambda b: p_aero(omega_rated, b) - k_t * omega_rated ** 2 - p_rated, 0, 15), p_rated

    fmus = [("wind", fmu_path("TurbulentWind"), {"V_hub": v, "I_ref": 0.0})]
    conns, sig = [], ["wind.v"]
    for law in (1, 2, 3, 4):
        w0 = expected(law)[0]
        fmus += [(f"pfc{law}", fmu_path("PowerFlowController"), {"law": law}),
                 (f"wt{law}", fmu_path("WindTurbine"), {"cp_table": str(table), "omega_r_start": 0.95 * w0})]
        conns += coupling.connections({"wind": "wind", "pfc": f"pfc{law}", "wt": f"wt{law}"})
        sig += [f"wt{law}.omega_r", f"wt{law}.P_e", f"pfc{law}.beta"]
    desc = tmp_path / "steady.toml"
    desc.write_text(coupling.description_text(coupling.description(fmus, conns, sig, 300.0, 0.02, "run.csv"),
                                              "tests/test_paper_study.py"))
    subprocess.run([str(ROOT / "target" / "release" / "cosim"), "run", "--quiet", str(desc)], check=True,
                   capture_output=True, text=True)
    d = np.genfromtxt(tmp_path / "run.csv", delimiter=",", names=True, deletechars="")
    tail = d["time"] >= 260.0
    for law in (1, 2, 3, 4):
        w_e, b_e, p_e = expected(law)
        w, b, p = (float(np.mean(d[f"wt{law}.omega_r"][tail])), math.degrees(float(np.mean(d[f"pfc{law}.beta"][tail]))),
                   float(np.mean(d[f"wt{law}.P_e"][tail])))
        assert abs(p - p_e) < 5e-3 * p_rated, (law, v, p, p_e)
        assert abs(b - b_e) < 0.3, (law, v, b, b_e)
        assert abs(w / w_e - 1) < 0.01, (law, v, w, w_e)
        assert np.max(d[f"wt{law}.P_e"]) <= 1.005 * p_rated

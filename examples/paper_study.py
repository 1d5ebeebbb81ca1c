#!/usr/bin/env python3
"""The paper's study through the FMUs (run by `cargo xtask paper`).

Every simulation is a co-simulation of the bundled FMUs by the project's Rust
master (`target/release/cosim`), described by a TOML file this script writes
next to the results. The script then reads the recorded CSVs and writes

  results/fig4_wind.png ... fig10_upfc_energy.png  the paper's Figs. 4-10
  results/fig*.csv                                   the signals of each figure
  results/comparison.md                              ISC vs HSSPFC over seeds and the sensitivity table
  results/summary.md                                 the study's numbers

Every number in the Markdown files is computed here from the recorded runs.

Coupling (paper Sec. V): TurbulentWind -> PowerFlowController <-> WindTurbine
-> OmibUpfc. The turbine is the OMIB's machine, on the base P_base chosen so
that its mean electrical power under HSSPFC in the same wind (measured in the
seed-1 comparison run, which therefore runs first) maps to P_mref = 1.1 pu: then
P_m(t) = P_e(t)/P_base varies around P_mref, as in the paper, and the UPFC
storage handles the fluctuation, not a mismatch of means.
"""

import argparse
import concurrent.futures as cf
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
RHO, R, LAMBDA_OPT, K_T, J_T = 1.225, 21.65, 7.7, 400.0, 3.9e5
P_MREF = 1.1
TRANSIENT = 30.0  # s excluded from the averages: the start of the controllers


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    return '"' + str(v).replace("\\", "\\\\").replace('"', '\\"') + '"'


def description(fmus, connections, signals, stop, step, output):
    lines = [
        "# written by examples/paper_study.py",
        "[experiment]",
        f"start = 0.0\nstop = {stop!r}\nstep = {step!r}\noutput = {toml_value(output)}",
        "",
    ]
    for name, model, params in fmus:
        lines += ["[[fmu]]", f"name = {toml_value(name)}", f"path = {toml_value(str(FMU_DIR / (model + '.fmu')))}"]
        if params:
            lines.append("[fmu.parameters]")
            lines += [f"{k} = {toml_value(v)}" for k, v in params.items()]
        lines.append("")
    for c in connections:
        lines += ["[[connection]]", f"from = {toml_value(c[0])}", f"to = {toml_value(c[1])}"]
        if len(c) > 2:
            lines += [f"{k} = {toml_value(v)}" for k, v in c[2].items()]
        lines.append("")
    lines += ["[record]", "signals = [" + ", ".join(toml_value(s) for s in signals) + "]", ""]
    return "\n".join(lines)


# The torque laws compared: (prefix, law, controller parameters, label). Every law runs with the
# controller's rated-power ceiling and pitch loop, beta wired to the turbine.
LAWS = [
    ("isc", 1, {}, "ISC (paper's baseline)"),
    ("hss", 2, {}, "adaptive HSSPFC (robust adaptation, braking limits; the default)"),
    ("hna", 2, dict(gamma_1=0.0, gamma_2=0.0), "non-adaptive HSSPFC (gamma_1 = gamma_2 = 0)"),
    ("hlit", 2, dict(adaptation=1, braking_limits=False), "HSSPFC as printed (paper's adaptation, no braking limits)"),
    ("hpa", 2, dict(adaptation=1), "HSSPFC with the paper's adaptation and the braking limits"),
    ("tsr", 3, {}, "ROSCO TSR-tracking PI torque control"),
    ("kred", 4, {}, "K omega^2 with the reduced gain 0.95 K_opt (Johnson et al. 2006)"),
]
LAW_LABEL = {prefix: label for prefix, _, _, label in LAWS}

_FIRST_WIND = {}


def first_wind_sample(seed, v_hub, stop):
    """The wind's first sample v(0) of TurbulentWind with this seed (one 10 ms run), so the rotor can start
    on the optimal speed of the wind it meets rather than of the mean."""
    key = (seed, v_hub, stop)
    if key not in _FIRST_WIND:
        import tempfile
        with tempfile.TemporaryDirectory() as tmp:
            desc = Path(tmp) / "wind.toml"
            desc.write_text(description([("wind", "TurbulentWind", dict(seed=seed, V_hub=v_hub, T_record=max(600.0, stop)))],
                                        [], ["wind.v"], 0.01, 0.01, "wind.csv"))
            subprocess.run([str(COSIM), "run", "--quiet", str(desc)], check=True, capture_output=True)
            d = np.genfromtxt(Path(tmp) / "wind.csv", delimiter=",", names=True, deletechars="")
            _FIRST_WIND[key] = float(d["wind.v"][0])
    return _FIRST_WIND[key]


def chain(prefix, law, wind="wind", pfc_params=None, wt_params=None, v_start=7.0):
    """A controller and a turbine driven by `wind`; the rotor starts at lambda_opt v_start / R."""
    pfc = dict(law=law)
    pfc.update(pfc_params or {})
    wt = dict(omega_r_start=LAMBDA_OPT * v_start / R)
    wt.update(wt_params or {})
    fmus = [(f"{prefix}_pfc", "PowerFlowController", pfc), (f"{prefix}_wt", "WindTurbine", wt)]
    conns = [
        (f"{wind}.v", f"{prefix}_pfc.v_meas"),
        (f"{prefix}_wt.omega_r", f"{prefix}_pfc.omega_r"),
        (f"{wind}.v", f"{prefix}_wt.v"),
        (f"{prefix}_pfc.T_g", f"{prefix}_wt.T_g"),
        (f"{prefix}_pfc.beta", f"{prefix}_wt.beta"),
    ]
    sig = [f"{prefix}_wt.C_Pmax", f"{prefix}_wt.omega_r", f"{prefix}_wt.P_e", f"{prefix}_wt.P_e_pu", f"{prefix}_wt.C_p",
           f"{prefix}_pfc.T_g", f"{prefix}_pfc.omega_ref", f"{prefix}_pfc.v_hat", f"{prefix}_pfc.saturated",
           f"{prefix}_pfc.beta", f"{prefix}_pfc.J_T_hat", f"{prefix}_pfc.K_T_hat", f"{prefix}_pfc.time_zero_power",
           f"{prefix}_pfc.time_at_power_limit", f"{prefix}_pfc.time_at_torque_floor"]
    return fmus, conns, sig


COMPARED = ("isc", "hss", "hna", "hlit", "tsr", "kred")  # the per-law tables
DRIFT = ("isc", "hss", "hna", "hpa")  # the 1 h adaptation runs


def comparison_system(seed, v_hub=7.0, isc=None, hss=None, wt=None, stop=600.0, step=0.01, all_laws=False,
                      prefixes=None):
    """ISC and HSSPFC (with all_laws the laws of COMPARED, or the given prefixes) side by side in the same wind."""
    wind = [("wind", "TurbulentWind", dict(seed=seed, V_hub=v_hub, T_record=max(600.0, stop)))]
    v0 = first_wind_sample(seed, v_hub, stop)
    fmus, conns, sig = list(wind), [], ["wind.v"]
    chosen = prefixes or (COMPARED if all_laws else ("isc", "hss"))
    for prefix, law, params, _ in LAWS:
        if prefix not in chosen:
            continue
        pfc = dict(params)
        pfc.update({"isc": isc, "hss": hss}.get(prefix) or {})
        f, c, s_ = chain(prefix, law, pfc_params=pfc, wt_params=wt, v_start=v0)
        fmus += f
        conns += c
        sig += s_
    return fmus, conns, sig, stop, step


def paper_system(p_base, stop=600.0, step=0.01, seed=1):
    fmus, conns, sig, _, _ = comparison_system(seed, stop=stop, step=step)
    for name, model, params in fmus:
        if name.endswith("_wt"):
            params["P_base"] = p_base
    faulted = dict(delta_start=1.8, ddelta_start=0.0, P_mref=P_MREF)
    fmus += [("omib1", "OmibUpfc", dict(faulted, feedback=True, feedforward=False)),
             ("omib2", "OmibUpfc", dict(faulted, feedback=True, feedforward=True))]
    for o in ("omib1", "omib2"):
        conns.append(("hss_wt.P_e_pu", f"{o}.P_m"))
        sig += [f"{o}.{v}" for v in ("P_m", "delta", "ddelta", "P_e", "P_gen", "P_upfc", "E_upfc", "H",
                                    "W_diss", "W_int", "delta_s", "delta_u")]
        sig += [f"{o}.dynamic_condition", f"{o}.synchronism_lost"]
    return fmus, conns, sig, stop, step


def run(name, system, outdir):
    fmus, conns, sig, stop, step = system
    out = outdir / "runs" / f"{name}.csv"
    desc = outdir / "runs" / f"{name}.toml"
    desc.write_text(description(fmus, conns, sig, stop, step, out.name))
    started = time.perf_counter()
    p = subprocess.run([str(COSIM), "run", "--quiet", str(desc)], capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"{desc}: the co-simulation failed:\n{p.stderr}{p.stdout}")
    data = np.genfromtxt(out, delimiter=",", names=True, deletechars="")
    return name, data, time.perf_counter() - started


def window(d):
    return d["time"] >= TRANSIENT


def metrics(d, prefix):
    m = window(d)
    t = d["time"][m]
    v = d["wind.v"][m]
    omega = d[f"{prefix}_wt.omega_r"][m]
    omega_opt = LAMBDA_OPT * v / R
    tg = d[f"{prefix}_pfc.T_g"][m]
    dtg = np.diff(tg) / np.diff(t)
    return dict(
        p_mean=float(np.mean(d[f"{prefix}_wt.P_e"][m])),
        cp_mean=float(np.mean(d[f"{prefix}_wt.C_p"][m])),
        rms_opt=float(np.sqrt(np.mean((omega - omega_opt) ** 2))),
        rms_ref=float(np.sqrt(np.mean((omega - d[f"{prefix}_pfc.omega_ref"][m]) ** 2))),
        tg_std=float(np.std(tg)),
        tg_rate_rms=float(np.sqrt(np.mean(dtg ** 2))),
        saturated=float(np.mean(d[f"{prefix}_pfc.saturated"][m] > 0.5)),
        p_std=float(np.std(d[f"{prefix}_wt.P_e"][m])),
        p_max=float(np.max(d[f"{prefix}_wt.P_e"][m])),
        omega_max=float(np.max(omega)),
        beta_max=float(np.max(d[f"{prefix}_pfc.beta"][m])),
        # time counters of the controller over the averaging window [s]
        zero_power=counted(d, prefix, "time_zero_power"),
        at_power_limit=counted(d, prefix, "time_at_power_limit"),
        at_floor=counted(d, prefix, "time_at_torque_floor"),
        j_range=(float(np.min(d[f"{prefix}_pfc.J_T_hat"])) / J_T, float(np.max(d[f"{prefix}_pfc.J_T_hat"])) / J_T),
        k_range=(float(np.min(d[f"{prefix}_pfc.K_T_hat"])) / K_T, float(np.max(d[f"{prefix}_pfc.K_T_hat"])) / K_T),
    )


def counted(d, prefix, counter):
    """A controller time counter's increase over the averaging window [s]."""
    c = d[f"{prefix}_pfc.{counter}"]
    m = window(d)
    return float(c[-1] - c[m][0])


def available_power(d, cp_max):
    """The ceiling: C_Pmax at every instant, no inertia (what perfect tracking would give, before losses)."""
    v = d["wind.v"][window(d)]
    return float(np.mean(0.5 * RHO * math.pi * R ** 2 * cp_max * v ** 3))


def write_csv(path, columns):
    names = list(columns)
    arr = np.column_stack([columns[n] for n in names])
    np.savetxt(path, arr, delimiter=",", header=",".join(names), comments="", fmt="%.10g")


def main():
    global FMU_DIR, COSIM
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results", type=Path)
    ap.add_argument("--fmu-dir", type=Path, default=ROOT / "target" / "fmu")
    ap.add_argument("--cosim", type=Path, default=ROOT / "target" / "release" / "cosim")
    ap.add_argument("--seeds", type=int, default=5, help="wind seeds of the comparison (default 5)")
    ap.add_argument("--stop", type=float, default=600.0, help="simulated time of each run [s]")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--no-sensitivity", action="store_true")
    args = ap.parse_args()
    FMU_DIR, COSIM = args.fmu_dir.resolve(), args.cosim.resolve()
    outdir = args.results.resolve()
    (outdir / "runs").mkdir(parents=True, exist_ok=True)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cp_max = 0.480011903  # aero::cp_max(); checked against the FMU's C_Pmax below

    # The sensitivity cases: (name, description, system)
    peaked = make_peaked_table(outdir, sharpness=2.0)
    cases = [("base", "CART defaults, seed 1", comparison_system(1, stop=args.stop, all_laws=True))]
    if not args.no_sensitivity:
        cases += [
            ("isc_gain_-20", "ISC gain K_opt 20 % low", comparison_system(1, isc=dict(K_opt=0.8 * 9623.33), stop=args.stop)),
            ("isc_gain_+75", "ISC gain K_opt 75 % high", comparison_system(1, isc=dict(K_opt=1.75 * 9623.33), stop=args.stop)),
            ("isc_gain_+20", "ISC gain K_opt 20 % high", comparison_system(1, isc=dict(K_opt=1.2 * 9623.33), stop=args.stop)),
            ("isc_gain_+50", "ISC gain K_opt 50 % high", comparison_system(1, isc=dict(K_opt=1.5 * 9623.33), stop=args.stop)),
            ("cp_peaked", "C_P twice as peaked in lambda (table)", comparison_system(1, wt=dict(cp_table=str(peaked)), stop=args.stop)),
            ("inertia_x3", "rotor inertia 3x (plant and HSSPFC nominal)", comparison_system(
                1, wt=dict(J_T=3 * J_T), hss=dict(J_T=3 * J_T, J_T_hat_start=3 * J_T, J_T_hat_min=1.5 * J_T,
                                                  J_T_hat_max=4.5 * J_T), stop=args.stop)),
            ("jhat_half", "HSSPFC starts with J_T_hat = J_T/2", comparison_system(1, hss=dict(J_T_hat_start=0.5 * J_T), stop=args.stop)),
            ("kd_low", "HSSPFC K_D = 5e4 N.m.s/rad (5x softer)", comparison_system(1, hss=dict(K_D=5e4), stop=args.stop)),
            ("kd_high", "HSSPFC K_D = 1e6 N.m.s/rad (4x stiffer)", comparison_system(1, hss=dict(K_D=1e6), stop=args.stop)),
            ("tau_v_0.25", "wind estimator tau_v = 0.25 s", comparison_system(1, hss=dict(tau_v=0.25), stop=args.stop)),
            ("tau_v_1", "wind estimator tau_v = 1 s (4x faster)", comparison_system(1, hss=dict(tau_v=1.0), stop=args.stop)),
            ("v_hub_5", "mean wind 5 m/s", comparison_system(1, v_hub=5.0, stop=args.stop)),
        ]
    seeds = [(f"seed_{s}", f"wind seed {s}", comparison_system(s, stop=args.stop, all_laws=True)) for s in range(2, args.seeds + 1)]
    if not args.no_sensitivity:
        # ISC with K_opt 75 % high in every seed: the setting that reproduces the paper's gap
        seeds += [(f"seed_{s}_isc_+75", f"wind seed {s}, ISC gain K_opt 75 % high",
                   comparison_system(s, isc=dict(K_opt=1.75 * 9623.33), stop=args.stop)) for s in range(2, args.seeds + 1)]
    n_jobs = 1 + len(cases) + len(seeds)
    print(f"paper_study: {n_jobs} co-simulations of {args.stop:g} s on {args.jobs} processes", flush=True)
    results, walls = {}, {}
    name, data, wall = run(*cases[0][::2], outdir)
    results[name], walls[name] = data, wall
    print(f"  [1/{n_jobs}] {name}: {wall:.2f} s", flush=True)
    p_base = metrics(data, "hss")["p_mean"] / P_MREF
    # The coupled system in the other seeds with the same P_base and P_mref, chosen a priori from seed 1
    # (the seed-1 run's own mean is hindsight for that record only).
    apriori = [(f"paper_seed_{s}", f"coupled system, seed {s}", paper_system(p_base, stop=args.stop, seed=s))
               for s in range(2, args.seeds + 1)]
    # 1 h of the paper's wind, seeds 1-3: the adaptation's drift, robust vs the paper's law
    drift = [] if args.no_sensitivity else [
        (f"drift_seed_{s}", f"wind seed {s}, 3600 s", comparison_system(s, stop=3600.0, prefixes=DRIFT))
        for s in range(1, 4)]
    jobs = [("paper", "coupled system", paper_system(p_base, stop=args.stop))] + drift + cases[1:] + seeds + apriori
    n_jobs += len(apriori) + len(drift)
    with cf.ThreadPoolExecutor(max_workers=args.jobs) as ex:
        futs = {ex.submit(run, n, s, outdir): n for n, _, s in jobs}
        for k, f in enumerate(cf.as_completed(futs), 2):
            name, data, wall = f.result()
            results[name], walls[name] = data, wall
            print(f"  [{k}/{n_jobs}] {name}: {wall:.2f} s", flush=True)

    d = results["paper"]
    fmu_cp_max = float(d["hss_wt.C_Pmax"][0])
    assert abs(fmu_cp_max - cp_max) < 1e-8, f"WindTurbine reports C_Pmax = {fmu_cp_max}"
    summary = []
    add = summary.append
    t = d["time"]
    v = d["wind.v"]

    # Fig. 4: the wind
    write_csv(outdir / "fig4_wind.csv", {"time": t, "v": v, "v_hat": d["hss_pfc.v_hat"]})
    fig, ax = plt.subplots(figsize=(9, 3.5))
    ax.plot(t, v, lw=0.6, label="v (TurbulentWind, IEC NTM class A, 7 m/s)")
    ax.plot(t, d["hss_pfc.v_hat"], lw=0.8, label="v_hat (controller's estimate)")
    ax.set(xlabel="time [s]", ylabel="wind speed [m/s]", title="Fig. 4: turbulent wind, IEC NTM type A, 7 m/s")
    ax.legend(); ax.grid(alpha=0.3); fig.tight_layout(); fig.savefig(outdir / "fig4_wind.png", dpi=120); plt.close(fig)

    # Fig. 5: rotor speeds
    omega_opt = LAMBDA_OPT * v / R
    cols = {"time": t, "omega_opt": omega_opt, "omega_est": d["hss_pfc.omega_ref"],
            "omega_PFC": d["hss_wt.omega_r"], "omega_base": d["isc_wt.omega_r"]}
    write_csv(outdir / "fig5_rotor_speeds.csv", cols)
    fig, ax = plt.subplots(figsize=(9, 4))
    for k, c in (("omega_opt", "g"), ("omega_est", "k"), ("omega_PFC", "b"), ("omega_base", "r")):
        ax.plot(t, cols[k], c, lw=0.7, label=k)
    ax.set(xlabel="time [s]", ylabel="rotor speed [rad/s]", title="Fig. 5: rotor speeds")
    ax.legend(); ax.grid(alpha=0.3); fig.tight_layout(); fig.savefig(outdir / "fig5_rotor_speeds.png", dpi=120); plt.close(fig)

    # Fig. 6: electrical power
    cols = {"time": t, "P_e_PFC": d["hss_wt.P_e"], "P_e_base": d["isc_wt.P_e"]}
    write_csv(outdir / "fig6_power.csv", cols)
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(t, cols["P_e_PFC"] / 1e3, "b", lw=0.7, label="HSSPFC")
    ax.plot(t, cols["P_e_base"] / 1e3, "r", lw=0.7, label="ISC baseline")
    ax.set(xlabel="time [s]", ylabel="electrical power [kW]", title="Fig. 6: generated electrical power")
    ax.legend(); ax.grid(alpha=0.3); fig.tight_layout(); fig.savefig(outdir / "fig6_power.png", dpi=120); plt.close(fig)

    # Figs. 7-10: the OMIB with UPFC, delta_1 = feedback only, delta_2 = feedback + feedforward
    o1, o2 = "omib1", "omib2"
    ds = float(d[f"{o1}.delta_s"][0])
    cols = {"time": t, "delta_1": d[f"{o1}.delta"], "ddelta_1": d[f"{o1}.ddelta"],
            "delta_2": d[f"{o2}.delta"], "ddelta_2": d[f"{o2}.ddelta"]}
    write_csv(outdir / "fig7_phase_plane.csv", cols)
    write_csv(outdir / "fig8_machine_angles.csv", {k: cols[k] for k in ("time", "delta_1", "delta_2")})
    fig, ax = plt.subplots(figsize=(6, 5))
    ax.plot(cols["delta_1"], cols["ddelta_1"], "b", lw=0.7, label="delta_1 (feedback)")
    ax.plot(cols["delta_2"], cols["ddelta_2"], "r", lw=0.7, label="delta_2 (feedback + feedforward)")
    ax.plot([ds], [0], "k+", ms=12, label="delta_s")
    ax.set(xlabel="delta [rad]", ylabel="d delta/dt [rad/s]", title="Fig. 7: phase plane of the OMIB with UPFC")
    ax.legend(); ax.grid(alpha=0.3); fig.tight_layout(); fig.savefig(outdir / "fig7_phase_plane.png", dpi=120); plt.close(fig)
    fig, ax = plt.subplots(figsize=(9, 4))
    m = t <= 20
    ax.plot(t[m], cols["delta_1"][m], "b", lw=0.8, label="delta_1 (feedback)")
    ax.plot(t[m], cols["delta_2"][m], "r", lw=0.8, label="delta_2 (feedback + feedforward)")
    ax.axhline(ds, color="k", lw=0.5, ls="--", label="delta_s")
    ax.set(xlabel="time [s]", ylabel="delta [rad]", title="Fig. 8: machine angles (first 20 s)")
    ax.legend(); ax.grid(alpha=0.3); fig.tight_layout(); fig.savefig(outdir / "fig8_machine_angles.png", dpi=120); plt.close(fig)

    # Fig. 9. Sign convention: P_upfc > 0 when the storage delivers, so the power into the bus is
    # P_e = P_gen + P_upfc, and once the swing has settled P_gen = P_m: bus power = P_wind + P_upfc.
    cols = {"time": t, "P_wind": d[f"{o1}.P_m"], "P_upfc_1": d[f"{o1}.P_upfc"], "P_upfc_2": d[f"{o2}.P_upfc"],
            "P_bus_1": d[f"{o1}.P_e"], "P_bus_2": d[f"{o2}.P_e"],
            "P_wind_plus_P_upfc_1": d[f"{o1}.P_m"] + d[f"{o1}.P_upfc"],
            "P_wind_plus_P_upfc_2": d[f"{o2}.P_m"] + d[f"{o2}.P_upfc"]}
    write_csv(outdir / "fig9_power_flows.csv", cols)
    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.plot(t, cols["P_wind"], "g", lw=0.6, label="P_wind = P_m (turbine, pu)")
    ax.plot(t, cols["P_upfc_1"], "b", lw=0.6, label="P_UPFC,1 (feedback; + = storage delivers)")
    ax.plot(t, cols["P_upfc_2"], "r", lw=0.6, label="P_UPFC,2 (feedback + feedforward)")
    ax.plot(t, cols["P_bus_1"], "c", lw=0.6, label="P_bus,1 = P_wind + P_UPFC,1 (settled)")
    ax.plot(t, cols["P_bus_2"], "m", lw=0.6, label="P_bus,2 = P_wind + P_UPFC,2 = P_mref")
    ax.set(xlabel="time [s]", ylabel="power [pu]", title="Fig. 9: power flows of the OMIB with UPFC")
    ax.legend(fontsize=8, ncol=2); ax.grid(alpha=0.3); fig.tight_layout(); fig.savefig(outdir / "fig9_power_flows.png", dpi=120); plt.close(fig)

    cols = {"time": t, "E_upfc_1": d[f"{o1}.E_upfc"], "E_upfc_2": d[f"{o2}.E_upfc"]}
    write_csv(outdir / "fig10_upfc_energy.csv", cols)
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(t, cols["E_upfc_1"], "b", lw=0.8, label="UPFC 1 (feedback)")
    ax.plot(t, cols["E_upfc_2"], "r", lw=0.8, label="UPFC 2 (feedback + feedforward)")
    ax.set(xlabel="time [s]", ylabel="energy delivered [pu.s]", title="Fig. 10: UPFC storage energy")
    ax.legend(); ax.grid(alpha=0.3); fig.tight_layout(); fig.savefig(outdir / "fig10_upfc_energy.png", dpi=120); plt.close(fig)

    # ---- the numbers
    base = results["base"]
    mi, mh = metrics(d, "isc"), metrics(d, "hss")
    p_av = available_power(d, cp_max)
    add("# The paper's study through the FMUs\n")
    add(f"Co-simulation of TurbulentWind -> PowerFlowController <-> WindTurbine -> OmibUpfc by the Rust master, "
        f"{args.stop:g} s at a {float(t[1] - t[0]):g} s communication step; averages over t >= {TRANSIENT:g} s. "
        f"Every controller runs with its rated-power ceiling (600 kW) and pitch loop, beta wired to the turbine; "
        f"each rotor starts on the optimal speed of the first wind sample, {float(v[0]):.3f} m/s. "
        f"P_base = {p_base / 1e3:.2f} kW maps the turbine's mean power under HSSPFC to P_mref = {P_MREF} pu.\n")
    add("## Wind turbine: every torque law in the same wind (paper Sec. V.A, seed 1)\n")
    prefixes = list(COMPARED)
    mb = {p: metrics(base, p) for p in prefixes}
    add("| law | mean P_e [kW] | vs ISC [%] | mean C_P | rms(omega_r - omega_opt) [rad/s] | rms dT_g/dt [kN.m/s] | "
        "std P_e [kW] | max P_e [kW] | zero-power time [s] | time at the torque floor [s] | time at the power ceiling [s] |")
    add("|---|---|---|---|---|---|---|---|---|---|---|")
    for p in prefixes:
        m = mb[p]
        add(f"| {LAW_LABEL[p]} | {m['p_mean'] / 1e3:.2f} | {100 * (m['p_mean'] / mb['isc']['p_mean'] - 1):+.2f} | "
            f"{m['cp_mean']:.4f} | {m['rms_opt']:.4f} | {m['tg_rate_rms'] / 1e3:.2f} | {m['p_std'] / 1e3:.1f} | "
            f"{m['p_max'] / 1e3:.1f} | {m['zero_power']:.2f} | {m['at_floor']:.1f} | {m['at_power_limit']:.1f} |")
    gain = 100 * (mh["p_mean"] / mi["p_mean"] - 1)
    add(f"\nHSSPFC gain over ISC in mean electrical power: **{gain:+.2f} %** (the paper reports +28.5 %; "
        f"the non-adaptive HSSPFC gains {100 * (mb['hna']['p_mean'] / mb['isc']['p_mean'] - 1):+.2f} %). "
        f"The ceiling, C_Pmax at every instant with no inertia and no losses, is {p_av / 1e3:.2f} kW: "
        f"ISC already captures {100 * mi['p_mean'] / p_av:.1f} % of it, which bounds any controller's gain at "
        f"{100 * (p_av / mi['p_mean'] - 1):+.1f} %. See comparison.md for what makes the gap grow.\n")
    lit = mb["hlit"]
    add(f"Zero-power time is the time the generator torque sits at zero (at most 100 N.m) while the rotor turns "
        f"above its cut-in speed. The paper's law as printed over-brakes the rotor in the lulls "
        f"(-J_T_hat domega_ref/dt is unbounded) and then delivers nothing for {lit['zero_power']:.2f} s in this run; "
        f"with the braking limits (feedforward bounded at 40 kN.m, torque floor 0.2 K_opt omega^2, released while "
        f"the rotor is far below its reference) no law does. "
        f"J_T_hat stays within [{mh['j_range'][0]:.3f}, {mh['j_range'][1]:.3f}] J_T under the robust adaptation "
        f"(the paper's adaptation: [{lit['j_range'][0]:.3f}, {lit['j_range'][1]:.3f}]).\n")

    add("## OMIB with UPFC (paper Sec. V.B), from the faulted start delta = 1.8 rad\n")
    add("| | delta_1: feedback | delta_2: feedback + feedforward |\n|---|---|---|")
    rows = {}
    for o in (o1, o2):
        pu = d[f"{o}.P_upfc"]
        e = d[f"{o}.E_upfc"]
        late = t >= TRANSIENT
        dev = np.abs(d[f"{o}.delta"] - ds)
        band = 0.01
        outside = np.nonzero(dev > band)[0]
        settle = float(t[outside[-1] + 1]) if len(outside) and outside[-1] + 1 < len(t) else (0.0 if not len(outside) else math.inf)
        static_ok = bool(not np.any(d[f"{o}.synchronism_lost"] > 0.5) and np.all(d[f"{o}.delta"] < d[f"{o}.delta_u"]))
        dyn_ok = bool(np.all(d[f"{o}.dynamic_condition"] > 0.5))
        # Eq. (15)'s balance: W_diss + W_int = H(0) - H + integral of (P_m - P_mref) ddelta dt, the last term
        # being the work of the wind input on the machine (zero only for a constant P_m = P_mref). P_m is
        # held over each communication step (the value recorded at its end), so the integral is a sum over
        # the steps of (P_m - P_mref) times the step's increment of delta.
        wind_work = np.concatenate([[0.0], np.cumsum((d[f"{o}.P_m"][1:] - P_MREF) * np.diff(d[f"{o}.delta"]))])
        lhs = d[f"{o}.W_diss"] + d[f"{o}.W_int"]
        residual = lhs - (d[f"{o}.H"][0] - d[f"{o}.H"] + wind_work)
        rows[o] = dict(
            deliver=float(np.max(pu[late])), absorb=float(-np.min(pu[late])),
            e_range=float(np.max(e) - np.min(e)), e_range_late=float(np.max(e[late]) - np.min(e[late])),
            settle=settle, dev_late=float(np.max(dev[late])), static=static_ok, dynamic=dyn_ok,
            p_bus_std=float(np.std(d[f"{o}.P_e"][late])),
            wind_work=float(wind_work[-1]), balance=float(np.ptp(residual[late])),
            balance_scale=float(np.ptp(lhs[late])),
        )
    r1, r2 = rows[o1], rows[o2]
    add(f"| peak UPFC delivery after the fault transient [pu] | {r1['deliver']:.4f} | {r2['deliver']:.4f} |")
    add(f"| peak UPFC absorption after the fault transient [pu] | {r1['absorb']:.4f} | {r2['absorb']:.4f} |")
    add(f"| UPFC energy range, whole run [pu.s] | {r1['e_range']:.4f} | {r2['e_range']:.4f} |")
    add(f"| UPFC energy range after the fault transient [pu.s] | {r1['e_range_late']:.4f} | {r2['e_range_late']:.4f} |")
    fmt_settle = lambda x: "does not settle: the wind keeps moving it" if math.isinf(x) else f"{x:.2f}"
    add(f"| settling of delta into delta_s +- 0.01 rad [s] | {fmt_settle(r1['settle'])} | {fmt_settle(r2['settle'])} |")
    add(f"| max abs(delta - delta_s) after the transient [rad] | {r1['dev_late']:.5f} | {r2['dev_late']:.2e} |")
    add(f"| std of the power into the bus after the transient [pu] | {r1['p_bus_std']:.5f} | {r2['p_bus_std']:.2e} |")
    add(f"| delta below delta_u, synchronism kept along the run | {'yes' if r1['static'] else 'no'} | {'yes' if r2['static'] else 'no'} |")
    add(f"| W_diss + W_int >= 0 along the run (Eq. 15 read literally) | {'yes' if r1['dynamic'] else 'no'} | {'yes' if r2['dynamic'] else 'no'} |")
    add(f"| work of the wind input, integral of (P_m - P_mref) ddelta dt [pu.rad] | {r1['wind_work']:.4f} | {r2['wind_work']:.2e} |")
    add(f"| change of W_diss + W_int after the fault transient [pu.rad] | {r1['balance_scale']:.4f} | {r2['balance_scale']:.2e} |")
    add(f"| change of the balance's residual W_diss + W_int - (H(0) - H + that work) after it [pu.rad] | "
        f"{r1['balance']:.1e} | {r2['balance']:.1e} |")
    add(f"\nH >= 0 holds by construction (H is a sum of squares and 1 - cos terms) and is not a test. Where "
        f"W_diss + W_int turns negative for delta_1 that is the work done by the fluctuating wind input, not an "
        f"instability: after the fault transient the balance W_diss + W_int = H(0) - H + integral of "
        f"(P_m - P_mref) ddelta dt closes to {100 * r1['balance'] / max(r1['balance_scale'], 1e-300):.1f} % of the "
        f"change of W_diss + W_int, and delta_1 stays below delta_u and in synchronism.\n")
    base_pu = p_base
    add(f"In SI on P_base = {base_pu / 1e3:.1f} kW after the fault transient: the feedforward UPFC delivers up to "
        f"{r2['deliver'] * base_pu / 1e3:.1f} kW and absorbs up to {r2['absorb'] * base_pu / 1e3:.1f} kW, and stores "
        f"{r2['e_range_late'] * base_pu / 3.6e6:.2f} kWh ({r2['e_range_late'] * base_pu / 1e6:.2f} MJ); with feedback "
        f"alone {r1['deliver'] * base_pu / 1e3:.1f} / {r1['absorb'] * base_pu / 1e3:.1f} kW and "
        f"{r1['e_range_late'] * base_pu / 1e6:.3f} MJ.\n")
    if apriori:
        kwh = [ (lambda e: (np.max(e[results[n]['time'] >= TRANSIENT]) - np.min(e[results[n]['time'] >= TRANSIENT])) * base_pu / 3.6e6)(results[n]["omib2.E_upfc"])
                for n, _, _ in apriori]
        add(f"P_mref is the seed-1 record's own mean power, which is hindsight for that record. Chosen a priori "
            f"(the same P_base and P_mref) for seeds 2-{args.seeds}, the feedforward storage needs "
            f"{min(kwh):.2f}-{max(kwh):.2f} kWh: a mean below P_mref drains it, so it must be sized for the "
            f"drift of the mean as well as for the fluctuation.\n")
    j_kin = 0.5 * J_T * (LAMBDA_OPT * 7.0 / R) ** 2
    add(f"The OMIB's inertia constant H_inertia = 0.2268 s is the paper's, for a synchronous machine; it is not "
        f"the turbine's: 1/2 J_T omega^2 / P_base = {j_kin / base_pu:.2f} s at the 7 m/s optimum.\n")
    add(f"Wall time of the coupled run in the Rust master: {walls['paper']:.2f} s including process start.\n")
    (outdir / "summary.md").write_text("\n".join(summary) + "\n")

    # ---- comparison.md: seeds and sensitivity
    def stalled(dd, prefix="isc"):
        return metrics(dd, prefix)["p_mean"] < 0.2 * available_power(dd, cp_max)

    def gain_text(dd):
        a, b = metrics(dd, "isc"), metrics(dd, "hss")
        return "ISC stalled" if stalled(dd) else f"{100 * (b['p_mean'] / a['p_mean'] - 1):+.2f}"

    comp = ["# Every law over seeds, and ISC vs HSSPFC sensitivity\n",
            f"Each row is one co-simulation of {args.stop:g} s (all controllers see the same wind); "
            f"averages over t >= {TRANSIENT:g} s. Ceiling = mean of 1/2 rho pi R^2 C_Pmax v^3.\n",
            "## Every law, seeds 1-%d\n" % args.seeds,
            "Mean electrical power [kW], its change against ISC [%] and the zero-power time [s] "
            "(generator torque at zero with the rotor above cut-in).\n",
            "| seed | " + " | ".join(LAW_LABEL[p] for p in prefixes) + " |",
            "|---|" + "---|" * len(prefixes)]
    law_gains = {p: [] for p in prefixes}
    for name, desc_text, _ in [c for c in cases if c[0] == "base"] + [c for c in seeds if "isc" not in c[0]]:
        dd = results[name]
        ms = {p: metrics(dd, p) for p in prefixes}
        cells = []
        for p in prefixes:
            g = 100 * (ms[p]["p_mean"] / ms["isc"]["p_mean"] - 1)
            law_gains[p].append(g)
            cells.append(f"{ms[p]['p_mean'] / 1e3:.2f} ({g:+.2f} %, {ms[p]['zero_power']:.1f} s)")
        comp.append(f"| {desc_text} | " + " | ".join(cells) + " |")
    comp.append("| mean change vs ISC | " + " | ".join(f"{np.mean(law_gains[p]):+.2f} %" for p in prefixes) + " |")
    comp.append("")
    if drift:
        comp.append("## Adaptation over 1 h of the paper's wind (seeds 1-3)\n")
        comp.append("Range of J_T_hat / J_T and K_T_hat / K_T over the whole hour, and the mean power. Projection "
                    "bounds [0.5, 1.5]; the robust law's dead zone, sigma-modification and excitation gate are the "
                    "defaults.\n")
        comp.append("| seed | ISC mean P [kW] | robust adaptive HSSPFC: J, K range; mean P [kW] | "
                    "non-adaptive HSSPFC mean P [kW] | paper's adaptation: J, K range; mean P [kW] |")
        comp.append("|---|---|---|---|---|")
        for name, desc_text, _ in drift:
            dd = results[name]
            ms = {p: metrics(dd, p) for p in DRIFT}
            rng = lambda p: (f"J [{ms[p]['j_range'][0]:.3f}, {ms[p]['j_range'][1]:.3f}], "
                             f"K [{ms[p]['k_range'][0]:.3f}, {ms[p]['k_range'][1]:.3f}]")
            comp.append(f"| {desc_text} | {ms['isc']['p_mean'] / 1e3:.2f} | {rng('hss')}; {ms['hss']['p_mean'] / 1e3:.2f} | "
                        f"{ms['hna']['p_mean'] / 1e3:.2f} | {rng('hpa')}; {ms['hpa']['p_mean'] / 1e3:.2f} |")
        comp.append("")
    comp.append("## ISC vs HSSPFC: sensitivity\n")
    comp += ["| case | ISC mean P [kW] | HSSPFC mean P [kW] | gain [%] | ISC capture of ceiling [%] | "
             "rms speed error ISC / HSSPFC [rad/s] | rms dT_g/dt ISC / HSSPFC [kN.m/s] | "
             "std of P_e ISC / HSSPFC [kW] | zero-power time ISC / HSSPFC [s] |",
             "|---|---|---|---|---|---|---|---|---|"]
    seed_gains = []
    for name, desc_text, _ in cases + seeds:
        dd = results[name]
        a, b = metrics(dd, "isc"), metrics(dd, "hss")
        if name == "base" or (name.startswith("seed_") and "isc" not in name):
            seed_gains.append(100 * (b["p_mean"] / a["p_mean"] - 1))
        comp.append(f"| {desc_text} | {a['p_mean'] / 1e3:.2f} | {b['p_mean'] / 1e3:.2f} | {gain_text(dd)} | "
                    f"{100 * a['p_mean'] / available_power(dd, cp_max):.1f} | {a['rms_opt']:.3f} / {b['rms_opt']:.3f} | "
                    f"{a['tg_rate_rms'] / 1e3:.2f} / {b['tg_rate_rms'] / 1e3:.2f} | "
                    f"{a['p_std'] / 1e3:.1f} / {b['p_std'] / 1e3:.1f} | "
                    f"{a['zero_power']:.1f} / {b['zero_power']:.1f} |")
    comp.append(f"\nOver {len(seed_gains)} wind seeds the HSSPFC gain is {np.mean(seed_gains):+.2f} % "
                f"(min {np.min(seed_gains):+.2f}, max {np.max(seed_gains):+.2f}).")
    plus75 = [100 * (metrics(results[n], "hss")["p_mean"] / metrics(results[n], "isc")["p_mean"] - 1)
              for n, _, _ in cases + seeds if n.endswith("isc_gain_+75") or n.endswith("_isc_+75")]
    if plus75:
        comp.append(f"\nThe paper's +28.5 % is reproduced by an ISC whose K_opt is 75 % too high: "
                    f"{min(plus75):+.1f} ... {max(plus75):+.1f} % over {len(plus75)} seeds.")
    st = [desc_text for name, desc_text, _ in cases + seeds if stalled(results[name])]
    if st:
        comp.append("\nWhere ISC captures under 20 % of the ceiling its rotor has stalled: it fell off the C_P "
                    "peak into the region where K_opt omega^2 exceeds the aerodynamic torque, and the torque law "
                    "keeps it there; HSSPFC, tracking a speed reference instead of a torque curve, does not stall. "
                    "No gain is quoted for those cases. Cases: " + "; ".join(st) + ".")
    (outdir / "comparison.md").write_text("\n".join(comp) + "\n")
    print((outdir / "summary.md").read_text())
    print((outdir / "comparison.md").read_text())


def make_peaked_table(outdir, sharpness):
    """The shipped CART table with its TSR axis squeezed towards lambda_opt: C_P'(l) = C_P(7.7 + k (l - 7.7))."""
    src = ROOT / "fmus" / "wind_turbine" / "resources" / "Cp_Ct_Cq.CART_analytic.txt"
    lines = src.read_text().splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith("# TSR vector")) + 1
    tsr = [float(x) for x in lines[i].split()]
    lines[i] = "   ".join(f"{LAMBDA_OPT + (x - LAMBDA_OPT) / sharpness:.6f}" for x in tsr)
    lines[0] = f"# ----- CART analytic surface made {sharpness:g}x as peaked in lambda (examples/paper_study.py) -----"
    out = outdir / "runs" / "Cp_Ct_Cq.CART_peaked.txt"
    out.write_text("\n".join(lines) + "\n")
    return out


if __name__ == "__main__":
    main()

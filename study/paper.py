"""The paper's study through the FMUs (run by `cargo xtask paper`, through examples/paper_study.py).

Every simulation is a co-simulation of the bundled FMUs by the project's Rust
master (`target/release/cosim`), described by a TOML file written next to the
results. The recorded CSVs then give

  results/fig4_wind.png ... fig10_upfc_energy.png  the paper's Figs. 4-10
  results/fig*.csv                                   the signals of each figure
  results/comparison.md                              ISC vs HSSPFC over seeds and the sensitivity table
  results/summary.md                                 the study's numbers

Every number in the Markdown files is computed from the recorded runs.

Coupling (paper Sec. V, `study.coupling`): TurbulentWind -> PowerFlowController <->
WindTurbine -> OmibUpfc, with several controller and turbine pairs side by side in
one wind. The turbine is the OMIB's machine, on the base P_base chosen so that its
mean electrical power under HSSPFC in the same wind (measured in the seed-1
comparison run, which therefore runs first) maps to P_mref = 1.1 pu: then
P_m(t) = P_e(t)/P_base varies around P_mref, as in the paper, and the UPFC storage
handles the fluctuation, not a mismatch of means.

The turbine's and the controller's constants (rho, R, lambda_opt, J_T, K_T, C_P max)
are the start values of the FMUs' modelDescription.xml, the ISC gain K_opt the
controller's K_opt_used after initialization.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import math
import os
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import coupling

ROOT = Path(__file__).resolve().parent.parent
P_MREF = coupling.P_MREF
V_MEAN = coupling.V_MEAN  # m/s, the mean wind of the study
TRANSIENT = 30.0  # s excluded from the averages: the start of the controllers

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
COMPARED = ("isc", "hss", "hna", "hlit", "tsr", "kred")  # the per-law tables
DRIFT = ("isc", "hss", "hna", "hpa")  # the 1 h adaptation runs
OMIBS = ("omib1", "omib2")  # delta_1: UPFC feedback only; delta_2: feedback + feedforward


@dataclass(frozen=True)
class Constants:
    """The turbine's and the controller's constants the metrics use."""

    rho: float  # air density [kg/m3]
    radius: float  # rotor radius R [m]
    lambda_opt: float  # optimal tip-speed ratio
    j_t: float  # rotor-side inertia [kg.m2]
    k_t: float  # drive-train damping [N.m.s/rad]
    cp_max: float  # the C_P peak of the built-in surface
    k_opt: float  # the ISC gain in use [N.m.s2/rad2]
    p_rated: float  # the controller's rated-power ceiling [W]

    def omega_opt(self, v):
        return self.lambda_opt * v / self.radius


@dataclass(frozen=True)
class System:
    """One co-simulation: FMUs (name, model identifier, parameters), connections, recorded signals."""

    fmus: List[Tuple[str, str, Dict[str, Any]]]
    connections: List[Tuple[str, str]]
    signals: List[str]
    stop: float
    step: float


@dataclass
class Master:
    """The Rust master and the FMUs it runs; `first_values` keeps the one-step runs made."""

    cosim: Path
    fmu_dir: Path
    first_values: Dict[Any, Dict[str, float]] = field(default_factory=dict)

    def description(self, system: System, output: str, folder: Optional[Path] = None) -> str:
        """The description text; with `folder` (where the file goes) the FMU paths are
        relative to it, so that results/runs/*.toml run from any clone."""
        def fmu(model):
            path = self.fmu_dir / f"{model}.fmu"
            if folder is None:
                return path
            return Path(os.path.relpath(Path(path).resolve(), Path(folder).resolve())).as_posix()

        fmus = [(name, fmu(model), params) for name, model, params in system.fmus]
        desc = coupling.description(fmus, system.connections, system.signals, system.stop, system.step, output)
        return coupling.description_text(desc, "study/paper.py")

    def run(self, system: System, desc: Path, out: Path) -> np.ndarray:
        """Write `desc` (recording into `out`, beside it), run it, return the record."""
        desc.write_text(self.description(system, out.name, desc.parent))
        p = subprocess.run([str(self.cosim), "run", "--quiet", str(desc)], capture_output=True, text=True)
        if p.returncode != 0:
            raise SystemExit(f"{desc}: the co-simulation failed:\n{p.stderr}{p.stdout}")
        return read_record(out)

    def initial(self, system: System) -> Dict[str, float]:
        """The first recorded row of `system` (its values after initialization), from a run of one step."""
        key = repr(system)
        if key not in self.first_values:
            with tempfile.TemporaryDirectory() as tmp:
                d = self.run(system, Path(tmp) / "first.toml", Path(tmp) / "first.csv")
            self.first_values[key] = {s: float(d[s][0]) for s in system.signals}
        return self.first_values[key]

    def first_wind_sample(self, seed, v_hub, stop):
        """The wind's first sample v(0) of TurbulentWind with this seed, so the rotor can start
        on the optimal speed of the wind it meets rather than of the mean."""
        wind = System([("wind", "TurbulentWind", dict(seed=seed, V_hub=v_hub, T_record=max(600.0, stop)))],
                      [], ["wind.v"], 0.01, 0.01)
        return self.initial(wind)["wind.v"]

    def variables(self, model):
        return coupling.fmu_variables(self.fmu_dir / f"{model}.fmu")

    def constants(self) -> Constants:
        wt, pfc = self.variables("WindTurbine"), self.variables("PowerFlowController")
        k_opt = self.initial(System([("pfc", "PowerFlowController", {})], [], ["pfc.K_opt_used"], 0.01, 0.01))
        return Constants(
            rho=coupling.start(wt, "rho"), radius=coupling.start(wt, "R"),
            lambda_opt=coupling.start(pfc, "lambda_opt"), j_t=coupling.start(wt, "J_T"),
            k_t=coupling.start(wt, "K_T"), cp_max=coupling.start(pfc, "C_p_max"),
            k_opt=k_opt["pfc.K_opt_used"], p_rated=coupling.start(pfc, "P_rated"),
        )


# ---------------------------------------------------------------- the systems


def chain(prefix, law, omega_start, wind="wind", pfc_params=None, wt_params=None):
    """A controller and a turbine driven by `wind`, wired as study.coupling; the rotor starts at omega_start."""
    pfc = dict(law=law)
    pfc.update(pfc_params or {})
    wt = dict(omega_r_start=omega_start)
    wt.update(wt_params or {})
    names = {"pfc": f"{prefix}_pfc", "wt": f"{prefix}_wt"}
    fmus = [(names["pfc"], coupling.MODELS["pfc"], pfc), (names["wt"], coupling.MODELS["wt"], wt)]
    return fmus, coupling.connections({"wind": wind, **names}), coupling.recorded(names)


def comparison_system(consts, v0, seed, v_hub=V_MEAN, isc=None, hss=None, wt=None, stop=600.0, step=0.01,
                      prefixes=("isc", "hss"), wind=None) -> System:
    """The laws of `prefixes` side by side in the same wind (`wind`: more TurbulentWind parameters);
    each rotor starts on the optimal speed of the first wind sample v0."""
    fmus = [("wind", coupling.MODELS["wind"], dict(seed=seed, V_hub=v_hub, T_record=max(600.0, stop), **(wind or {})))]
    conns, sig = [], coupling.recorded({"wind": "wind"})
    for prefix, law, params, _ in LAWS:
        if prefix not in prefixes:
            continue
        pfc = dict(params)
        pfc.update({"isc": isc, "hss": hss}.get(prefix) or {})
        f, c, s_ = chain(prefix, law, consts.omega_opt(v0), pfc_params=pfc, wt_params=wt)
        fmus += f
        conns += c
        sig += s_
    return System(fmus, conns, sig, stop, step)


def paper_system(consts, v0, p_base, stop=600.0, step=0.01, seed=1) -> System:
    """ISC and HSSPFC in the wind of `seed`, the HSSPFC turbine driving two OMIBs with UPFC from the
    faulted start: feedback only (omib1) and feedback + feedforward (omib2)."""
    s = comparison_system(consts, v0, seed, stop=stop, step=step)
    fmus, conns, sig = list(s.fmus), list(s.connections), list(s.signals)
    for name, _, params in fmus:
        if name.endswith("_wt"):
            params["P_base"] = p_base
    faulted = dict(delta_start=coupling.DELTA_FAULT, ddelta_start=0.0, P_mref=P_MREF)
    for o, feedforward in zip(OMIBS, (False, True)):
        fmus.append((o, coupling.MODELS["grid"], dict(faulted, feedback=True, feedforward=feedforward)))
    for o in OMIBS:
        conns += coupling.connections({"wt": "hss_wt", "grid": o})
        sig += coupling.recorded({"grid": o})
    return System(fmus, conns, sig, stop, step)


@dataclass(frozen=True)
class Case:
    name: str
    label: str
    system: System


def sensitivity_cases(master, consts, stop, peaked, sensitivity=True) -> List[Case]:
    """The base case (every law, seed 1) and, with `sensitivity`, one change at a time against it
    (`peaked`: the C_P table of peaked_table)."""
    def comp(seed=1, v_hub=V_MEAN, **kw):
        v0 = master.first_wind_sample(seed, v_hub, stop)
        return comparison_system(consts, v0, seed, v_hub=v_hub, stop=stop, **kw)

    cases = [Case("base", "CART defaults, seed 1", comp(prefixes=COMPARED))]
    if not sensitivity:
        return cases
    k, j = consts.k_opt, consts.j_t
    return cases + [
        Case("isc_gain_-20", "ISC gain K_opt 20 % low", comp(isc=dict(K_opt=0.8 * k))),
        Case("isc_gain_+75", "ISC gain K_opt 75 % high", comp(isc=dict(K_opt=1.75 * k))),
        Case("isc_gain_+20", "ISC gain K_opt 20 % high", comp(isc=dict(K_opt=1.2 * k))),
        Case("isc_gain_+50", "ISC gain K_opt 50 % high", comp(isc=dict(K_opt=1.5 * k))),
        Case("cp_peaked", "C_P twice as peaked in lambda (table)",
             comp(wt=dict(cp_table=str(peaked)))),
        Case("inertia_x3", "rotor inertia 3x (plant and HSSPFC nominal)",
             comp(wt=dict(J_T=3 * j), hss=dict(J_T=3 * j, J_T_hat_start=3 * j, J_T_hat_min=1.5 * j, J_T_hat_max=4.5 * j))),
        Case("jhat_half", "HSSPFC starts with J_T_hat = J_T/2", comp(hss=dict(J_T_hat_start=0.5 * j))),
        Case("kd_low", "HSSPFC K_D = 5e4 N.m.s/rad (5x softer)", comp(hss=dict(K_D=5e4))),
        Case("kd_high", "HSSPFC K_D = 1e6 N.m.s/rad (4x stiffer)", comp(hss=dict(K_D=1e6))),
        Case("tau_v_0.25", "wind estimator tau_v = 0.25 s", comp(hss=dict(tau_v=0.25))),
        Case("tau_v_1", "wind estimator tau_v = 1 s (4x faster)", comp(hss=dict(tau_v=1.0))),
        Case("v_hub_5", "mean wind 5 m/s", comp(v_hub=5.0)),
        Case("rotor_effective", "rotor-effective wind (disk of 43.3 m) for rotor and controller",
             comp(wind=dict(rotor_diameter=43.3))),
        Case("wind_estimator", "HSSPFC on the I&I wind estimate from rotor speed, torque and pitch, not v_meas",
             comp(hss=dict(wind_estimator=1))),
        Case("torque_rate_17k", "torque rate limit 17.3 kN.m/s for both laws (5.8x slower)",
             comp(isc=dict(T_g_rate_max=17.3e3), hss=dict(T_g_rate_max=17.3e3))),
    ]


def seed_cases(master, consts, stop, seeds, sensitivity=True) -> List[Case]:
    """Every law in the wind of seeds 2..seeds and, with `sensitivity`, ISC with K_opt 75 % high in
    each: the setting that reproduces the paper's gap."""
    def comp(seed, **kw):
        return comparison_system(consts, master.first_wind_sample(seed, V_MEAN, stop), seed, stop=stop, **kw)

    cases = [Case(f"seed_{s}", f"wind seed {s}", comp(s, prefixes=COMPARED)) for s in range(2, seeds + 1)]
    if sensitivity:
        cases += [Case(f"seed_{s}_isc_+75", f"wind seed {s}, ISC gain K_opt 75 % high",
                       comp(s, isc=dict(K_opt=1.75 * consts.k_opt))) for s in range(2, seeds + 1)]
    return cases


def coupled_cases(master, consts, p_base, stop, seeds) -> Tuple[Case, List[Case]]:
    """The coupled system in seed 1 and, with the same P_base and P_mref chosen a priori from seed 1
    (the seed-1 run's own mean is hindsight for that record only), in seeds 2..seeds."""
    def coupled(seed):
        return paper_system(consts, master.first_wind_sample(seed, V_MEAN, stop), p_base, stop=stop, seed=seed)

    return (Case("paper", "coupled system", coupled(1)),
            [Case(f"paper_seed_{s}", f"coupled system, seed {s}", coupled(s)) for s in range(2, seeds + 1)])


def drift_cases(master, consts, sensitivity=True) -> List[Case]:
    """1 h of the paper's wind, seeds 1-3: the adaptation's drift, robust vs the paper's law."""
    if not sensitivity:
        return []
    return [Case(f"drift_seed_{s}", f"wind seed {s}, 3600 s",
                 comparison_system(consts, master.first_wind_sample(s, V_MEAN, 3600.0), s, stop=3600.0, prefixes=DRIFT))
            for s in range(1, 4)]


def peaked_table(consts, sharpness, outdir):
    """The shipped CART table with its TSR axis squeezed towards lambda_opt:
    C_P'(l) = C_P(lambda_opt + k (l - lambda_opt)), written to outdir/runs; returns its path."""
    out = outdir / "runs" / "Cp_Ct_Cq.CART_peaked.txt"
    src = ROOT / "fmus" / "wind_turbine" / "resources" / "Cp_Ct_Cq.CART_analytic.txt"
    lines = src.read_text().splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith("# TSR vector")) + 1
    tsr = [float(x) for x in lines[i].split()]
    lam = consts.lambda_opt
    lines[i] = "   ".join(f"{lam + (x - lam) / sharpness:.6f}" for x in tsr)
    lines[0] = f"# ----- CART analytic surface made {sharpness:g}x as peaked in lambda (examples/paper_study.py) -----"
    out.write_text("\n".join(lines) + "\n")
    return out


# ---------------------------------------------------------------- running


def read_record(path: Path) -> np.ndarray:
    """A recorded CSV as a structured array of float64, one field per column (the header's
    names), as `np.genfromtxt(path, delimiter=",", names=True, deletechars="")` reads it.

    With pyarrow (tests/requirements.txt) the file is parsed by its multithreaded CSV reader,
    outside the GIL, and correctly rounded, so bit for bit what genfromtxt gives, about 8x
    faster: genfromtxt's parsing of the study's 2.1 GB of records took most of the study's
    time and kept the runs of the other thread waiting on the GIL."""
    try:
        import pyarrow as pa
        import pyarrow.csv as pa_csv
    except ImportError:
        return np.atleast_1d(np.genfromtxt(path, delimiter=",", names=True, deletechars=""))
    with open(path) as f:
        names = f.readline().rstrip("\r\n").split(",")
    table = pa_csv.read_csv(path, convert_options=pa_csv.ConvertOptions(
        column_types={n: pa.float64() for n in names}))
    out = np.empty(table.num_rows, dtype=[(n, np.float64) for n in names])
    for n in names:
        out[n] = table.column(n).to_numpy()
    return out


def run_case(master, case: Case, outdir: Path):
    """One co-simulation into outdir/runs/<name>.{toml,csv}: (name, record, wall time [s])."""
    started = time.perf_counter()
    runs = outdir / "runs"
    data = master.run(case.system, runs / f"{case.name}.toml", runs / f"{case.name}.csv")
    return case.name, data, time.perf_counter() - started


def run_all(master, cases: Sequence[Case], outdir: Path, jobs: int, counted_from: int, total: int):
    """The cases on `jobs` threads: {name: record}, {name: wall time}; progress numbered from counted_from."""
    results, walls = {}, {}
    with cf.ThreadPoolExecutor(max_workers=jobs) as ex:
        futs = [ex.submit(run_case, master, c, outdir) for c in cases]
        for k, f in enumerate(cf.as_completed(futs), counted_from):
            name, data, wall = f.result()
            results[name], walls[name] = data, wall
            print(f"  [{k}/{total}] {name}: {wall:.2f} s", flush=True)
    return results, walls


# ---------------------------------------------------------------- metrics


def window(d):
    return d["time"] >= TRANSIENT


def counted(d, prefix, counter):
    """A controller time counter's increase over the averaging window [s]."""
    c = d[f"{prefix}_pfc.{counter}"]
    m = window(d)
    return float(c[-1] - c[m][0])


def metrics(d, prefix, consts):
    m = window(d)
    t = d["time"][m]
    v = d["wind.v"][m]
    omega = d[f"{prefix}_wt.omega_r"][m]
    omega_opt = consts.omega_opt(v)
    tg = d[f"{prefix}_pfc.T_g"][m]
    dtg = np.diff(tg) / np.diff(t)
    j_hat, k_hat = d[f"{prefix}_pfc.J_T_hat"], d[f"{prefix}_pfc.K_T_hat"]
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
        j_range=(float(np.min(j_hat)) / consts.j_t, float(np.max(j_hat)) / consts.j_t),
        k_range=(float(np.min(k_hat)) / consts.k_t, float(np.max(k_hat)) / consts.k_t),
    )


def available_power(d, consts):
    """The ceiling: C_Pmax at every instant, no inertia (what perfect tracking would give, before losses)."""
    v = d["wind.v"][window(d)]
    return float(np.mean(0.5 * consts.rho * math.pi * consts.radius ** 2 * consts.cp_max * v ** 3))


def gain(a, b):
    """The change [%] of b's mean power against a's."""
    return 100 * (b["p_mean"] / a["p_mean"] - 1)


def settling_time(t, dev, band=0.01):
    """When dev stays within band for good (0 if always, inf if never)."""
    outside = np.nonzero(dev > band)[0]
    if not len(outside):
        return 0.0
    return float(t[outside[-1] + 1]) if outside[-1] + 1 < len(t) else math.inf


def omib_metrics(d, o):
    """The UPFC sizing and stability figures of OMIB `o` in the coupled run."""
    t = d["time"]
    pu, e = d[f"{o}.P_upfc"], d[f"{o}.E_upfc"]
    late = t >= TRANSIENT
    dev = np.abs(d[f"{o}.delta"] - float(d[f"{o}.delta_s"][0]))
    static_ok = bool(not np.any(d[f"{o}.synchronism_lost"] > 0.5) and np.all(d[f"{o}.delta"] < d[f"{o}.delta_u"]))
    dyn_ok = bool(np.all(d[f"{o}.dynamic_condition"] > 0.5))
    # Eq. (15)'s balance: W_diss + W_int = H(0) - H + integral of (P_m - P_mref) ddelta dt, the last term
    # being the work of the wind input on the machine (zero only for a constant P_m = P_mref). P_m is
    # held over each communication step (the value recorded at its end), so the integral is a sum over
    # the steps of (P_m - P_mref) times the step's increment of delta.
    wind_work = np.concatenate([[0.0], np.cumsum((d[f"{o}.P_m"][1:] - P_MREF) * np.diff(d[f"{o}.delta"]))])
    lhs = d[f"{o}.W_diss"] + d[f"{o}.W_int"]
    residual = lhs - (d[f"{o}.H"][0] - d[f"{o}.H"] + wind_work)
    return dict(
        deliver=float(np.max(pu[late])), absorb=float(-np.min(pu[late])),
        e_range=float(np.max(e) - np.min(e)), e_range_late=float(np.max(e[late]) - np.min(e[late])),
        settle=settling_time(t, dev), dev_late=float(np.max(dev[late])), static=static_ok, dynamic=dyn_ok,
        p_bus_std=float(np.std(d[f"{o}.P_e"][late])),
        wind_work=float(wind_work[-1]), balance=float(np.ptp(residual[late])),
        balance_scale=float(np.ptp(lhs[late])),
    )


def storage_kwh(d, p_base):
    """The feedforward UPFC's storage range after the fault transient [kWh]."""
    e = d["omib2.E_upfc"][d["time"] >= TRANSIENT]
    return (np.max(e) - np.min(e)) * p_base / 3.6e6


# ---------------------------------------------------------------- figures


def write_csv(path, columns):
    names = list(columns)
    arr = np.column_stack([columns[n] for n in names])
    np.savetxt(path, arr, delimiter=",", header=",".join(names), comments="", fmt="%.10g")


def _save(fig, axes, path, **legend):
    """Legends, the shared time axis's label on the last panel, then PDF + PNG (study.figstyle)."""
    from study import figstyle
    for i, ax in enumerate(axes):
        if ax.get_legend_handles_labels()[0]:
            ax.legend(**legend) if i == 0 else ax.legend(loc="upper right", ncol=2, fontsize=6)
    return figstyle.save(fig, path)


def fig4_wind(d, outdir, consts):
    from study import figstyle
    t, v = d["time"], d["wind.v"]
    write_csv(outdir / "fig4_wind.csv", {"time": t, "v": v, "v_hat": d["hss_pfc.v_hat"]})
    fig, (ax,) = figstyle.figure(1, 2.0)
    ax.plot(t, v, color=figstyle.COLORS["wind"], lw=0.5, label=r"$v$")
    ax.plot(t, d["hss_pfc.v_hat"], color=figstyle.COLORS["ref"], lw=0.9, label=r"$\hat{v}$ (estimate)")
    ax.set(xlabel=r"$t$ [s]", ylabel=r"wind speed [m/s]", xlim=(t[0], t[-1]))
    _save(fig, [ax], outdir / "fig4_wind.png", ncol=2, loc="upper right")


def fig5_rotor_speeds(d, outdir, consts):
    """Rotor speeds, and the tracking error below: ISC and HSSPFC differ by less than a line width
    in the speeds themselves."""
    from study import figstyle
    t = d["time"]
    cols = {"time": t, "omega_opt": consts.omega_opt(d["wind.v"]), "omega_est": d["hss_pfc.omega_ref"],
            "omega_PFC": d["hss_wt.omega_r"], "omega_base": d["isc_wt.omega_r"]}
    write_csv(outdir / "fig5_rotor_speeds.csv", cols)
    c = figstyle.COLORS
    fig, (ax, ax2) = figstyle.figure(2, 3.9, ratios=[1.4, 1])
    ax.plot(t, cols["omega_opt"], color=c["opt"], lw=0.5, label=r"$\omega_{opt}$")
    ax.plot(t, cols["omega_est"], color=c["ref"], lw=0.6, ls="--", label=r"$\omega_{ref}$ (HSSPFC)")
    ax.plot(t, cols["omega_PFC"], color=c["hss"], label=r"$\omega_r$ HSSPFC")
    ax.plot(t, cols["omega_base"], color=c["isc"], label=r"$\omega_r$ ISC")
    ax.set(ylabel=r"$\omega$ [rad/s]", xlim=(t[0], t[-1]))
    # The difference of the two rotor speeds: a fraction of the turbulent tracking error both
    # share, invisible in the panel above.
    ax2.plot(t, cols["omega_PFC"] - cols["omega_base"], color="k", lw=0.5)
    ax2.axhline(0, color="k", lw=0.4)
    ax2.set(xlabel=r"$t$ [s]", ylabel=r"$\omega_r^{HSSPFC} - \omega_r^{ISC}$ [rad/s]")
    _save(fig, [ax], outdir / "fig5_rotor_speeds.png", ncol=2, loc="lower right", fontsize=6)


def fig6_power(d, outdir, consts):
    """Electrical power, and below the cumulative energy HSSPFC gains over ISC: the difference
    the study is about, too small to see in the power traces."""
    from study import figstyle
    t = d["time"]
    cols = {"time": t, "P_e_PFC": d["hss_wt.P_e"], "P_e_base": d["isc_wt.P_e"]}
    write_csv(outdir / "fig6_power.csv", cols)
    c = figstyle.COLORS
    fig, (ax, ax2) = figstyle.figure(2, 3.9, ratios=[1.4, 1])
    ax.plot(t, cols["P_e_PFC"] / 1e3, color=c["hss"], lw=0.6, label="HSSPFC")
    ax.plot(t, cols["P_e_base"] / 1e3, color=c["isc"], lw=0.6, label="ISC")
    ax.set(ylabel=r"$P_e$ [kW]", xlim=(t[0], t[-1]))
    # Trapezoidal integral of the difference from t = 0 [kWh].
    diff = cols["P_e_PFC"] - cols["P_e_base"]
    energy = np.concatenate([[0.0], np.cumsum(0.5 * (diff[1:] + diff[:-1]) * np.diff(t))]) / 3.6e6
    ax2.plot(t, energy, color="k", lw=0.8)
    ax2.axhline(0, color="k", lw=0.4)
    ax2.axvline(TRANSIENT, color="0.5", lw=0.5, ls=":")
    ax2.set(xlabel=r"$t$ [s]", ylabel=r"$\int (P_e^{HSSPFC} - P_e^{ISC})\,dt$ [kWh]")
    _save(fig, [ax], outdir / "fig6_power.png", ncol=2, loc="upper right")


def _angles(d):
    o1, o2 = OMIBS
    return {"time": d["time"], "delta_1": d[f"{o1}.delta"], "ddelta_1": d[f"{o1}.ddelta"],
            "delta_2": d[f"{o2}.delta"], "ddelta_2": d[f"{o2}.ddelta"]}


def fig7_phase_plane(d, outdir, consts):
    """Figs. 7-10: the OMIB with UPFC, delta_1 = feedback only, delta_2 = feedback + feedforward."""
    from study import figstyle
    ds = float(d[f"{OMIBS[0]}.delta_s"][0])
    cols = _angles(d)
    write_csv(outdir / "fig7_phase_plane.csv", cols)
    c = figstyle.COLORS
    fig, (ax,) = figstyle.figure(1, 2.8, sharex=False)
    ax.plot(cols["delta_1"], cols["ddelta_1"], color=c["fb"], lw=0.6, label=r"$\delta_1$ (feedback)")
    ax.plot(cols["delta_2"], cols["ddelta_2"], color=c["ff"], lw=0.6, label=r"$\delta_2$ (feedback + feedforward)")
    ax.plot([ds], [0], "k+", ms=8, label=r"$\delta_s$")
    ax.set(xlabel=r"$\delta$ [rad]", ylabel=r"$\dot{\delta}$ [rad/s]")
    _save(fig, [ax], outdir / "fig7_phase_plane.png", loc="best")


def fig8_machine_angles(d, outdir, consts):
    from study import figstyle
    ds = float(d[f"{OMIBS[0]}.delta_s"][0])
    cols = _angles(d)
    t = cols["time"]
    write_csv(outdir / "fig8_machine_angles.csv", {k: cols[k] for k in ("time", "delta_1", "delta_2")})
    c = figstyle.COLORS
    fig, (ax,) = figstyle.figure(1, 2.2)
    m = t <= 20
    ax.plot(t[m], cols["delta_1"][m], color=c["fb"], label=r"$\delta_1$ (feedback)")
    ax.plot(t[m], cols["delta_2"][m], color=c["ff"], ls="--", label=r"$\delta_2$ (feedback + feedforward)")
    ax.axhline(ds, color="k", lw=0.5, ls=":", label=r"$\delta_s$")
    ax.set(xlabel=r"$t$ [s]", ylabel=r"$\delta$ [rad]", xlim=(0, 20))
    _save(fig, [ax], outdir / "fig8_machine_angles.png", loc="upper right")


def fig9_power_flows(d, outdir, consts):
    """Sign convention: P_upfc > 0 when the storage delivers, so the power into the bus is
    P_e = P_gen + P_upfc, and once the swing has settled P_gen = P_m: bus power = P_wind + P_upfc.
    Two panels: the sources (wind and the two UPFCs), then the bus powers they add up to."""
    from study import figstyle
    o1, o2 = OMIBS
    t = d["time"]
    cols = {"time": t, "P_wind": d[f"{o1}.P_m"], "P_upfc_1": d[f"{o1}.P_upfc"], "P_upfc_2": d[f"{o2}.P_upfc"],
            "P_bus_1": d[f"{o1}.P_e"], "P_bus_2": d[f"{o2}.P_e"],
            "P_wind_plus_P_upfc_1": d[f"{o1}.P_m"] + d[f"{o1}.P_upfc"],
            "P_wind_plus_P_upfc_2": d[f"{o2}.P_m"] + d[f"{o2}.P_upfc"]}
    write_csv(outdir / "fig9_power_flows.csv", cols)
    c = figstyle.COLORS
    fig, (ax, ax2) = figstyle.figure(2, 4.4, ratios=[1.3, 1])
    ax.plot(t, cols["P_wind"], color=c["wind"], lw=0.6, label=r"$P_{wind} = P_m$")
    ax.plot(t, cols["P_upfc_2"], color=c["ff"], lw=0.5, label=r"$P_{UPFC,2}$ (+ feedforward)")
    ax.plot(t, cols["P_upfc_1"], color=c["fb"], lw=0.8, label=r"$P_{UPFC,1}$ (feedback)")
    ax.axhline(0, color="k", lw=0.4)
    ax.set(ylabel="power [pu]", xlim=(t[0], t[-1]))
    ax2.plot(t, cols["P_bus_1"], color=c["fb"], lw=0.6, label=r"$P_{bus,1}$")
    ax2.plot(t, cols["P_bus_2"], color=c["ff"], lw=0.9, label=r"$P_{bus,2}$")
    ax2.set(xlabel=r"$t$ [s]", ylabel="bus power [pu]")
    _save(fig, [ax, ax2], outdir / "fig9_power_flows.png", ncol=3, loc="upper center", fontsize=6,
          bbox_to_anchor=(0.5, 1.16))


def fig10_upfc_energy(d, outdir, consts):
    from study import figstyle
    o1, o2 = OMIBS
    t = d["time"]
    cols = {"time": t, "E_upfc_1": d[f"{o1}.E_upfc"], "E_upfc_2": d[f"{o2}.E_upfc"]}
    write_csv(outdir / "fig10_upfc_energy.csv", cols)
    c = figstyle.COLORS
    fig, (ax,) = figstyle.figure(1, 2.2)
    ax.plot(t, cols["E_upfc_1"], color=c["fb"], label="UPFC 1 (feedback)")
    ax.plot(t, cols["E_upfc_2"], color=c["ff"], label="UPFC 2 (feedback + feedforward)")
    ax.set(xlabel=r"$t$ [s]", ylabel=r"$E_{UPFC}$ [pu s]", xlim=(t[0], t[-1]))
    _save(fig, [ax], outdir / "fig10_upfc_energy.png", loc="best")


#: The captions of the figures (summary.md lists them; the figures carry no titles).
CAPTIONS = {
    "fig4_wind": "Fig. 4. Hub-height wind speed $v$ of TurbulentWind (IEC 61400-1 NTM, class A, "
                 "7 m/s mean, seed 1) and the HSSPFC controller's estimate $\\hat{v}$.",
    "fig5_rotor_speeds": "Fig. 5. Top: the optimal rotor speed $\\omega_{opt} = \\lambda_{opt} v / R$, "
                         "the HSSPFC reference $\\omega_{ref}$ and the rotor speeds under HSSPFC and ISC. "
                         "Bottom: the difference of the two rotor speeds, $\\omega_r^{HSSPFC} - \\omega_r^{ISC}$.",
    "fig6_power": "Fig. 6. Top: electrical power $P_e$ under HSSPFC and ISC. Bottom: the energy HSSPFC "
                  "delivers beyond ISC since $t = 0$, $\\int (P_e^{HSSPFC} - P_e^{ISC})\\,dt$ (dotted: "
                  "the end of the start-up transient excluded from the averages).",
    "fig7_phase_plane": "Fig. 7. Phase plane of the OMIB with UPFC from the faulted start: "
                        "$\\delta_1$ with UPFC feedback only, $\\delta_2$ with feedback and feedforward.",
    "fig8_machine_angles": "Fig. 8. Machine angles $\\delta_1$ (feedback) and $\\delta_2$ (feedback + "
                           "feedforward) over the first 20 s, and the stable equilibrium $\\delta_s$.",
    "fig9_power_flows": "Fig. 9. Power flows of the OMIB with UPFC. Top: the turbine's power $P_{wind} = P_m$ "
                        "and the UPFC powers ($> 0$: the storage delivers). Bottom: the bus powers, "
                        "$P_{bus} = P_{wind} + P_{UPFC}$ once the swing has settled; with feedforward "
                        "$P_{bus,2} = P_{mref}$.",
    "fig10_upfc_energy": "Fig. 10. Energy delivered by the UPFC storage, $E_{UPFC} = \\int P_{UPFC}\\,dt$, "
                         "with feedback only (1) and with feedback and feedforward (2).",
}


def captions() -> List[str]:
    """The figures section of summary.md: each figure (PNG, with its PDF) and its caption."""
    out = ["## Figures\n", "Each figure is in results/ as PDF (vector, for print) and PNG; the CSV of the same "
           "name holds its data.\n"]
    for f in FIGURES:
        name = f.__name__
        out.append(f"![{name}]({name}.png)\n\n{CAPTIONS[name]} ([PDF]({name}.pdf))\n")
    return out


FIGURES = (fig4_wind, fig5_rotor_speeds, fig6_power, fig7_phase_plane, fig8_machine_angles, fig9_power_flows,
           fig10_upfc_energy)


# ---------------------------------------------------------------- summary.md


def summary_turbine(d, base, consts, stop, p_base) -> List[str]:
    """The study's setting and the per-law table of the base run (paper Sec. V.A)."""
    t, v = d["time"], d["wind.v"]
    mi, mh = metrics(d, "isc", consts), metrics(d, "hss", consts)
    p_av = available_power(d, consts)
    out = [
        "# The paper's study through the FMUs\n",
        f"Co-simulation of TurbulentWind -> PowerFlowController <-> WindTurbine -> OmibUpfc by the Rust master, "
        f"{stop:g} s at a {float(t[1] - t[0]):g} s communication step; averages over t >= {TRANSIENT:g} s. "
        f"Every controller runs with its rated-power ceiling ({consts.p_rated / 1e3:g} kW) and pitch loop, beta wired to the turbine; "
        f"each rotor starts on the optimal speed of the first wind sample, {float(v[0]):.3f} m/s. "
        f"P_base = {p_base / 1e3:.2f} kW maps the turbine's mean power under HSSPFC to P_mref = {P_MREF} pu.\n",
        "## Wind turbine: every torque law in the same wind (paper Sec. V.A, seed 1)\n",
    ]
    mb = {p: metrics(base, p, consts) for p in COMPARED}
    out.append("| law | mean P_e [kW] | vs ISC [%] | mean C_P | rms(omega_r - omega_opt) [rad/s] | rms dT_g/dt [kN.m/s] | "
               "std P_e [kW] | max P_e [kW] | zero-power time [s] | time at the torque floor [s] | time at the power ceiling [s] |")
    out.append("|---|---|---|---|---|---|---|---|---|---|---|")
    for p in COMPARED:
        m = mb[p]
        out.append(f"| {LAW_LABEL[p]} | {m['p_mean'] / 1e3:.2f} | {gain(mb['isc'], m):+.2f} | "
                   f"{m['cp_mean']:.4f} | {m['rms_opt']:.4f} | {m['tg_rate_rms'] / 1e3:.2f} | {m['p_std'] / 1e3:.1f} | "
                   f"{m['p_max'] / 1e3:.1f} | {m['zero_power']:.2f} | {m['at_floor']:.1f} | {m['at_power_limit']:.1f} |")
    out.append(f"\nHSSPFC gain over ISC in mean electrical power: **{gain(mi, mh):+.2f} %** (the paper reports +28.5 %; "
               f"the non-adaptive HSSPFC gains {gain(mb['isc'], mb['hna']):+.2f} %). "
               f"The ceiling, C_Pmax at every instant with no inertia and no losses, is {p_av / 1e3:.2f} kW: "
               f"ISC already captures {100 * mi['p_mean'] / p_av:.1f} % of it, which bounds any controller's gain at "
               f"{100 * (p_av / mi['p_mean'] - 1):+.1f} %. See comparison.md for what makes the gap grow.\n")
    lit = mb["hlit"]
    out.append(f"Zero-power time is the time the generator torque sits at zero (at most 100 N.m) while the rotor turns "
               f"above its cut-in speed. The paper's law as printed over-brakes the rotor in the lulls "
               f"(-J_T_hat domega_ref/dt is unbounded) and then delivers nothing for {lit['zero_power']:.2f} s in this run; "
               f"with the braking limits (feedforward bounded at 40 kN.m, torque floor 0.2 K_opt omega^2, released while "
               f"the rotor is far below its reference) no law does. "
               f"J_T_hat stays within [{mh['j_range'][0]:.3f}, {mh['j_range'][1]:.3f}] J_T under the robust adaptation "
               f"(the paper's adaptation: [{lit['j_range'][0]:.3f}, {lit['j_range'][1]:.3f}]).\n")
    return out


def summary_grid(d, apriori, consts, p_base, seeds, wall) -> List[str]:
    """The OMIB with UPFC from the faulted start (paper Sec. V.B): storage sizing and stability."""
    r1, r2 = (omib_metrics(d, o) for o in OMIBS)
    yes = lambda ok: "yes" if ok else "no"
    fmt_settle = lambda x: "does not settle: the wind keeps moving it" if math.isinf(x) else f"{x:.2f}"
    out = [
        "## OMIB with UPFC (paper Sec. V.B), from the faulted start delta = 1.8 rad\n",
        "| | delta_1: feedback | delta_2: feedback + feedforward |\n|---|---|---|",
        f"| peak UPFC delivery after the fault transient [pu] | {r1['deliver']:.4f} | {r2['deliver']:.4f} |",
        f"| peak UPFC absorption after the fault transient [pu] | {r1['absorb']:.4f} | {r2['absorb']:.4f} |",
        f"| UPFC energy range, whole run [pu.s] | {r1['e_range']:.4f} | {r2['e_range']:.4f} |",
        f"| UPFC energy range after the fault transient [pu.s] | {r1['e_range_late']:.4f} | {r2['e_range_late']:.4f} |",
        f"| settling of delta into delta_s +- 0.01 rad [s] | {fmt_settle(r1['settle'])} | {fmt_settle(r2['settle'])} |",
        f"| max abs(delta - delta_s) after the transient [rad] | {r1['dev_late']:.5f} | {r2['dev_late']:.2e} |",
        f"| std of the power into the bus after the transient [pu] | {r1['p_bus_std']:.5f} | {r2['p_bus_std']:.2e} |",
        f"| delta below delta_u, synchronism kept along the run | {yes(r1['static'])} | {yes(r2['static'])} |",
        f"| W_diss + W_int >= 0 along the run (Eq. 15 read literally) | {yes(r1['dynamic'])} | {yes(r2['dynamic'])} |",
        f"| work of the wind input, integral of (P_m - P_mref) ddelta dt [pu.rad] | {r1['wind_work']:.4f} | {r2['wind_work']:.2e} |",
        f"| change of W_diss + W_int after the fault transient [pu.rad] | {r1['balance_scale']:.4f} | {r2['balance_scale']:.2e} |",
        f"| change of the balance's residual W_diss + W_int - (H(0) - H + that work) after it [pu.rad] | "
        f"{r1['balance']:.1e} | {r2['balance']:.1e} |",
        f"\nH >= 0 holds by construction (H is a sum of squares and 1 - cos terms) and is not a test. Where "
        f"W_diss + W_int turns negative for delta_1 that is the work done by the fluctuating wind input, not an "
        f"instability: after the fault transient the balance W_diss + W_int = H(0) - H + integral of "
        f"(P_m - P_mref) ddelta dt closes to {100 * r1['balance'] / max(r1['balance_scale'], 1e-300):.1f} % of the "
        f"change of W_diss + W_int, and delta_1 stays below delta_u and in synchronism.\n",
        f"In SI on P_base = {p_base / 1e3:.1f} kW after the fault transient: the feedforward UPFC delivers up to "
        f"{r2['deliver'] * p_base / 1e3:.1f} kW and absorbs up to {r2['absorb'] * p_base / 1e3:.1f} kW, and stores "
        f"{r2['e_range_late'] * p_base / 3.6e6:.2f} kWh ({r2['e_range_late'] * p_base / 1e6:.2f} MJ); with feedback "
        f"alone {r1['deliver'] * p_base / 1e3:.1f} / {r1['absorb'] * p_base / 1e3:.1f} kW and "
        f"{r1['e_range_late'] * p_base / 1e6:.3f} MJ.\n",
    ]
    if apriori:
        kwh = [storage_kwh(a, p_base) for a in apriori]
        out.append(f"P_mref is the seed-1 record's own mean power, which is hindsight for that record. Chosen a priori "
                   f"(the same P_base and P_mref) for seeds 2-{seeds}, the feedforward storage needs "
                   f"{min(kwh):.2f}-{max(kwh):.2f} kWh: a mean below P_mref drains it, so it must be sized for the "
                   f"drift of the mean as well as for the fluctuation.\n")
    j_kin = 0.5 * consts.j_t * consts.omega_opt(V_MEAN) ** 2
    out.append(f"The OMIB's inertia constant H_inertia = 0.2268 s is the paper's, for a synchronous machine; it is not "
               f"the turbine's: 1/2 J_T omega^2 / P_base = {j_kin / p_base:.2f} s at the 7 m/s optimum.\n")
    out.append(f"Wall time of the coupled run in the Rust master: {wall:.2f} s including process start.\n")
    return out


# ---------------------------------------------------------------- comparison.md


def stalled(d, consts, prefix="isc"):
    return metrics(d, prefix, consts)["p_mean"] < 0.2 * available_power(d, consts)


def comparison_laws(results, laws_cases, consts, stop, seeds) -> List[str]:
    """Every law over the seeds: mean power, change against ISC and zero-power time."""
    out = ["# Every law over seeds, and ISC vs HSSPFC sensitivity\n",
           f"Each row is one co-simulation of {stop:g} s (all controllers see the same wind); "
           f"averages over t >= {TRANSIENT:g} s. Ceiling = mean of 1/2 rho pi R^2 C_Pmax v^3.\n",
           "## Every law, seeds 1-%d\n" % seeds,
           "Mean electrical power [kW], its change against ISC [%] and the zero-power time [s] "
           "(generator torque at zero with the rotor above cut-in).\n",
           "| seed | " + " | ".join(LAW_LABEL[p] for p in COMPARED) + " |",
           "|---|" + "---|" * len(COMPARED)]
    law_gains = {p: [] for p in COMPARED}
    for case in laws_cases:
        ms = {p: metrics(results[case.name], p, consts) for p in COMPARED}
        cells = []
        for p in COMPARED:
            g = gain(ms["isc"], ms[p])
            law_gains[p].append(g)
            cells.append(f"{ms[p]['p_mean'] / 1e3:.2f} ({g:+.2f} %, {ms[p]['zero_power']:.1f} s)")
        out.append(f"| {case.label} | " + " | ".join(cells) + " |")
    out.append("| mean change vs ISC | " + " | ".join(f"{np.mean(law_gains[p]):+.2f} %" for p in COMPARED) + " |")
    out.append("")
    return out


def comparison_drift(results, drift, consts) -> List[str]:
    """The adaptation over 1 h: range of the estimates and mean power."""
    if not drift:
        return []
    out = ["## Adaptation over 1 h of the paper's wind (seeds 1-3)\n",
           "Range of J_T_hat / J_T and K_T_hat / K_T over the whole hour, and the mean power. Projection "
           "bounds [0.5, 1.5]; the robust law's dead zone, sigma-modification and excitation gate are the "
           "defaults.\n",
           "| seed | ISC mean P [kW] | robust adaptive HSSPFC: J, K range; mean P [kW] | "
           "non-adaptive HSSPFC mean P [kW] | paper's adaptation: J, K range; mean P [kW] |",
           "|---|---|---|---|---|"]
    for case in drift:
        ms = {p: metrics(results[case.name], p, consts) for p in DRIFT}
        rng = lambda p: (f"J [{ms[p]['j_range'][0]:.3f}, {ms[p]['j_range'][1]:.3f}], "
                         f"K [{ms[p]['k_range'][0]:.3f}, {ms[p]['k_range'][1]:.3f}]")
        out.append(f"| {case.label} | {ms['isc']['p_mean'] / 1e3:.2f} | {rng('hss')}; {ms['hss']['p_mean'] / 1e3:.2f} | "
                   f"{ms['hna']['p_mean'] / 1e3:.2f} | {rng('hpa')}; {ms['hpa']['p_mean'] / 1e3:.2f} |")
    out.append("")
    return out


def comparison_sensitivity(results, cases, consts) -> List[str]:
    """ISC vs HSSPFC in every case: the gain, what ISC captures, tracking and actuation."""
    out = ["## ISC vs HSSPFC: sensitivity\n",
           "| case | ISC mean P [kW] | HSSPFC mean P [kW] | gain [%] | ISC capture of ceiling [%] | "
           "rms speed error ISC / HSSPFC [rad/s] | rms dT_g/dt ISC / HSSPFC [kN.m/s] | "
           "std of P_e ISC / HSSPFC [kW] | zero-power time ISC / HSSPFC [s] |",
           "|---|---|---|---|---|---|---|---|---|"]
    seed_gains = []
    for case in cases:
        dd = results[case.name]
        a, b = metrics(dd, "isc", consts), metrics(dd, "hss", consts)
        if case.name == "base" or (case.name.startswith("seed_") and "isc" not in case.name):
            seed_gains.append(gain(a, b))
        gain_text = "ISC stalled" if stalled(dd, consts) else f"{gain(a, b):+.2f}"
        out.append(f"| {case.label} | {a['p_mean'] / 1e3:.2f} | {b['p_mean'] / 1e3:.2f} | {gain_text} | "
                   f"{100 * a['p_mean'] / available_power(dd, consts):.1f} | {a['rms_opt']:.3f} / {b['rms_opt']:.3f} | "
                   f"{a['tg_rate_rms'] / 1e3:.2f} / {b['tg_rate_rms'] / 1e3:.2f} | "
                   f"{a['p_std'] / 1e3:.1f} / {b['p_std'] / 1e3:.1f} | "
                   f"{a['zero_power']:.1f} / {b['zero_power']:.1f} |")
    out.append(f"\nOver {len(seed_gains)} wind seeds the HSSPFC gain is {np.mean(seed_gains):+.2f} % "
               f"(min {np.min(seed_gains):+.2f}, max {np.max(seed_gains):+.2f}).")
    plus75 = [gain(metrics(results[c.name], "isc", consts), metrics(results[c.name], "hss", consts))
              for c in cases if c.name.endswith("isc_gain_+75") or c.name.endswith("_isc_+75")]
    if plus75:
        out.append(f"\nThe paper's +28.5 % is reproduced by an ISC whose K_opt is 75 % too high: "
                   f"{min(plus75):+.1f} ... {max(plus75):+.1f} % over {len(plus75)} seeds.")
    st = [c.label for c in cases if stalled(results[c.name], consts)]
    if st:
        out.append("\nWhere ISC captures under 20 % of the ceiling its rotor has stalled: it fell off the C_P "
                   "peak into the region where K_opt omega^2 exceeds the aerodynamic torque, and the torque law "
                   "keeps it there; HSSPFC, tracking a speed reference instead of a torque curve, does not stall. "
                   "No gain is quoted for those cases. Cases: " + "; ".join(st) + ".")
    return out


# ---------------------------------------------------------------- the study


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results", type=Path)
    ap.add_argument("--fmu-dir", type=Path, default=ROOT / "target" / "fmu")
    ap.add_argument("--cosim", type=Path, default=ROOT / "target" / "release" / "cosim")
    ap.add_argument("--seeds", type=int, default=5, help="wind seeds of the comparison (default 5)")
    ap.add_argument("--stop", type=float, default=600.0, help="simulated time of each run [s]")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--no-sensitivity", action="store_true")
    return ap.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
    import matplotlib
    matplotlib.use("Agg")

    master = Master(args.cosim.resolve(), args.fmu_dir.resolve())
    outdir = args.results.resolve()
    (outdir / "runs").mkdir(parents=True, exist_ok=True)
    consts = master.constants()
    sensitivity = not args.no_sensitivity

    peaked = peaked_table(consts, 2.0, outdir)
    cases = sensitivity_cases(master, consts, args.stop, peaked, sensitivity)
    seeds = seed_cases(master, consts, args.stop, args.seeds, sensitivity)
    n_jobs = 1 + len(cases) + len(seeds)
    print(f"paper_study: {n_jobs} co-simulations of {args.stop:g} s on {args.jobs} processes", flush=True)
    name, base, wall = run_case(master, cases[0], outdir)
    results, walls = {name: base}, {name: wall}
    print(f"  [1/{n_jobs}] {name}: {wall:.2f} s", flush=True)
    p_base = metrics(base, "hss", consts)["p_mean"] / P_MREF
    paper, apriori = coupled_cases(master, consts, p_base, args.stop, args.seeds)
    drift = drift_cases(master, consts, sensitivity)
    n_jobs += len(apriori) + len(drift)
    more, more_walls = run_all(master, [paper] + drift + cases[1:] + seeds + apriori, outdir, args.jobs, 2, n_jobs)
    results.update(more)
    walls.update(more_walls)

    d = results["paper"]
    fmu_cp_max = float(d["hss_wt.C_Pmax"][0])
    assert abs(fmu_cp_max - consts.cp_max) < 1e-8, f"WindTurbine reports C_Pmax = {fmu_cp_max}"
    for figure in FIGURES:
        figure(d, outdir, consts)

    summary = summary_turbine(d, base, consts, args.stop, p_base)
    summary += summary_grid(d, [results[c.name] for c in apriori], consts, p_base, args.seeds, walls["paper"])
    summary += captions()
    (outdir / "summary.md").write_text("\n".join(summary) + "\n")

    laws_cases = [c for c in cases if c.name == "base"] + [c for c in seeds if "isc" not in c.name]
    comp = comparison_laws(results, laws_cases, consts, args.stop, args.seeds)
    comp += comparison_drift(results, drift, consts)
    comp += comparison_sensitivity(results, cases + seeds, consts)
    (outdir / "comparison.md").write_text("\n".join(comp) + "\n")
    print((outdir / "summary.md").read_text())
    print((outdir / "comparison.md").read_text())


if __name__ == "__main__":
    main()

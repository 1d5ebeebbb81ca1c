"""`cargo xtask grid`: the grid studies, written to results/grid/.

    python -m study.grid.report results/grid [--quick]

For each case (Kundur two-area, IEEE 39-bus) and event (load step, loss of a generator,
three-phase fault with clearing, 600 s of turbulent wind) the grid runs with its
synchronous machine kept, with a constant injection in its place and with the wind
plant (and, when the build has the grid interface, with the plant's frequency support).
Storage at the wind bus is sized under turbulent wind. summary.md has a table per case
and the checks of the grid-coupling issue; every figure has its CSV beside it.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

from .andes_grid import CASES
from .coupled import Outcome, Scenario, run
from .plant import WindPlant

ROOT = Path(__file__).resolve().parents[2]
FMU_DIR = ROOT / "target" / "fmu"

#: (case, event, stop [s]) of the full study; --quick shortens every run.
RUNS = [
    ("kundur", "load_step", 60.0), ("kundur", "gen_trip", 30.0), ("kundur", "fault", 20.0),
    ("ieee39", "load_step", 30.0), ("ieee39", "fault", 10.0),
]
#: (case, stop [s]) of the storage sizing under turbulent wind.
TURBULENCE = [("kundur", 600.0), ("ieee39", 600.0)]
#: The frequency band the storage is sized for: max |f_COI - f_n| within it over the run.
BAND_HZ = 0.050
#: The limited storages tried: these fractions of the power the feedforward asked for.
POWER_FRACTIONS = (0.25, 0.5)
SOC_MIN, SOC_MAX, SOC_START, ETA = 0.1, 0.9, 0.5, 0.95
STORAGE_HEAD = "## Storage at the wind bus"


def write_csv(path: Path, columns: Dict[str, np.ndarray]) -> None:
    names = list(columns)
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        for row in zip(*(np.asarray(columns[n]) for n in names)):
            w.writerow([repr(float(x)) for x in row])


def figure(path: Path, title: str, panels: List[tuple]) -> None:
    """panels: (ylabel, [(label, t, y), ...]); the CSV beside it has every curve."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.6 * len(panels)), sharex=True, squeeze=False)
    cols: Dict[str, np.ndarray] = {}
    for ax, (ylabel, curves) in zip(axes[:, 0], panels):
        for label, t, y in curves:
            ax.plot(t, y, label=label, lw=1)
            cols.setdefault("time", t)
            if len(t) == len(cols["time"]):
                cols[f"{ylabel} [{label}]"] = y
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    write_csv(path.with_suffix(".csv"), cols)


def fmt(x, spec=".4f"):
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, spec)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m study.grid.report")
    ap.add_argument("out", type=Path, nargs="?", default=ROOT / "results" / "grid")
    ap.add_argument("--quick", action="store_true", help="short runs (a minute), for a check of the pipeline")
    ap.add_argument("--fmu-dir", type=Path, default=FMU_DIR)
    ap.add_argument("--part", choices=("all", "storage"), default="all",
                    help="storage: only the storage sizing, its section of an existing summary.md replaced")
    ap.add_argument("--storage-cases", default=",".join(c for c, _ in TURBULENCE),
                    help="the cases of the storage sizing (comma-separated)")
    ap.add_argument("--storage-stop", type=float, default=None,
                    help="the length [s] of the storage sizing's turbulent-wind runs (default: TURBULENCE's)")
    args = ap.parse_args(argv)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    probe = WindPlant(args.fmu_dir, 1, stop=1.0)
    support_ok = probe.has_frequency_input
    converter = probe.has_converter
    scale = 0.2 if args.quick else 1.0
    started = time.time()
    results: Dict[str, List[Outcome]] = {}
    lines = [
        "# Grid studies: the wind plant in ANDES multi-machine grids",
        "",
        f"Written by `cargo xtask grid`{' --quick' if args.quick else ''} (`python -m study.grid.report`). "
        "ANDES 2.0.0 time-domain simulation coupled step by step with the wind plant on "
        "hsspfc_cosim's stepping API (communication step 0.1 s, plant step 0.01 s; Jacobi exchange, "
        "study/grid/coupled.py). The plant is one CART turbine scaled to N turbines, "
        "10 m/s constant wind unless stated, the adaptive HSSPFC law; its active power enters "
        "the grid as a negative constant-power load at the replaced machine's bus, whose static "
        "generator stays with P = 0 and holds the bus voltage (the plant's Q). Loads constant power.",
        "",
        f"Grid interface in this build: frequency input of the controller {'yes' if support_ok else 'no'}, "
        f"GridConverter {'yes' if converter else 'no'}. "
        + ("" if support_ok else "Without it the plant does not see the grid: its power is that of a "
           "constant injection to within the wind's variation, and the frequency-support rows are absent."),
        "",
    ]

    def go(s: Scenario) -> Outcome:
        t0 = time.time()
        o = run(s, args.fmu_dir)
        print(f"  {s.label():45s} {time.time() - t0:6.1f} s", flush=True)
        results.setdefault(f"{s.case}/{s.event}", []).append(o)
        return o

    storage_cases = [c for c in args.storage_cases.split(",") if c]
    for c in storage_cases:
        if c not in CASES:
            ap.error(f"--storage-cases: unknown case {c!r} (the cases: {', '.join(CASES)})")
    if args.part == "storage":
        summary = out / "summary.md"
        if not summary.exists():
            ap.error(f"--part storage replaces the storage section of {summary}, which does not exist")
        text = summary.read_text()
        if STORAGE_HEAD not in text:
            ap.error(f"{summary} has no section {STORAGE_HEAD!r} to replace")
        section = storage_section(storage_runs(storage_cases, go, args.quick, args.storage_stop), out, args.quick)
        before, rest = text.split(STORAGE_HEAD, 1)
        after = rest[rest.index("\n## ", 0) + 1:] if "\n## " in rest else ""
        section += [f"Section written by `python -m study.grid.report --part storage` "
                    f"({time.time() - started:.0f} s); the rest of this file by the run it names.", ""]
        summary.write_text(before + "\n".join(section) + "\n" + after)
        print(f"wrote the storage section of {summary}")
        return 0

    for case_name, event, stop in RUNS:
        stop = max(5.0, round(stop * scale))
        base = Scenario(case=case_name, event=event, stop=stop)
        print(f"{case_name} {event} ({stop:g} s)", flush=True)
        for plant in ("machine", "constant", "wind"):
            go(replace(base, plant=plant))
        if support_ok:
            if case_name == "kundur" and event == "load_step":
                go(replace(base, plant="wind", support=True))            # at the optimum: no reserve
            go(replace(base, plant="wind", support=True, reserve=0.1))
            if event == "load_step":
                go(replace(base, plant="wind", support=True, reserve=0.1, comm_step=0.05))
    sized = storage_runs(storage_cases, go, args.quick, args.storage_stop)

    # --- the tables --------------------------------------------------------------------
    head = ("| plant | nadir [Hz] | RoCoF [Hz/s] | settled [Hz] | Δf settled [mHz] | droop formula [mHz] "
            "| P plant [MW] (min–max) | Q plant [Mvar] | ω_r min [rad/s] | β max [deg] | energy grid/plant − 1 |")
    sep = "|" + "---|" * 11
    for key, outs in results.items():
        c = CASES[outs[0].scenario.case]
        lines += [f"## {key}", "", c.description + ".", ""]
        if outs[0].scenario.event == "fault":
            lines += ["Three-phase fault at bus " + str(c.fault_bus) + " from t = 1.0 s, cleared after 0.1 s. "
                      "ANDES 2.0.0 does not get through the fault with constant-power (or constant-current) "
                      "loads, so these runs keep its constant-impedance loads; the plant's PQ device is then "
                      "an impedance too (its power follows V²) and what the plant computes does not reach the "
                      "grid: the rows show the grid's side and the plant's own response (P, rotor speed) to "
                      "the voltage and frequency it measures.", ""]
        elif outs[0].scenario.event == "gen_trip":
            lines += [f"Loss of a {c.trip_pu * 100:.0f} MW generating unit at bus {c.trip_bus} at t = 1.0 s (its "
                      "injection tripped; toggling a whole GENROU with its controls off diverged in ANDES with "
                      "constant-power loads).", ""]
        elif outs[0].scenario.event == "load_step":
            lines += [f"+{c.load_step * 100:.0f} MW constant-power load at bus {c.load_bus} at t = 1.0 s. The "
                      "droop formula: Δf = −ΔP f_n / Σ(1/R_i), over the governors in service (R on the system "
                      "base); the difference is the growth of the line losses.", ""]
        if outs[0].scenario.event == "turbulence":
            lines.append(f"600 s of IEC class A turbulence (I_ref = 0.16) at 10 m/s, seed 1, communication step 0.2 s; "
                         "the wind averaged over a disk of 2 km (TurbulentWind's rotor-effective wind) for the "
                         "spatial smoothing of the plant's turbines (one turbine's wind scaled to 700 MW swings "
                         "the plant by ±250 MW within a second and ANDES stops within 2 s)." if not args.quick
                         else "Turbulent wind (shortened run).")
            lines.append("")
        lines += [head, sep]
        for o in outs:
            m, s = o.metrics, o.scenario
            label = (s.plant + (" + support" if s.support else "") + (f", {s.reserve:.0%} reserve" if s.reserve else "")
                     + (f" (H = {s.comm_step} s)" if s.comm_step != 0.1 else ""))
            if s.storage is not None:
                label += " + storage" + (" (limited)" if "P_max" in s.storage else " (unlimited)")
            pr = (f"{fmt(m.get('p_plant_mean_mw'), '.1f')} ({fmt(m.get('p_plant_min_mw'), '.1f')}–"
                  f"{fmt(m.get('p_plant_max_mw'), '.1f')})" if "p_plant_mean_mw" in m else "–")
            lines.append(
                f"| {label} | {fmt(m['nadir_hz'])} | {fmt(m['rocof_hz_s'], '.3f')} | {fmt(m['settled_hz'])} "
                f"| {fmt(m['settled_dev_hz'] * 1e3, '.1f')} | {fmt(m.get('droop_dev_hz', math.nan) * 1e3, '.1f')} "
                f"| {pr} | {fmt(m.get('q_plant_mean_mvar'), '.1f')} | {fmt(m.get('omega_r_min'), '.3f')} "
                f"| {fmt(m.get('beta_max_deg'), '.2f')} | {fmt(m.get('energy_mismatch'), '.2e')} |")
        lines.append("")
        wind_outs = [o for o in outs if o.plant is not None]
        if wind_outs:
            m0 = wind_outs[0].metrics
            lines.append(f"Wind plant: {m0['n_turbines']} turbines, {m0['p_plant_mean_mw']:.0f} MW mean, "
                         f"{m0['wind_share'] * 100:.1f} % of the system's load.")
        # Figures
        slug = key.replace("/", "_")
        figure(out / f"{slug}_frequency.png", f"{key}: COI frequency and plant-bus voltage", [
            ("f_COI [Hz]", [(_lab(o), o.rows["time"], o.rows["f_coi"]) for o in outs]),
            ("V plant bus [pu]", [(_lab(o), o.rows["time"], o.rows[_vkey(o)]) for o in outs]),
        ])
        if wind_outs:
            figure(out / f"{slug}_plant.png", f"{key}: the wind plant", [
                ("P plant [MW]", [(_lab(o), o.rows["time"], o.rows["p_plant"] * 100) for o in wind_outs]),
                ("Q plant [Mvar]", [(_lab(o), o.rows["time"], o.rows["q_plant"] * 100) for o in wind_outs]),
                ("omega_r [rad/s]", [(_lab(o), o.plant["time"], o.plant["wt.omega_r"]) for o in wind_outs]),
                ("beta [deg]", [(_lab(o), o.plant["time"], np.degrees(o.plant["pfc.beta"])) for o in wind_outs]),
            ])
            lines.append(f"Figures: `{slug}_frequency.png`, `{slug}_plant.png` (CSV beside each).")
        lines.append("")

    lines += storage_section(sized, out, args.quick)

    # Checks of the issue
    ls = {o.scenario.plant + ("+s" if o.scenario.support else "") + ("r" if o.scenario.reserve else "")
          + (f"@{o.scenario.comm_step}"): o.metrics
          for o in results["kundur/load_step"]}
    mach, wind = ls["machine@0.1"], ls["wind@0.1"]
    checks = [
        ("Kundur load step: the wind case's nadir is lower than the four-machine case's",
         wind["nadir_hz"] < mach["nadir_hz"], f"{wind['nadir_hz']:.4f} < {mach['nadir_hz']:.4f} Hz"),
        ("settled frequency deviation matches the governor droop formula within 20 mHz (wind case)",
         abs(wind["settled_dev_hz"] - wind["droop_dev_hz"]) < 0.020,
         f"{wind['settled_dev_hz'] * 1e3:.1f} vs {wind['droop_dev_hz'] * 1e3:.1f} mHz"),
        ("the same for the four machines",
         abs(mach["settled_dev_hz"] - mach["droop_dev_hz"]) < 0.020,
         f"{mach['settled_dev_hz'] * 1e3:.1f} vs {mach['droop_dev_hz'] * 1e3:.1f} mHz"),
        ("energy across the interface agrees on both sides within 0.5 %",
         abs(wind["energy_mismatch"]) < 0.005, f"{wind['energy_mismatch']:.2e}"),
    ]
    if "wind+sr@0.1" in ls:
        sup, sup2 = ls["wind+sr@0.1"], ls["wind+sr@0.05"]
        checks.append(("with frequency support (10 % reserve) the nadir improves", sup["nadir_hz"] > wind["nadir_hz"],
                       f"{sup['nadir_hz']:.4f} vs {wind['nadir_hz']:.4f} Hz (+{(sup['nadir_hz'] - wind['nadir_hz']) * 1e3:.1f} mHz)"))
        mppt = ls["wind+s@0.1"]
        checks.append(("support at the optimum (no reserve): inertia only, then the speed recovery", None,
                       f"nadir {mppt['nadir_hz']:.4f} Hz ({(mppt['nadir_hz'] - wind['nadir_hz']) * 1e3:+.1f} mHz)"))
        checks.append(("halving the communication step changes the nadir by less than 5 mHz",
                       abs(sup2["nadir_hz"] - sup["nadir_hz"]) < 0.005,
                       f"{abs(sup2['nadir_hz'] - sup['nadir_hz']) * 1e3:.2f} mHz"))
    else:
        checks.append(("frequency support (nadir improvement, communication step halved)", None,
                       "not in this build (the controller has no f_grid input)"))
    lines += ["## Checks", "", "| check | result | figures |", "|---|---|---|"]
    for what, ok, detail in checks:
        lines.append(f"| {what} | {'pass' if ok else ('n/a' if ok is None else 'FAIL')} | {detail} |")
    lines += ["", f"Wall time of the study: {time.time() - started:.0f} s."]
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {out / 'summary.md'}")
    return 0 if all(ok is not False for _, ok, _ in checks) else 1


def _turbulence(case_name: str, stop: float) -> Scenario:
    return Scenario(case=case_name, event="turbulence", plant="wind", stop=stop, i_ref=0.16, v_hub=10.0,
                    comm_step=0.2, wind_diameter=2000.0)


def storage_runs(cases: List[str], go, quick: bool, stop: Optional[float] = None) -> Dict[str, List[tuple]]:
    """For each case under turbulent wind: (label, outcome, the storage's E_max or None) of the
    plant without storage, with a storage as good as unlimited (what the feedforward asks
    for), with POWER_FRACTIONS of that power and the energy it used, and with the full power
    and half that energy."""
    runs: Dict[str, List[tuple]] = {}
    length = stop
    for case_name in cases:
        stop = length or dict(TURBULENCE).get(case_name, 600.0)
        stop = round(stop * (0.1 if quick else 1.0))
        print(f"{case_name} turbulence and storage ({stop:g} s)", flush=True)
        turb = _turbulence(case_name, stop)
        free = go(turb)
        p_mref = free.metrics["p_plant_mean_mw"] * 1e6
        unl = go(replace(turb, storage={"P_mref": p_mref, "eta": ETA}))
        p_need = unl.metrics["storage_p_max_mw"] * 1e6
        # The energy that holds the unlimited run's excursions below and above the start
        # within the SoC band.
        es = unl.plant["storage.E_stored"]
        e_need = max((es[0] - es.min()) / (SOC_START - SOC_MIN), (es.max() - es[0]) / (SOC_MAX - SOC_START), 1e3)
        rs = [("none", free, None), ("unlimited", unl, None)]
        band = {"soc_min": SOC_MIN, "soc_max": SOC_MAX, "soc_start": SOC_START, "eta": ETA, "P_mref": p_mref}
        for f in POWER_FRACTIONS:
            rs.append((f"{f:.0%} of the power", go(replace(turb, storage={**band, "P_max": f * p_need,
                                                                         "E_max": e_need})), e_need))
        rs.append(("full power, half the energy", go(replace(turb, storage={**band, "P_max": p_need,
                                                                            "E_max": 0.5 * e_need})), 0.5 * e_need))
        runs[case_name] = rs
    return runs


def storage_section(runs: Dict[str, List[tuple]], out: Path, quick: bool) -> List[str]:
    lines = [STORAGE_HEAD + " (the feedforward of Eq. (16), P_storage = P_mref − P_wind)", "",
             "The Storage FMU (`modelDescription/Storage.xml`) in the wind plant's description on the "
             "stepping API, fed with GridConverter.P_plant at the plant's step of 0.01 s; ANDES gets plant and "
             "storage together at the bus. Turbulent wind as in the turbulence rows (IEC class A, 10 m/s, "
             f"seed 1, 2 km disk){' (shortened: --quick)' if quick else ''}; P_mref = the mean power of the "
             f"run without storage; efficiency {ETA} each way. The unlimited storage (E_max 10¹⁶ J, P_max "
             "10¹³ W) shows what the law asks for: its peak power and the energy that holds its excursions "
             f"from SoC {SOC_START} within {SOC_MIN}–{SOC_MAX} size the limited ones. The band: max |f_COI − f_n| "
             f"≤ {BAND_HZ * 1e3:.0f} mHz over the run.", ""]
    for case_name, rs in runs.items():
        f_n = CASES[case_name].f_n
        lines += [f"### {case_name} ({rs[0][1].scenario.stop:g} s of turbulent wind)", "",
                  "| storage | P_max [MW] | E_max [MWh] | P used max [MW] | energy range [MWh] | SoC range "
                  "| unserved [MWh] | losses [MWh] | COI f std [mHz] | max abs(f − f_n) [mHz] | within band |",
                  "|" + "---|" * 11]
        smallest = None
        for label, o, e_max in rs:
            m = o.metrics
            dev = float(np.max(np.abs(o.rows["f_coi"] - f_n)))
            st = o.scenario.storage
            p_max = st.get("P_max") if st else None
            soc = (f"{m['storage_soc_min']:.3f}–{m['storage_soc_max']:.3f}" if e_max else "–")
            ok = dev <= BAND_HZ
            if ok and st and p_max is not None and smallest is None:
                smallest = (label, p_max, e_max)
            lines.append(
                f"| {label} | {fmt(p_max / 1e6 if p_max else None, '.1f')} | {fmt(e_max / 3.6e9 if e_max else None, '.3f')} "
                f"| {fmt(m.get('storage_p_max_mw'), '.1f')} | {fmt(m.get('storage_e_range_mwh'), '.3f')} | {soc} "
                f"| {fmt(m.get('storage_e_unserved_mwh'), '.3f')} | {fmt(m.get('storage_e_loss_mwh'), '.3f')} "
                f"| {m['f_std_hz'] * 1e3:.2f} | {dev * 1e3:.1f} | {'yes' if ok else 'no'} |")
        lines.append("")
        m0 = rs[0][1].metrics
        lines.append(f"Wind plant: {m0['n_turbines']} turbines, {m0['p_plant_mean_mw']:.0f} MW mean, "
                     f"{m0['wind_share'] * 100:.1f} % of the load.")
        if smallest:
            lines.append(f"The least power of the limited storages tried that keeps ±{BAND_HZ * 1e3:.0f} mHz: {smallest[0]}, "
                         f"{smallest[1] / 1e6:.1f} MW and {smallest[2] / 3.6e9:.3f} MWh.")
        else:
            lines.append(f"No limited storage tried keeps the frequency within ±{BAND_HZ * 1e3:.0f} mHz.")
        bal = max(abs(o.metrics.get("storage_balance_j", 0.0)) for _, o, e in rs if e)
        bal_unl = abs(rs[1][1].metrics["storage_balance_j"])
        lines.append(f"The storage's energy balance, E_stored(0) − E_stored(end) − E_delivered − E_loss, closes "
                     f"to {bal:.2g} J in the limited runs ({bal_unl:.2g} J in the unlimited one, whose "
                     "10¹⁶ J store rounds each step's energy to about 2 J).")
        with_st = [(l, o) for l, o, _ in rs if o.scenario.storage]
        figure(out / f"storage_{case_name}.png", f"{case_name}: storage at the wind bus under turbulent wind", [
            ("f_COI [Hz]", [(l, o.rows["time"], o.rows["f_coi"]) for l, o, _ in rs]),
            ("P storage [MW]", [(l, o.plant["time"], o.plant["storage.P_storage"] / 1e6) for l, o in with_st]),
            ("SoC", [(l, o.plant["time"], o.plant["storage.SoC"]) for l, o, e in
                     [(l, o, e) for l, o, e in rs if e]]),
        ])
        lines += [f"Figure: `storage_{case_name}.png` (CSV beside it).", ""]
    return lines


def _lab(o: Outcome) -> str:
    s = o.scenario
    lab = s.plant + (" + support" if s.support else "") + (f" {s.reserve:.0%} reserve" if s.reserve else "")
    if s.comm_step != 0.1:
        lab += f" H={s.comm_step}"
    if s.storage is not None:
        lab += " + storage" + (" (limited)" if "P_max" in s.storage else " (unlimited)")
    return lab


def _vkey(o: Outcome) -> str:
    return next(k for k in o.rows if k.startswith("v_bus"))


if __name__ == "__main__":
    sys.exit(main())

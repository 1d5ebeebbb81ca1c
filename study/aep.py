"""The study's answer from runs.parquet rows: aep.md, figures and the CSV behind each.

Annual energy production (AEP) of a law for a wind class, by the method of bins
(IEC 61400-12-1): the hub-height wind follows a Rayleigh distribution of annual
mean V_ave (IEC 61400-1 wind classes I, II, III: 10, 8.5, 7.5 m/s),

    F(V) = 1 - exp(-pi/4 (V / V_ave)^2),
    AEP  = 8760 h * sum_i P_i [F(V_i + w/2) - F(V_i - w/2)],

with P_i the mean electrical power [W] of bin i (centre V_i, width w); below the
first and above the last bin (cut-in, cut-out) the turbine produces nothing.

The gain of the reference law over a baseline, with a 95 % confidence interval
over seeds: AEP_k is the AEP from the k-th seed of every bin (the seeds are the
same for every law, so the comparison is paired); the gain is the mean over k
of AEP_k(reference) / AEP_k(baseline) - 1, its interval the Student t interval
of that mean.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Sequence, Tuple

import numpy as np

from .spec import Study

HOURS_PER_YEAR = 8760.0
#: Cut-out wind speed [m/s] of the AEP-extrapolated (the CART's, as the sweeps' last bin).
CUT_OUT = 25.0


def rayleigh_cdf(v: np.ndarray, v_ave: float) -> np.ndarray:
    """Rayleigh cumulative distribution of wind speed v [m/s] with annual mean v_ave [m/s]."""
    v = np.asarray(v, dtype=float)
    return 1.0 - np.exp(-math.pi / 4.0 * (v / v_ave) ** 2)


def bin_probabilities(v_hub: Sequence[float], width: float, v_ave: float) -> np.ndarray:
    """Probability [1] of each wind bin (centre v_hub, width [m/s]) under Rayleigh(v_ave)."""
    v = np.asarray(v_hub, dtype=float)
    return rayleigh_cdf(v + width / 2, v_ave) - rayleigh_cdf(v - width / 2, v_ave)


def annual_energy_mwh(power_w: Sequence[float], v_hub: Sequence[float], width: float, v_ave: float) -> float:
    """AEP [MWh] of a power curve (mean power [W] per bin) under Rayleigh(v_ave)."""
    p = np.asarray(power_w, dtype=float)
    return float(HOURS_PER_YEAR * np.sum(p * bin_probabilities(v_hub, width, v_ave)) / 1e6)


def annual_energy_iec_mwh(power_w: Sequence[float], v_hub: Sequence[float], v_ave: float,
                          cut_out: float | None = None) -> float:
    """AEP [MWh] by IEC 61400-12-1's summation: the trapezoid between bin centres,

        AEP = 8760 h * sum_{i=1..N} [F(V_i) - F(V_{i-1})] (P_{i-1} + P_i) / 2,

    with V_0 = V_1 - 0.5 m/s and P_0 = 0 ("AEP-measured"); with `cut_out` [m/s] the
    last bin's power is held from V_N to the cut-out speed ("AEP-extrapolated",
    + [F(V_cut-out) - F(V_N)] P_N)."""
    p = np.concatenate([[0.0], np.asarray(power_w, dtype=float)])
    v = np.asarray(v_hub, dtype=float)
    v = np.concatenate([[v[0] - 0.5], v])
    f = rayleigh_cdf(v, v_ave)
    energy = np.sum(np.diff(f) * (p[:-1] + p[1:]) / 2.0)
    if cut_out is not None and cut_out > v[-1]:
        energy += (rayleigh_cdf(cut_out, v_ave) - f[-1]) * p[-1]
    return float(HOURS_PER_YEAR * energy / 1e6)


def t_interval(samples: Sequence[float], level: float = 0.95) -> Tuple[float, float]:
    """Mean and half-width of the Student t confidence interval of the mean (NaN for n < 2)."""
    from scipy.stats import t

    x = np.asarray(samples, dtype=float)
    if len(x) < 2:
        return (float(np.mean(x)) if len(x) else math.nan), math.nan
    half = t.ppf(0.5 + level / 2, len(x) - 1) * np.std(x, ddof=1) / math.sqrt(len(x))
    return float(np.mean(x)), float(half)


class Rows:
    """The rows of one study, indexed by law, bin and seed index."""

    def __init__(self, rows: Iterable[Mapping[str, Any]], study: Study):
        self.study = study
        self.by: Dict[Tuple[str, float, int], Mapping[str, Any]] = {
            (r["law"], float(r["v_hub"]), int(r["seed_index"])): r for r in rows
        }
        self.laws = [x.name for x in study.laws if any(k[0] == x.name for k in self.by)]
        self.v_hub = sorted({k[1] for k in self.by})
        self.seeds = sorted({k[2] for k in self.by})

    def values(self, law: str, v: float, column: str) -> List[float]:
        return [float(self.by[(law, v, k)][column]) for k in self.seeds if (law, v, k) in self.by]

    def complete(self, law: str) -> bool:
        return all((law, v, k) in self.by for v in self.v_hub for k in self.seeds)

    def power_curve(self, law: str) -> Dict[str, np.ndarray]:
        """Per bin: mean, min and max over seeds of the scenarios' mean P_e [W]."""
        stats = [(np.mean(x), np.min(x), np.max(x)) if x else (math.nan,) * 3
                 for x in (self.values(law, v, "p_e_mean") for v in self.v_hub)]
        a = np.array(stats, dtype=float).reshape(-1, 3)
        return {"mean": a[:, 0], "min": a[:, 1], "max": a[:, 2]}

    def seed_curve(self, law: str, k: int) -> np.ndarray:
        return np.array([float(self.by[(law, v, k)]["p_e_mean"]) if (law, v, k) in self.by else math.nan
                         for v in self.v_hub])

    def aep(self, law: str, v_ave: float) -> float:
        return annual_energy_mwh(self.power_curve(law)["mean"], self.v_hub, self.study.bin_width, v_ave)

    def aep_iec(self, law: str, v_ave: float, cut_out: float | None = None) -> float:
        return annual_energy_iec_mwh(self.power_curve(law)["mean"], self.v_hub, v_ave, cut_out)

    def aep_gain(self, reference: str, baseline: str, v_ave: float) -> Tuple[float, float]:
        """Mean paired per-seed AEP gain [1] of `reference` over `baseline` and its 95 % half-width."""
        w = self.study.bin_width
        gains = [annual_energy_mwh(self.seed_curve(reference, k), self.v_hub, w, v_ave)
                 / annual_energy_mwh(self.seed_curve(baseline, k), self.v_hub, w, v_ave) - 1.0
                 for k in self.seeds]
        return t_interval([g for g in gains if math.isfinite(g)])

    def bin_gain(self, reference: str, baseline: str, v: float) -> Tuple[float, float]:
        """Mean paired per-seed gain [1] of mean P_e in one bin and its 95 % half-width."""
        pairs = [(self.by[(reference, v, k)]["p_e_mean"], self.by[(baseline, v, k)]["p_e_mean"])
                 for k in self.seeds if (reference, v, k) in self.by and (baseline, v, k) in self.by]
        return t_interval([a / b - 1.0 for a, b in pairs if b > 0])


def _write_csv(path: Path, header: Sequence[str], rows: Iterable[Sequence[Any]]) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    with tmp.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            w.writerow([f"{x:.10g}" if isinstance(x, float) else x for x in r])
    tmp.replace(path)


def _save(fig, path: Path) -> None:
    """PDF and PNG in the study's one style (study.figstyle); no title: aep.md has the captions."""
    from . import figstyle

    for ax in fig.axes:
        if ax.get_legend() is None and ax.get_legend_handles_labels()[0]:
            ax.legend()
    figstyle.save(fig, path)


#: The captions of the sweep's figures, in aep.md.
CAPTIONS = {
    "power_curve.png": "Power curve. Top: mean electrical power per wind bin, mean over the seeds, bars from the "
                       "lowest to the highest seed. Bottom: each law's mean power relative to ISC's in the same "
                       "bin, the difference the laws make (the top panel's curves overlap within a line width).",
    "gain_vs_wind.png": "Gain of the reference law in mean electrical power over each other law, per wind bin: "
                        "mean of the paired per-seed ratios, bars the 95 % Student t interval over the seeds.",
    "storage_distribution.png": "Storage energy range the UPFC needs per scenario: the distribution over every "
                                "wind bin and seed, per law.",
}


def figure_power_curve(r: Rows, out: Path) -> str:
    from . import figstyle

    fig, (ax, ax2) = figstyle.figure(2, 4.2, ratios=[1.3, 1])
    table = []
    base = "ISC" if "ISC" in r.laws else r.study.reference
    base_mean = r.power_curve(base)["mean"]
    # Marker and dash per law: laws that nearly coincide stay told apart.
    styles = [("o", "-"), ("s", "--"), ("^", ":"), ("v", "-."), ("D", "-")]
    for i, law in enumerate(r.laws):
        c = r.power_curve(law)
        marker, dash = styles[i % len(styles)]
        line = ax.errorbar(r.v_hub, c["mean"] / 1e3,
                           yerr=[(c["mean"] - c["min"]) / 1e3, (c["max"] - c["mean"]) / 1e3],
                           marker=marker, ms=2.5, ls=dash, capsize=1.5, elinewidth=0.5, label=law)
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = np.where(base_mean > 0, c["mean"] / base_mean - 1.0, np.nan) * 100
        ax2.plot(r.v_hub, rel, marker=marker, ms=2.5, ls=dash, mfc="none" if i % 2 else None,
                 color=line[0].get_color())
        table += [(law, v, m, lo, hi) for v, m, lo, hi in zip(r.v_hub, c["mean"], c["min"], c["max"])]
    ax.set(ylabel=r"mean $P_e$ [kW]")
    ax2.axhline(0, color="k", lw=0.4)
    # Symmetric-log: the few per cent near cut-in and the tenths of a per cent above it both show.
    import matplotlib.ticker as mticker

    ax2.set_yscale("symlog", linthresh=1.0)
    ax2.yaxis.set_major_formatter(mticker.FormatStrFormatter("%g"))
    ax2.set(xlabel=r"hub-height mean wind $V_{hub}$ [m/s]", ylabel=f"mean $P_e$ vs {base} [%]")
    ax.legend(loc="lower right")
    _save(fig, out / "power_curve.png")
    _write_csv(out / "power_curve.csv", ["law", "v_hub_m_s", "p_e_mean_w", "p_e_min_w", "p_e_max_w"], table)
    return "power_curve.png"


def figure_gain(r: Rows, out: Path) -> str:
    from . import figstyle

    ref = r.study.reference
    fig, (ax,) = figstyle.figure(1, 2.6)
    table = []
    for base in [x for x in r.laws if x != ref]:
        g = [r.bin_gain(ref, base, v) for v in r.v_hub]
        mean = np.array([m for m, _ in g]) * 100
        half = np.nan_to_num(np.array([h for _, h in g]) * 100)
        ax.errorbar(r.v_hub, mean, yerr=half, marker="o", ms=2, capsize=1.5, elinewidth=0.5, label=f"over {base}")
        table += [(base, v, m, h) for v, (m, h) in zip(r.v_hub, g)]
    ax.axhline(0, color="k", lw=0.4)
    ax.set(xlabel=r"hub-height mean wind $V_{hub}$ [m/s]", ylabel=f"gain of {ref} in mean $P_e$ [%]")
    _save(fig, out / "gain_vs_wind.png")
    _write_csv(out / "gain_vs_wind.csv", ["baseline", "v_hub_m_s", "gain", "ci95_half_width"], table)
    return "gain_vs_wind.png"


def figure_storage(r: Rows, out: Path) -> str:
    from . import figstyle

    fig, (ax,) = figstyle.figure(1, 2.4)
    table = []
    for law in r.laws:
        x = np.sort([float(row["storage_energy_range_kwh"]) for k, row in r.by.items() if k[0] == law])
        x = x[np.isfinite(x)]
        if len(x):
            ax.step(x, np.arange(1, len(x) + 1) / len(x), where="post", label=law)
        table += [(law, float(v)) for v in x]
    ax.set(xlabel="UPFC storage energy range per scenario [kWh]", ylabel="fraction of scenarios")
    _save(fig, out / "storage_distribution.png")
    _write_csv(out / "storage_distribution.csv", ["law", "storage_energy_range_kwh"], table)
    return "storage_distribution.png"


def _fmt(x: float, digits: int = 1) -> str:
    return "n/a" if not math.isfinite(x) else f"{x:,.{digits}f}"


def _grid_note(s: Study) -> str:
    """How the turbine feeds the OMIB grid in this study, in words."""
    common = ("The turbine is the machine of the one-machine infinite-bus grid (P_m = P_e / P_base, "
              "P_base = the turbine's default 600 kW), the UPFC dispatched at P_mref = the steady power at the bin's mean wind. ")
    if s.feedforward:
        return common + ("UPFC: nonlinear PID feedback (13) and the feedforward (16) of P_m - P_mref (the paper's "
                         "delta_2 case): the storage absorbs the turbulent deviation, the rotor angle stays at "
                         "delta_s, so the margin of (14) stays near 1.")
    return common + ("UPFC: nonlinear PID feedback (13) only (the paper's delta_1 case): the rotor angle swings "
                     "with P_m and the margin of (14) measures how far it gets from the potential barrier.")


def markdown(r: Rows, figures: Sequence[str], note: str = "") -> str:
    s = r.study
    ref = s.reference
    n_runs = len(r.by)
    title = f"# Annual energy: {s.description or s.name}"
    if s.quick:
        title = (f"# Smoke run, not an AEP: {s.description or s.name}\n\n"
                 "`--quick` runs a few bins for a short time to check that the sweep works; "
                 "its numbers are no estimate of annual energy.")
    lines = [
        title,
        "",
        f"Written by `cargo xtask sweep{' --quick' if s.quick else ''}` from `runs.parquet` "
        f"({n_runs} scenarios: {len(r.laws)} laws x {len(r.v_hub)} wind bins x {len(r.seeds)} seeds, "
        f"{s.duration:g} s each, statistics after {s.transient:g} s; NTM class {s.turbulence_class}, "
        f"I_ref = {s.i_ref}). Wind bins: V_hub {r.v_hub[0]:g} to {r.v_hub[-1]:g} m/s "
        f"in {s.bin_width:g} m/s bins.",
        "",
        f"FMU build {', '.join(sorted({str(x.get('build', '?')) for x in r.by.values()}))} "
        "(a hash of the four .fmu files)." + (f" {note}" if note else ""),
        "",
    ]
    missing = [x.name for x in s.laws if x.name not in r.laws]
    if missing:
        lines += [f"Laws of the study without rows (not offered by this build, or failed): "
                  f"{', '.join(missing)}.", ""]
    lines += [_grid_note(s), ""]
    lines += [
        "AEP by the method of bins under a Rayleigh distribution of the class's annual mean wind "
        "(IEC 61400-1 classes; IEC 61400-12-1 bins), no availability or loss factors. "
        "Gains: mean of the paired per-seed AEP ratios, 95 % Student t interval over seeds.",
        "",
        "## AEP per law [MWh/year]",
        "",
        "| law | " + " | ".join(f"class {c} (V_ave {v:g} m/s)" for c, v in s.classes) + " |",
        "|---|" + "---|" * len(s.classes),
    ]
    for law in r.laws:
        mark = "" if r.complete(law) else " (incomplete: bins missing)"
        lines.append(f"| {law}{mark} | " + " | ".join(_fmt(r.aep(law, v)) for _, v in s.classes) + " |")
    lines += ["", "## AEP per law by IEC 61400-12-1's summation [MWh/year]", "",
              "The trapezoid between bin centres (V_0 = V_1 - 0.5 m/s, P_0 = 0): AEP-measured over the "
              "bins run, AEP-extrapolated with the last bin's power held to the 25 m/s cut-out. "
              "The standard asks 0.5 m/s bins (`bin_width` in the study file).", "",
              "| law | " + " | ".join(f"class {c} measured / extrapolated" for c, _ in s.classes) + " |",
              "|---|" + "---|" * len(s.classes)]
    for law in r.laws:
        lines.append(f"| {law} | " + " | ".join(
            f"{_fmt(r.aep_iec(law, v))} / {_fmt(r.aep_iec(law, v, CUT_OUT))}" for _, v in s.classes) + " |")
    lines += ["", f"## Gain of {ref} over each baseline (AEP, 95 % CI over seeds)", "",
              "| baseline | " + " | ".join(f"class {c}" for c, _ in s.classes) + " |",
              "|---|" + "---|" * len(s.classes)]
    lines[-3] += " (n.s.: the interval does not exclude zero)"
    for base in [x for x in r.laws if x != ref]:
        cells = []
        for _, v in s.classes:
            m, h = r.aep_gain(ref, base, v)
            significant = math.isfinite(h) and abs(m) > h
            cells.append(f"{_fmt(100 * m, 2)} % ± {_fmt(100 * h, 2)}" + ("" if significant else " (n.s.)"))
        lines.append(f"| {base} | " + " | ".join(cells) + " |")
    lines += ["", "## UPFC and grid, over every scenario of a law", "",
              "| law | storage range median / 95th pct / max [kWh] | peak delivery max [pu] | "
              "peak absorption max [pu] | min static margin (14) | synchronism lost |",
              "|---|---|---|---|---|---|"]
    for law in r.laws:
        rows = [row for k, row in r.by.items() if k[0] == law]
        e = np.array([float(x["storage_energy_range_kwh"]) for x in rows])
        col = lambda c: np.array([float(x[c]) for x in rows])
        lost = sum(bool(x["synchronism_lost"]) for x in rows)
        lines.append(
            f"| {law} | {_fmt(np.nanmedian(e), 2)} / {_fmt(np.nanpercentile(e, 95), 2)} / {_fmt(np.nanmax(e), 2)} | "
            f"{_fmt(np.nanmax(col('upfc_peak_delivery')), 3)} | {_fmt(np.nanmax(col('upfc_peak_absorption')), 3)} | "
            f"{_fmt(np.nanmin(col('static_margin_min')), 4)} | {lost} of {len(rows)} |")
    lines += ["", "## Time at the limits, mean per scenario [s]", ""]
    limit_cols = [c for c in ("time_saturated", "time_at_torque_max", "time_at_power_limit",
                              "time_at_torque_rate_limit", "time_at_pitch_rate_limit", "time_at_pitch_max",
                              "time_zero_power")
                  if any(math.isfinite(float(x[c])) for x in r.by.values())]
    lines += ["| law | " + " | ".join(limit_cols) + " |", "|---|" + "---|" * len(limit_cols)]
    for law in r.laws:
        rows = [row for k, row in r.by.items() if k[0] == law]
        lines.append(f"| {law} | " + " | ".join(_fmt(float(np.mean([float(x[c]) for x in rows])), 2)
                                              for c in limit_cols) + " |")
    wall = np.array([float(x["wall_time"]) for x in r.by.values()])
    lines += ["", f"Task wall time: mean {wall.mean():.3f} s, max {wall.max():.3f} s per scenario.", "",
              "## Figures (PDF and PNG; the CSV of the same name holds the numbers)", ""]
    for f in figures:
        pdf = f.replace(".png", ".pdf")
        lines += [f"![{f}]({f})", "", f"{CAPTIONS.get(f, '')} ([PDF]({pdf}))", ""]
    return "\n".join(lines) + "\n"


def write_report(study: Study, rows: Iterable[Mapping[str, Any]], out: Path, note: str = "") -> str:
    """Write aep.md (with `note` after its introduction), the figures and their CSVs to
    `out`; returns what was written."""
    import matplotlib

    matplotlib.use("Agg")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    r = Rows(rows, study)
    figures = [figure_power_curve(r, out), figure_gain(r, out), figure_storage(r, out)]
    _write_aep_csv(r, out)
    tmp = out / ".aep.md.tmp"
    tmp.write_text(markdown(r, figures, note))
    tmp.replace(out / "aep.md")
    return "aep.md, aep_by_class.csv, " + ", ".join(figures) + " (with CSVs)"


def _write_aep_csv(r: Rows, out: Path) -> None:
    table = []
    for law in r.laws:
        for c, v in r.study.classes:
            m, h = r.aep_gain(r.study.reference, law, v) if law != r.study.reference else (0.0, 0.0)
            table.append((law, c, v, r.aep(law, v), m, h))
    _write_csv(out / "aep_by_class.csv",
               ["law", "iec_class", "v_ave_m_s", "aep_mwh", f"gain_of_{r.study.reference}", "ci95_half_width"],
               table)

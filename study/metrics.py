"""One row of runs.parquet from one run's recorded signals.

Every statistic is over the window t >= transient (the controllers' start left
out). Units: W for P_e, s for times, pu (on the turbine's P_base) for UPFC
power, pu.s for UPFC energy (and kWh beside it). A quantity whose signal the
build does not record is NaN.
"""

from __future__ import annotations

import math
from typing import Dict, Mapping

import numpy as np

from .system import COUNTERS

#: Every metric column, in order (the schema of runs.parquet after the inputs).
METRICS = (
    "p_e_mean", "p_e_max", "p_e_std",
    "time_saturated", "time_at_pitch_max", *COUNTERS,
    "upfc_peak_delivery", "upfc_peak_absorption", "storage_energy_range", "storage_energy_range_kwh",
    "static_margin_min", "synchronism_lost",
)


def _duration_where(t: np.ndarray, condition: np.ndarray) -> float:
    """Time [s] during which `condition` holds, each sample standing for the step before it."""
    dt = np.diff(t)
    return float(np.sum(dt[condition[1:]]))


def counter_increase(signals: Mapping[str, np.ndarray], name: str, start: int) -> float:
    """Increase of a cumulative time counter over the window (NaN if not recorded)."""
    x = signals.get(f"pfc.{name}")
    return math.nan if x is None else float(x[-1] - x[start])


def static_margin(signals: Mapping[str, np.ndarray], window: np.ndarray) -> float:
    """Minimum over the window of 1 - H / H_u, the margin of the static stability
    condition (14): H = J ddelta^2/2 + P_ec (1 + K_Pe)(1 - cos(delta - delta_s)) is the
    OMIB's Hamiltonian, H_u its value at rest on the unstable equilibrium delta_u, the
    top of the potential barrier. 1 = at rest on delta_s, 0 = on the barrier, < 0 =
    energy enough to slip a pole."""
    needed = ("grid.H", "grid.P_max", "grid.delta_s", "grid.delta_u", "grid.K_Pe")
    if not all(n in signals for n in needed):
        return math.nan
    p_max, ds, du, k_pe = (float(signals[n][0]) for n in needed[1:])
    barrier = p_max * (1.0 + k_pe) * (1.0 - math.cos(du - ds))
    return float(np.min(1.0 - signals["grid.H"][window] / barrier))


def row_metrics(signals: Mapping[str, np.ndarray], transient: float, p_base: float,
                beta_max: float = math.nan) -> Dict[str, float]:
    """The metric columns of one run (see METRICS); `p_base` [W] converts pu.s to kWh,
    `beta_max` [rad] is the pitch limit counted by time_at_pitch_max."""
    t = signals["time"]
    window = t >= transient - 1e-9
    start = int(np.argmax(window))
    p_e = signals["wt.P_e"][window]
    out = {
        "p_e_mean": float(np.mean(p_e)),
        "p_e_max": float(np.max(p_e)),
        "p_e_std": float(np.std(p_e)),
        "time_saturated": _duration_where(t[start:], signals["pfc.saturated"][start:] > 0.5)
        if "pfc.saturated" in signals else math.nan,
        "time_at_pitch_max": _duration_where(t[start:], signals["pfc.beta"][start:] >= beta_max - 1e-6)
        if "pfc.beta" in signals and math.isfinite(beta_max) else math.nan,
    }
    for c in COUNTERS:
        out[c] = counter_increase(signals, c, start)
    if "grid.P_upfc" in signals:
        p_upfc = signals["grid.P_upfc"][window]
        e = signals["grid.E_upfc"][window]
        out["upfc_peak_delivery"] = float(max(np.max(p_upfc), 0.0))
        out["upfc_peak_absorption"] = float(max(-np.min(p_upfc), 0.0))
        out["storage_energy_range"] = float(np.max(e) - np.min(e))
        out["storage_energy_range_kwh"] = out["storage_energy_range"] * p_base / 3.6e6
    else:
        out.update(upfc_peak_delivery=math.nan, upfc_peak_absorption=math.nan,
                   storage_energy_range=math.nan, storage_energy_range_kwh=math.nan)
    out["static_margin_min"] = static_margin(signals, window)
    lost = signals.get("grid.synchronism_lost")
    out["synchronism_lost"] = bool(lost is not None and np.any(lost > 0.5))
    return out

"""The wind plant and an ANDES grid, coupled step by step in one process.

Exchange (Jacobi, communication step H): at each communication point t_k both sides
read the other's values at t_k, then both advance to t_k + H. The grid sees the plant's
injection of t_k for the whole step (zero-order hold); the plant sees the grid's
frequency and voltage of t_k. This is what a HELICS federation of the two gives (a value
published at t_k is read after the grant of t_k + H; study/federate.py): the federated
run equals this one.

Scenarios (``Scenario.plant``):
- "machine": the case as it is, the synchronous machine kept;
- "constant": the machine replaced by a constant injection of the plant's initial power;
- "wind": the machine replaced by the wind plant (with ``support`` its frequency
  support on, when the build has it; with ``storage`` the Storage FMU at the wind bus,
  in the plant's description, dispatching P_mref - P_wind at the plant's step).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

from .andes_grid import S_BASE, Grid, GridError, case as get_case, droop_deviation
from .plant import WindPlant, turbines_for

PLANTS = ("machine", "constant", "wind")
#: The storage's E_max [J] and P_max [W] where a scenario leaves them out: limits no run reaches
#: (1e16 J is 2.8 TWh, 1e13 W 10 TW), so that it dispatches whatever the feedforward asks.
UNLIMITED = {"E_max": 1e16, "P_max": 1e13}


@dataclass(frozen=True)
class Scenario:
    case: str = "kundur"
    event: str = "load_step"
    plant: str = "wind"
    stop: float = 30.0
    comm_step: float = 0.1     # s, the exchange step H
    support: bool = False
    v_hub: float = 10.0
    i_ref: float = 0.0         # 0: constant wind; 0.16: IEC class A turbulence
    seed: int = 1
    t_event: float = 1.0
    replace: Optional[tuple] = None   # buses; None: the case's default
    n_turbines: Optional[int] = None  # None: as many as give the replaced machine's power
    # The Storage FMU's parameters (E_max, P_max, soc_start, soc_min, soc_max, eta) and its
    # set point P_mref [W] (default: the plant's power at t = 0); E_max or P_max left out:
    # as good as unlimited (UNLIMITED), for the runs that size what the feedforward asks for.
    storage: Optional[Dict] = None
    reserve: float = 0.0       # the plant curtailed to (1 - reserve) of its available power (P_ref)
    # m: > 0 averages the turbulence over a disk of this diameter (TurbulentWind's
    # rotor-effective wind, IEC 61400-1 Annex B coherence), standing in for the spatial
    # smoothing of the plant's many turbines; 0: one turbine's wind scaled to the plant.
    wind_diameter: float = 0.0
    law: int = 2

    def label(self) -> str:
        s = (self.plant + ("+support" if self.support else "") + (f"+reserve{self.reserve:g}" if self.reserve else "")
             + ("+storage" if self.storage is not None else ""))
        return f"{self.case}/{self.event}/{s}"


@dataclass
class Outcome:
    scenario: Scenario
    rows: Dict[str, np.ndarray]            # at the communication points
    plant: Optional[Dict[str, np.ndarray]] = None   # the plant's own record (fine steps)
    metrics: Dict[str, float] = field(default_factory=dict)


def _machine_power(c, bus) -> float:
    """The replaced machine's scheduled active power [pu] (the PV's p0 in the case)."""
    import pandas as pd
    import andes

    pv = pd.read_excel(andes.get_case(c.file), sheet_name="PV")
    rows = pv[pv["bus"].astype(int) == int(bus)]
    if rows.empty:
        gens = sorted(pv["bus"].astype(int))
        raise GridError(f"case {c.name!r}: bus {bus} has no generator to replace "
                        f"(the PV generators are at buses {', '.join(map(str, gens))})")
    return float(rows["p0"].iloc[0])


def buses_of(s: Scenario) -> tuple:
    c = get_case(s.case)
    buses = tuple(s.replace) if s.replace is not None else tuple(c.replace)
    if len(buses) != 1:
        raise GridError("the wind plant replaces one machine here (give one bus)")
    return buses


def make_plant(s: Scenario, fmu_dir: Path) -> WindPlant:
    """The scenario's wind plant, initialized and warmed up: as many turbines as give the
    replaced machine's scheduled power at v_hub, unless n_turbines is given."""
    c = get_case(s.case)
    bus = buses_of(s)[0]
    p_machine = _machine_power(c, bus)
    if not 0.0 <= s.reserve < 1.0:
        raise GridError(f"reserve = {s.reserve}: a fraction of the available power in [0, 1)")
    p_ref = None
    if s.reserve:
        # Delta control: each turbine's power reference (1 - reserve) of what it gives at
        # v_hub, so that the droop has headroom; the plant's size is counted at that power.
        p_one = turbines_for(fmu_dir, 1.0, s.v_hub, s.law, power=True)
        p_ref = (1.0 - s.reserve) * p_one
        n = s.n_turbines or max(1, int(round(p_machine * S_BASE / p_ref)))
    else:
        n = s.n_turbines or turbines_for(fmu_dir, p_machine * S_BASE, s.v_hub, s.law)
    extra = {"wind.rotor_diameter": float(s.wind_diameter)} if s.wind_diameter else None
    storage = None if s.storage is None else {**UNLIMITED, **s.storage}
    plant = WindPlant(fmu_dir, n, v_hub=s.v_hub, i_ref=s.i_ref, seed=s.seed, stop=s.stop,
                      law=s.law, f_n=c.f_n, support=s.support, extra=extra, storage=storage)
    if p_ref is not None:
        if not plant.has_frequency_input:
            raise GridError("a reserve needs the controller's P_ref input (the grid-interface FMUs)")
        plant.sim.set("pfc.P_ref", p_ref)   # held: it replaces the converter's P_limit
    plant.initialize()
    return plant


def run(s: Scenario, fmu_dir: Path, progress=None, delayed: bool = False) -> Outcome:
    """Run a scenario. delayed: each side gets the other's values one communication step
    late (those of t_(k-1) for the step from t_k; before the first point, the plant's
    initial power and the nominal frequency at 1 pu voltage), as a HELICS federation
    exchanges them (study/federate.py)."""
    if s.plant not in PLANTS:
        raise GridError(f"unknown plant {s.plant!r} (the plants: {', '.join(PLANTS)})")
    c = get_case(s.case)
    buses = buses_of(s) if s.plant != "machine" else ()
    H = float(s.comm_step)
    n_steps = int(round(s.stop / H))
    if not (H > 0 and abs(n_steps * H - s.stop) < 1e-9 * s.stop):
        raise GridError(f"stop = {s.stop} s is not a whole number of communication steps of {H} s")
    plant = None
    if s.plant == "machine":
        grid = Grid(c, replace=(), event=s.event, t_event=s.t_event, comm_step=H)
        grid.build([])
    else:
        plant = make_plant(s, fmu_dir)
        # The power flow starts from what plant and storage inject together at t = 0.
        p0 = plant.p_pu()
        grid = Grid(c, replace=buses, event=s.event, t_event=s.t_event, comm_step=H)
        grid.build([p0])
    bus = grid.watch[0]
    names = ["time", "f_coi", f"f_bus{bus}", f"v_bus{bus}", "p_plant", "q_plant", "p_storage",
             "e_storage", "v_load_bus"]
    rows: Dict[str, List[float]] = {k: [] for k in names}
    p_const = plant.p_pu() if plant else math.nan

    def record(t, m, p, q, ps, es):
        for k, v in zip(names, (t, m["f_coi"], m[f"f_bus{bus}"], m[f"v_bus{bus}"], p, q, ps, es,
                                m["v_load_bus"])):
            rows[k].append(v)

    sent = []
    prev_m = {f"f_bus{bus}": c.f_n, f"v_bus{bus}": 1.0}
    prev_p = None
    for k in range(n_steps + 1):
        t = k * H
        m = grid.measure()
        if plant is None:
            p_send, q, ps, es = math.nan, math.nan, 0.0, math.nan
        else:
            p_wind = plant.p_plant()
            ps = plant.p_storage()
            es = float(plant.sim.get("storage.E_stored")) if s.storage is not None else math.nan
            p_send = p_const if s.plant == "constant" else (p_wind + ps) / S_BASE
            q = m.get(f"q_plant{bus}", math.nan)
        record(t, m, p_send, q, ps, es)
        if k == n_steps:
            break
        t_next = (k + 1) * H
        if plant is not None:
            if delayed:
                p_use = p_send if prev_p is None else prev_p
                m_use, prev_p, prev_m = prev_m, p_send, m
            else:
                p_use, m_use = p_send, m
            grid.set_plant([p_use])
            sent.append(p_use)
            plant.exchange(m_use[f"f_bus{bus}"], m_use[f"v_bus{bus}"])
            plant.step_until(t_next)
        grid.advance(t_next)
        if progress:
            progress(t_next / s.stop)
    out = Outcome(s, {k: np.asarray(v) for k, v in rows.items()})
    if plant is not None:
        out.plant = plant.close()
    out.metrics = metrics(out, grid, sent, H)
    if plant is not None:
        out.metrics["n_turbines"] = plant.n
        load = sum(float(p) for i, p in zip(grid.ss.PQ.idx.v, grid.ss.PQ.p0.v)
                   if not str(i).startswith(("WIND_", "LOAD_STEP")))
        out.metrics["wind_share"] = out.metrics["p_plant_mean_mw"] / (load * S_BASE / 1e6)
    return out


def metrics(o: Outcome, grid: Grid, sent: List[float], H: float) -> Dict[str, float]:
    s, r = o.scenario, o.rows
    t, f = r["time"], r["f_coi"]
    f_n = grid.case.f_n
    after = t >= s.t_event
    m: Dict[str, float] = {}
    m["nadir_hz"] = float(f[after].min()) if after.any() else float(f.min())
    m["zenith_hz"] = float(f[after].max()) if after.any() else float(f.max())
    # RoCoF: the steepest slope of the COI frequency over 0.5 s windows after the event.
    w = max(1, int(round(0.5 / H)))
    slopes = (f[w:] - f[:-w]) / (t[w:] - t[:-w]) if len(f) > w else np.array([0.0])
    m["rocof_hz_s"] = float(slopes[after[w:]].min()) if (after[w:]).any() else float(slopes.min())
    tail = t >= t[-1] - 5.0
    m["settled_hz"] = float(f[tail].mean())
    m["settled_dev_hz"] = m["settled_hz"] - f_n
    m["f_std_hz"] = float(np.std(f[t >= min(t[-1] / 2, 10.0)]))
    if s.event == "load_step":
        m["droop_dev_hz"] = droop_deviation(grid, grid.case.load_step)
    if o.plant is not None:
        p = o.plant
        m["p_plant_mean_mw"] = float(np.mean(r["p_plant"]) * S_BASE / 1e6)
        m["p_plant_min_mw"] = float(np.min(r["p_plant"]) * S_BASE / 1e6)
        m["p_plant_max_mw"] = float(np.max(r["p_plant"]) * S_BASE / 1e6)
        m["q_plant_mean_mvar"] = float(np.nanmean(r["q_plant"]) * S_BASE / 1e6)
        m["omega_r_min"] = float(p["wt.omega_r"].min())
        m["beta_max_deg"] = float(np.degrees(p["pfc.beta"].max()))
        # The energy across the interface [J]: the plant's own record, integrated over its
        # fine steps (trapezoid), and what the grid received (the held value each step).
        # With storage, what plant and storage give together at the bus.
        if s.plant == "wind" and s.event != "fault":
            m["energy_plant_j"] = float(np.trapezoid(p["P_bus" if s.storage is not None else "P_plant"], p["time"]))
            m["energy_grid_j"] = float(np.sum(sent) * H * S_BASE)
            m["energy_mismatch"] = m["energy_grid_j"] / m["energy_plant_j"] - 1.0
        if s.storage is not None:
            # From the Storage FMU's own record at the plant's step.
            ps, es, soc = p["storage.P_storage"], p["storage.E_stored"], p["storage.SoC"]
            m["storage_p_max_mw"] = float(np.max(np.abs(ps)) / 1e6)
            m["storage_p_discharge_max_mw"] = float(max(0.0, np.max(ps)) / 1e6)
            m["storage_p_charge_max_mw"] = float(max(0.0, -np.min(ps)) / 1e6)
            m["storage_e_range_mwh"] = float((np.max(es) - np.min(es)) / 3.6e9)
            m["storage_soc_min"] = float(np.min(soc))
            m["storage_soc_max"] = float(np.max(soc))
            # The storage's own balance: what left the store is what it delivered plus its losses.
            d = {k: float(p[f"storage.{k}"][-1] - p[f"storage.{k}"][0]) for k in ("E_delivered", "E_loss", "E_unserved")}
            m["storage_balance_j"] = float(es[0] - es[-1]) - d["E_delivered"] - d["E_loss"]
            m["storage_e_delivered_mwh"] = d["E_delivered"] / 3.6e9
            m["storage_e_loss_mwh"] = d["E_loss"] / 3.6e9
            m["storage_e_unserved_mwh"] = d["E_unserved"] / 3.6e9
    return m

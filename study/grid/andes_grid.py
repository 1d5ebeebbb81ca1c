"""The grid side: an ANDES time-domain simulation advanced one communication step at
a time, with the wind plant as an external P/Q injection at the bus of a replaced
synchronous machine.

How the coupling works (ANDES 2.0.0):
- the plant's active power is a PQ device at the machine's bus with a negative load,
  p0 = -P_plant; the static generator (PV) of the bus stays with p0 = 0 and holds the
  bus voltage, as the plant's converter in voltage control would (its Q is the plant's
  reactive power; ANDES keeps a PV without a machine as an ideal voltage source);
- every PQ load is made constant power (``p2p = q2q = 1``, ``p2z = q2z = 0``) before
  the power flow, otherwise ANDES turns them into impedances in the time domain and
  an injection set later has no effect;
- between steps the injection is changed with ``ss.PQ.set("Ppf", idx, value)``, and
  ``ss.TDS.config.tf = t + h; ss.TDS.run()`` resumes the simulation to the next point;
- the frequency at the plant's bus comes from a ``BusFreq`` device, the centre of
  inertia (COI) frequency from the machines' speeds weighted by their M = 2H S_n.

Replacing a machine removes its GENROU and every device attached to it (governor,
exciter, stabilizer) from the case's spreadsheet (ANDES cannot initialize a governor
of a disabled machine) and sets the static generator's active power to zero.
"""

from __future__ import annotations

import contextlib
import io
import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence

import numpy as np

S_BASE = 100e6  # VA, the system base of the ANDES cases


class GridError(ValueError):
    """A grid case or event the study cannot build, with the reason."""


@dataclass(frozen=True)
class Case:
    """An ANDES case and the buses the study uses."""
    name: str
    file: str                 # andes.get_case(...) name
    f_n: float                # Hz
    replace: Sequence[int]    # buses whose machine the wind plant replaces by default
    load_bus: int             # bus of the load step
    load_step: float          # pu on S_BASE (100 MW = 1.0)
    fault_bus: int            # bus of the three-phase fault
    trip_bus: int             # bus of the generating unit lost
    trip_pu: float            # its power, pu on S_BASE
    description: str = ""


CASES: Dict[str, Case] = {
    "kundur": Case("kundur", "kundur/kundur_full.xlsx", 60.0, (4,), 8, 1.0, 7, 2, 2.0,
                   "Kundur two-area system, 4 machines of 900 MVA (GENROU, TGOV1, EXDC2); "
                   "generator 4 (bus 4, 700 MW) replaced by the wind plant"),
    "ieee39": Case("ieee39", "ieee39/ieee39_full.xlsx", 60.0, (38,), 16, 2.5, 16, 32, 3.0,
                   "IEEE 39-bus (New England) system, 10 machines (GENROU, TGOV1N, IEEEX1, IEEEST); "
                   "the machine at bus 38 (765 MW) replaced by the wind plant"),
}

EVENTS = ("none", "load_step", "gen_trip", "fault", "turbulence")


def case(name: str) -> Case:
    try:
        return CASES[name]
    except KeyError:
        raise GridError(f"unknown grid case {name!r} (the cases: {', '.join(CASES)})") from None


def _quiet():
    return contextlib.redirect_stdout(io.StringIO())


def _andes():
    import andes

    andes.config_logger(stream_level=40)
    return andes


def _idx_list(model) -> List:
    return list(model.idx.v)



@dataclass
class Grid:
    """One ANDES system set up for a study run (see the module docs).

    replace: buses whose machine becomes the wind plant (empty: the machines are kept).
    event: one of EVENTS, at t_event.
    """
    case: Case
    replace: Sequence[int] = ()
    event: str = "none"
    t_event: float = 1.0
    fault_duration: float = 0.1
    comm_step: float = 0.1
    tds_h: float = 1.0 / 120.0
    ss: object = field(init=False, default=None)
    plant_idx: List[str] = field(init=False, default_factory=list)
    plant_q: List[float] = field(init=False, default_factory=list)
    plant_p_pf: List[float] = field(init=False, default_factory=list)

    def _load(self, drop_buses: Sequence[int] = ()):
        """The case, with the machines at drop_buses taken out of its spreadsheet: the
        static generator, its GENROU and every device attached to them (ANDES cannot
        initialize a governor whose machine is disabled, so they are removed, not
        switched off). The case's own scripted events (Toggle) are left out too."""
        import tempfile

        import pandas as pd

        andes = _andes()
        source = andes.get_case(self.case.file)
        sheets = pd.read_excel(source, sheet_name=None)
        gens = sorted({int(b) for m in ("PV", "Slack") if m in sheets for b in sheets[m]["bus"]})
        static = set()
        for bus in drop_buses:
            hit = False
            for m in ("PV", "Slack"):
                if m in sheets:
                    rows = sheets[m]["bus"].astype(int) == int(bus)
                    if rows.any():
                        if m == "Slack":
                            raise GridError(f"case {self.case.name!r}: the generator at bus {bus} is the "
                                            f"slack bus; choose another to replace")
                        static.update(sheets[m].loc[rows, "idx"])
                        # The static generator stays, with no active power: it holds the bus
                        # voltage (the plant's reactive power), the PQ device injects P.
                        sheets[m].loc[rows, "p0"] = 0.0
                        hit = True
            if not hit:
                raise GridError(f"case {self.case.name!r}: bus {bus} has no generator to replace "
                                f"(the generators are at buses {', '.join(map(str, gens))})")

        def drop(key, among):
            hit = set()
            for name, df in list(sheets.items()):
                if key in df.columns and len(df):
                    rows = df[key].isin(among)
                    if rows.any():
                        hit.update(df.loc[rows, "idx"])
                        sheets[name] = df.loc[~rows]
            return hit

        # The machine (gen -> static generator), then its governor and exciter (syn -> the
        # machine), then the stabilizer (avr -> the exciter).
        machines = drop("gen", static)
        controls = drop("syn", machines)
        drop("avr", controls)
        for name in ("Toggle", "Toggler", "Alter", "Fault"):
            sheets.pop(name, None)
        tmp = tempfile.mkdtemp(prefix="grid_")
        path = f"{tmp}/{self.case.name}.xlsx"
        with pd.ExcelWriter(path) as w:
            for name, df in sheets.items():
                df.to_excel(w, sheet_name=name, index=False)
        with _quiet():
            ss = andes.load(path, setup=False, no_output=True, default_config=True)
        import shutil

        shutil.rmtree(tmp, ignore_errors=True)
        return ss

    def _static_gen_at(self, ss, bus: int):
        for model in (ss.PV, ss.Slack):
            for i, b in enumerate(model.bus.v):
                if int(b) == int(bus):
                    return model, model.idx.v[i]
        gens = sorted({int(b) for m in (ss.PV, ss.Slack) for b in m.bus.v})
        raise GridError(f"case {self.case.name!r}: bus {bus} has no generator to replace "
                        f"(the generators are at buses {', '.join(map(str, gens))})")

    def build(self, plant_p: Sequence[float]) -> None:
        """Load, modify and set up the case, and run the power flow. plant_p: the plant's
        active power at each replaced bus [pu on S_BASE] (its reactive power is what the
        machine gave in the power flow of the unmodified case)."""
        if self.event not in EVENTS:
            raise GridError(f"unknown event {self.event!r} (the events: {', '.join(EVENTS)})")
        if len(plant_p) != len(self.replace):
            raise GridError(f"{len(self.replace)} buses to replace but {len(plant_p)} plant powers")
        ss = self._load(self.replace)
        self.plant_idx, self.plant_q, self.plant_p_pf = [], [], []
        for bus, p in zip(self.replace, plant_p):
            idx = f"WIND_{bus}"
            ss.add("PQ", dict(idx=idx, name=idx, bus=bus, p0=-float(p), q0=0.0,
                              Vn=self._bus_vn(ss, bus), vmax=1.5, vmin=0.5))
            self.plant_idx.append(idx)
            self.plant_p_pf.append(float(p))
        self._add_event(ss)
        # The plant's bus, or with the machines kept the bus of the one the plant would replace.
        watch = list(self.replace) or list(self.case.replace)
        for bus in watch:
            ss.add("BusFreq", dict(idx=f"BF_{bus}", name=f"BF_{bus}", bus=bus, Tf=0.02, Tw=0.1,
                                   fn=self.case.f_n))
        self.watch = watch
        with _quiet():
            ss.setup()
            if self.event != "fault":
                _constant_power(ss)
            # else: ANDES 2.0.0 does not get through a three-phase fault with constant-power
            # (or constant-current) loads: tried on the Kundur case alone, it stops at the fault;
            # with its default constant-impedance loads it does. The plant's PQ device is then
            # an impedance too: its power follows V^2 and the values set between steps do not
            # reach the grid (the fault runs show the grid's side and the plant's ride-through
            # of the frequency and voltage it measures).
            if not ss.PFlow.run():
                raise GridError(f"case {self.case.name!r}: the power flow did not converge")
            ss.TDS.config.tf = 0.0
            ss.TDS.config.no_tqdm = 1
            # ANDES's fixed step: a whole number of them per communication step, each a
            # little longer than the exact fraction, so that the last one of a resumed run
            # overshoots and is cut to land on the requested time (an exact fraction lands
            # one rounding short of it, and ANDES then fails on a step of 1e-17 s).
            m = max(1, math.ceil(self.comm_step / self.tds_h - 1e-9))
            ss.TDS.config.tstep = self.comm_step / m * (1.0 + 1e-6)
            ss.TDS.init()
        self.ss = ss
        self._gen_u = np.asarray(ss.GENROU.u.v, dtype=float).copy()
        self._bus_pos = {int(b): i for i, b in enumerate(ss.Bus.idx.v)}
        self._pv_pos = [list(ss.PV.bus.v).index(b) for b in self.replace]

    def _first_gen_bus(self, ss) -> int:
        return int(ss.PV.bus.v[0])

    def _add_event(self, ss) -> None:
        c, t = self.case, self.t_event
        self._add_event_load(ss)
        if self.event == "fault":
            ss.add("Fault", dict(idx="F1", name="F1", bus=c.fault_bus, tf=t, tc=t + self.fault_duration,
                                 xf=1e-4, rf=0.0))
        elif self.event == "gen_trip":
            # A generating unit at the machine's bus, tripped at t_event. (Toggling a whole
            # GENROU with its governor and exciter off diverged in ANDES 2.0.0 with
            # constant-power loads: Kundur, 700 MW, at the trip; IEEE 39-bus, 725 MW, 2 s
            # after it. The unit's injection is lost; no inertia goes with it.)
            self._static_gen_at(ss, c.trip_bus)
            ss.add("PQ", dict(idx="TRIP_UNIT", name="TRIP_UNIT", bus=c.trip_bus, p0=-c.trip_pu, q0=0.0,
                              Vn=self._bus_vn(ss, c.trip_bus), vmax=1.5, vmin=0.5))

    def _add_event_load(self, ss) -> None:
        ss.add("PQ", dict(idx="LOAD_STEP", name="LOAD_STEP", bus=self.case.load_bus, p0=0.0, q0=0.0,
                          Vn=self._bus_vn(ss, self.case.load_bus), vmax=1.5, vmin=0.5))

    @staticmethod
    def _bus_vn(ss, bus) -> float:
        return float(ss.Bus.Vn.v[list(ss.Bus.idx.v).index(bus)])

    # --- stepping ---------------------------------------------------------------------

    @property
    def time(self) -> float:
        return float(self.ss.dae.t)

    def set_plant(self, p: Sequence[float], q: Optional[Sequence[float]] = None) -> None:
        """The plant's injection [pu on S_BASE, generator sign] until the next advance."""
        for k, idx in enumerate(self.plant_idx):
            self.ss.PQ.set("Ppf", idx, -float(p[k]))
            if q is not None:
                self.ss.PQ.set("Qpf", idx, -float(q[k]))

    def advance(self, t: float) -> None:
        """Resume the time-domain simulation to t (the load step applied at t_event)."""
        ss = self.ss
        if self.event in ("load_step", "gen_trip") and ss.dae.t < self.t_event - 1e-9 < t:
            # The step lands on a communication point: advance to it first.
            self._resume(self.t_event)
            if self.event == "load_step":
                ss.PQ.set("Ppf", "LOAD_STEP", self.case.load_step)
            else:
                ss.PQ.set("Ppf", "TRIP_UNIT", 0.0)
        self._resume(t)

    def _resume(self, t: float) -> None:
        ss = self.ss
        ss.TDS.config.tf = t
        with _quiet():
            ok = ss.TDS.run(no_summary=True)
        if ok is False or ss.exit_code != 0 or abs(ss.dae.t - t) > 1e-6:
            raise GridError(f"case {self.case.name!r}: ANDES's time-domain simulation stopped at "
                            f"t = {ss.dae.t:.4f} s before {t:.4f} s (it did not converge)")

    def measure(self) -> Dict[str, float]:
        """COI frequency, the plant bus's frequency and voltage [Hz, pu], the machines'
        minimum speed [pu] and the load-step bus voltage."""
        ss = self.ss
        g = ss.GENROU
        u = np.asarray(g.u.v, dtype=float)
        M = np.asarray(g.M.v, dtype=float) * np.asarray(g.Sn.v, dtype=float) * u
        w = np.asarray(g.omega.v, dtype=float)
        f_n = self.case.f_n
        out = {"f_coi": f_n * float(np.dot(M, w) / M.sum())}
        for k, bus in enumerate(self.watch):
            out[f"f_bus{bus}"] = f_n * float(ss.BusFreq.f.v[k])
            out[f"v_bus{bus}"] = float(ss.Bus.v.v[self._bus_pos[bus]])
        for k, bus in enumerate(self.replace):
            # The plant's reactive power: what the voltage-holding static generator gives.
            out[f"q_plant{bus}"] = float(ss.PV.q.v[self._pv_pos[k]])
        out["v_load_bus"] = float(ss.Bus.v.v[self._bus_pos[self.case.load_bus]])
        return out


def _constant_power(ss) -> None:
    ss.PQ.config.p2p = 1.0
    ss.PQ.config.q2q = 1.0
    ss.PQ.config.p2i = 0.0
    ss.PQ.config.q2i = 0.0
    ss.PQ.config.p2z = 0.0
    ss.PQ.config.q2z = 0.0


def droop_deviation(grid: Grid, delta_p: float) -> float:
    """The settled frequency deviation [Hz] the governors' droops give for a load change
    delta_p [pu on S_BASE]: delta_f = -delta_p f_n / sum(S_n,i / (R_i S_BASE)) over the
    machines in service with a governor (no load damping: the loads are constant power)."""
    ss = grid.ss
    gains = 0.0
    on = {ss.GENROU.idx.v[i] for i in range(ss.GENROU.n) if ss.GENROU.u.v[i]}
    tripped = set()
    for name, m in ss.models.items():
        if m.n and "syn" in m.params and "R" in m.params and name.startswith(("TGOV", "IEEEG", "GAST")):
            for i in range(m.n):
                s = m.syn.v[i]
                if m.u.v[i] and s in on and s not in tripped:
                    gains += 1.0 / float(m.R.v[i])   # R on the system base after setup
    if gains == 0:
        return math.nan
    return -delta_p * grid.case.f_n / gains

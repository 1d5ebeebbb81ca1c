"""The wind plant on the stepping API: TurbulentWind -> PowerFlowController <-> WindTurbine
[-> GridConverter], one turbine simulated and the plant aggregated to N turbines.

With the FMUs of the paper alone the plant's active power is N * WindTurbine.P_e (the
turbine does not see the grid). When the build has the grid interface (a
PowerFlowController with the input f_grid, a GridConverter FMU), it is wired in: the
grid's frequency at the plant's bus reaches the controller (frequency support), the
converter takes the terminal voltage and frequency and gives P_inj on the system base.

With ``storage`` the Storage FMU joins the plant's description at the wind bus: it reads
the plant's power (GridConverter.P_plant, or N * WindTurbine.P_e) at the plant's step and
dispatches the paper's feedforward P_mref - P_wind (Eq. (16)) within its power, energy and
SoC limits; the grid then gets the plant's and the storage's power together.
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any, Dict, Mapping, Optional

import numpy as np

from .. import coupling

S_BASE = 100e6  # VA
#: s the plant runs at the nominal frequency before the coupling starts, so that the
#: controller's filters and the rotor settle (at constant wind they do within about 10 s).
WARMUP = 15.0


class PlantError(ValueError):
    """A plant the FMUs cannot build as asked."""


class WindPlant:
    """One turbine stepped with hsspfc_cosim and scaled to n_turbines.

    v_hub, i_ref, seed: the wind (i_ref = 0: a constant v_hub). law: the controller's law.
    support: frequency support on (needs a PowerFlowController with f_grid). stop: the
    run's length [s]; step: the plant's communication step [s]. The plant runs `warmup`
    seconds before the coupled run's t = 0 (its own clock is t + warmup).

    storage: the Storage FMU's parameters (E_max, P_max, soc_start, soc_min, soc_max, eta)
    and ``P_mref`` [W], the feedforward's set point (default: the plant's power after the
    warm-up). The storage starts with the coupled run (at the end of the warm-up).
    """

    def __init__(self, fmu_dir: Path, n_turbines: int, v_hub: float = 10.0, i_ref: float = 0.0,
                 seed: int = 1, stop: float = 60.0, step: float = 0.01, law: int = 2,
                 f_n: float = 60.0, support: bool = False, s_base: float = S_BASE,
                 extra: Optional[Mapping[str, Any]] = None, warmup: float = WARMUP,
                 storage: Optional[Mapping[str, Any]] = None):
        import hsspfc_cosim

        if n_turbines < 1:
            raise PlantError(f"n_turbines = {n_turbines}: the plant needs at least one turbine")
        self.fmu_dir = Path(fmu_dir)
        for m in coupling.MODELS.values():
            if m != "OmibUpfc" and not (self.fmu_dir / f"{m}.fmu").exists():
                raise PlantError(f"{self.fmu_dir / (m + '.fmu')} is missing: run cargo xtask bundle")
        self.n = int(n_turbines)
        self.s_base = s_base
        self.f_n = f_n
        pfc_vars = coupling.fmu_variables(self.fmu_dir / "PowerFlowController.fmu")
        self.has_frequency_input = "f_grid" in pfc_vars
        conv_path = self.fmu_dir / "GridConverter.fmu"
        self.has_converter = conv_path.exists()
        if support and not self.has_frequency_input:
            raise PlantError("frequency support asked, but this build's PowerFlowController has no "
                             "f_grid input (the grid-interface FMUs are not built)")
        self.support = support
        names = {"wind": "wind", "pfc": "pfc", "wt": "wt"}
        params: Dict[str, Dict[str, Any]] = {
            "wind": {"seed": int(seed), "V_hub": float(v_hub), "I_ref": float(i_ref),
                     "T_record": max(600.0, float(stop) + warmup)},
            "pfc": {"law": int(law)},
            "wt": {"omega_r_start": coupling.optimal_speed(pfc_vars, min(v_hub, 11.0))},
        }
        if self.has_frequency_input:
            params["pfc"].update({"f_n": float(f_n), "frequency_support": int(bool(support))})
        fmus = [(i, str(self.fmu_dir / f"{coupling.MODELS[i]}.fmu"), params[i]) for i in names]
        conns = coupling.connections(names)
        signals = ["wind.v", "wt.omega_r", "wt.P_e", "wt.P_aero", "pfc.beta", "pfc.T_g"]
        if self.has_converter:
            fmus.append(("conv", str(conv_path), {"N_turbines": self.n, "S_base": float(s_base),
                                                   "f_n": float(f_n)}))
            conns.append(("wt.P_e", "conv.P_e"))
            # In a dip the converter curtails the turbine through the controller's power
            # reference (a loop back to an earlier FMU: one plant step of delay).
            conns.append(("conv.P_limit", "pfc.P_ref"))
            signals += ["conv.P_inj", "conv.Q_inj", "conv.P_plant", "conv.I_q", "conv.P_chopper"]
        if self.has_frequency_input:
            signals += ["pfc.P_support"] if "P_support" in pfc_vars else []
        self.storage = None
        if storage is not None:
            storage_path = self.fmu_dir / "Storage.fmu"
            if not storage_path.exists():
                raise PlantError(f"{storage_path} is missing: run cargo xtask bundle")
            st = dict(storage)
            self.storage = {"P_mref": st.pop("P_mref", None)}
            known = coupling.fmu_variables(storage_path)
            for k in st:
                if k not in known or known[k].get("causality") != "parameter":
                    raise PlantError(f"storage parameter {k!r}: the Storage FMU has no such parameter "
                                     f"(its parameters: {', '.join(n for n, v in known.items() if v.get('causality') == 'parameter')})")
            # Off (enabled = false) during the warm-up: the storage starts with the coupled run.
            fmus.append(("storage", str(storage_path), {k: float(v) for k, v in st.items()}))
            conns.append(("conv.P_plant" if self.has_converter else "wt.P_e", "storage.P_wind"))
            signals += ["storage.P_storage", "storage.P_demand", "storage.SoC", "storage.E_stored",
                        "storage.P_unserved", "storage.E_delivered", "storage.E_loss", "storage.E_unserved"]
        for k, v in (extra or {}).items():
            inst, var = k.split(".", 1)
            for name, _, p in fmus:
                if name == inst:
                    p[var] = v
        self.warmup = float(warmup)
        self.step = float(step)
        desc = coupling.description(fmus, conns, signals, stop=float(stop) + self.warmup, step=float(step))
        if self.storage is not None and not self.has_converter:
            for c in desc["connection"]:
                if c["to"] == "storage.P_wind":
                    c["gain"] = float(self.n)   # one turbine's power scaled to the plant
        self._dir = tempfile.TemporaryDirectory(prefix="plant_")
        path = Path(self._dir.name) / "plant.toml"
        path.write_text(coupling.description_text(desc, "study.grid.plant"))
        self.description = path
        self.sim = hsspfc_cosim.Simulator(path)
        self.stop = float(stop)

    def initialize(self) -> None:
        """Initialize and run the warm-up at the nominal frequency and 1 pu voltage."""
        self.sim.initialize()
        self.exchange(self.f_n, 1.0)
        if self.storage is None:
            self.sim.step_until(self.warmup)
            return
        # The storage is off through the warm-up but its last plant step: a value set reaches
        # the FMU before its next step, so that at t = 0 its output is already the dispatch
        # P_mref - P_wind(0) the grid's power flow starts from.
        self.sim.set("storage.enabled", False)
        self.sim.step_until(self.warmup - self.step)
        p_mref = self.storage["P_mref"]
        self.storage["P_mref"] = float(self.p_plant() if p_mref is None else p_mref)
        self.sim.set("storage.P_mref", self.storage["P_mref"])
        self.sim.set("storage.enabled", True)
        self.sim.step_until(self.warmup)

    @property
    def time(self) -> float:
        """The coupled run's time [s] (the plant's own clock minus the warm-up)."""
        return self.sim.time - self.warmup

    def p_plant(self) -> float:
        """The plant's active power [W]."""
        if self.has_converter:
            return float(self.sim.get("conv.P_plant"))
        return self.n * float(self.sim.get("wt.P_e"))

    def p_storage(self) -> float:
        """The storage's power into the grid now [W] (0 without storage)."""
        return float(self.sim.get("storage.P_storage")) if self.storage is not None else 0.0

    def p_pu(self) -> float:
        """The plant's active power injected [pu on s_base, generator sign], with the
        storage's."""
        if self.has_converter:
            p = float(self.sim.get("conv.P_inj"))
        else:
            p = self.p_plant() / self.s_base
        return p + self.p_storage() / self.s_base

    def exchange(self, f_hz: float, v_pu: float) -> None:
        """The grid's frequency [Hz] and voltage [pu] at the plant's bus, held until the next
        exchange."""
        if self.has_frequency_input:
            self.sim.set("pfc.f_grid", float(f_hz))
        if self.has_converter:
            self.sim.set("conv.V_t", float(v_pu))
            self.sim.set("conv.f_grid", float(f_hz))

    def step_until(self, t: float) -> None:
        """Advance to the coupled run's time t."""
        self.sim.step_until(t + self.warmup)

    def signals(self) -> Dict[str, np.ndarray]:
        """The plant's record from the coupled run's t = 0 (time shifted by the warm-up)."""
        s = self.sim.signals()
        keep = s["time"] >= self.warmup - 1e-9
        s = {k: np.ascontiguousarray(v[keep]) for k, v in s.items()}
        s["time"] = s["time"] - self.warmup
        s["P_plant"] = (s["conv.P_plant"] if self.has_converter else self.n * s["wt.P_e"])
        if self.storage is not None:
            s["P_bus"] = s["P_plant"] + s["storage.P_storage"]
        return s

    def close(self) -> Dict[str, np.ndarray]:
        s = self.signals()
        self.sim.terminate()
        return s


def turbines_for(fmu_dir: Path, p_target: float, v_hub: float, law: int = 2, power: bool = False):
    """The number of turbines whose steady power at v_hub (after the warm-up) is p_target
    [W]; with power=True, that steady power of one turbine [W]."""
    probe = WindPlant(fmu_dir, 1, v_hub=v_hub, i_ref=0.0, stop=1.0, law=law)
    probe.initialize()
    p1 = float(probe.sim.get("wt.P_e"))
    probe.close()
    if not p1 > 0:
        raise PlantError(f"the turbine gives no power at {v_hub} m/s")
    return p1 if power else max(1, int(round(p_target / p1)))

"""The coupled system of one scenario: description file and parameter overrides.

TurbulentWind -> PowerFlowController <-> WindTurbine -> OmibUpfc, the paper's
coupling (Sec. V), wired as `study.coupling` describes it: the turbine is the machine of the one-machine infinite-bus
grid, its electrical power P_e on the base P_base is the OMIB's mechanical input
P_m. The UPFC (feedback, and feedforward unless the study's [grid] says
otherwise: the paper's delta_2 and delta_1 cases) is dispatched
at P_mref = the turbine's steady power at the bin's mean wind, so its storage
covers the turbulent deviation from that set point. The OMIB starts at its
equilibrium delta_s = asin(P_mref / P_max).

The description is written once per build (every FMU the same for all
scenarios); a scenario is a set of parameter overrides of it. What is wired and
recorded follows what the built FMUs offer (read from their
modelDescription.xml): a connection whose ends the build lacks is left out, and
the controller's time-at-limit counters are recorded where they exist.
"""

from __future__ import annotations

import hashlib
import io
import math
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Tuple

from . import coupling
from .spec import Scenario

#: Instance name -> model identifier of the coupled system.
FMUS = coupling.MODELS

#: PowerFlowController counters [s] of time at a limit, recorded where they exist.
COUNTERS = (
    "time_at_torque_max",
    "time_at_power_limit",
    "time_at_torque_rate_limit",
    "time_at_torque_floor",
    "time_at_pitch_rate_limit",
    "time_zero_power",
)


@dataclass(frozen=True)
class Variable:
    name: str
    causality: str
    var_type: str
    start: Optional[str]
    minimum: Optional[str]
    maximum: Optional[str]


def model_variables(fmu: bytes) -> Dict[str, Variable]:
    """The variables of an .fmu's modelDescription.xml (the archive's bytes), by name."""
    with zipfile.ZipFile(io.BytesIO(fmu)) as z:
        return xml_variables(z.read("modelDescription.xml"))


def xml_variables(xml: bytes) -> Dict[str, Variable]:
    """The variables of a modelDescription.xml text, by name."""
    return {name: Variable(name, v["causality"], v["type"], v["start"], v["min"], v["max"])
            for name, v in coupling.variables_of(xml).items()}


@dataclass(frozen=True)
class Build:
    """The FMUs a sweep runs: their folder, their bytes (read once: a bundle rewritten
    while the sweep runs does not reach it), the bytes' hash and what they offer."""

    fmu_dir: Path
    digest: str
    variables: Mapping[str, Mapping[str, Variable]]  # instance name -> variables
    files: Mapping[str, bytes]  # "<Id>.fmu" -> archive

    @property
    def laws(self) -> Tuple[int, int]:
        """The PowerFlowController `law` range the build accepts."""
        law = self.variables["pfc"]["law"]
        return int(law.minimum or 1), int(law.maximum or 1)

    def has(self, instance: str, name: str) -> bool:
        return name in self.variables[instance]

    def start(self, instance: str, name: str) -> float:
        return float(self.variables[instance][name].start)


def load_build(fmu_dir: Path) -> Build:
    """Read the four FMUs of `fmu_dir`; the digest is a SHA-256 of their bytes."""
    h = hashlib.sha256()
    variables, files = {}, {}
    for instance, model in FMUS.items():
        path = fmu_dir / f"{model}.fmu"
        if not path.exists():
            raise FileNotFoundError(f"{path} is missing: build the FMUs first (cargo xtask bundle --host-only)")
        data = path.read_bytes()
        h.update(model.encode() + b"\0" + data)
        try:
            variables[instance] = model_variables(data)
        except (zipfile.BadZipFile, KeyError, ET.ParseError) as e:
            raise FileNotFoundError(f"{path}: not a readable FMU ({e}); is a bundle being written?") from None
        files[path.name] = data
    return Build(fmu_dir, h.hexdigest()[:16], variables, files)


def recorded_signals(build: Build) -> List[str]:
    """The signals each scenario records (only those the build has)."""
    wanted = [
        ("wind", "v"), ("wt", "P_e"), ("wt", "omega_r"), ("pfc", "T_g"), ("pfc", "saturated"),
        ("pfc", "beta"), *(("pfc", c) for c in COUNTERS),
        ("grid", "P_upfc"), ("grid", "E_upfc"), ("grid", "H"), ("grid", "delta"),
        ("grid", "synchronism_lost"), ("grid", "P_max"), ("grid", "delta_s"), ("grid", "delta_u"),
        ("grid", "K_Pe"),
    ]
    return [f"{i}.{n}" for i, n in wanted if build.has(i, n)]


def description(build: Build, step: float, duration: float) -> Dict[str, Any]:
    """The coupled system as a cosim description (a dict for tomli_w); FMU paths are
    relative to the description file, which lives beside the FMUs."""
    present = lambda qualified: build.has(*qualified.split(".", 1))
    connections = [(a, b) for a, b in coupling.connections({i: i for i in FMUS}) if present(a) and present(b)]
    parameters = {"grid": {"feedback": True, "feedforward": True}}
    fmus = [(i, f"{model}.fmu", parameters.get(i, {})) for i, model in FMUS.items()]
    return coupling.description(fmus, connections, recorded_signals(build), duration, step)


def description_text(build: Build, step: float, duration: float) -> str:
    return coupling.description_text(description(build, step, duration), "the study package (study/system.py)")


def rated_power(build: Build) -> float:
    """Rated power [W]: the controller's P_rated where it has one, else the turbine's P_base."""
    return build.start("pfc", "P_rated") if build.has("pfc", "P_rated") else build.start("wt", "P_base")


def steady_power(build: Build, v_hub: float) -> float:
    """Steady electrical power [W] at wind speed v_hub [m/s] on the C_P peak,
    1/2 rho pi R^2 C_P,max v^3, capped at rated power."""
    rho, radius = build.start("pfc", "rho"), build.start("pfc", "R")
    cp_max = build.start("pfc", "C_p_max")
    return min(0.5 * rho * math.pi * radius**2 * cp_max * v_hub**3, rated_power(build))


def overrides(build: Build, s: Scenario) -> Dict[str, Any]:
    """The parameters of one scenario, as "<instance>.<parameter>" -> value."""
    lambda_opt, radius = build.start("pfc", "lambda_opt"), build.start("pfc", "R")
    omega_start = lambda_opt * s.v_hub / radius
    if build.has("pfc", "omega_rated"):
        omega_start = min(omega_start, build.start("pfc", "omega_rated"))
    p_base = build.start("wt", "P_base")
    p_max = build.start("grid", "E_prime") * build.start("grid", "V_inf") / build.start("grid", "x_L")
    p_mref = steady_power(build, s.v_hub) / p_base
    p = {
        "wind.V_hub": s.v_hub,
        "wind.seed": s.seed,
        "wind.I_ref": s.i_ref,
        "wind.T_record": s.duration,
        "pfc.law": s.law_id,
        "wt.omega_r_start": omega_start,
        "grid.P_mref": p_mref,
        "grid.delta_start": math.asin(min(p_mref / p_max, 1.0)),
        "grid.ddelta_start": 0.0,
        "grid.feedforward": s.feedforward,
    }
    p.update({f"pfc.{k}": v for k, v in s.law_parameters})
    return p

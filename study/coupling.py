"""The coupled system of the paper (Sec. V), described once.

    TurbulentWind --v--> PowerFlowController --T_g, beta--> WindTurbine --P_e_pu--> OmibUpfc
                              ^                                  |
                              +------------- omega_r ------------+

Which FMU each instance is (`MODELS`), how they are wired (`CONNECTIONS`), what a
run records (`RECORDED`) and the reference scenario (`reference_parameters`):
the adaptive HSSPFC in the 7 m/s wind of seed 1, the turbine's power on a base
P_base that maps its optimal power at 7 m/s to P_mref = 1.1 pu, the OMIB with
UPFC feedback and feedforward from the faulted start delta = 1.8 rad.

Every description of the system is made from this module:

- `examples/wind_turbine_grid.toml`, the reference system as a description of the
  Rust master (`python -m study.coupling examples/wind_turbine_grid.toml` writes
  it), which the benchmark `crates/cosim/benches/fmus.rs` runs;
- the SSP of `examples/ssp/make_ssp.py`;
- the runs of the paper's study (`study/paper.py`), several controller and
  turbine pairs side by side in one wind, each wired as here;
- the sweeps' description (`study/system.py`).

`tests/test_coupling.py` checks that all of them have these connections.
"""

from __future__ import annotations

import argparse
import math
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple


#: Instance name -> model identifier. The order is the master's stepping order.
MODELS = {"wind": "TurbulentWind", "pfc": "PowerFlowController", "wt": "WindTurbine", "grid": "OmibUpfc"}

#: (source, destination) as "<instance>.<variable>".
CONNECTIONS: Tuple[Tuple[str, str], ...] = (
    ("wind.v", "pfc.v_meas"),
    ("wt.omega_r", "pfc.omega_r"),
    ("wind.v", "wt.v"),
    ("pfc.T_g", "wt.T_g"),
    ("pfc.beta", "wt.beta"),
    ("wt.P_e_pu", "grid.P_m"),
)

#: The signals a run records, as (instance, variable), in the order of the record.
RECORDED: Tuple[Tuple[str, str], ...] = (
    ("wind", "v"),
    *(("wt", v) for v in ("C_Pmax", "omega_r", "P_e", "P_e_pu", "C_p")),
    *(("pfc", v) for v in ("T_g", "omega_ref", "v_hat", "saturated", "beta", "J_T_hat", "K_T_hat",
                           "time_zero_power", "time_at_power_limit", "time_at_torque_floor")),
    *(("grid", v) for v in ("P_m", "delta", "ddelta", "P_e", "P_gen", "P_upfc", "E_upfc", "H", "W_diss",
                            "W_int", "delta_s", "delta_u", "dynamic_condition", "synchronism_lost")),
)

#: The reference scenario's choices (the rest of its parameters follow from the FMUs' start values).
V_MEAN = 7.0  # m/s, the mean wind
P_MREF = 1.1  # pu, the OMIB's mechanical power set point
DELTA_FAULT = 1.8  # rad, the faulted start of the machine angle

ROOT = Path(__file__).resolve().parent.parent
#: The checked-in description of the reference system.
REFERENCE = ROOT / "examples" / "wind_turbine_grid.toml"


def _split(qualified: str) -> Tuple[str, str]:
    instance, variable = qualified.split(".", 1)
    return instance, variable


def connections(names: Mapping[str, str]) -> List[Tuple[str, str]]:
    """The connections among the instances of `names` (instance of MODELS -> the name it has
    in a description), renamed, in the order of CONNECTIONS; those with an end outside
    `names` are left out."""
    out = []
    for a, b in CONNECTIONS:
        (ia, va), (ib, vb) = _split(a), _split(b)
        if ia in names and ib in names:
            out.append((f"{names[ia]}.{va}", f"{names[ib]}.{vb}"))
    return out


def recorded(names: Mapping[str, str]) -> List[str]:
    """The recorded signals of the instances of `names`, renamed, in the order of RECORDED."""
    return [f"{names[i]}.{v}" for i, v in RECORDED if i in names]


def description(fmus: Iterable[Tuple[str, str, Mapping[str, Any]]], connections: Sequence[Tuple[str, str]],
                signals: Sequence[str], stop: float, step: float, output: Optional[str] = None,
                start: float = 0.0) -> Dict[str, Any]:
    """A description of the Rust master as a dict for tomli_w: `fmus` are (name, path, parameters)."""
    experiment: Dict[str, Any] = {"start": start, "stop": stop, "step": step}
    if output is not None:
        experiment["output"] = output
    entries = []
    for name, path, params in fmus:
        entry: Dict[str, Any] = {"name": name, "path": str(path)}
        if params:
            entry["parameters"] = dict(params)
        entries.append(entry)
    return {
        "experiment": experiment,
        "fmu": entries,
        "connection": [{"from": a, "to": b} for a, b in connections],
        "record": {"signals": list(signals)},
    }


def description_text(desc: Mapping[str, Any], written_by: str) -> str:
    import tomli_w  # here, so that make_ssp.py runs on a bare Python without it

    return f"# written by {written_by}\n" + tomli_w.dumps(desc)


def variables_of(xml: bytes) -> Dict[str, Dict[str, Optional[str]]]:
    """The variables of a modelDescription.xml text, by name: causality, type, start, min, max, unit."""
    root = ET.fromstring(xml)
    # An Enumeration's range defaults to its type's items (FMI 2.0, 2.2.3).
    items = {st.get("name"): [int(i.get("value")) for i in st.iter("Item")]
             for st in root.iter("SimpleType")}
    out = {}
    for sv in root.iter("ScalarVariable"):
        typed = next(iter(sv))
        values = items.get(typed.get("declaredType"), []) if typed.tag == "Enumeration" else []
        lo = typed.get("min") or (str(min(values)) if values else None)
        hi = typed.get("max") or (str(max(values)) if values else None)
        out[sv.get("name")] = {
            "causality": sv.get("causality", "local"), "type": typed.tag, "start": typed.get("start"),
            "min": lo, "max": hi, "unit": typed.get("unit"),
        }
    return out


def fmu_variables(path: Path) -> Dict[str, Dict[str, Optional[str]]]:
    """The variables of an .fmu file's modelDescription.xml."""
    with zipfile.ZipFile(path) as z:
        return variables_of(z.read("modelDescription.xml"))


def repository_variables(model: str) -> Dict[str, Dict[str, Optional[str]]]:
    """The variables of `modelDescription/<model>.xml` in the repository."""
    return variables_of((ROOT / "modelDescription" / f"{model}.xml").read_bytes())


def start(variables: Mapping[str, Mapping[str, Optional[str]]], name: str) -> float:
    value = variables[name]["start"]
    if value is None:
        raise KeyError(f"{name} has no start value")
    return float(value)


def optimal_speed(pfc: Mapping[str, Mapping[str, Optional[str]]], v: float) -> float:
    """lambda_opt v / R [rad/s] with the controller's lambda_opt and R."""
    return start(pfc, "lambda_opt") * v / start(pfc, "R")


def reference_parameters(variables: Mapping[str, Mapping[str, Mapping[str, Optional[str]]]]
                         ) -> Dict[str, Dict[str, Any]]:
    """The reference scenario's parameters by instance, from the start values of the FMUs'
    variables (instance -> variables). The rotor starts on the 7 m/s optimum; P_base maps the
    optimal electrical power there, 1/2 rho pi R^2 C_P,max v^3 - K_T omega_opt^2, to P_MREF."""
    pfc, wt = variables["pfc"], variables["wt"]
    omega = optimal_speed(pfc, V_MEAN)
    aero = 0.5 * start(wt, "rho") * math.pi * start(wt, "R") ** 2 * start(pfc, "C_p_max") * V_MEAN ** 3
    p_base = (aero - start(wt, "K_T") * omega ** 2) / P_MREF
    return {
        "wind": {"seed": 1, "V_hub": V_MEAN, "T_record": 600.0},
        "pfc": {"law": 2},
        "wt": {"omega_r_start": omega, "P_base": p_base},
        "grid": {"P_mref": P_MREF, "delta_start": DELTA_FAULT, "ddelta_start": 0.0,
                 "feedback": True, "feedforward": True},
    }


def reference_description(fmu_dir: str = "../target/fmu", stop: float = 600.0, step: float = 0.01,
                          output: Optional[str] = None,
                          variables: Optional[Mapping[str, Mapping[str, Mapping[str, Optional[str]]]]] = None
                          ) -> Dict[str, Any]:
    """The reference system as a description (FMU paths `fmu_dir/<Id>.fmu`, relative to the
    description file's folder); the parameters from `variables` (instance -> variables), by
    default those of the repository's modelDescription/*.xml."""
    variables = variables or {i: repository_variables(m) for i, m in MODELS.items()}
    params = reference_parameters(variables)
    names = {i: i for i in MODELS}
    fmus = [(i, f"{fmu_dir}/{m}.fmu", params[i]) for i, m in MODELS.items()]
    return description(fmus, connections(names), recorded(names), stop, step, output)


def reference_text() -> str:
    """The text of examples/wind_turbine_grid.toml."""
    return description_text(reference_description(), "python -m study.coupling examples/wind_turbine_grid.toml")


def main(argv: Optional[Sequence[str]] = None) -> None:
    ap = argparse.ArgumentParser(description="Write the reference system's description of the Rust master.")
    ap.add_argument("out", type=Path, nargs="?", default=REFERENCE)
    args = ap.parse_args(argv)
    args.out.write_text(reference_text())
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

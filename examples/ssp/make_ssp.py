#!/usr/bin/env python3
"""Write the paper's coupled system (Sec. V) as an SSP 1.0 archive.

    python examples/ssp/make_ssp.py OUT.ssp [--fmu-dir target/fmu] [--stop 600] [--step 0.01]

One chain: TurbulentWind -> PowerFlowController <-> WindTurbine -> OmibUpfc

    wind.v        -> pfc.v_meas, wt.v
    wt.omega_r    -> pfc.omega_r
    pfc.T_g       -> wt.T_g
    wt.P_e_pu     -> omib.P_m

with the adaptive HSSPFC (law 2), the OMIB with UPFC feedback + feedforward from the
faulted start delta_start = 1.8 rad, and the turbine's P_base chosen so that the optimal
power at 7 m/s maps to P_mref = 1.1 pu (as examples/paper_study.py).

The archive holds SystemStructure.ssd and the FMUs under resources/. Parameters are
component-level ssd:ParameterBindings with an inline ssd:ParameterValues/ssv:ParameterSet
(bare variable names): the one form both libcosim (cosim_ssp_*execution_create) and
fmpy.ssp parse. Note that fmpy 0.3's simulate_ssp parses these bindings but does not apply
them by itself: pass `parameter_set=fmpy_parameter_set(path)` (below), which turns the
SSD's own bindings into the ParameterSet simulate_ssp expects. The step size of the default
experiment is given as the OSP annotation libcosim reads (osp:FixedStepAlgorithm).

Every input connector declared is connected (fmpy.ssp requires it); WindTurbine.beta is
left out and keeps its start value (fine pitch). The connected inputs also get start values
equal to their sources' initial outputs (computed through fmpy, see consistent_input_starts;
--no-input-starts leaves them out), because fmpy.ssp does not propagate outputs to inputs at
initialization while libcosim and the Rust master do.
"""

import argparse
import math
import zipfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

ROOT = Path(__file__).resolve().parent.parent.parent

RHO, R, CP_MAX, LAMBDA_OPT, K_T = 1.225, 21.65, 0.480011903, 7.7, 400.0
P_MREF = 1.1
V_MEAN = 7.0
OMEGA_OPT = LAMBDA_OPT * V_MEAN / R
P_BASE = (0.5 * RHO * math.pi * R ** 2 * CP_MAX * V_MEAN ** 3 - K_T * OMEGA_OPT ** 2) / P_MREF

# (instance name, model identifier, parameters, connectors [(name, kind, type, unit)])
# The order is also the stepping order of the equivalent Gauss-Seidel run (tests).
COMPONENTS = [
    ("wind", "TurbulentWind", {"seed": 1, "V_hub": 7.0, "z_hub": 36.6, "I_ref": 0.16, "T_record": 600.0},
     [("v", "output", "Real", "m/s"), ("dv_dt", "output", "Real", "m/s2")]),
    ("pfc", "PowerFlowController", {"law": 2},
     [("omega_r", "input", "Real", "rad/s"), ("v_meas", "input", "Real", "m/s"),
      ("T_g", "output", "Real", "N.m"), ("omega_ref", "output", "Real", "rad/s"),
      ("v_hat", "output", "Real", "m/s"), ("J_T_hat", "output", "Real", "kg.m2")]),
    ("wt", "WindTurbine", {"omega_r_start": OMEGA_OPT, "P_base": P_BASE},
     [("v", "input", "Real", "m/s"), ("T_g", "input", "Real", "N.m"),
      ("omega_r", "output", "Real", "rad/s"), ("C_p", "output", "Real", "1"),
      ("P_e", "output", "Real", "W"), ("P_e_pu", "output", "Real", "pu")]),
    ("omib", "OmibUpfc", {"P_mref": P_MREF, "delta_start": 1.8, "ddelta_start": 0.0,
                          "feedback": True, "feedforward": True},
     [("P_m", "input", "Real", "pu"), ("delta", "output", "Real", "rad"),
      ("ddelta", "output", "Real", "rad/s"), ("P_e", "output", "Real", "pu"),
      ("P_upfc", "output", "Real", "pu"), ("E_upfc", "output", "Real", "pu.s")]),
]

CONNECTIONS = [
    ("wind.v", "pfc.v_meas"),
    ("wt.omega_r", "pfc.omega_r"),
    ("wind.v", "wt.v"),
    ("pfc.T_g", "wt.T_g"),
    ("wt.P_e_pu", "omib.P_m"),
]

# SI base-unit exponents of the connector units
UNITS = {
    "m/s": dict(m=1, s=-1), "m/s2": dict(m=1, s=-2), "rad/s": dict(rad=1, s=-1), "rad": dict(rad=1),
    "N.m": dict(kg=1, m=2, s=-2), "W": dict(kg=1, m=2, s=-3), "kg.m2": dict(kg=1, m=2),
    "1": {}, "pu": {}, "pu.s": dict(s=1),
}

NS = ('xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
      'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" '
      'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
      'xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations"')


def _value(v):
    if isinstance(v, bool):
        return "Boolean", "true" if v else "false"
    if isinstance(v, int):
        return "Integer", str(v)
    if isinstance(v, float):
        return "Real", repr(v)
    return "String", str(v)


def ssd(stop=600.0, step=0.01, name="WindTurbineGrid", input_starts=None):
    """The SystemStructure.ssd text; `input_starts` {"inst.var": value} adds start values of inputs."""
    input_starts = input_starts or {}
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           f'<ssd:SystemStructureDescription {NS} version="1.0" name="{name}" '
           'generationTool="examples/ssp/make_ssp.py">',
           '  <ssd:System name="system" description="TurbulentWind -> PowerFlowController (HSSPFC) &lt;-> '
           'WindTurbine -> OmibUpfc (feedback + feedforward), paper Sec. V">',
           '    <ssd:Elements>']
    for inst, model, params, connectors in COMPONENTS:
        out.append(f'      <ssd:Component name="{inst}" type="application/x-fmu-sharedlibrary" '
                   f'source="resources/{model}.fmu">')
        out.append('        <ssd:Connectors>')
        for cname, kind, typ, unit in connectors:
            u = f' unit={quoteattr(unit)}' if unit and typ == "Real" else ""
            out.append(f'          <ssd:Connector name="{cname}" kind="{kind}"><ssc:{typ}{u}/></ssd:Connector>')
        out.append('        </ssd:Connectors>')
        params = dict(params)
        params.update({k.split(".", 1)[1]: v for k, v in input_starts.items() if k.split(".", 1)[0] == inst})
        if params:
            out += ['        <ssd:ParameterBindings>',
                    '          <ssd:ParameterBinding>',
                    '            <ssd:ParameterValues>',
                    f'              <ssv:ParameterSet version="1.0" name="{inst}_parameters">',
                    '                <ssv:Parameters>']
            for pname, v in params.items():
                typ, text = _value(v)
                out.append(f'                  <ssv:Parameter name="{pname}"><ssv:{typ} value={quoteattr(text)}/>'
                           '</ssv:Parameter>')
            out += ['                </ssv:Parameters>',
                    '              </ssv:ParameterSet>',
                    '            </ssd:ParameterValues>',
                    '          </ssd:ParameterBinding>',
                    '        </ssd:ParameterBindings>']
        out.append('      </ssd:Component>')
    out.append('    </ssd:Elements>')
    out.append('    <ssd:Connections>')
    for a, b in CONNECTIONS:
        ea, ca = a.split(".")
        eb, cb = b.split(".")
        out.append(f'      <ssd:Connection startElement="{ea}" startConnector="{ca}" '
                   f'endElement="{eb}" endConnector="{cb}"/>')
    out.append('    </ssd:Connections>')
    out.append('  </ssd:System>')
    out.append('  <ssd:Units>')
    for uname, exps in UNITS.items():
        attrs = "".join(f' {k}="{v}"' for k, v in exps.items())
        out.append(f'    <ssc:Unit name={quoteattr(uname)}><ssc:BaseUnit{attrs}/></ssc:Unit>')
    out.append('  </ssd:Units>')
    out.append(f'  <ssd:DefaultExperiment startTime="0.0" stopTime="{stop!r}">')
    out.append('    <ssd:Annotations>')
    out.append('      <ssc:Annotation type="com.opensimulationplatform">')
    out.append(f'        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="{step!r}"/></osp:Algorithm>')
    out.append('      </ssc:Annotation>')
    out.append('    </ssd:Annotations>')
    out.append('  </ssd:DefaultExperiment>')
    out.append('</ssd:SystemStructureDescription>')
    return "\n".join(out) + "\n"


def consistent_input_starts(fmu_dir):
    """Start values of the connected inputs equal to the initial outputs of their sources.

    SSP masters differ at initialization: libcosim (and the project's Rust master, along the
    declaration order) propagate the sources' initial outputs to the inputs in initialization
    mode; fmpy.ssp does not, so an FMU whose initial state depends on an input (the controller's
    wind estimate v_hat(0) = v_meas) would start from the input's start value instead (7 m/s
    against the record's first sample). Binding the inputs to the values the propagation gives
    makes the system start the same in every master. They are computed here by initializing
    the FMUs through fmpy and propagating along the connections until nothing changes."""
    import shutil
    import tempfile
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    insts, tmp = {}, tempfile.mkdtemp(prefix="make_ssp_")
    try:
        for inst, model, params, _ in COMPONENTS:
            path = str(Path(fmu_dir) / f"{model}.fmu")
            md = read_model_description(path)
            var = {v.name: v for v in md.modelVariables}
            fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path, str(Path(tmp) / inst)),
                            modelIdentifier=md.coSimulation.modelIdentifier, instanceName=inst)
            fmu.instantiate()
            fmu.setupExperiment(startTime=0.0)
            for k, v in params.items():
                vr = [var[k].valueReference]
                {"Real": fmu.setReal, "Integer": fmu.setInteger, "Boolean": fmu.setBoolean}[var[k].type](vr, [v])
            fmu.enterInitializationMode()
            insts[inst] = (fmu, var)
        values = {}
        for _ in range(len(COMPONENTS) + 1):
            changed = False
            for a, b in CONNECTIONS:
                (ia, va), (ib, vb) = a.split("."), b.split(".")
                fa, vara = insts[ia]
                x = fa.getReal([vara[va].valueReference])[0]
                fb, varb = insts[ib]
                fb.setReal([varb[vb].valueReference], [x])
                changed |= values.get(b) != x
                values[b] = x
            if not changed:
                break
        for fmu, _ in insts.values():
            fmu.exitInitializationMode()
            fmu.terminate()
            fmu.freeInstance()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return values


def write_ssp(path, fmu_dir=ROOT / "target" / "fmu", stop=600.0, step=0.01, consistent_inputs=True):
    """Write the .ssp archive; returns its path."""
    path, fmu_dir = Path(path), Path(fmu_dir)
    models = sorted({model for _, model, _, _ in COMPONENTS})
    missing = [m for m in models if not (fmu_dir / f"{m}.fmu").exists()]
    if missing:
        raise FileNotFoundError(f"{fmu_dir}: missing {', '.join(m + '.fmu' for m in missing)} "
                                "(run `cargo xtask bundle`)")
    check_output(path, [fmu_dir / f"{m}.fmu" for m in models])
    path.parent.mkdir(parents=True, exist_ok=True)
    # Written to a temporary file in the same folder and renamed at the end: a failure
    # (fmpy missing, an FMU refusing its parameters, a full disk) leaves an existing
    # archive at `path` as it was.
    import os
    import tempfile
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    os.close(fd)
    try:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            starts = consistent_input_starts(fmu_dir) if consistent_inputs else None
            z.writestr("SystemStructure.ssd", ssd(stop=stop, step=step, input_starts=starts))
            for m in models:
                z.write(fmu_dir / f"{m}.fmu", f"resources/{m}.fmu")
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _umask():
    import os
    mask = os.umask(0)
    os.umask(mask)
    return mask


def check_output(path, inputs):
    """Refuse an output that is a folder or one of the input FMUs (also through a symlink
    or `..`), as the Rust master refuses an output over its inputs."""
    path = Path(path)
    if path.is_dir():
        raise IsADirectoryError(f"{path}: the output is a folder")
    target = path.resolve()
    for f in inputs:
        if Path(f).resolve() == target:
            raise ValueError(f"{path}: the output is the input FMU {f}; choose another name")


def fmpy_parameter_set(ssp_path):
    """The SSD's own component parameter bindings as the ParameterSet fmpy.ssp.simulation.simulate_ssp
    takes (names "<component>.<variable>"): simulate_ssp (fmpy 0.3) ignores the bindings otherwise.
    Boolean values become Python bools (fmpy's set_value compares them with 0.0)."""
    from fmpy.ssp.ssd import ParameterSet, Parameter, read_ssd

    system = read_ssd(str(ssp_path)).system
    out = ParameterSet(name="from SystemStructure.ssd")
    for comp in system.elements:
        for binding in getattr(comp, "parameterBindings", []):
            for pset in binding.parameterValues:
                for p in pset.parameters:
                    q = Parameter(name=f"{comp.name}.{p.name}")
                    q.type = p.type
                    if p.type == "Boolean":
                        q.value = p.value.strip().lower() in ("true", "1")
                    elif p.type == "Integer":
                        q.value = int(p.value)
                    elif p.type == "Real":
                        q.value = float(p.value)
                    else:
                        q.value = p.value
                    out.parameters.append(q)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", type=Path, help="the .ssp to write")
    ap.add_argument("--fmu-dir", type=Path, default=ROOT / "target" / "fmu")
    ap.add_argument("--stop", type=float, default=600.0, help="DefaultExperiment stopTime [s]")
    ap.add_argument("--step", type=float, default=0.01, help="fixed step of the OSP algorithm annotation [s]")
    ap.add_argument("--no-input-starts", action="store_true",
                    help="do not bind the connected inputs to their sources' initial outputs (needs no fmpy)")
    args = ap.parse_args()
    try:
        p = write_ssp(args.out, args.fmu_dir, stop=args.stop, step=args.step,
                      consistent_inputs=not args.no_input_starts)
    except (OSError, ValueError) as e:
        raise SystemExit(f"make_ssp: error: {e}")
    print(f"make_ssp: wrote {p} (P_base = {P_BASE:.3f} W)")


if __name__ == "__main__":
    main()

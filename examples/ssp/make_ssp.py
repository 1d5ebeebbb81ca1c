#!/usr/bin/env python3
"""Write the paper's coupled system (Sec. V) as an SSP 1.0 archive.

    python examples/ssp/make_ssp.py OUT.ssp [--fmu-dir target/fmu] [--stop 600] [--step 0.01]

The system is the reference system of `study.coupling` (also
examples/wind_turbine_grid.toml): TurbulentWind -> PowerFlowController <-> WindTurbine
-> OmibUpfc,

    wind.v        -> pfc.v_meas, wt.v
    wt.omega_r    -> pfc.omega_r
    pfc.T_g       -> wt.T_g
    pfc.beta      -> wt.beta
    wt.P_e_pu     -> grid.P_m

with the adaptive HSSPFC (law 2), the OMIB with UPFC feedback + feedforward from the
faulted start delta_start = 1.8 rad, and the turbine's P_base chosen so that the optimal
power at 7 m/s maps to P_mref = 1.1 pu.

The archive holds SystemStructure.ssd and the FMUs under resources/. Parameters are
component-level ssd:ParameterBindings with an inline ssd:ParameterValues/ssv:ParameterSet
(bare variable names): the one form both libcosim (cosim_ssp_*execution_create) and
fmpy.ssp parse. Note that fmpy 0.3's simulate_ssp parses these bindings but does not apply
them by itself: pass `parameter_set=fmpy_parameter_set(path)` (below), which turns the
SSD's own bindings into the ParameterSet simulate_ssp expects. The step size of the default
experiment is given as the OSP annotation libcosim reads (osp:FixedStepAlgorithm).

Each component's connectors are its connected variables and the outputs of SHOWN, with
their types and units from modelDescription/<Id>.xml; every input connector declared is
connected (fmpy.ssp requires it). The connected inputs also get start values equal to
their sources' initial outputs (computed through fmpy, see consistent_input_starts;
--no-input-starts leaves them out), because fmpy.ssp does not propagate outputs to inputs
at initialization while libcosim and the Rust master do.
"""

import argparse
import sys
import zipfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

ROOT = Path(__file__).resolve().parent.parent.parent
sys.path.insert(0, str(ROOT))
from study import coupling  # noqa: E402

#: Outputs each component shows besides its connected variables.
SHOWN = {
    "wind": ("dv_dt",),
    "pfc": ("omega_ref", "v_hat", "J_T_hat"),
    "wt": ("C_p", "P_e"),
    "grid": ("delta", "ddelta", "P_e", "P_upfc", "E_upfc"),
}

# SI base-unit exponents of the connector units
UNITS = {
    "m/s": dict(m=1, s=-1), "m/s2": dict(m=1, s=-2), "rad/s": dict(rad=1, s=-1), "rad": dict(rad=1),
    "N.m": dict(kg=1, m=2, s=-2), "W": dict(kg=1, m=2, s=-3), "kg.m2": dict(kg=1, m=2),
    "1": {}, "pu": {}, "pu.s": dict(s=1),
}

CONNECTIONS = coupling.connections({i: i for i in coupling.MODELS})


def components(variables=None):
    """(instance name, model identifier, parameters, connectors [(name, kind, type, unit)]) of
    each component, in the stepping order of the equivalent Gauss-Seidel run (tests);
    `variables` (instance -> variables) defaults to the repository's modelDescription/*.xml."""
    variables = variables or {i: coupling.repository_variables(m) for i, m in coupling.MODELS.items()}
    params = coupling.reference_parameters(variables)
    out = []
    for inst, model in coupling.MODELS.items():
        ends = {q.split(".", 1)[1] for c in CONNECTIONS for q in c if q.split(".", 1)[0] == inst}
        wanted = ends | set(SHOWN.get(inst, ()))
        connectors = [(name, v["causality"], v["type"], v["unit"]) for name, v in variables[inst].items()
                      if name in wanted]
        missing = wanted - {c[0] for c in connectors}
        if missing:
            raise KeyError(f"{model} has no variables {sorted(missing)}")
        unknown = {u for _, _, _, u in connectors if u is not None and u not in UNITS}
        if unknown:
            raise KeyError(f"{model}: units {sorted(unknown)} are missing from UNITS")
        out.append((inst, model, params[inst], connectors))
    return out


COMPONENTS = components()
P_BASE = COMPONENTS[[c[0] for c in COMPONENTS].index("wt")][2]["P_base"]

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
                {"Real": fmu.setReal, "Integer": fmu.setInteger, "Enumeration": fmu.setInteger,
                 "Boolean": fmu.setBoolean}[var[k].type](vr, [v])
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
                    elif p.type in ("Integer", "Enumeration"):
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

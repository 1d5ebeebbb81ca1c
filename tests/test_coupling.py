"""One description of the coupled system: the checked-in description the Rust benchmark
runs, the SSP, the sweeps' description and the paper study's runs all have the
connections of study/coupling.py. Needs no built FMU: the variables come from
modelDescription/*.xml."""

import importlib.util
import sys
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from study import coupling, paper, system  # noqa: E402

SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
ROLE = {model: instance for instance, model in coupling.MODELS.items()}


def load_make_ssp():
    spec = importlib.util.spec_from_file_location("make_ssp", ROOT / "examples" / "ssp" / "make_ssp.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def repository_build():
    """A study Build of the repository's modelDescription/*.xml (no FMU files)."""
    variables = {i: system.xml_variables((ROOT / "modelDescription" / f"{m}.xml").read_bytes())
                 for i, m in coupling.MODELS.items()}
    return system.Build(ROOT / "modelDescription", "repository", variables, {})


def as_roles(connections, models):
    """Connections between named instances as connections between the instances of coupling.MODELS
    (`models`: instance name -> model identifier)."""
    role = lambda q: f"{ROLE[models[q.split('.', 1)[0]]]}.{q.split('.', 1)[1]}"
    return [(role(a), role(b)) for a, b in connections]


def test_the_connections_include_the_pitch():
    assert ("pfc.beta", "wt.beta") in coupling.CONNECTIONS
    for a, b in coupling.CONNECTIONS:
        for q, causality in ((a, "output"), (b, "input")):
            instance, name = q.split(".", 1)
            variables = coupling.repository_variables(coupling.MODELS[instance])
            assert variables[name]["causality"] == causality, q


def test_the_checked_in_description_is_the_one_coupling_writes():
    assert coupling.REFERENCE.read_text() == coupling.reference_text(), \
        "rewrite it: python -m study.coupling examples/wind_turbine_grid.toml"


def test_the_benchmark_runs_the_checked_in_description():
    bench = (ROOT / "crates" / "cosim" / "benches" / "fmus.rs").read_text()
    assert '"examples/wind_turbine_grid.toml"' in bench
    # The coupled system is not restated there (its own small systems may be).
    assert not any(f'from = "{a}"' in bench or f'to = "{b}"' in bench for a, b in coupling.CONNECTIONS)
    desc = tomllib.loads(coupling.REFERENCE.read_text())
    assert [(c["from"], c["to"]) for c in desc["connection"]] == list(coupling.CONNECTIONS)
    assert {f["name"]: Path(f["path"]).stem for f in desc["fmu"]} == coupling.MODELS
    recorded = [f"{i}.{v}" for i, v in coupling.RECORDED]
    assert desc["record"]["signals"] == recorded
    # what the benchmark keeps of the record
    kept = bench.split("const RECORDED", 1)[1].split("];", 1)[0]
    assert all(s in recorded for s in kept.split('"')[1::2])


def test_the_ssp_has_the_connections():
    make_ssp = load_make_ssp()
    root = ET.fromstring(make_ssp.ssd())
    components = {c.get("name"): c for c in root.iter(f"{SSD}Component")}
    assert {n: Path(c.get("source")).stem for n, c in components.items()} == coupling.MODELS
    connections = [(f"{c.get('startElement')}.{c.get('startConnector')}", f"{c.get('endElement')}.{c.get('endConnector')}")
                   for c in root.iter(f"{SSD}Connection")]
    assert connections == list(coupling.CONNECTIONS)
    # every input connector is connected (fmpy.ssp requires it)
    ends = {b for _, b in connections}
    for name, c in components.items():
        for k in c.iter(f"{SSD}Connector"):
            if k.get("kind") == "input":
                assert f"{name}.{k.get('name')}" in ends


def test_the_sweep_description_has_the_connections():
    desc = system.description(repository_build(), 0.01, 10.0)
    assert [(c["from"], c["to"]) for c in desc["connection"]] == list(coupling.CONNECTIONS)
    assert {f["name"]: Path(f["path"]).stem for f in desc["fmu"]} == coupling.MODELS


@pytest.mark.parametrize("which", ["paper", "comparison", "drift"])
def test_the_paper_runs_are_wired_as_the_coupling(which):
    consts = paper.Constants(rho=1.225, radius=21.65, lambda_opt=7.7, j_t=3.9e5, k_t=400.0, cp_max=0.48, k_opt=1.0,
                             p_rated=6e5)
    s = {"paper": lambda: paper.paper_system(consts, 7.0, 1e5),
         "comparison": lambda: paper.comparison_system(consts, 7.0, 1, prefixes=paper.COMPARED),
         "drift": lambda: paper.comparison_system(consts, 7.0, 1, stop=3600.0, prefixes=paper.DRIFT)}[which]()
    models = {name: model for name, model, _ in s.fmus}
    roles = as_roles(s.connections, models)
    expected = [c for c in coupling.CONNECTIONS if which == "paper" or not c[1].startswith("grid.")]
    assert set(roles) == set(expected)
    # each controller and turbine pair, and each grid, has all of its connections
    pairs = [n[:-len("_pfc")] for n, m in models.items() if m == "PowerFlowController"]
    grids = [n for n, m in models.items() if m == "OmibUpfc"]
    for p in pairs:
        chain = coupling.connections({"wind": "wind", "pfc": f"{p}_pfc", "wt": f"{p}_wt"})
        assert set(chain) <= set(s.connections), p
    for g in grids:
        assert coupling.connections({"wt": "hss_wt", "grid": g})[0] in s.connections
    n_chain = len([c for c in coupling.CONNECTIONS if not c[1].startswith("grid.")])
    assert len(s.connections) == n_chain * len(pairs) + len(grids)

"""Every FMU's FMI-LS-REF manifest validates against the layered standard's schema
(tests/schema/fmi-ls-ref/, from modelica/fmi-ls-ref and modelica/fmi-standard), and every
file it names is in the archive."""

import posixpath
import zipfile

import pytest
from lxml import etree

from conftest import MODELS, ROOT, fmu_path

REF_DIR = "extra/org.fmi-standard.fmi-ls-ref"
SCHEMA = ROOT / "tests" / "schema" / "fmi-ls-ref" / "fmi3LayeredStandardReferenceManifest.xsd"


@pytest.fixture(scope="module")
def schema():
    return etree.XMLSchema(etree.parse(str(SCHEMA)))


@pytest.mark.parametrize("model", MODELS)
def test_the_manifest_follows_fmi_ls_ref_and_names_files_of_the_archive(model, schema):
    with zipfile.ZipFile(fmu_path(model)) as z:
        names = set(z.namelist())
        doc = etree.fromstring(z.read(f"{REF_DIR}/fmi-ls-manifest.xml"))
    assert schema.validate(doc), schema.error_log
    assert etree.QName(doc).localname == "fmiReferences"
    related = doc.findall("Related")
    roles = {r.get("role") for r in related}
    assert {"result", "experiment/smoke-test", "document"} <= roles, roles
    for r in related:
        target = posixpath.normpath(posixpath.join(REF_DIR, r.get("source")))
        assert target in names, f"{model}: <Related source={r.get('source')!r}> is not in the archive"


def test_the_schema_refuses_the_old_root(schema):
    """The check can fail: the root the bundler wrote before (fmiLayeredStandardManifest, no
    <Related>) is refused."""
    old = etree.fromstring(
        b'<fmiLayeredStandardManifest xmlns:fmi-ls="http://fmi-standard.org/fmi-ls-manifest" '
        b'fmi-ls:fmi-ls-name="org.fmi-standard.fmi-ls-ref" fmi-ls:fmi-ls-version="1.0.0-alpha.1" '
        b'fmi-ls:fmi-ls-description="x"/>')
    assert not schema.validate(old)
    bad_role = etree.fromstring(
        b'<fmiReferences xmlns:fmi-ls="http://fmi-standard.org/fmi-ls-manifest" '
        b'fmi-ls:fmi-ls-name="org.fmi-standard.fmi-ls-ref" fmi-ls:fmi-ls-version="1.0.0-alpha.1" '
        b'fmi-ls:fmi-ls-description="Layered Standard providing information on related files included in an FMU.">'
        b'<Related source="a.csv" role="results"/></fmiReferences>')
    assert not schema.validate(bad_role)


@pytest.mark.parametrize("model", ["WindTurbine", "PowerFlowController"])
def test_fmpy_reproduces_the_stimulus_experiment_from_its_input_table(model, tmp_path):
    """The stimulus experiment's inputs, given to fmpy's input= as the manifest describes
    them, give the shipped outputs (the master played them through TurbulentWind)."""
    import csv
    import io

    import numpy as np
    from fmpy import simulate_fmu

    with zipfile.ZipFile(fmu_path(model)) as z:
        inputs = list(csv.reader(io.StringIO(z.read(f"{REF_DIR}/{model}_stimulus_in.csv").decode())))
        ref = list(csv.reader(io.StringIO(z.read(f"{REF_DIR}/{model}_stimulus_ref.csv").decode())))
    in_names, in_data = inputs[0], np.array(inputs[1:], dtype=float)
    names, data = ref[0][1:], np.array(ref[1:], dtype=float)
    # The inputs do change (the experiment is not the start-value run).
    assert all(np.ptp(in_data[:, j]) > 0.5 for j in range(1, len(in_names)))
    signals = np.array([tuple(r) for r in in_data], dtype=[(n, float) for n in in_names])
    t = data[:, 0]
    res = simulate_fmu(str(fmu_path(model)), start_time=t[0], stop_time=t[-1], output_interval=t[1] - t[0],
                       input=signals, output=names)
    idx = [int(np.argmin(np.abs(res["time"] - tk))) for tk in t]
    moved = 0
    for j, n in enumerate(names):
        want = data[:, j + 1]
        scale = max(1e-12, float(np.max(np.abs(want))))
        err = float(np.max(np.abs(res[n][idx] - want))) / scale
        assert err < 1e-9, f"{model}.{n}: relative difference {err}"
        moved += np.ptp(want) > 1e-6 * scale
    assert moved >= 3, "the outputs barely move: the stimulus shows nothing"

"""Every FMU's FMI-LS-REF manifest follows the layered standard's reference manifest
(modelica/fmi-ls-ref, schema/fmi3LayeredStandardReferenceManifest.xsd: its rules written
out here, the schema file is not part of the project), and every file it names is in the
archive."""

import posixpath
import re
import zipfile

import pytest
from lxml import etree

from conftest import MODELS, fmu_path

REF_DIR = "extra/org.fmi-standard.fmi-ls-ref"
FMI_LS = "http://fmi-standard.org/fmi-ls-manifest"
#: The roles of <Related> the reference manifest allows.
ROLE = re.compile(r"(document|requirement|specification|model|parameter|system|testcase|"
                  r"experiment(/(smoke-test|validation|uncertainty-analysis))?|result|method|"
                  r"rationale|report|request|delivery|configuration|signature|"
                  r"serialized-state(/.*)?|meta-data|other)")
DESCRIPTION = "Layered Standard providing information on related files included in an FMU."


class ReferenceManifest:
    """The reference manifest's rules: root fmiReferences with the fixed fmi-ls name and
    description and a version; then <Related> elements (source required, role from ROLE,
    optional type, description, <Label name=...> and <Annotations> children), then at most
    one <Annotations>. validate() returns True or fills error_log."""

    def __init__(self):
        self.error_log = []

    def validate(self, doc) -> bool:
        e = self.error_log = []
        ls = lambda a: doc.get(f"{{{FMI_LS}}}{a}")
        if doc.tag != "fmiReferences":
            e.append(f"root is {doc.tag}, not fmiReferences")
        if ls("fmi-ls-name") != "org.fmi-standard.fmi-ls-ref":
            e.append(f"fmi-ls-name is {ls('fmi-ls-name')!r}")
        if not ls("fmi-ls-version"):
            e.append("fmi-ls-version is missing")
        if ls("fmi-ls-description") != DESCRIPTION:
            e.append(f"fmi-ls-description is {ls('fmi-ls-description')!r}")
        extra = set(doc.attrib) - {f"{{{FMI_LS}}}{a}" for a in ("fmi-ls-name", "fmi-ls-version", "fmi-ls-description")}
        if extra:
            e.append(f"unknown attributes of the root: {sorted(extra)}")
        seen_annotations = False
        for child in doc:
            if not isinstance(child.tag, str):
                continue
            if child.tag == "Annotations":
                seen_annotations = True
                continue
            if child.tag != "Related" or seen_annotations:
                e.append(f"unexpected element <{child.tag}> in fmiReferences")
                continue
            if not child.get("source"):
                e.append("<Related> without source")
            role = child.get("role")
            if role is None or not ROLE.fullmatch(role):
                e.append(f"<Related> role {role!r} is not a role of the standard")
            unknown = set(child.attrib) - {"type", "source", "role", "description"}
            if unknown:
                e.append(f"<Related> has unknown attributes {sorted(unknown)}")
            for sub in child:
                if isinstance(sub.tag, str) and not (sub.tag == "Annotations" or (sub.tag == "Label" and sub.get("name"))):
                    e.append(f"unexpected <{sub.tag}> in <Related>")
        return not e


@pytest.fixture(scope="module")
def schema():
    return ReferenceManifest()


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


def test_the_rules_refuse_the_old_root_and_a_wrong_role(schema):
    """The check can fail: the root the bundler wrote before (fmiLayeredStandardManifest, no
    <Related>) is refused, and so is a role the standard does not have."""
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


@pytest.mark.parametrize("model", ["WindTurbine", "PowerFlowController", "GridConverter"])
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

"""CITATION.cff validates against the Citation File Format 1.2.0 schema (cffconvert), and
names the paper it implements.

cffconvert 2.0.0 pins jsonschema < 4, which the project's venv has newer: it runs from a venv
of its own, made here (pip from PyPI); skipped when that cannot be installed.
"""

import re
import subprocess
import sys

import pytest

from conftest import ROOT

CFF = ROOT / "CITATION.cff"
PAPER = "Transient Stability and Performance Based on Nonlinear Power Flow Control Design of Renewable Energy Systems"


def test_citation_cff_names_the_paper_and_the_licenses():
    text = CFF.read_text()
    assert re.search(r"^cff-version: 1\.2\.0$", text, re.M)
    assert f'title: "{PAPER}"' in text
    assert "preferred-citation:" in text
    assert "- MIT" in text and "- Apache-2.0" in text
    version = re.search(r'\[workspace\.package\][^\[]*?version\s*=\s*"([^"]+)"', (ROOT / "Cargo.toml").read_text(), re.S)
    assert f"version: {version.group(1)}" in text, "CITATION.cff's version is not the workspace's"


def test_citation_cff_validates_with_cffconvert(tmp_path):
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    pip = subprocess.run([str(venv / "bin" / "python"), "-m", "pip", "install", "-q", "--disable-pip-version-check",
                          "cffconvert==2.0.0"], capture_output=True, text=True)
    if pip.returncode != 0:
        pytest.skip(f"cffconvert cannot be installed here: {pip.stderr.strip()[-300:]}")
    run = subprocess.run([str(venv / "bin" / "cffconvert"), "--validate", "-i", str(CFF)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "valid" in run.stdout and "1.2.0" in run.stdout, run.stdout

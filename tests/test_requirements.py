"""study/requirements-paper.txt (what `cargo xtask paper` installs) is a subset of
tests/requirements.txt with the same pins, so the paper's venv and the tests' agree."""

from conftest import ROOT


def pins(path):
    return {line.strip() for line in path.read_text().splitlines() if line.strip() and not line.startswith("#")}


def test_the_papers_requirements_are_pinned_as_the_tests_are():
    paper = pins(ROOT / "study" / "requirements-paper.txt")
    assert paper, "no requirement in study/requirements-paper.txt"
    assert all("==" in p for p in paper), paper
    missing = paper - pins(ROOT / "tests" / "requirements.txt")
    assert not missing, f"not in tests/requirements.txt with the same pin: {sorted(missing)}"

"""One version to cite: pyproject's, in CITATION.cff, README's BibTeX and the package itself."""

import re
from pathlib import Path

import expnet

ROOT = Path(__file__).resolve().parent.parent


def test_the_version_to_cite_is_the_packages_everywhere():
    version = re.search(r'^version = "([^"]+)"$', (ROOT / "pyproject.toml").read_text(), re.MULTILINE)[1]
    cff = re.search(r'^version: "([^"]+)"$', (ROOT / "CITATION.cff").read_text(), re.MULTILINE)[1]
    bibtex = re.search(
        r"@software\{expnet,.*?version\s*=\s*\{([^}]+)\}", (ROOT / "README.md").read_text(), re.DOTALL
    )[1]
    assert cff == bibtex == version
    assert expnet.__version__ == version  # a checkout reports its own tree's version

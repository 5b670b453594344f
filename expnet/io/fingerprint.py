"""A fingerprint of the code that produced a file: a hash of the package's own source files.

A checkpoint continues bit for bit only under the code that wrote it, and a version number that is
set by hand does not change with every edit; the fingerprint does.
"""

from __future__ import annotations

import hashlib
import re
from functools import cache
from pathlib import Path

import expnet

SOURCES = ("*.py", "*.xml")  # the code and the MuJoCo scenes: everything that can change a result


@cache
def code_fingerprint() -> str:
    """The SHA-256 (hex, first 16 digits) of every ``.py`` and ``.xml`` file of the installed package,
    by path relative to the package and content."""
    root = Path(expnet.__file__).parent
    digest = hashlib.sha256()
    for path in sorted(p for pattern in SOURCES for p in root.rglob(pattern)):
        digest.update(path.relative_to(root).as_posix().encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


def tree_version(package: Path) -> str | None:
    """The version in the ``pyproject.toml`` beside ``package`` (the ``expnet`` folder) when it is
    expnet's source tree, else ``None``.

    Code run from a checkout that is not the installed one (a worktree first on ``PYTHONPATH``)
    would otherwise report the installed package's version beside its own code's fingerprint.
    """
    pyproject = package.parent / "pyproject.toml"
    try:
        text = pyproject.read_text(encoding="utf-8")
    except OSError:
        return None
    if not re.search(r'^name = "expnet"$', text, re.MULTILINE):
        return None
    found = re.search(r'^version = "([^"]+)"$', text, re.MULTILINE)
    return found[1] if found else None

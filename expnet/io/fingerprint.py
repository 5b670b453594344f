"""A fingerprint of the code that produced a file: a hash of the package's own source files.

A checkpoint continues bit for bit only under the code that wrote it, and a version number that is
set by hand does not change with every edit; the fingerprint does.
"""

from __future__ import annotations

import hashlib
import re
from functools import cache
from importlib import metadata
from pathlib import Path

import expnet

SOURCES = ("*.py", "*.xml")  # the code and the MuJoCo scenes: everything that can change a result
SIMULATOR = ("sim", "robot")  # the simulated robot: physics, scenes, camera, sensors, perception, drive
SIMULATOR_PACKAGES = ("mujoco", "opencv-python-headless", "numpy", "numba")  # what computes it


def _hash(root: Path, folders: tuple[str, ...], extra: bytes = b"") -> str:
    digest = hashlib.sha256(extra)
    for folder in folders:
        for path in sorted(p for pattern in SOURCES for p in (root / folder).rglob(pattern)):
            digest.update(path.relative_to(root).as_posix().encode() + b"\0")
            digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


@cache
def code_fingerprint() -> str:
    """The SHA-256 (hex, first 16 digits) of every ``.py`` and ``.xml`` file of the installed package,
    by path relative to the package and content."""
    return _hash(Path(expnet.__file__).parent, ("",))


@cache
def simulator_fingerprint() -> str:
    """A hash of what decides a trajectory of the simulated robot, apart from the learner: the code
    and MJCF scenes of ``expnet/sim`` and ``expnet/robot``, and the installed versions of the packages
    that compute them (``SIMULATOR_PACKAGES``). Two results with the same one came from the same
    simulator, whatever else of the code changed between them."""
    versions = []
    for name in SIMULATOR_PACKAGES:
        try:
            versions.append(f"{name}=={metadata.version(name)}")
        except metadata.PackageNotFoundError:
            versions.append(f"{name} not installed")
    return _hash(Path(expnet.__file__).parent, SIMULATOR, "\n".join(versions).encode() + b"\0")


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

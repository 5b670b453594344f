"""The environment a result was made in: Python, the platform, the numerical packages' versions and
the code's fingerprint; and how the installed packages differ from the lock they were pinned by.

A seed's numbers are the same bit for bit only under the same versions of the packages that compute
them (MuJoCo's minor version alone moves study 1's seed-0 times), so every results file records
them, and a run under other versions than the lock's says so when it starts.
"""

from __future__ import annotations

import platform
import re
from functools import cache
from importlib import metadata, resources
from typing import Any

from expnet.core.validate import Fields
from expnet.io.fingerprint import code_fingerprint, simulator_fingerprint

# The distributions whose versions can move a number, by their names on PyPI.
RECORDED = ("numpy", "scipy", "mujoco", "opencv-python-headless", "numba", "jax", "jaxlib", "skrl")
LOCK = "constraints.txt"  # the lock, shipped inside the package so that a wheel can check against it
_PIN = re.compile(r"^([A-Za-z0-9_.\-]+)==([^\s;#]+)")


def _canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def installed_versions() -> dict[str, str]:
    """The installed version of each of ``RECORDED`` that is installed, by name."""
    found = {}
    for name in RECORDED:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return found


def environment() -> dict[str, Any]:
    """What results files record under ``environment``: Python, platform, versions, code, and the
    simulator's own fingerprint (``simulator_fingerprint``)."""
    return {
        "python": platform.python_version(),
        "implementation": platform.python_implementation(),
        "platform": platform.platform(),
        "machine": platform.machine(),
        "packages": installed_versions(),
        "code": code_fingerprint(),
        "simulator": simulator_fingerprint(),
    }


def parse_lock(text: str) -> dict[str, str]:
    """The pinned versions of a pip constraints file (``name==version`` lines), by canonical name.

    >>> parse_lock("numpy==2.4.6\\n    # via scipy\\nMuJoCo==4.1.0 ; python_version >= '3.11'\\n")
    {'numpy': '2.4.6', 'mujoco': '4.1.0'}
    """
    pins = {}
    for line in text.splitlines():
        match = _PIN.match(line.strip())
        if match:
            pins[_canonical(match[1])] = match[2]
    return pins


@cache
def locked_versions() -> dict[str, str]:
    """The lock's pins (``expnet/constraints.txt``), or nothing when the package ships none."""
    try:
        return parse_lock(resources.files("expnet").joinpath(LOCK).read_text(encoding="utf-8"))
    except (FileNotFoundError, OSError):
        return {}


def lock_differences(installed: dict[str, str], locked: dict[str, str]) -> list[str]:
    """Each recorded package installed at another version than the lock's, as ``"name a (lock b)"``.

    >>> lock_differences({"numpy": "2.4.6", "mujoco": "4.0.1"}, {"numpy": "2.4.6", "mujoco": "4.1.0"})
    ['mujoco 4.0.1 (lock 4.1.0)']
    """
    return [
        f"{name} {version} (lock {locked[_canonical(name)]})"
        for name, version in installed.items()
        if _canonical(name) in locked and locked[_canonical(name)] != version
    ]


def lock_warning() -> str | None:
    """One line for a run's start when the installed versions are not the lock's, else ``None``."""
    differ = lock_differences(installed_versions(), locked_versions())
    if not differ:
        return None
    return (
        f"warning: {', '.join(differ)}: a seed's numbers may differ from the docs' "
        f"(install with -c expnet/{LOCK} to match them)"
    )


def check_environment(env: Any, where: str, fields: Fields) -> dict[str, Any]:
    """An ``environment`` record, field by field (``fields`` raises the file's own error)."""
    fields.keys(
        env,
        {"python", "implementation", "platform", "machine", "packages", "code"},
        where,
        optional={"simulator"},
    )  # fmt: skip  (the simulator's fingerprint: since 0.15)
    for key in ("python", "implementation", "platform", "machine", "code", "simulator"):
        if key in env:
            fields.string(env[key], f"{where}.{key}")
    fields.keys(env["packages"], set(), f"{where}.packages", optional=set(RECORDED))
    for name, version in env["packages"].items():
        fields.string(version, f"{where}.packages.{name}")
    return dict(env)

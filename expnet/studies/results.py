"""``results.json`` (schema ``expnet/results-v1``, DESIGN §7): assemble, write atomically, read back."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from expnet import __version__
from expnet.errors import ExpnetError
from expnet.params import Params
from expnet.persist import write_atomic

SCHEMA = "expnet/results-v1"


class ResultsFileError(ExpnetError, ValueError):
    """A results file is missing, unreadable or not ``expnet/results-v1``."""


def assemble(seed: int, quick: bool, params: Params, **sections: dict[str, Any]) -> dict[str, Any]:
    """The results document: header first (schema, version, seed, mode, parameters), then studies."""
    return {
        "schema": SCHEMA,
        "version": __version__,
        "seed": seed,
        "quick": quick,
        "params": params.to_dict(),
        **sections,
    }


def write_results(results: dict[str, Any], path: str | Path) -> None:
    write_atomic(path, json.dumps(results, indent=1, allow_nan=False))


def read_results(path: str | Path) -> dict[str, Any]:
    """Read a results file back, refusing anything that is not ``expnet/results-v1``."""
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ResultsFileError(f"{path}: no such results file") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise ResultsFileError(f"{path}: not a readable results file ({err})") from None
    if not isinstance(data, dict) or data.get("schema") != SCHEMA:
        raise ResultsFileError(f"{path}: not an {SCHEMA} file")
    return data

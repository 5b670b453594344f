"""Small checks shared by every loader and sensor-frame parser."""

from __future__ import annotations

import builtins
import json
import math
from collections.abc import Set as AbstractSet
from typing import Any

import numpy as np


def is_finite(value: Any) -> bool:
    """A real number (not a bool) that is finite as a float; huge integers count as not finite."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.number)):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:  # an int too large for a float
        return False


def shorten(value: Any) -> str:
    """``repr(value)`` for an error message, a huge value cut short."""
    text = repr(value)
    return text if len(text) <= 24 else f"{text[:12]}… ({len(text)} characters)"


def strict_json(text: str) -> Any:
    """Parse JSON, refusing NaN and ±Infinity (Python's ``json`` accepts them); raises ``ValueError``."""
    return json.loads(text, parse_constant=_refuse_constant)


def _refuse_constant(name: str) -> Any:
    raise ValueError(f"non-finite number {name} is not allowed")


def json_number(x: float) -> float | None:
    """NaN (a gated-off element, an undefined statistic) as JSON null."""
    return None if math.isnan(x) else x


MAX_INT = 2**62  # counts, ids and seeds are stored as int64


class Fields:
    """Typed reads of parsed JSON that raise ``error`` naming the field (``where``) at fault.

    Every loader (networks, results, checkpoints) reads through one of these, so that a damaged file
    always fails with one line saying which field is wrong and why, never with a traceback.
    """

    def __init__(self, error: type[Exception]) -> None:
        self.error = error

    def get(self, obj: Any, key: str, where: str) -> Any:
        if not isinstance(obj, dict):
            raise self.error(f"{where}: expected an object, got {type(obj).__name__}")
        if key not in obj:
            raise self.error(f"{where}: missing field {key!r}")
        return obj[key]

    def integer(self, value: Any, where: str, minimum: int = 0, maximum: int = MAX_INT) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or not minimum <= value < maximum:
            big = maximum >= 2**32  # the large bounds are powers of 2: 2^32, 2^62, 2^128
            bound = f"2^{maximum.bit_length() - 1}" if big else str(maximum)
            raise self.error(f"{where}: must be an integer in [{minimum}, {bound}), got {shorten(value)}")
        return value

    def number(self, value: Any, where: str, minimum: float = -math.inf) -> float:
        if not is_finite(value) or value < minimum:
            bound = "" if minimum == -math.inf else f" >= {minimum:g}"
            raise self.error(f"{where}: must be a finite number{bound}, got {shorten(value)}")
        return float(value)

    def boolean(self, value: Any, where: str) -> bool:
        if not isinstance(value, bool):
            raise self.error(f"{where}: must be true or false, got {shorten(value)}")
        return value

    def string(self, value: Any, where: str) -> str:
        if not isinstance(value, str):
            raise self.error(f"{where}: must be a string, got {shorten(value)}")
        return value

    def list(self, value: Any, where: str, length: int | None = None) -> builtins.list[Any]:
        if not isinstance(value, list):
            raise self.error(f"{where}: must be a list, got {type(value).__name__}")
        if length is not None and len(value) != length:
            raise self.error(f"{where}: must have {length} items, got {len(value)}")
        return value

    def mapping(self, value: Any, where: str) -> dict[str, Any]:
        """An object of any keys (JSON's keys are strings)."""
        if not isinstance(value, dict):
            raise self.error(f"{where}: expected an object, got {type(value).__name__}")
        return value

    def numbers(self, value: Any, where: str, length: int | None = None) -> builtins.list[float]:
        return [self.number(v, f"{where}[{k}]") for k, v in enumerate(self.list(value, where, length))]

    def keys(
        self, obj: Any, expected: AbstractSet[str], where: str, optional: AbstractSet[str] = frozenset()
    ) -> dict[str, Any]:
        """An object with the ``expected`` keys and perhaps some ``optional`` ones; a missing or an
        unknown key is refused."""
        if not isinstance(obj, dict):
            raise self.error(f"{where}: expected an object, got {type(obj).__name__}")
        for key in sorted(expected - set(obj)):
            raise self.error(f"{where}: missing field {key!r}")
        for key in sorted(set(obj) - expected - optional, key=str):
            raise self.error(f"{where}: unknown field {shorten(key)}")
        return obj

"""Small checks shared by every loader and sensor-frame parser."""

from __future__ import annotations

import math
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

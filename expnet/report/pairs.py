"""Study 3's paired comparisons: EN trial k against wander trial k, from the same pose with the same
wander draws, for one seed's report and for the statistics over seeds alike."""

from __future__ import annotations

import math
from statistics import mean
from typing import Any

PAPER_TRIALS = 3  # the paper's three pairs of trials; later ones are reported apart


def not_carried(trial: dict[str, Any]) -> float:
    """A trial's time in view outside carries (NaN for a file from before carries were counted)."""
    return float(trial["time_in_view_s"] - trial.get("carried_in_view_s", math.nan))


def pair_ratio(en: list[float], wander: list[float]) -> float:
    """The geometric mean of the per-pair ratios EN_k / wander_k, over the pairs where both are
    positive (NaN when none is).

    >>> round(pair_ratio([1.0, 16.0, 5.0], [2.0, 2.0, 0.0]), 12)
    2.0
    """
    logs = [math.log(a / b) for a, b in zip(en, wander, strict=True) if a > 0 and b > 0]
    return math.exp(mean(logs)) if logs else math.nan


def study3_ratio(
    section: dict[str, Any], measure: str = "in view", trials: slice = slice(0, PAPER_TRIALS)
) -> float:
    """``pair_ratio`` of study 3's time in view (``"in view"``) or its not-carried part
    (``"not carried"``) over the pairs ``trials``."""
    get = (lambda t: float(t["time_in_view_s"])) if measure == "in view" else not_carried
    en, wander = section["en"]["trials"][trials], section["wander"]["trials"][trials]
    return pair_ratio([get(t) for t in en], [get(t) for t in wander])

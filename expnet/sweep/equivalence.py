"""The rule for a change that moves results: two sweeps over the same seeds, before and after it.

A change passes when, for every headline, each sweep's mean lies inside the other's 95% bootstrap
interval, and no effect's conclusion changes. An effect is a headline with a reference it is read
against (a ratio against 1, a paired difference against 0); its conclusion is on which side of the
reference its interval lies, or that it holds the reference.

    >>> a = {"n": 30, "mean": 1.05, "ci_low": 0.85, "ci_high": 1.26}
    >>> b = {"n": 30, "mean": 0.92, "ci_low": 0.80, "ci_high": 1.04}
    >>> compare("ratio", a, b, reference=1.0)
    Compared(headline='ratio', before=..., after=..., after_in_before=True, before_in_after=False, \
conclusion_before='holds 1', conclusion_after='holds 1')
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from expnet.sweep.stats import headlines, summarise_rows

# the headlines read against a reference: ratios against 1, paired differences against 0
REFERENCES = {
    "study1_speedup": 1.0,
    "study1_over_bound": 1.0,
    "study2_over_bound": 1.0,
    "study2_fresh_minus_pre_s": 0.0,
    "study3_in_view_ratio": 1.0,
    "study3_not_carried_ratio": 1.0,
    "study3_collisions_en_minus_wander": 0.0,
}


@dataclass(frozen=True)
class Compared:
    """One headline before and after a change, and whether the rule holds for it."""

    headline: str
    before: dict[str, float]
    after: dict[str, float]
    after_in_before: bool
    before_in_after: bool
    conclusion_before: str | None
    conclusion_after: str | None

    def __repr__(self) -> str:  # the statistics are long; the doctest shows the verdicts
        return (
            f"Compared(headline={self.headline!r}, before=..., after=..., "
            f"after_in_before={self.after_in_before}, before_in_after={self.before_in_after}, "
            f"conclusion_before={self.conclusion_before!r}, conclusion_after={self.conclusion_after!r})"
        )

    @property
    def holds(self) -> bool:
        if not self.before["n"] and not self.after["n"]:
            return True  # undefined on every seed of both: nothing moved
        return (
            self.after_in_before and self.before_in_after and self.conclusion_before == self.conclusion_after
        )


def inside(x: float, s: dict[str, float]) -> bool:
    """Whether ``x`` lies in the closed interval of summary ``s`` (never, for a NaN)."""
    return bool(s["ci_low"] <= x <= s["ci_high"])


def conclusion(s: dict[str, float], reference: float) -> str:
    """Which side of ``reference`` the interval of ``s`` lies on ("above 1"), or "holds 1"."""
    ref = f"{reference:g}"
    if s["ci_low"] > reference:
        return f"above {ref}"
    if s["ci_high"] < reference:
        return f"below {ref}"
    return f"holds {ref}"


def compare(
    headline: str, before: dict[str, float], after: dict[str, float], reference: float | None = None
) -> Compared:
    """One headline's verdict under the rule, from its two summaries."""
    ref = reference if reference is not None else REFERENCES.get(headline)
    return Compared(
        headline,
        before,
        after,
        after_in_before=inside(after["mean"], before),
        before_in_after=inside(before["mean"], after),
        conclusion_before=None if ref is None else conclusion(before, ref),
        conclusion_after=None if ref is None else conclusion(after, ref),
    )


def summaries(results: list[dict[str, Any]]) -> dict[str, dict[str, float]]:
    """Every headline over a sweep's seeds (``results.json`` each), as ``expnet sweep`` and the
    docs' tables summarise them: one generator of seed 0 resampling the headlines in turn."""
    return summarise_rows([headlines(r) for r in results], np.random.default_rng(0))


def compare_sweeps(
    before: list[dict[str, Any]], after: list[dict[str, Any]], keys: list[str]
) -> list[Compared]:
    """Every headline of ``keys`` over two sweeps' results, which must hold the same seeds: the
    rule compares a change on the same set-ups."""
    seeds_before, seeds_after = [r["seed"] for r in before], [r["seed"] for r in after]
    if seeds_before != seeds_after:
        raise ValueError(f"the sweeps hold different seeds: {seeds_before} against {seeds_after}")
    a, b = summaries(before), summaries(after)
    return [compare(key, a[key], b[key]) for key in keys]


def verdict(rows: list[Compared]) -> str:
    """One line: whether the change passes, and which headlines do not."""
    failing = [r.headline for r in rows if not r.holds]
    if not failing:
        return f"all {len(rows)} headlines hold: each mean inside the other's interval, no conclusion changed"
    return f"{len(rows) - len(failing)} of {len(rows)} headlines hold; not: {', '.join(failing)}"

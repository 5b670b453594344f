"""The peers' criterion, one definition for the protocol that stops a part, the statistics over
seeds and the figure: a learner has learned a goal when ``window`` consecutive runs all reached it,
averaging within ``factor`` × the hand-written controller's bound, and that has held for ``hold``
consecutive runs.

A run has one of three outcomes: ``reached``; ``failed`` (the run's time limit ran out first); or
``cut off`` (the part's robot-time budget ran out during it). A cut-off run is no evidence either way:
it is left out of every window. A failed run breaks any window it is in.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

REACHED, FAILED, CUT_OFF = "reached", "failed", "cut off"
OUTCOMES = (REACHED, FAILED, CUT_OFF)


def outcome(run: dict[str, Any]) -> str:
    """A run entry's outcome; entries from before 0.8 have no ``outcome``: a run that did not reach
    and ended at or past the part's budget (``budget_s``, added by the caller) was cut off."""
    if "outcome" in run:
        return str(run["outcome"])
    if run["reached"]:
        return REACHED
    return CUT_OFF if run.get("robot_s", 0.0) >= run.get("budget_s", float("inf")) - 1e-6 else FAILED


@dataclass(frozen=True)
class Criterion:
    """``window`` runs reached within ``factor`` × the bound, held for ``hold`` consecutive runs."""

    window: int = 5
    factor: float = 1.5
    hold: int = 20

    def window_met(self, runs: Sequence[dict[str, Any]], bound_s: float) -> bool:
        """Whether the last ``window`` runs that count (not cut off) all reached, averaging within
        ``factor`` × ``bound_s``."""
        last = [r for r in runs if outcome(r) != CUT_OFF][-self.window :]
        return (
            len(last) == self.window
            and all(outcome(r) == REACHED for r in last)
            and sum(r["time_s"] for r in last) / self.window <= self.factor * bound_s
        )

    def streak(self, runs: Sequence[dict[str, Any]], bound_s: float) -> tuple[float | None, int]:
        """The robot time (``robot_s`` of the run) at which the first streak of ``hold`` consecutive
        met windows began (``None``: no streak that long), and the length of the streak in progress
        at the end (the protocol stops a part once it reaches ``hold``).

        >>> c = Criterion(window=1, factor=1.0, hold=2)
        >>> run = lambda t, s: {"time_s": t, "reached": True, "robot_s": s}
        >>> c.streak([run(1, 1), run(9, 10), run(1, 11), run(1, 12)], bound_s=2.0)
        (11, 2)
        """
        first: float | None = None
        began, length = None, 0
        last: list[dict[str, Any]] = []  # the last ``window`` runs that count
        for run in runs:
            if outcome(run) == CUT_OFF:
                continue
            last = [*last, run][-self.window :]
            if self.window_met(last, bound_s):
                began = run["robot_s"] if length == 0 else began
                length += 1
                if length >= self.hold and first is None:
                    first = began
            else:
                began, length = None, 0
        return first, length

    def last_runs_s(self, runs: Sequence[dict[str, Any]]) -> float | None:
        """The mean time of the last ``window`` runs that reached (``None``: fewer reached)."""
        reached = [r["time_s"] for r in runs if outcome(r) == REACHED][-self.window :]
        return sum(reached) / len(reached) if len(reached) == self.window else None


CRITERION = Criterion()

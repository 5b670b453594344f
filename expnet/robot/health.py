"""How healthy a network's grounding is, counted frame by frame as the agent runs.

Three symptoms of a network that dithers instead of acting (docs/design.md, "Diagnostics"):
experience changes that go straight back to the experience before (flicker at a boundary), long
episodes of following (an action followed that no longer gets anywhere), and the P(goal) the
behaviour saw at its decisions (a P(goal) that never falls never makes the EN explore).
"""

from __future__ import annotations

from typing import Any

from expnet.core.behaviour import Decision, Mode
from expnet.core.state import FIELDS

BINS = 10  # P(goal) in [0, 0.1), [0.1, 0.2), …, [0.9, 1]
DIGITS = 9
"""P(goal) is binned to this many decimals: a plan's P is often an exact tenth (a goal reached by
one outcome in two), which the solver's last bits put 10⁻¹³ either side of it, differently on
different CPUs (OpenBLAS picks its kernels by CPU); rounded, it counts in the tenth's own bin."""
LONG_FOLLOW_S = 15.0  # a following episode longer than this counts as long


class Health:
    """Counts for one agent's runs. ``long_follow_frames``: a following episode longer than this is
    counted as long (``LONG_FOLLOW_S`` at the robot's frame rate)."""

    def __init__(self, long_follow_frames: int) -> None:
        self.long_follow_frames = long_follow_frames
        self.changes = 0  # changes of experience
        self.returns = 0  # ... straight back to the experience before
        self.long_follows = 0  # following episodes longer than long_follow_frames
        self.p_goal = [0] * BINS  # decisions by the P(goal) the behaviour saw
        self._last: int | None = None  # the current experience, and the one before it
        self._before: int | None = None
        self._following = 0  # frames following in a row

    def observed(self, experience: int) -> None:
        if experience != self._last:
            if self._last is not None:
                self.changes += 1
                self.returns += experience == self._before
            self._before, self._last = self._last, experience

    def decided(self, decision: Decision, new: bool) -> None:
        if new and decision.p_goal is not None:
            self.p_goal[min(int(round(decision.p_goal, DIGITS) * BINS), BINS - 1)] += 1
        if decision.mode is Mode.FOLLOW:
            self._following += 1
        else:
            self._end_follow()

    def interrupted(self) -> None:
        """The world changed under the robot: no change of experience or episode spans it."""
        self._end_follow()
        self._last = self._before = None

    def _end_follow(self) -> None:
        self.long_follows += self._following > self.long_follow_frames
        self._following = 0

    def get_state(self) -> dict[str, Any]:
        return {
            "changes": self.changes,
            "returns": self.returns,
            "long_follows": self.long_follows,
            "p_goal": list(self.p_goal),
            "last": self._last,
            "before": self._before,
            "following": self._following,
        }

    def set_state(self, state: Any, where: str = "health") -> None:
        F = FIELDS
        F.keys(state, {"changes", "returns", "long_follows", "p_goal", "last", "before", "following"}, where)
        counts = [
            F.integer(state[k], f"{where}.{k}") for k in ("changes", "returns", "long_follows", "following")
        ]
        hist = [
            F.integer(v, f"{where}.p_goal[{k}]")
            for k, v in enumerate(F.list(state["p_goal"], f"{where}.p_goal", BINS))
        ]
        last, before = (
            None if state[k] is None else F.integer(state[k], f"{where}.{k}") for k in ("last", "before")
        )
        self.changes, self.returns, self.long_follows, self._following = counts
        self.p_goal, self._last, self._before = hist, last, before

    def to_dict(self) -> dict[str, Any]:
        """The counts as results.json has them (``returns_share``: of the changes; null if none)."""
        return {
            "experience_changes": self.changes,
            "returns_to_previous": self.returns,
            "returns_share": self.returns / self.changes if self.changes else None,
            "following_over_15s": self.long_follows + (self._following > self.long_follow_frames),
            "p_goal_at_decisions": list(self.p_goal),
        }

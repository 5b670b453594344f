"""A tabular, ε-greedy Q-learner over a fixed discretisation of the Pioneer's sensation.

The baseline the EN is compared with when the task changes: it learns one goal's values, and a new
goal needs new values. Numpy only.

**States** (``discretise``): 0 — nothing detected; 1 — the break-beam is cut (whatever the camera
sees); otherwise the blob's cell on a grid of ``cell`` px (40 px: 8 columns × 6 rows of the 320×240
image), 2 + column·rows + row. 50 states with the defaults.

**Decisions** are made as the EN's behaviour makes them (§3.2.3): when the state changes, or after
E_timeout frames in one state. The action is one of Table 3's; with probability ε a uniformly drawn
one, else the greedy one (ties broken at random).

**Update** (semi-Markov Q-learning, undiscounted): when the decision made in state s with action a
ends after τ frames in state s', the reward is −τ / frame rate (seconds, as the EN's time to goal)
and Q(s, a) ← Q(s, a) + α (r + max_a' Q(s', a') − Q(s, a)); at the goal the target is r alone; when
the run fails (the object leaves the view in studies 1–2), the target is r − ``failure_s`` (the EN's
F). Values start at 0 (optimistic under negative rewards, so untried actions get tried).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray


def n_states(width: int = 320, height: int = 240, cell: int = 40) -> int:
    return 2 + math.ceil(width / cell) * math.ceil(height / cell)


def discretise(
    sensation: dict[str, bool | float], width: int = 320, height: int = 240, cell: int = 40
) -> int:
    """The state index of a sensation (see the module docstring)."""
    if sensation["haptic"]:
        return 1
    if not sensation["detected"]:
        return 0
    rows = math.ceil(height / cell)
    col = min(max(int(float(sensation["x"]) // cell), 0), math.ceil(width / cell) - 1)
    row = min(max(int(float(sensation["y"]) // cell), 0), rows - 1)
    return 2 + col * rows + row


def q_update(
    q: NDArray[np.float64], s: int, a: int, reward: float, s_next: int | None, alpha: float
) -> float:
    """One undiscounted Q-learning update in place; ``s_next=None`` ends the episode. Returns Q(s, a)."""
    target = reward + (0.0 if s_next is None else float(q[s_next].max()))
    q[s, a] += alpha * (target - q[s, a])
    return float(q[s, a])


class QLearner:
    """ε-greedy tabular Q-learning with the EN's decision points (see the module docstring).

    Args:
        actions: the motor commands (Table 3's).
        rng: the only source of randomness.
        timeout_frames: E_timeout in frames: a decision is also made after this long in one state.
        frame_rate_hz: turns frames into seconds for the reward.
        epsilon, alpha: exploration rate and learning rate.
        failure_s: the extra cost of a failed run, seconds (the EN's F, 600 frames, is 60 s at 10 Hz).
    """

    def __init__(
        self,
        actions: Sequence[tuple[float, float]],
        rng: np.random.Generator,
        *,
        states: int | None = None,
        timeout_frames: int = 50,
        frame_rate_hz: float = 10.0,
        epsilon: float = 0.1,
        alpha: float = 0.3,
        failure_s: float = 60.0,
    ) -> None:
        self.actions = [(float(a[0]), float(a[1])) for a in actions]
        self.rng = rng
        self.q = np.zeros((states or n_states(), len(self.actions)))
        self.timeout_frames, self.hz = timeout_frames, frame_rate_hz
        self.epsilon, self.alpha, self.failure_s = epsilon, alpha, failure_s
        self.reset()

    def reset(self) -> None:
        """Forget the decision in progress (after a pause: no update across it)."""
        self._state: int | None = None
        self._action = 0
        self._frames = 0

    def choose(self, s: int) -> int:
        if self.rng.random() < self.epsilon:
            return int(self.rng.integers(len(self.actions)))
        best = np.flatnonzero(self.q[s] == self.q[s].max())
        return int(best[0] if len(best) == 1 else self.rng.choice(best))

    def step(self, s: int) -> tuple[float, float]:
        """The motor command for a frame in state ``s``, updating Q when a decision ends."""
        if self._state is None or s != self._state or self._frames >= self.timeout_frames:
            if self._state is not None:
                self.learn(self._state, self._action, -self._frames / self.hz, s)
            self._state, self._action, self._frames = s, self.choose(s), 0
        self._frames += 1
        return self.actions[self._action]

    def end(self, reached: bool) -> None:
        """The episode ended in the goal (``reached``) or failed: the last decision's final update."""
        if self._state is not None:
            cost = -self._frames / self.hz - (0.0 if reached else self.failure_s)
            self.learn(self._state, self._action, cost, None)
        self.reset()

    def learn(self, s: int, a: int, reward: float, s_next: int | None) -> None:
        """What one finished decision teaches: here, one Q-learning update (``s_next=None``: the
        episode ended)."""
        q_update(self.q, s, a, reward, s_next, self.alpha)

    def get_table(self) -> dict[str, Any]:
        """What it has learned, as JSON data (the values; Dyna adds its model)."""
        return {"q": self.q.tolist()}

    def set_table(self, data: Mapping[str, Any]) -> None:
        """Restore ``get_table()`` of a learner of the same kind."""
        self.q = np.array(data["q"], dtype=float).reshape(self.q.shape)

"""Dyna-Q over the Q-learner's grid: model-based tabular RL, a learned model plus planning.

What the EN has (a model of what each action did from each place, and planning over it) but over
a fixed grid of the image, with values for one goal. The learner is ``QLearner``'s (states,
decisions, semi-Markov rewards, ε-greedy) with Dyna-Q's model and planning added (Sutton & Barto,
*Reinforcement Learning*, 2nd ed., §8.2): every finished decision (s, a) → (r, s') is counted in the
model, then ``planning_steps`` updates replay outcomes drawn from it: a pair seen before, uniformly,
then one of its outcomes in proportion to how often it happened (the model is the empirical
distribution, since the robot's outcomes are not deterministic). Numpy only.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from expnet.baselines.qlearning import QLearner, q_update

Outcome = tuple[float, int | None]  # (reward, next state; None: the episode ended)


class DynaQ(QLearner):
    """Dyna-Q with the Q-learner's decisions (see the module docstring).

    Args:
        planning_steps: simulated updates after each real one (n; Sutton & Barto's maze example
            shows the gain from 5 and 50, we default to 10).
        **kwargs: ``QLearner``'s.
    """

    def __init__(
        self,
        actions: Sequence[tuple[float, float]],
        rng: np.random.Generator,
        *,
        planning_steps: int = 10,
        **kwargs: Any,
    ) -> None:
        if planning_steps < 0:
            raise ValueError(f"planning_steps must be >= 0, got {planning_steps}")
        self.planning_steps = planning_steps
        self.model: dict[tuple[int, int], dict[Outcome, int]] = {}
        self._pairs: list[tuple[int, int]] = []  # the pairs seen, in the order first seen
        super().__init__(actions, rng, **kwargs)

    def learn(self, s: int, a: int, reward: float, s_next: int | None) -> None:
        """The real update, the model's count, then ``planning_steps`` replayed updates."""
        q_update(self.q, s, a, reward, s_next, self.alpha)
        outcomes = self.model.get((s, a))
        if outcomes is None:
            outcomes = self.model[(s, a)] = {}
            self._pairs.append((s, a))
        outcomes[(reward, s_next)] = outcomes.get((reward, s_next), 0) + 1
        for _ in range(self.planning_steps):
            ps, pa = self._pairs[int(self.rng.integers(len(self._pairs)))]
            seen = self.model[(ps, pa)]
            counts = np.fromiter(seen.values(), dtype=float, count=len(seen))
            r, nxt = list(seen)[int(self.rng.choice(len(seen), p=counts / counts.sum()))]
            q_update(self.q, ps, pa, r, nxt, self.alpha)

    def get_table(self) -> dict[str, Any]:
        """The values and the model (each pair's outcomes and counts, in the order first seen)."""
        model = [[s, a, [[r, nxt, n] for (r, nxt), n in self.model[(s, a)].items()]] for s, a in self._pairs]
        return {**super().get_table(), "model": model}

    def set_table(self, data: Mapping[str, Any]) -> None:
        super().set_table(data)
        self.model, self._pairs = {}, []
        for s, a, outcomes in data["model"]:
            self._pairs.append((int(s), int(a)))
            self.model[(int(s), int(a))] = {
                (float(r), None if nxt is None else int(nxt)): int(n) for r, nxt, n in outcomes
            }

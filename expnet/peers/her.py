"""Hindsight experience replay (Andrychowicz et al., 2017) for a goal that is a box of the image.

A goal-conditioned learner sees the goal beside the observation; an episode that missed its goal
still shows how to reach where it went. ``relabel`` rewrites an episode as if the goal had been a
box of the same half-size centred where the blob was at the end (the paper's "final" strategy):
the reward is 0 on the first step whose blob lies in that box, which ends the rewritten episode,
and −1 before it. An episode that ended with no blob in view teaches nothing this way.
``relabel_future`` is the paper's "future" strategy, its best and the one ``GoalDQN`` uses: each
step is stored again towards ``k`` boxes centred where the blob was on steps drawn from that one to
the episode's end (k = 4, as the paper recommends).

A goal is a box of the image or ``HAPTIC``, the gripper's break-beam (study 1's goal); the learner
sees it as four numbers after the observation: the box scaled as the blob is and 0, or ``(0, 0, 0,
1)``. Hindsight goals are always boxes.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from expnet.peers.dqn import HEIGHT, SIZE, WIDTH, DQNLearner
from expnet.peers.hindsight import HindsightDQN, Step, Transition

Box = tuple[float, float, float]  # centre x, centre y, half-size (px)
HAPTIC = None  # the goal "the beam is broken"
Target = Box | None
GOAL_SIZE = 4

K = 4  # HER's copies a step (Andrychowicz et al. 2017's future strategy, k = 4)


def in_box(achieved: tuple[float, float] | None, box: Box) -> bool:
    """Whether a blob at ``achieved`` lies in the goal box."""
    if achieved is None:
        return False
    x, y, half = box
    return abs(achieved[0] - x) <= half and abs(achieved[1] - y) <= half


def with_goal(observation: NDArray[np.float32], goal: Target) -> NDArray[np.float32]:
    """The goal-conditioned observation: the observation, then the goal (the module docstring)."""
    if goal is HAPTIC:
        code = (0.0, 0.0, 0.0, 1.0)
    else:
        code = (goal[0] / WIDTH, goal[1] / HEIGHT, goal[2] / WIDTH, 0.0)
    return np.concatenate([observation, np.array(code, dtype=np.float32)])


def relabel(episode: list[Step], half: float) -> list[Transition]:
    """The episode's transitions (observation with goal, action, reward, next, terminated) towards
    the box of half-size ``half`` around where it ended; none if it ended with nothing in view."""
    if not episode or episode[-1].achieved is None:
        return []
    box = (episode[-1].achieved[0], episode[-1].achieved[1], half)
    out: list[Transition] = []
    for step in episode:
        reached = in_box(step.achieved, box)
        out.append((with_goal(step.observation, box), step.action, 0.0 if reached else -1.0,
                    with_goal(step.next_observation, box), reached))  # fmt: skip
        if reached:
            break
    return out


def relabel_future(episode: list[Step], half: float, k: int, rng: np.random.Generator) -> list[Transition]:
    """Each step towards ``k`` boxes of half-size ``half`` around where the blob was on steps drawn
    uniformly from it to the end (steps with nothing in view are not drawn)."""
    seen = [j for j, step in enumerate(episode) if step.achieved is not None]
    out: list[Transition] = []
    first = 0  # the first index of ``seen`` at or after step i
    for i, step in enumerate(episode):
        while first < len(seen) and seen[first] < i:
            first += 1
        if first == len(seen):
            break
        for j in rng.integers(first, len(seen), size=k):
            x, y = episode[seen[int(j)]].achieved  # type: ignore[misc]
            box = (x, y, half)
            reached = in_box(step.achieved, box)
            out.append((with_goal(step.observation, box), step.action, 0.0 if reached else -1.0,
                        with_goal(step.next_observation, box), reached))  # fmt: skip
    return out


class GoalDQN(HindsightDQN):
    """DQN over (observation, goal), one network for any box and the beam, with HER: every episode
    is also stored relabelled towards boxes where it went (``relabel_future``, ``k`` a step);
    ``half`` is the size of those boxes when the episode's own goal is the beam. A step's
    ``achieved`` is where the blob was (``act``, ``end``)."""

    def __init__(
        self,
        n_actions: int,
        rng: np.random.Generator,
        seed: int,
        *,
        budget_frames: int,
        half: float = 15.0,
        k: int = K,
        **kw: Any,
    ) -> None:
        dqn = DQNLearner(n_actions, rng, seed, budget_frames=budget_frames, size=SIZE + GOAL_SIZE, **kw)
        super().__init__(dqn, HAPTIC)
        self.half, self.k = half, k

    def conditioned(self, observation: NDArray[np.float32], goal: Target) -> NDArray[np.float32]:
        return with_goal(observation, goal)

    def hindsight(self, episode: list[Step]) -> list[Transition]:
        half = self.half if self.goal is HAPTIC else self.goal[2]
        return relabel_future(episode, half, self.k, self.dqn.rng)

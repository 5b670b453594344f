"""Hindsight experience replay (Andrychowicz et al., 2017) for a goal that is a box of the image.

A goal-conditioned learner sees the goal beside the observation; an episode that missed its goal
still shows how to reach where it ended. ``relabel`` rewrites an episode as if the goal had been a
box of the same half-size centred where the blob was at the end (the "final" strategy): the
reward is 0 on the first step whose blob lies in that box, which ends the rewritten episode, and −1
before it. An episode that ended with no blob in view teaches nothing this way.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from expnet.peers.dqn import HEIGHT, SIZE, WIDTH, DQNLearner

Box = tuple[float, float, float]  # centre x, centre y, half-size (px)


@dataclass(frozen=True)
class Step:
    """One frame of an episode: what was seen, the action, what was seen next, and where the blob
    was then (``None``: not detected)."""

    observation: NDArray[np.float32]
    action: int
    next_observation: NDArray[np.float32]
    achieved: tuple[float, float] | None


def in_box(achieved: tuple[float, float] | None, box: Box) -> bool:
    """Whether a blob at ``achieved`` lies in the goal box."""
    if achieved is None:
        return False
    x, y, half = box
    return abs(achieved[0] - x) <= half and abs(achieved[1] - y) <= half


def with_goal(observation: NDArray[np.float32], box: Box) -> NDArray[np.float32]:
    """The goal-conditioned observation: the observation, then the box scaled as the blob is."""
    x, y, half = box
    return np.concatenate([observation, np.array([x / WIDTH, y / HEIGHT, half / WIDTH], dtype=np.float32)])


Transition = tuple[NDArray[np.float32], int, float, NDArray[np.float32], bool]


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


class GoalDQN:
    """DQN over (observation, goal box), one network for any box, with HER: every episode is also
    stored relabelled towards where it ended (``relabel``)."""

    def __init__(
        self, n_actions: int, rng: np.random.Generator, seed: int, *, budget_frames: int, **kw: Any
    ) -> None:
        self.dqn = DQNLearner(n_actions, rng, seed, budget_frames=budget_frames, size=SIZE + 3, **kw)
        self.goal: Box = (0.0, 0.0, 1.0)
        self._episode: list[Step] = []
        self._last: tuple[NDArray[np.float32], int] | None = None

    def begin(self, goal: Box) -> None:
        """A new episode towards ``goal``."""
        self.goal, self._episode, self._last = goal, [], None
        self.dqn.begin()

    def greedy(self, observation: NDArray[np.float32], goal: Box) -> int:
        return self.dqn.greedy(with_goal(observation, goal))

    def act(self, observation: NDArray[np.float32], achieved: tuple[float, float] | None) -> int:
        """Learn from the frame that led here (where the blob is: ``achieved``) and choose."""
        self._remember(observation, achieved)
        action = self.dqn.act(with_goal(observation, self.goal))
        self._last = (observation, action)
        return action

    def end(
        self, observation: NDArray[np.float32], achieved: tuple[float, float] | None, reached: bool
    ) -> None:
        """The episode ended; its relabelled copy joins the replay memory (no extra update)."""
        self._remember(observation, achieved)
        self.dqn.end(with_goal(observation, self.goal), reached)
        memory = self.dqn.agent.memory
        for obs, action, reward, after, terminated in relabel(self._episode, self.goal[2]):
            memory.add_samples(
                observations=obs[None, :], states=None, actions=np.array([[action]]),
                rewards=np.array([[reward]], dtype=np.float32), next_observations=after[None, :],
                next_states=None, terminated=np.array([[terminated]]),
            )  # fmt: skip
        self._episode, self._last = [], None

    def _remember(self, observation: NDArray[np.float32], achieved: tuple[float, float] | None) -> None:
        if self._last is not None:
            before, action = self._last
            self._episode.append(Step(before, action, observation, achieved))

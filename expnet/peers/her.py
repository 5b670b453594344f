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

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from expnet.peers.dqn import CUT_OFF, HEIGHT, SIZE, WIDTH, DQNLearner

Box = tuple[float, float, float]  # centre x, centre y, half-size (px)
HAPTIC = None  # the goal "the beam is broken"
Target = Box | None
GOAL_SIZE = 4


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


def with_goal(observation: NDArray[np.float32], goal: Target) -> NDArray[np.float32]:
    """The goal-conditioned observation: the observation, then the goal (the module docstring)."""
    if goal is HAPTIC:
        code = (0.0, 0.0, 0.0, 1.0)
    else:
        code = (goal[0] / WIDTH, goal[1] / HEIGHT, goal[2] / WIDTH, 0.0)
    return np.concatenate([observation, np.array(code, dtype=np.float32)])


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


class GoalDQN:
    """DQN over (observation, goal), one network for any box and the beam, with HER: every episode
    is also stored relabelled towards boxes where it went (``relabel_future``, ``k`` a step);
    ``half`` is the size of those boxes when the episode's own goal is the beam."""

    def __init__(
        self,
        n_actions: int,
        rng: np.random.Generator,
        seed: int,
        *,
        budget_frames: int,
        half: float = 15.0,
        k: int = 4,
        **kw: Any,
    ) -> None:
        self.dqn = DQNLearner(n_actions, rng, seed, budget_frames=budget_frames, size=SIZE + GOAL_SIZE, **kw)
        self.goal: Target = HAPTIC
        self.half, self.k = half, k
        self._episode: list[Step] = []
        self._last: tuple[NDArray[np.float32], int] | None = None

    def begin(self, goal: Target) -> None:
        """A new episode towards ``goal``."""
        self.goal, self._episode, self._last = goal, [], None
        self.dqn.begin()

    def greedy(self, observation: NDArray[np.float32], goal: Target) -> int:
        return self.dqn.greedy(with_goal(observation, goal))

    def act(self, observation: NDArray[np.float32], achieved: tuple[float, float] | None) -> int:
        """Learn from the frame that led here (where the blob is: ``achieved``) and choose."""
        self._remember(observation, achieved)
        action = self.dqn.act(with_goal(observation, self.goal))
        self._last = (observation, action)
        return action

    def end(
        self, observation: NDArray[np.float32] | None, achieved: tuple[float, float] | None, outcome: str
    ) -> None:
        """The episode ended (``outcome``: ``DQNLearner.end``'s; ``observation`` ``None`` when cut
        off); its relabelled copy joins the replay memory (no extra update). A cut-off episode is
        relabelled up to its last sensed step."""
        if outcome != CUT_OFF and observation is not None:
            self._remember(observation, achieved)
        self.dqn.end(None if observation is None else with_goal(observation, self.goal), outcome)
        memory = self.dqn.agent.memory
        half = self.half if self.goal is HAPTIC else self.goal[2]
        for obs, action, reward, after, terminated in relabel_future(
            self._episode, half, self.k, self.dqn.rng
        ):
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

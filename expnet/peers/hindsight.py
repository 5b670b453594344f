"""A DQN over (observation, goal) with hindsight replay: the bookkeeping both goal-conditioned
learners share (``expnet.peers.her``'s boxes, ``expnet.peers.masked``'s masked sensations).

A learner keeps its episode's steps; when the episode ends, the DQN learns its own outcome
(``DQNLearner.end``) and each step is stored again towards goals met later in the episode
(``hindsight``, the learner's own strategy), with no extra update.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from expnet.peers.dqn import CUT_OFF, DQNLearner


@dataclass(frozen=True)
class Step:
    """One frame of an episode: what was seen, the action, what was seen next, and what the step
    achieved, where the learner needs it apart (the blob's position; ``None``: not detected)."""

    observation: NDArray[np.float32]
    action: int
    next_observation: NDArray[np.float32]
    achieved: tuple[float, float] | None


Transition = tuple[NDArray[np.float32], int, float, NDArray[np.float32], bool]
"""(observation with goal, action, reward, next observation with goal, terminated)."""


class HindsightDQN:
    """The shared part: ``begin``, ``greedy``, ``act`` and ``end``. A learner gives
    ``conditioned`` (the observation with a goal) and ``hindsight`` (an ended episode's copies)."""

    def __init__(self, dqn: DQNLearner, goal: Any) -> None:
        self.dqn = dqn
        self.goal = goal
        self._episode: list[Step] = []
        self._last: tuple[NDArray[np.float32], int] | None = None

    def conditioned(self, observation: NDArray[np.float32], goal: Any) -> NDArray[np.float32]:
        raise NotImplementedError

    def hindsight(self, episode: list[Step]) -> list[Transition]:
        raise NotImplementedError

    def begin(self, goal: Any) -> None:
        """A new episode towards ``goal``."""
        self.goal, self._episode, self._last = goal, [], None
        self.dqn.begin()

    def greedy(self, observation: NDArray[np.float32], goal: Any) -> int:
        return self.dqn.greedy(self.conditioned(observation, goal))

    def act(self, observation: NDArray[np.float32], achieved: tuple[float, float] | None = None) -> int:
        """Learn from the frame that led here (what it achieved: ``achieved``) and choose,
        ε-greedy towards the episode's goal."""
        self._remember(observation, achieved)
        action = self.dqn.act(self.conditioned(observation, self.goal))
        self._last = (observation, action)
        return action

    def end(
        self,
        observation: NDArray[np.float32] | None,
        outcome: str,
        achieved: tuple[float, float] | None = None,
    ) -> None:
        """The episode ended (``outcome``: ``DQNLearner.end``'s; ``observation`` ``None`` when cut
        off); its hindsight copies join the replay memory. A cut-off episode is copied up to its
        last sensed step."""
        if outcome != CUT_OFF and observation is not None:
            self._remember(observation, achieved)
        self.dqn.end(None if observation is None else self.conditioned(observation, self.goal), outcome)
        memory = self.dqn.agent.memory
        for obs, action, reward, after, terminated in self.hindsight(self._episode):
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

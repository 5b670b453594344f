"""What a learner does with a sensation: one ``Policy`` protocol, its adapters for each learner
(DQN, the goal-conditioned DQN, the masked-goal DQN, the tables), and the one controller that runs
any of them, in a run to a goal or as the wander's steering (``PolicyController``)."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any, Protocol

import numpy as np

from expnet.baselines.qlearning import QLearner, discretise
from expnet.core.goals import Goal
from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params
from expnet.peers.dqn import CUT_OFF, LOST, REACHED, DQNLearner, observation
from expnet.robot.agent import Agent, Perceived
from expnet.robot.control import Command, Controller
from expnet.studies.setup import Setup

BLANK = {"detected": False, "x": 0.0, "y": 0.0, "haptic": False}
Motor = tuple[float, float]
Make = Callable[[Setup], tuple[Agent, Controller]]


class Policy(Protocol):
    """A learner's side of a run: ``act`` chooses the motor command for a sensation (learning from
    the frame that led to it, when it learns); ``end(sensation, outcome)`` closes the episode, at the
    sensation it ended at (``None`` when cut off: nothing was sensed after the last action), with
    one of ``OUTCOMES``: every learner meets the same three, each mapped to its own target in the
    open (docs/paper.md, "The peers")."""

    def begin(self) -> None: ...

    def act(self, sensation: Mapping[str, Any]) -> Motor: ...

    def end(self, sensation: Mapping[str, Any] | None, outcome: str) -> None: ...


class DQNPolicy:
    """DQN's policy: ε-greedy and learning, or greedy (``learning=False``)."""

    def __init__(self, learner: DQNLearner, actions: list[Motor], *, learning: bool = True) -> None:
        self.learner, self.actions, self.learning = learner, actions, learning

    def begin(self) -> None:
        self.learner.begin()

    def act(self, sensation: Mapping[str, Any]) -> Motor:
        obs = observation(sensation)
        return self.actions[self.learner.act(obs) if self.learning else self.learner.greedy(obs)]

    def end(self, sensation: Mapping[str, Any] | None, outcome: str) -> None:
        if self.learning:
            self.learner.end(None if sensation is None else observation(sensation), outcome)


def _achieved(sensation: Mapping[str, Any]) -> tuple[float, float] | None:
    return (float(sensation["x"]), float(sensation["y"])) if sensation["detected"] else None


class GoalPolicy:
    """The goal-conditioned DQN's policy towards ``goal``: learning (with HER), or greedy."""

    def __init__(self, learner: Any, goal: Any, actions: list[Motor], *, learning: bool = True) -> None:
        self.learner, self.goal, self.actions, self.learning = learner, goal, actions, learning

    def begin(self) -> None:
        self.learner.begin(self.goal)

    def act(self, sensation: Mapping[str, Any]) -> Motor:
        obs = observation(sensation)
        if self.learning:
            return self.actions[self.learner.act(obs, _achieved(sensation))]
        return self.actions[self.learner.greedy(obs, self.goal)]

    def end(self, sensation: Mapping[str, Any] | None, outcome: str) -> None:
        if self.learning:
            if sensation is None:
                self.learner.end(None, outcome)
            else:
                self.learner.end(observation(sensation), outcome, _achieved(sensation))


class TablePolicy:
    """A tabular learner's policy: its own ε-greedy decisions and updates, or greedy (the first
    action of highest value in the sensation's cell, nothing learned)."""

    def __init__(self, learner: QLearner, cell: int, *, learning: bool = True) -> None:
        self.learner, self.cell, self.learning = learner, cell, learning

    def begin(self) -> None:
        self.learner.reset()

    def act(self, sensation: Mapping[str, Any]) -> Motor:
        state = discretise(dict(sensation), cell=self.cell)
        if self.learning:
            return self.learner.step(state)
        return self.learner.actions[int(np.argmax(self.learner.q[state]))]

    def end(self, sensation: Mapping[str, Any] | None, outcome: str) -> None:
        if not self.learning:
            return
        if outcome == CUT_OFF:
            self.learner.reset()  # no next state sensed: no update, as the baseline does
        else:
            self.learner.end(reached=outcome == REACHED)  # lost: the failure cost F


class PolicyController:
    """A policy as the protocol's controller (``run_to_goal``) or as the wander's steering: the run
    ends when the *sensation* is a goal (a policy has no experiences). ``reached(seen)`` is asked of
    every frame that can end an episode (the wander asks it of the frame the object left the view
    on), so ``end`` hands the policy the sensation its episode ended at."""

    def __init__(self, policy: Policy, goal: Goal) -> None:
        self.policy, self.goal = policy, goal
        self._seen: Mapping[str, Any] = BLANK

    def begin(self) -> None:
        self.policy.begin()

    def reached(self, seen: Perceived) -> bool:
        self._seen = seen.sensation
        return self.goal(seen.sensation)

    def command(self, seen: Perceived) -> Command:
        self._seen = seen.sensation
        return Command(self.policy.act(seen.sensation), "explore")

    def end(self, reached: bool | None) -> None:
        if reached is None:
            self.policy.end(None, CUT_OFF)
        else:
            self.policy.end(self._seen, REACHED if reached else LOST)


def perceiving(setup: Setup, params: Params, network: ExperienceNetwork | None = None) -> Agent:
    """An agent for its perception only: its network (the Pioneer's senses unless given) is grown
    but never consulted."""
    return setup.agent(ExperienceNetwork.pioneer(params) if network is None else network, None)


def with_policy(policy: Policy, goal: Goal, params: Params) -> Make:
    return lambda setup: (perceiving(setup, params), PolicyController(policy, goal))


class MaskedPolicy:
    """The masked-goal DQN's policy towards ``goal`` (``expnet.peers.masked``): ε-greedy and
    learning, or greedy."""

    def __init__(self, learner: Any, goal: Any, actions: list[Motor], *, learning: bool) -> None:
        self.learner, self.goal, self.actions, self.learning = learner, goal, actions, learning

    def begin(self) -> None:
        self.learner.begin(self.goal)

    def act(self, sensation: Mapping[str, Any]) -> Motor:
        from expnet.peers.masked import encode

        obs = encode(sensation, self.learner.elements)
        return self.actions[self.learner.act(obs) if self.learning else self.learner.greedy(obs, self.goal)]

    def end(self, sensation: Mapping[str, Any] | None, outcome: str) -> None:
        from expnet.peers.masked import encode

        if self.learning:
            self.learner.end(None if sensation is None else encode(sensation, self.learner.elements), outcome)

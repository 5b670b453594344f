"""The learners of ``expnet peers``: one adapter each, over the one protocol (``expnet.studies.peers``).

A learner is declared by its facts (``key``, ``label``, ``colour``, the steps it runs, whether it
trains in the arena before study 3's trials) and by how it starts fresh, resumes from a carry,
saves a carry and acts towards a goal, learning or not (``make``). Those that act through a
``Policy`` (DQN, the tables) steer study 3's trials with it; the EN steers with its network.
``run_step`` runs one step for one learner, the same code for every learner.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Protocol

from expnet.core.errors import ExpnetError
from expnet.core.goals import Goal
from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params
from expnet.io.network_file import network_from_dict, network_to_dict
from expnet.peers.dqn import DQNLearner, DQNSettings, fine_tuning
from expnet.peers.her import GoalDQN, Target
from expnet.peers.her import K as HER_K
from expnet.robot.agent import Agent
from expnet.robot.control import Controller, EnController
from expnet.studies.baseline import describe as describe_table
from expnet.studies.baseline import learner_for
from expnet.studies.peers import (
    ARENA,
    LEARN,
    STEPS,
    ZERO_SHOT,
    Advance,
    Context,
    Data,
    PeerBudget,
    Step,
    arena,
    learn,
    policy_trial,
    train_in_arena,
    zero_shot,
)
from expnet.studies.policies import DQNPolicy, GoalPolicy, Make, Policy, TablePolicy, with_policy
from expnet.studies.protocol import frames_for
from expnet.studies.setup import Setup
from expnet.studies.study2 import GOAL_BOX
from expnet.studies.study3 import run_trial

EVERY_STEP = tuple(STEPS)


class Learner(Protocol):
    """A learner's adapter: its facts, and how it starts (``fresh``, or ``resume`` from a carry),
    what it carries on (``carry``), how it acts towards a goal, learning or not (``make``), how it
    steers study 3's trials (``trial``) and, when it ``trains_in_arena``, its learning ``policy``."""

    key: str
    label: str
    colour: str
    steps: tuple[str, ...]
    trains_in_arena: bool

    def describe(self, params: Params) -> str: ...

    def settings(self) -> Data: ...

    def fresh(self, c: Context, step: Step) -> Any: ...

    def resume(self, c: Context, step: Step, carry: Data) -> Any: ...

    def carry(self, learner: Any) -> Data: ...

    def make(self, c: Context, learner: Any, goal: Goal, target: Target, learning: bool) -> Make: ...

    def policy(self, c: Context, learner: Any, learning: bool) -> Policy: ...

    def trial(self, c: Context, learner: Any, name: str, learning: bool) -> Data: ...

    def section(self, learner: Any) -> Data: ...


class EN:
    """The experience network: a carry is its network file's dictionary; frozen, it grows nothing
    (``ExperienceNetwork.freeze``); in the arena it grounds on from trial to trial."""

    key, label, colour = "en", "EN", "#0072B2"  # Okabe & Ito's colour-blind-safe palette throughout
    steps = EVERY_STEP
    trains_in_arena = False

    def describe(self, params: Params) -> str:
        return "the experience network (expnet's Params)"

    def settings(self) -> Data:
        return {}  # the run's Params, recorded in full beside

    def fresh(self, c: Context, step: Step) -> ExperienceNetwork:
        return ExperienceNetwork.pioneer(c.params)

    def resume(self, c: Context, step: Step, carry: Data) -> ExperienceNetwork:
        return network_from_dict(carry["network"])

    def carry(self, learner: ExperienceNetwork) -> Data:
        return {"network": network_to_dict(learner)}

    def make(
        self, c: Context, learner: ExperienceNetwork, goal: Goal, target: Target, learning: bool
    ) -> Make:
        def make(setup: Setup) -> tuple[Agent, Controller]:
            if not learning:
                learner.freeze()
            agent = setup.agent(learner, goal)
            return agent, EnController(agent, goal)

        return make

    def policy(self, c: Context, learner: Any, learning: bool) -> Policy:
        raise ExpnetError("the EN acts through its network, not a policy")

    def trial(self, c: Context, learner: ExperienceNetwork, name: str, learning: bool) -> Data:
        return run_trial(c.seed, name, c.params, c.budget.duration_s, learner)

    def section(self, learner: ExperienceNetwork) -> Data:
        return {"experiences": learner.n_experiences, "links": learner.n_links}


def dqn_learner(c: Context, step: Step, weights: Data | None = None, *, goal_conditioned: bool = False,
                **settings: Any) -> Any:  # fmt: skip
    """A fresh learner for ``step``, from ``weights`` if given: then ε starts at its floor and
    updates as soon as a batch is in memory (fine-tuning exploits what it was given)."""
    rng = c.rng("gcdqn" if goal_conditioned else "dqn", step)
    if weights is not None:
        settings["settings"] = fine_tuning(settings.get("settings") or DQNSettings())
    seed = int(rng.integers(2**31))
    settings.setdefault("failure_frames", c.params.failure_time)  # the EN's F, and the tables': one Params
    frames = frames_for(step.seconds(c.budget), c.params)
    learner: Any
    if goal_conditioned:
        learner = GoalDQN(len(c.actions), rng, seed, budget_frames=frames, half=GOAL_BOX[2], **settings)
        if weights is not None:
            learner.dqn.load(weights)
        return learner
    learner = DQNLearner(len(c.actions), rng, seed, budget_frames=frames, **settings)
    if weights is not None:
        learner.load(weights)
    return learner


class PolicyLearner:
    """A learner that acts through a ``Policy``: towards a goal (``make``), in the arena's training
    and in study 3's trials."""

    trains_in_arena = True

    def policy(self, c: Context, learner: Any, learning: bool) -> Policy:
        raise NotImplementedError

    def make(self, c: Context, learner: Any, goal: Goal, target: Target, learning: bool) -> Make:
        return with_policy(self.policy(c, learner, learning), goal, c.params)

    def trial(self, c: Context, learner: Any, name: str, learning: bool) -> Data:
        return policy_trial(c.seed, name, c.params, c.budget.duration_s, self.policy(c, learner, learning))

    def section(self, learner: Any) -> Data:
        return {}


class DQN(PolicyLearner):
    """DQN, one network per goal (study 3's trained afresh for "not detected"); a carry is its
    weights."""

    key, label, colour = "dqn", "DQN", "#D55E00"
    steps: tuple[str, ...] = ("study 1", "study 2", "study 2, fresh", "study 3")

    def describe(self, params: Params) -> str:
        return DQNSettings().describe() + "; one network per goal"

    def settings(self) -> Data:
        return DQNSettings().as_data()

    def fresh(self, c: Context, step: Step) -> DQNLearner:
        return dqn_learner(c, step)

    def resume(self, c: Context, step: Step, carry: Data) -> DQNLearner:
        if step.kind == ARENA:
            return self.fresh(c, step)  # a network for the arena's own goal
        return dqn_learner(c, step, carry["weights"])

    def carry(self, learner: DQNLearner) -> Data:
        return {"weights": learner.weights()}

    def policy(self, c: Context, learner: DQNLearner, learning: bool) -> Policy:
        return DQNPolicy(learner, c.actions, learning=learning)


class GoalConditionedDQN(PolicyLearner):
    """DQN over (observation, goal) with HER: one network for every goal, so it can be given boxes
    it never trained on (no study 3: its goal is no box)."""

    key, label, colour = "gcdqn", "goal-conditioned DQN + HER", "#CC79A7"
    steps = tuple(name for name in EVERY_STEP if name not in ("study 2, fresh", "study 3"))

    def describe(self, params: Params) -> str:
        return DQNSettings().describe() + f"; the goal as 4 more inputs, HER (future strategy, k = {HER_K})"

    def settings(self) -> Data:
        return {**DQNSettings().as_data(), "hindsight": "future", "k": HER_K}

    def fresh(self, c: Context, step: Step) -> GoalDQN:
        return dqn_learner(c, step, goal_conditioned=True)

    def resume(self, c: Context, step: Step, carry: Data) -> GoalDQN:
        return dqn_learner(c, step, carry["weights"], goal_conditioned=True)

    def carry(self, learner: GoalDQN) -> Data:
        return {"weights": learner.dqn.weights()}

    def make(self, c: Context, learner: GoalDQN, goal: Goal, target: Target, learning: bool) -> Make:
        return with_policy(GoalPolicy(learner, target, c.actions, learning=learning), goal, c.params)

    def trial(self, c: Context, learner: GoalDQN, name: str, learning: bool) -> Data:
        raise ExpnetError("the goal-conditioned DQN has no study 3")


class Table(PolicyLearner):
    """Q-learning or Dyna-Q (``key``); a carry is its table (and Dyna's model)."""

    steps: tuple[str, ...] = ("study 1", "study 2", "study 2, fresh", "study 3")

    def __init__(self, key: str, label: str, colour: str) -> None:
        self.key, self.label, self.colour = key, label, colour

    def describe(self, params: Params) -> str:
        return describe_table(learner_for(0, "describe", params, self.key))

    def settings(self) -> Data:
        return {}  # the run's Params, recorded in full beside

    def fresh(self, c: Context, step: Step) -> Any:
        return learner_for(c.seed, f"learner-{self.key}-{step.slug}", c.params, self.key)

    def resume(self, c: Context, step: Step, carry: Data) -> Any:
        learner = self.fresh(c, step)
        learner.set_table(carry["table"])
        return learner

    def carry(self, learner: Any) -> Data:
        return {"table": learner.get_table()}

    def policy(self, c: Context, learner: Any, learning: bool) -> Policy:
        return TablePolicy(learner, c.params.q_cell_px, learning=learning)


LEARNERS: dict[str, Learner] = {
    learner.key: learner
    for learner in (
        EN(),
        DQN(),
        GoalConditionedDQN(),
        Table("dyna", "Dyna-Q", "#009E73"),
        Table("q", "Q-learning", "#E69F00"),
    )
}
METHODS = tuple(LEARNERS)


def learner(method: str) -> Learner:
    """The adapter of ``method``, refused in one line when there is none."""
    if method not in LEARNERS:
        raise ExpnetError(f"peer method {method!r}: one of {', '.join(METHODS)}")
    return LEARNERS[method]


def run_step(method: str, step: Step, c: Context, carry: Mapping[str, Any],
             advance: Advance | None = None) -> tuple[Data, Data]:  # fmt: skip
    """One step for one learner: (its section of ``peers.json``, its carry for later steps).
    ``carry`` holds the carries of the steps before, by name."""
    adapter = learner(method)

    def start() -> Any:
        return adapter.fresh(c, step) if step.start is None else adapter.resume(c, step, carry[step.start])

    if step.kind == LEARN:
        current = start()
        ((goal, target, setup),) = step.targets()
        section, _ = learn(c.seed, setup, adapter.make(c, current, goal, target, True), goal, c.params,
                           c.budget, c.bounds[step.goal], advance, step.seconds(c.budget))  # fmt: skip
        return {**section, **adapter.section(current)}, adapter.carry(current)
    if step.kind == ZERO_SHOT:
        boxes = []
        for goal, box, setup in step.targets():
            make = lambda goal=goal, box=box: adapter.make(c, start(), goal, box, step.learning)  # noqa: E731
            boxes.append(zero_shot(c.seed, setup, make, box, c.params, c.budget, advance))  # type: ignore[arg-type]
        return ({"boxes": boxes} if len(boxes) > 1 else boxes[0]), {}
    current = start()
    out: Data = {}
    trains = adapter.trains_in_arena  # it learns in the arena first, then steers greedily
    if trains:
        out["training"] = train_in_arena(
            c.seed, c.params, c.budget, adapter.policy(c, current, True), advance
        )
    out.update(arena(c.seed, c.params, c.budget, lambda name: adapter.trial(c, current, name, not trains),
                     advance))  # fmt: skip
    return out, {}


def steps(method: str) -> list[Step]:
    """A learner's steps, in an order in which each follows the steps it starts from."""
    return [STEPS[name] for name in learner(method).steps]


def ceiling_s(method: str, budget: PeerBudget) -> float:
    """The most robot time a learner's steps may take (the progress bar's length)."""
    total = 0.0
    zero = budget.zero_shot_runs * budget.zero_shot_limit_s
    for step in steps(method):
        if step.kind == ZERO_SHOT:
            total += len(step.targets()) * zero
        elif step.kind == ARENA:
            trained = step.seconds(budget) if learner(method).trains_in_arena else 0.0
            total += trained + 2 * budget.trials * budget.duration_s
        else:
            total += step.seconds(budget) + budget.run_limit_s  # a run in progress ends past the budget
    return total

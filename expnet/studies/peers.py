"""The EN and the learners people would use instead, through one protocol in robot time.

Every learner meets the same robot, experimenter, placements and arena poses, Table 3's four
actions at 10 Hz and the same goals. The protocol is one table of parts (``PARTS``); a learner is
an adapter (``Learner``) that says which parts it runs and how it starts fresh, starts from what a
part left (its *carry*), saves a carry and acts, learning or not. Every set-up is seeded by the
part's name alone (``Part.setup``: ``peer-study1``, ``peer-held-out-2`` …), so every learner meets
the same placements by construction; a learner's own generator by ``learner-<learner>-<part>``, so
that none draws the robot's sensor noise.

1. **study 1**: study 1's goal (the beam) from nothing, until ``hours`` of robot time are spent or
   the criterion has held for ``hold`` consecutive runs. The criterion
   (``expnet.studies.criterion``): 5 consecutive runs, each reaching the goal, averaging within
   1.5 × the bound the hand-written controller sets on the same seed (``expnet.studies.bounds``);
   a run the budget cut off is no evidence and counts for nothing.
2. **study 2**: study 2's box, to the same criterion against study 2's bound, within
   ``later_hours``: from what study 1 left (the EN's network, the weights, the tables), and from
   nothing (**study 2, fresh**).
3. **zero-shot**: study 2's box and three boxes nobody trained on (``HELD_OUT``) for the two
   learners that can be given a goal they never trained on, the EN and the goal-conditioned DQN,
   each run from what study 1 left, a run a success when it reaches the box within
   ``zero_shot_limit_s``; read two ways: **frozen** (the EN plans over its study-1 network adding no
   experience or link; the DQN greedy, nothing learned) and **learning** (the EN grounds as it
   goes; the DQN ε-greedy and learning, with HER).
4. **study 3**: the arena, goal "not detected": each learner's policy steers the wander while the
   object is in view. DQN trains a network for that goal, the tables go on from study 2's, each in
   arena trials for ``later_hours``; the EN uses its network after study 2 and grounds on as it
   goes, from trial to trial (§3.3.3), as in ``expnet reproduce``. Then ``trials`` trials of
   ``duration_s``, greedy, against the wander alone on the same poses: the ratio of their times with
   the object in view.

A part returns its section of ``peers.json`` and its carry, both JSON data, so a part depends only
on its inputs, and a run killed between parts resumes with the same results.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol

import numpy as np

from expnet.baselines.qlearning import QLearner
from expnet.core.errors import ExpnetError
from expnet.core.goals import Goal, goal_box
from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params
from expnet.core.seeds import generators
from expnet.io.network_file import network_from_dict, network_to_dict
from expnet.peers.dqn import DQNLearner
from expnet.peers.her import HAPTIC as BEAM
from expnet.peers.her import GoalDQN, Target
from expnet.robot.agent import Agent
from expnet.robot.control import Controller, EnController
from expnet.robot.wander import Wander
from expnet.studies.baseline import learner_for
from expnet.studies.bounds import bound
from expnet.studies.criterion import CUT_OFF as RUN_CUT_OFF
from expnet.studies.criterion import FAILED, Criterion
from expnet.studies.criterion import REACHED as RUN_REACHED
from expnet.studies.policies import (
    DQNPolicy,
    GoalPolicy,
    Make,
    Policy,
    PolicyController,
    TablePolicy,
    perceiving,
    with_policy,
)
from expnet.studies.protocol import arena_trial, frames_for, run_to_goal
from expnet.studies.setup import Budget, Limits, Setup
from expnet.studies.study1 import GOAL as HAPTIC
from expnet.studies.study2 import GOAL_BOX
from expnet.studies.study3 import GOAL as UNDETECTED
from expnet.studies.study3 import run_trial

METHODS = ("en", "dqn", "gcdqn", "dyna", "q")
# (x, y, half) px: far right, the middle, near left. The near-left box was (90, 190) until 0.7.1, but
# there the object would have to stand inside the left paddle (the rows below ~160 left of x ~105
# are the paddle's: no placement clear of the robot puts the blob there); (90, 145) is the lowest
# row of that column that the object can reach, the paddles clear (bench/held_out.py).
HELD_OUT = ((270.0, 80.0, 15.0), (160.0, 130.0, 15.0), (90.0, 145.0, 15.0))
DQN_SETTINGS = "skrl's DQN (JAX): 2×64 ReLU, batch 64, lr 1e-3, discount 0.99, an update every 4 frames"

Data = dict[str, Any]
Motor = tuple[float, float]
Box = tuple[float, float, float]
Advance = Callable[[float], None]  # told the robot seconds of each run or trial as it ends


@dataclass(frozen=True)
class PeerBudget(Limits):
    """How much robot time each part may spend, and the evaluations' sizes: ``hours`` for study 1,
    ``later_hours`` for each of study 2's learning parts and for study 3's training."""

    LABEL: ClassVar[str] = "peer budget"
    INTEGERS: ClassVar[tuple[str, ...]] = ("hold", "zero_shot_runs", "trials")

    hours: float = 10.0
    later_hours: float = 3.0
    hold: int = 20
    run_limit_s: float = Budget.run_limit_s
    zero_shot_runs: int = 5
    zero_shot_limit_s: float = 120.0
    trials: int = 3
    duration_s: float = 300.0

    @property
    def seconds(self) -> float:
        """Study 1's budget, s."""
        return self.hours * 3600.0

    @property
    def later_seconds(self) -> float:
        """Each later learning part's budget (study 2's, study 3's training), s."""
        return self.later_hours * 3600.0

    @property
    def criterion(self) -> Criterion:
        """The criterion this budget stops a part by: 5 runs within 1.5× the bound, held ``hold``."""
        return Criterion(hold=self.hold)

    @classmethod
    def quick(cls) -> PeerBudget:
        """A smoke test: two robot minutes a part, small evaluations."""
        return cls(hours=2 / 60, later_hours=2 / 60, hold=2, run_limit_s=60.0, zero_shot_runs=1,
                   zero_shot_limit_s=30.0, trials=1, duration_s=30.0)  # fmt: skip

    @classmethod
    def from_dict(cls, data: Any, where: str = "budget") -> PeerBudget:
        """As ``Limits.from_dict``; a budget from before 0.9 (no ``later_hours``) gave every part
        ``hours``."""
        if isinstance(data, dict) and "later_hours" not in data and "hours" in data:
            data = {**data, "later_hours": data["hours"]}
        return super().from_dict(data, where)


def learn(
    seed: int,
    name: str,
    make: Make,
    target: Goal,
    params: Params,
    budget: PeerBudget,
    bound_s: float,
    advance: Advance | None = None,
    seconds: float | None = None,
) -> tuple[Data, Agent]:
    """Runs to ``target`` until ``seconds`` of robot time (study 1's budget by default) are spent or
    the criterion (``budget.criterion``) has held for ``hold`` consecutive runs: each run's time, its
    outcome (reached; failed at the run's time limit; cut off by the budget) and the robot time
    spent when it ended; the robot time at which the streak that held began (``None``: none held).
    Robot time is counted in whole frames. Also the agent (the EN's holds its network)."""
    setup = Setup(seed, name, params)
    agent, controller = make(setup)
    place = setup.placer(target)
    total = frames_for(budget.seconds if seconds is None else seconds, params)
    limit = frames_for(budget.run_limit_s, params)
    criterion, hz = budget.criterion, params.frame_rate_hz
    runs: list[Data] = []
    spent, first = 0, None
    while spent < total and first is None:
        left = total - spent
        record = run_to_goal(agent, controller, place, min(limit, left))
        spent += record.frames
        failed = FAILED if record.frames >= limit else RUN_CUT_OFF  # the run's limit, or the budget's
        outcome = RUN_REACHED if record.reached else failed
        runs.append({"time_s": record.frames / hz, "reached": record.reached, "outcome": outcome,
                     "robot_s": spent / hz})  # fmt: skip
        first = criterion.streak(runs, bound_s)[0]
        if advance:
            advance(record.frames / hz)
    return {"runs": runs, "criterion_robot_s": first, "robot_s": spent / hz, "bound_s": bound_s}, agent


def zero_shot(
    seed: int, name: str, make: Callable[[], Make], box: Box, params: Params,
    budget: PeerBudget, advance: Advance | None = None,
) -> Data:  # fmt: skip
    """``zero_shot_runs`` runs to ``box``, each from ``make()`` afresh (nothing carried between
    runs), each cut off at ``zero_shot_limit_s``."""
    setup = Setup(seed, name, params)
    target = goal_box(*box)
    place = setup.placer(target)
    runs = []
    for _ in range(budget.zero_shot_runs):
        agent, controller = make()(setup)
        record = run_to_goal(agent, controller, place, frames_for(budget.zero_shot_limit_s, params))
        runs.append({"time_s": record.frames / params.frame_rate_hz, "reached": record.reached})
        if advance:
            advance(runs[-1]["time_s"])
    return {"box": list(box), "runs": runs, "reached": sum(r["reached"] for r in runs)}


def policy_trial(seed: int, name: str, params: Params, duration_s: float, policy: Policy) -> Data:
    """One arena trial: the wander, steered by ``policy`` while the object is in view."""
    setup, wander_rng = Setup.arena(seed, name, params)
    steer = PolicyController(policy, UNDETECTED)
    wander = Wander(wander_rng, params, setup.robot.laser.angles, steer)
    trial = arena_trial(perceiving(setup, params), wander, setup.robot.world, duration_s)
    steer.end(None)  # the trial's end is no goal: an episode still open is cut off
    return trial


def train_in_arena(seed: int, params: Params, budget: PeerBudget, policy: Policy,
                   advance: Advance | None = None) -> Data:  # fmt: skip
    """Arena trials with ``policy`` learning, until the budget's ``later_seconds`` are spent."""
    spent, trials = 0.0, 0
    while spent < budget.later_seconds:
        duration = min(budget.duration_s, budget.later_seconds - spent)
        policy_trial(seed, f"{STUDY3.setup}-train-{trials}", params, duration, policy)
        spent, trials = spent + duration, trials + 1
        if advance:
            advance(duration)
    return {"robot_s": spent, "trials": trials}


def arena(seed: int, params: Params, budget: PeerBudget, steer: Callable[[str], Data],
          advance: Advance | None = None) -> Data:  # fmt: skip
    """``trials`` trials steered by ``steer(name)`` beside the wander alone on the same poses."""
    mine, wander = [], []
    for k in range(budget.trials):
        name = f"{STUDY3.setup}-{k}"
        mine.append(steer(name))
        wander.append(run_trial(seed, name, params, budget.duration_s, None))
        if advance:
            advance(2 * budget.duration_s)
    seen = sum(t["time_in_view_s"] for t in mine)
    alone = sum(t["time_in_view_s"] for t in wander)
    return {"trials": mine, "wander": wander, "ratio": seen / alone if alone else None}


# -- the protocol: one table of parts -----------------------------------------------------------

LEARN, ZERO_SHOT, ARENA = "learn", "zero-shot", "arena"
FROZEN, LEARNING = "frozen", "learning"


@dataclass(frozen=True)
class Part:
    """One part of the protocol: what it does (``kind``), its goal (``"study1"``, ``"study2"``,
    ``"held-out"`` or ``"study3"``), the part whose carry it starts from (``start``; ``None``: from
    nothing) and, for a zero-shot part, how it is read (``FROZEN`` or ``LEARNING``)."""

    name: str
    kind: str
    goal: str
    start: str | None = None
    reading: str | None = None

    @property
    def slug(self) -> str:
        """The part's name in set-up and generator names (a zero-shot part's two readings share
        it): ``study2-fresh``."""
        base = self.name.removesuffix(f", {self.reading}") if self.reading else self.name
        return base.replace(", ", "-").replace(" ", "")

    @property
    def setup(self) -> str:
        """The set-ups' name, from the part alone: ``peer-study2-fresh``."""
        return f"peer-{self.slug}"

    @property
    def learning(self) -> bool:
        return self.reading != FROZEN

    def targets(self) -> list[tuple[Goal, Target]]:
        """Its goals, each as a predicate and as a goal-conditioned learner's target."""
        if self.goal == "study1":
            return [(HAPTIC, BEAM)]
        if self.goal == "study2":
            return [(goal_box(*GOAL_BOX), GOAL_BOX)]
        if self.goal == "held-out":
            return [(goal_box(*box), box) for box in HELD_OUT]
        return [(UNDETECTED, BEAM)]


PARTS = {
    part.name: part
    for part in (
        Part("study 1", LEARN, "study1"),
        Part("study 2", LEARN, "study2", start="study 1"),
        Part("study 2, fresh", LEARN, "study2"),
        Part("study 2, zero-shot, frozen", ZERO_SHOT, "study2", start="study 1", reading=FROZEN),
        Part("study 2, zero-shot, learning", ZERO_SHOT, "study2", start="study 1", reading=LEARNING),
        Part("held-out, frozen", ZERO_SHOT, "held-out", start="study 1", reading=FROZEN),
        Part("held-out, learning", ZERO_SHOT, "held-out", start="study 1", reading=LEARNING),
        Part("study 3", ARENA, "study3", start="study 2"),
    )
}
STUDY3 = PARTS["study 3"]


@dataclass(frozen=True)
class Context:
    """What every part of one seed's run shares."""

    seed: int
    params: Params
    budget: PeerBudget
    bounds: Mapping[str, float]

    @property
    def actions(self) -> list[Motor]:
        return [(float(v), float(w)) for v, w in self.params.actions]

    def seconds(self, part: Part) -> float:
        """The robot time a learning part (or study 3's training) may spend."""
        return self.budget.seconds if part.name == "study 1" else self.budget.later_seconds

    def rng(self, method: str, part: Part) -> np.random.Generator:
        """A learner's own generator for a part: ``learner-…``, never a set-up's (``peer-…``)."""
        return generators(self.seed, f"learner-{method}-{part.slug}", 1)[0]


class Learner(Protocol):
    """A learner, declared: the parts it runs and, for each, how it starts (``fresh``, or
    ``resume`` from a carry), what it carries on (``carry``), and how it acts towards a goal,
    learning or not (``make``). Study 3 is ``trial`` (a ``PolicyLearner`` first learns in the
    arena with its ``policy``)."""

    key: str
    parts: tuple[str, ...]

    def fresh(self, c: Context, part: Part) -> Any: ...

    def resume(self, c: Context, part: Part, carry: Data) -> Any: ...

    def carry(self, learner: Any) -> Data: ...

    def make(self, c: Context, learner: Any, goal: Goal, target: Target, learning: bool) -> Make: ...

    def trial(self, c: Context, learner: Any, name: str, learning: bool) -> Data: ...

    def section(self, learner: Any) -> Data: ...


class EN:
    """The experience network: a carry is its network file's dictionary; frozen, it grows nothing
    (``ExperienceNetwork.freeze``); in the arena it grounds on from trial to trial."""

    key: str = "en"
    parts: tuple[str, ...] = ("study 1", "study 2", "study 2, fresh", "study 2, zero-shot, frozen",
             "study 2, zero-shot, learning", "held-out, frozen", "held-out, learning", "study 3")  # fmt: skip

    def fresh(self, c: Context, part: Part) -> ExperienceNetwork:
        return ExperienceNetwork.pioneer(c.params)

    def resume(self, c: Context, part: Part, carry: Data) -> ExperienceNetwork:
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

    def trial(self, c: Context, learner: ExperienceNetwork, name: str, learning: bool) -> Data:
        return run_trial(c.seed, name, c.params, c.budget.duration_s, learner)

    def section(self, learner: ExperienceNetwork) -> Data:
        return {"experiences": learner.n_experiences, "links": learner.n_links}


def dqn_learner(c: Context, part: Part, weights: Data | None = None, *, goal_conditioned: bool = False,
                **settings: Any) -> Any:  # fmt: skip
    """A fresh learner for ``part``, from ``weights`` if given: then ε starts at its floor and
    updates as soon as a batch is in memory (fine-tuning exploits what it was given)."""
    method = "gcdqn" if goal_conditioned else "dqn"
    rng = c.rng(method, part)
    if weights is not None:
        settings.setdefault("initial_epsilon", settings.get("final_epsilon", 0.05))
        settings.setdefault("learning_starts", 64)  # skrl's batch
    seed = int(rng.integers(2**31))
    settings.setdefault("failure_frames", c.params.failure_time)  # the EN's F, and the tables': one Params
    frames = frames_for(c.seconds(part), c.params)
    if goal_conditioned:
        learner: Any = GoalDQN(len(c.actions), rng, seed, budget_frames=frames, half=GOAL_BOX[2], **settings)
        if weights is not None:
            learner.dqn.load(weights)
        return learner
    learner = DQNLearner(len(c.actions), rng, seed, budget_frames=frames, **settings)
    if weights is not None:
        learner.load(weights)
    return learner


class PolicyLearner:
    """A learner that acts through a ``Policy`` (DQN, the tables): towards a goal (``make``), in
    study 3's trials and, learning, in the arena before them, it steers with ``policy``."""

    def policy(self, c: Context, learner: Any, learning: bool) -> Policy:
        raise NotImplementedError

    def make(self, c: Context, learner: Any, goal: Goal, target: Target, learning: bool) -> Make:
        return with_policy(self.policy(c, learner, learning), goal, c.params)

    def trial(self, c: Context, learner: Any, name: str, learning: bool) -> Data:
        return policy_trial(c.seed, name, c.params, c.budget.duration_s, self.policy(c, learner, learning))


class DQN(PolicyLearner):
    """DQN, one network per goal (study 3's trained afresh for "not detected"); a carry is its
    weights."""

    key: str = "dqn"
    parts: tuple[str, ...] = ("study 1", "study 2", "study 2, fresh", "study 3")

    def fresh(self, c: Context, part: Part) -> DQNLearner:
        return dqn_learner(c, part)

    def resume(self, c: Context, part: Part, carry: Data) -> DQNLearner:
        if part.kind == ARENA:
            return self.fresh(c, part)  # a network for the arena's own goal
        return dqn_learner(c, part, carry["weights"])

    def carry(self, learner: DQNLearner) -> Data:
        return {"weights": learner.weights()}

    def policy(self, c: Context, learner: DQNLearner, learning: bool) -> Policy:
        return DQNPolicy(learner, c.actions, learning=learning)

    def section(self, learner: DQNLearner) -> Data:
        return {}


class GoalConditionedDQN:
    """DQN over (observation, goal) with HER: one network for every goal, so it can be given boxes
    it never trained on (no study 3: its goal is no box)."""

    key: str = "gcdqn"
    parts: tuple[str, ...] = ("study 1", "study 2", "study 2, zero-shot, frozen", "study 2, zero-shot, learning",
                              "held-out, frozen", "held-out, learning")  # fmt: skip

    def fresh(self, c: Context, part: Part) -> GoalDQN:
        return dqn_learner(c, part, goal_conditioned=True)

    def resume(self, c: Context, part: Part, carry: Data) -> GoalDQN:
        return dqn_learner(c, part, carry["weights"], goal_conditioned=True)

    def carry(self, learner: GoalDQN) -> Data:
        return {"weights": learner.dqn.weights()}

    def make(self, c: Context, learner: GoalDQN, goal: Goal, target: Target, learning: bool) -> Make:
        return with_policy(GoalPolicy(learner, target, c.actions, learning=learning), goal, c.params)

    def trial(self, c: Context, learner: GoalDQN, name: str, learning: bool) -> Data:
        raise ExpnetError("the goal-conditioned DQN has no study 3")

    def section(self, learner: GoalDQN) -> Data:
        return {}


class Table(PolicyLearner):
    """Q-learning or Dyna-Q (``key``); a carry is its table (and Dyna's model)."""

    parts: tuple[str, ...] = ("study 1", "study 2", "study 2, fresh", "study 3")

    def __init__(self, key: str) -> None:
        self.key = key

    def fresh(self, c: Context, part: Part) -> QLearner:
        return learner_for(c.seed, f"learner-{self.key}-{part.slug}", c.params, self.key)

    def resume(self, c: Context, part: Part, carry: Data) -> QLearner:
        learner = self.fresh(c, part)
        learner.set_table(carry["table"])
        return learner

    def carry(self, learner: QLearner) -> Data:
        return {"table": learner.get_table()}

    def policy(self, c: Context, learner: QLearner, learning: bool) -> Policy:
        return TablePolicy(learner, c.params.q_cell_px, learning=learning)

    def section(self, learner: QLearner) -> Data:
        return {}


LEARNERS: dict[str, Learner] = {
    "en": EN(), "dqn": DQN(), "gcdqn": GoalConditionedDQN(), "dyna": Table("dyna"), "q": Table("q"),
}  # fmt: skip


def run_part(method: str, part: Part, c: Context, carry: Mapping[str, Any],
             advance: Advance | None = None) -> tuple[Data, Data]:  # fmt: skip
    """One part for one learner: (its section of ``peers.json``, its carry for later parts).
    ``carry`` holds the carries of the parts before, by name."""
    adapter = LEARNERS[method]

    def start() -> Any:
        return adapter.fresh(c, part) if part.start is None else adapter.resume(c, part, carry[part.start])

    if part.kind == LEARN:
        learner = start()
        ((goal, target),) = part.targets()
        section, _ = learn(c.seed, part.setup, adapter.make(c, learner, goal, target, True), goal, c.params,
                           c.budget, c.bounds[part.goal], advance, c.seconds(part))  # fmt: skip
        return {**section, **adapter.section(learner)}, adapter.carry(learner)
    if part.kind == ZERO_SHOT:
        boxes = []
        for k, (goal, box) in enumerate(part.targets()):
            name = part.setup if part.goal == "study2" else f"{part.setup}-{k}"
            make = lambda goal=goal, box=box: adapter.make(c, start(), goal, box, part.learning)  # noqa: E731
            boxes.append(zero_shot(c.seed, name, make, box, c.params, c.budget, advance))  # type: ignore[arg-type]
        return ({"boxes": boxes} if part.goal == "held-out" else boxes[0]), {}
    learner = start()
    out: Data = {}
    trains = isinstance(adapter, PolicyLearner)  # it learns in the arena first, then steers greedily
    if isinstance(adapter, PolicyLearner):
        out["training"] = train_in_arena(
            c.seed, c.params, c.budget, adapter.policy(c, learner, True), advance
        )
    out.update(arena(c.seed, c.params, c.budget, lambda name: adapter.trial(c, learner, name, not trains),
                     advance))  # fmt: skip
    return out, {}


def parts(method: str) -> list[Part]:
    """A learner's parts, in an order in which each follows the parts it starts from."""
    if method not in LEARNERS:
        raise ExpnetError(f"peer method {method!r}: one of {', '.join(METHODS)}")
    return [PARTS[name] for name in LEARNERS[method].parts]


def describe(method: str, params: Params) -> str:
    """What the learner is, with its settings, for ``peers.json``."""
    if method == "en":
        return "the experience network (expnet's Params)"
    if method == "dqn":
        return DQN_SETTINGS + "; one network per goal"
    if method == "gcdqn":
        return DQN_SETTINGS + "; the goal as 4 more inputs, HER (future strategy, k = 4)"
    from expnet.studies.baseline import describe as table

    return table(learner_for(0, "describe", params, method))


def ceiling_s(method: str, budget: PeerBudget) -> float:
    """The most robot time a learner's parts may take (the progress bar's length)."""
    total = 0.0
    zero = budget.zero_shot_runs * budget.zero_shot_limit_s
    for part in parts(method):
        if part.kind == ZERO_SHOT:
            total += len(part.targets()) * zero
        elif part.kind == ARENA:
            trained = budget.later_seconds if isinstance(LEARNERS[method], PolicyLearner) else 0.0
            total += trained + 2 * budget.trials * budget.duration_s
        else:
            seconds = budget.seconds if part.name == "study 1" else budget.later_seconds
            total += seconds + budget.run_limit_s  # a run in progress ends past the budget
    return total


def bounds_for(seed: int, params: Params) -> dict[str, float]:
    """The hand-written controller's mean time per run on studies 1 and 2 (the criterion's bound)."""
    return {
        study: float(bound(seed, study, params, Budget())["mean_time_s"]) for study in ("study1", "study2")
    }

"""The EN and the learners people would use instead, through one protocol in robot time.

Every learner meets the same robot, experimenter, placements and arena poses, Table 3's four
actions at 10 Hz and the same goals. The protocol is one table of steps (``STEPS``), each a part of
the engine for each learner (``expnet.studies.peer_runs``); a learner is an adapter
(``expnet.studies.learners``) that says which steps it runs and how it starts fresh, starts from
what a step left (its *carry*), saves a carry and acts, learning or not. Every set-up is seeded by
the step's name alone (``Step.setups``: ``peer-study1``, ``peer-held-out-2`` …), so every learner
meets the same placements by construction; a learner's own generator by
``learner-<learner>-<step>``, so that none draws the robot's sensor noise.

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
from typing import Any, ClassVar

import numpy as np

from expnet.core.errors import ExpnetError
from expnet.core.goals import Goal, goal_box
from expnet.core.params import Params
from expnet.core.seeds import generators
from expnet.peers.her import HAPTIC as BEAM
from expnet.peers.her import Target
from expnet.robot.agent import Agent
from expnet.robot.wander import Wander
from expnet.studies.bounds import bound
from expnet.studies.criterion import CUT_OFF as RUN_CUT_OFF
from expnet.studies.criterion import FAILED, Criterion
from expnet.studies.criterion import REACHED as RUN_REACHED
from expnet.studies.policies import Make, Motor, Policy, PolicyController, perceiving
from expnet.studies.protocol import arena_trial, frames_for, run_to_goal
from expnet.studies.setup import Budget, Limits, Setup
from expnet.studies.study1 import GOAL as HAPTIC
from expnet.studies.study2 import GOAL_BOX
from expnet.studies.study3 import GOAL as UNDETECTED
from expnet.studies.study3 import run_trial

# (x, y, half) px: far right, the middle, near left. The near-left box is (90, 145), not (90, 190):
# there the object would have to stand inside the left paddle (the rows below ~160 left of x ~105
# are the paddle's: no placement clear of the robot puts the blob there); (90, 145) is the lowest
# row of that column that the object can reach, the paddles clear (analyses/held_out.py).
HELD_OUT = ((270.0, 80.0, 15.0), (160.0, 130.0, 15.0), (90.0, 145.0, 15.0))

Data = dict[str, Any]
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
        policy_trial(seed, f"{STEPS['study 3'].setup}-train-{trials}", params, duration, policy)
        spent, trials = spent + duration, trials + 1
        if advance:
            advance(duration)
    return {"robot_s": spent, "trials": trials}


def arena(seed: int, params: Params, budget: PeerBudget, steer: Callable[[str], Data],
          advance: Advance | None = None) -> Data:  # fmt: skip
    """``trials`` trials steered by ``steer(name)`` beside the wander alone on the same poses."""
    mine, wander = [], []
    for k in range(budget.trials):
        name = f"{STEPS['study 3'].setup}-{k}"
        mine.append(steer(name))
        wander.append(run_trial(seed, name, params, budget.duration_s, None))
        if advance:
            advance(2 * budget.duration_s)
    seen = sum(t["time_in_view_s"] for t in mine)
    alone = sum(t["time_in_view_s"] for t in wander)
    return {"trials": mine, "wander": wander, "ratio": seen / alone if alone else None}


# -- the protocol: one table of steps ------------------------------------------------------------

LEARN, ZERO_SHOT, ARENA = "learn", "zero-shot", "arena"
FROZEN, LEARNING = "frozen", "learning"
TARGETS: dict[str, list[tuple[Goal, Target]]] = {  # each goal as a predicate and as a learner's target
    "study1": [(HAPTIC, BEAM)],
    "study2": [(goal_box(*GOAL_BOX), GOAL_BOX)],
    "held-out": [(goal_box(*box), box) for box in HELD_OUT],
    "study3": [(UNDETECTED, BEAM)],
}


@dataclass(frozen=True)
class Step:
    """One step of the protocol: what it does (``kind``), its goal (a key of ``TARGETS``), the
    step whose carry it starts from (``start``; ``None``: from nothing), for a zero-shot step how it
    is read (``FROZEN`` or ``LEARNING``), and the budget field of its robot hours (``hours``)."""

    name: str
    kind: str
    goal: str
    start: str | None = None
    reading: str | None = None
    hours: str = "later_hours"

    def __post_init__(self) -> None:
        if self.goal not in TARGETS:
            raise ExpnetError(f"step {self.name!r}: goal {self.goal!r} is not one of {', '.join(TARGETS)}")

    @property
    def slug(self) -> str:
        """The step's name in set-up and generator names (a zero-shot step's two readings share
        it): ``study2-fresh``."""
        base = self.name.removesuffix(f", {self.reading}") if self.reading else self.name
        return base.replace(", ", "-").replace(" ", "")

    @property
    def setup(self) -> str:
        """The set-ups' name, from the step alone: ``peer-study2-fresh``."""
        return f"peer-{self.slug}"

    @property
    def learning(self) -> bool:
        return self.reading != FROZEN

    def targets(self) -> list[tuple[Goal, Target, str]]:
        """Its goals, each as a predicate, as a goal-conditioned learner's target, and with the
        name of its set-ups (``peer-held-out-0`` … where the step has several)."""
        goals = TARGETS[self.goal]
        if len(goals) == 1:
            return [(goal, target, self.setup) for goal, target in goals]
        return [(goal, target, f"{self.setup}-{k}") for k, (goal, target) in enumerate(goals)]

    def seconds(self, budget: PeerBudget) -> float:
        """The robot time this step may learn for (study 1's ``hours``, the others' ``later_hours``)."""
        return float(getattr(budget, self.hours)) * 3600.0


STEPS = {
    step.name: step
    for step in (
        Step("study 1", LEARN, "study1", hours="hours"),
        Step("study 2", LEARN, "study2", start="study 1"),
        Step("study 2, fresh", LEARN, "study2"),
        Step("study 2, zero-shot, frozen", ZERO_SHOT, "study2", start="study 1", reading=FROZEN),
        Step("study 2, zero-shot, learning", ZERO_SHOT, "study2", start="study 1", reading=LEARNING),
        Step("held-out, frozen", ZERO_SHOT, "held-out", start="study 1", reading=FROZEN),
        Step("held-out, learning", ZERO_SHOT, "held-out", start="study 1", reading=LEARNING),
        Step("study 3", ARENA, "study3", start="study 2"),
    )
}
PARTS = STEPS  # the name peers.json's parts go by


@dataclass(frozen=True)
class Context:
    """What every step of one seed's run shares."""

    seed: int
    params: Params
    budget: PeerBudget
    bounds: Mapping[str, float]

    @property
    def actions(self) -> list[Motor]:
        return [(float(v), float(w)) for v, w in self.params.actions]

    def rng(self, method: str, step: Step) -> np.random.Generator:
        """A learner's own generator for a step: ``learner-…``, never a set-up's (``peer-…``)."""
        return generators(self.seed, f"learner-{method}-{step.slug}", 1)[0]


def bounds_for(seed: int, params: Params) -> dict[str, float]:
    """The hand-written controller's mean time per run on studies 1 and 2 (the criterion's bound)."""
    return {
        study: float(bound(seed, study, params, Budget())["mean_time_s"]) for study in ("study1", "study2")
    }

"""The EN and the learners people would use instead, through one protocol in robot time.

Every learner meets the same robot, experimenter, placements and arena poses (each part's set-up is
seeded by the part's name alone, ``peer-…``; a learner's own generators by ``learner-…`` names, so
that none draws the robot's sensor noise), Table 3's four actions at 10 Hz and the same goals:

1. **study 1**: study 1's goal (the beam) from nothing, until ``hours`` of robot time are spent or
   the criterion has held for ``hold`` consecutive runs. The criterion
   (``expnet.studies.criterion``): 5 consecutive runs, each reaching the goal, averaging within
   1.5 × the bound the hand-written controller sets on the same seed (``expnet.studies.bounds``);
   a run the budget cut off is no evidence and counts for nothing.
2. **study 2**: study 2's box, to the same criterion against study 2's bound, from what study 1
   left (the EN's network, DQN's and the goal-conditioned DQN's weights, the tables), and, for the
   EN, DQN and the tables, also from nothing (**study 2, fresh**). The goal-conditioned DQN first
   tries the box **zero-shot** (greedy, nothing learned).
3. **held-out**: three boxes nobody trained on (``HELD_OUT``), zero-shot, for the EN (each run from
   its study-1 network) and the goal-conditioned DQN (greedy): ``zero_shot_runs`` runs a box, a run
   a success when it reaches the box within ``zero_shot_limit_s``.
4. **study 3**: the arena, goal "not detected": each learner's policy steers the wander while the
   object is in view. DQN trains a network for that goal, the tables go on from study 2's, each in
   arena trials for ``hours`` of robot time; the EN uses its network after study 2 and grounds on
   as it goes, from trial to trial (§3.3.3), as in ``expnet reproduce``. Then ``trials`` trials of ``duration_s``, greedy, against the wander alone on the same
   poses: the ratio of their times with the object in view.

A part returns its section of ``peers.json`` and what later parts start from (its *carry*: a
network as a file dictionary, weights, a table), both JSON data, so a part depends only on its
inputs, and a run killed between parts resumes with the same results.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol

import numpy as np

from expnet.baselines.dyna import DynaQ
from expnet.baselines.qlearning import QLearner, discretise
from expnet.core.errors import ExpnetError
from expnet.core.goals import Goal, goal_box
from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params
from expnet.core.seeds import generators
from expnet.io.network_file import network_from_dict, network_to_dict
from expnet.peers.dqn import CUT_OFF, LOST, REACHED, DQNLearner, observation
from expnet.peers.her import HAPTIC as BEAM
from expnet.peers.her import GoalDQN, Target
from expnet.robot.agent import Agent, Perceived
from expnet.robot.control import Command, Controller, EnController
from expnet.robot.wander import Wander
from expnet.studies.baseline import learner_for
from expnet.studies.bounds import bound
from expnet.studies.criterion import CUT_OFF as RUN_CUT_OFF
from expnet.studies.criterion import FAILED, Criterion
from expnet.studies.criterion import REACHED as RUN_REACHED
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
BLANK = {"detected": False, "x": 0.0, "y": 0.0, "haptic": False}
DQN_SETTINGS = "skrl's DQN (JAX): 2×64 ReLU, batch 64, lr 1e-3, discount 0.99, an update every 4 frames"

Data = dict[str, Any]
Motor = tuple[float, float]
Advance = Callable[[float], None]  # told the robot seconds of each run or trial as it ends


@dataclass(frozen=True)
class PeerBudget(Limits):
    """How much robot time each part may spend, and the evaluations' sizes."""

    LABEL: ClassVar[str] = "peer budget"
    INTEGERS: ClassVar[tuple[str, ...]] = ("hold", "zero_shot_runs", "trials")

    hours: float = 1.0
    hold: int = 20
    run_limit_s: float = Budget.run_limit_s
    zero_shot_runs: int = 5
    zero_shot_limit_s: float = 120.0
    trials: int = 3
    duration_s: float = 300.0

    @property
    def seconds(self) -> float:
        return self.hours * 3600.0

    @property
    def criterion(self) -> Criterion:
        """The criterion this budget stops a part by: 5 runs within 1.5× the bound, held ``hold``."""
        return Criterion(hold=self.hold)

    @classmethod
    def quick(cls) -> PeerBudget:
        """A smoke test: two robot minutes a part, small evaluations."""
        return cls(hours=2 / 60, hold=2, run_limit_s=60.0, zero_shot_runs=1, zero_shot_limit_s=30.0,
                   trials=1, duration_s=30.0)  # fmt: skip


# -- policies: what each learner does with a sensation ------------------------------------------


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

    def __init__(
        self, learner: GoalDQN, goal: Target, actions: list[Motor], *, learning: bool = True
    ) -> None:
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
                self.learner.end(None, None, outcome)
            else:
                self.learner.end(observation(sensation), _achieved(sensation), outcome)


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


# -- the protocol's pieces ----------------------------------------------------------------------


Make = Callable[[Setup], tuple[Agent, Controller]]


def perceiving(setup: Setup, params: Params) -> Agent:
    """An agent for its perception only: its network is grown but never consulted."""
    return setup.agent(ExperienceNetwork.pioneer(params), None)


def with_policy(policy: Policy, goal: Goal, params: Params) -> Make:
    return lambda setup: (perceiving(setup, params), PolicyController(policy, goal))


def learn(
    seed: int,
    name: str,
    make: Make,
    target: Goal,
    params: Params,
    budget: PeerBudget,
    bound_s: float,
    advance: Advance | None = None,
) -> tuple[Data, Agent]:
    """Runs to ``target`` until the budget's frames are spent or the criterion (``budget.criterion``)
    has held for ``hold`` consecutive runs: each run's time, its outcome (reached; failed at the
    run's time limit; cut off by the budget) and the robot time spent when it ended; the robot time
    at which the streak that held began (``None``: none held). Robot time is counted in whole
    frames. Also the agent (the EN's holds its network)."""
    setup = Setup(seed, name, params)
    agent, controller = make(setup)
    place = setup.placer(target)
    limit, total = frames_for(budget.run_limit_s, params), frames_for(budget.seconds, params)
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
    seed: int, name: str, make: Make, box: tuple[float, float, float], params: Params,
    budget: PeerBudget, advance: Advance | None = None,
) -> Data:  # fmt: skip
    """``zero_shot_runs`` runs to ``box``, each from ``make`` afresh (nothing carried between
    runs), each cut off at ``zero_shot_limit_s``."""
    setup = Setup(seed, name, params)
    target = goal_box(*box)
    place = setup.placer(target)
    runs = []
    for _ in range(budget.zero_shot_runs):
        agent, controller = make(setup)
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
    """Arena trials with ``policy`` learning, until the budget's robot time is spent."""
    spent, trials = 0.0, 0
    while spent < budget.seconds:
        duration = min(budget.duration_s, budget.seconds - spent)
        policy_trial(seed, f"peer-study3-train-{trials}", params, duration, policy)
        spent, trials = spent + duration, trials + 1
        if advance:
            advance(duration)
    return {"robot_s": spent, "trials": trials}


def arena(seed: int, params: Params, budget: PeerBudget, steer: Callable[[str], Data],
          advance: Advance | None = None) -> Data:  # fmt: skip
    """``trials`` trials steered by ``steer(name)`` beside the wander alone on the same poses."""
    mine, wander = [], []
    for k in range(budget.trials):
        name = f"peer-study3-{k}"
        mine.append(steer(name))
        wander.append(run_trial(seed, name, params, budget.duration_s, None))
        if advance:
            advance(2 * budget.duration_s)
    seen = sum(t["time_in_view_s"] for t in mine)
    alone = sum(t["time_in_view_s"] for t in wander)
    return {"trials": mine, "wander": wander, "ratio": seen / alone if alone else None}


# -- each learner's parts -----------------------------------------------------------------------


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

    def frames(self) -> int:
        return frames_for(self.budget.seconds, self.params)


PartFn = Callable[[Context, Mapping[str, Any], Advance | None], tuple[Data, Data]]


@dataclass(frozen=True)
class Part:
    """One part of a learner's run: ``run(context, carry, advance)`` gives (section, carry), where
    ``carry`` holds the carries of the parts named in ``after``."""

    name: str
    run: PartFn
    after: tuple[str, ...] = ()


BOX = goal_box(*GOAL_BOX)


def _en_make(network: Data | None, goal: Goal, params: Params) -> Make:
    def make(setup: Setup) -> tuple[Agent, Controller]:
        net = ExperienceNetwork.pioneer(params) if network is None else network_from_dict(network)
        agent = setup.agent(net, goal)
        return agent, EnController(agent, goal)

    return make


def _en_learn(c: Context, name: str, network: Data | None, goal: Goal, study: str,
              advance: Advance | None) -> tuple[Data, Data]:  # fmt: skip
    section, agent = learn(c.seed, name, _en_make(network, goal, c.params), goal, c.params, c.budget,
                           c.bounds[study], advance)  # fmt: skip
    section["experiences"], section["links"] = agent.network.n_experiences, agent.network.n_links
    return section, {"network": network_to_dict(agent.network)}


def _en_parts() -> list[Part]:
    def study1(c: Context, carry: Mapping[str, Any], advance: Advance | None) -> tuple[Data, Data]:
        return _en_learn(c, "peer-study1", None, HAPTIC, "study1", advance)

    def study2(c: Context, carry: Mapping[str, Any], advance: Advance | None) -> tuple[Data, Data]:
        return _en_learn(c, "peer-study2", carry["study 1"]["network"], BOX, "study2", advance)

    def fresh(c: Context, carry: Mapping[str, Any], advance: Advance | None) -> tuple[Data, Data]:
        return _en_learn(c, "peer-study2-fresh", None, BOX, "study2", advance)[0], {}

    def held_out(c: Context, carry: Mapping[str, Any], advance: Advance | None) -> tuple[Data, Data]:
        network = carry["study 1"]["network"]
        boxes = [
            zero_shot(
                c.seed,
                f"peer-held-out-{k}",
                _en_make(network, goal_box(*box), c.params),
                box,
                c.params,
                c.budget,
                advance,
            )
            for k, box in enumerate(HELD_OUT)
        ]
        return {"boxes": boxes}, {}

    def study3(c: Context, carry: Mapping[str, Any], advance: Advance | None) -> tuple[Data, Data]:
        network = network_from_dict(carry["study 2"]["network"])  # grounded on from trial to trial

        def steer(name: str) -> Data:
            return run_trial(c.seed, name, c.params, c.budget.duration_s, network)

        return arena(c.seed, c.params, c.budget, steer, advance), {}

    return [
        Part("study 1", study1), Part("study 2", study2, ("study 1",)), Part("study 2, fresh", fresh),
        Part("held-out", held_out, ("study 1",)), Part("study 3", study3, ("study 2",)),
    ]  # fmt: skip


def dqn_learner(c: Context, name: str, weights: Data | None = None, *, goal_conditioned: bool = False,
         **settings: Any) -> Any:  # fmt: skip
    """A fresh learner seeded by ``name``, starting from ``weights`` (then ε starts at its floor:
    fine-tuning exploits what it was given)."""
    rng = generators(c.seed, f"learner-{name}", 1)[0]  # its own stream, never a set-up's (``peer-…``)
    if weights is not None:
        settings["initial_epsilon"] = settings.get("final_epsilon", 0.05)
    seed = int(rng.integers(2**31))
    settings.setdefault("failure_frames", c.params.failure_time)  # the EN's F, and the tables': one Params
    if goal_conditioned:
        learner: Any = GoalDQN(
            len(c.actions), rng, seed, budget_frames=c.frames(), half=GOAL_BOX[2], **settings
        )
        if weights is not None:
            learner.dqn.load(weights)
        return learner
    learner = DQNLearner(len(c.actions), rng, seed, budget_frames=c.frames(), **settings)
    if weights is not None:
        learner.load(weights)
    return learner


def _dqn_parts() -> list[Part]:
    def run(c: Context, name: str, goal: Goal, study: str, weights: Data | None,
            advance: Advance | None) -> tuple[Data, Data]:  # fmt: skip
        learner = dqn_learner(c, name, weights)
        section, _ = learn(c.seed, f"peer-{name}", with_policy(DQNPolicy(learner, c.actions), goal, c.params),
                           goal, c.params, c.budget, c.bounds[study], advance)  # fmt: skip
        return section, {"weights": learner.weights()}

    def study1(c: Context, carry: Mapping[str, Any], advance: Advance | None) -> tuple[Data, Data]:
        return run(c, "study1", HAPTIC, "study1", None, advance)

    def study2(c: Context, carry: Mapping[str, Any], advance: Advance | None) -> tuple[Data, Data]:
        return run(c, "study2", BOX, "study2", carry["study 1"]["weights"], advance)[0], {}

    def fresh(c: Context, carry: Mapping[str, Any], advance: Advance | None) -> tuple[Data, Data]:
        return run(c, "study2-fresh", BOX, "study2", None, advance)[0], {}

    def study3(c: Context, carry: Mapping[str, Any], advance: Advance | None) -> tuple[Data, Data]:
        learner = dqn_learner(c, "study3")
        training = train_in_arena(c.seed, c.params, c.budget, DQNPolicy(learner, c.actions), advance)
        greedy = DQNPolicy(learner, c.actions, learning=False)

        def steer(name: str) -> Data:
            return policy_trial(c.seed, name, c.params, c.budget.duration_s, greedy)

        return {"training": training, **arena(c.seed, c.params, c.budget, steer, advance)}, {}

    return [
        Part("study 1", study1), Part("study 2", study2, ("study 1",)), Part("study 2, fresh", fresh),
        Part("study 3", study3),
    ]  # fmt: skip


def _gcdqn_parts() -> list[Part]:
    def study1(c: Context, carry: Mapping[str, Any], advance: Advance | None) -> tuple[Data, Data]:
        learner = dqn_learner(c, "gc-study1", goal_conditioned=True)
        policy = GoalPolicy(learner, BEAM, c.actions)
        section, _ = learn(c.seed, "peer-study1", with_policy(policy, HAPTIC, c.params), HAPTIC, c.params,
                           c.budget, c.bounds["study1"], advance)  # fmt: skip
        return section, {"weights": learner.dqn.weights()}

    def greedy(c: Context, weights: Data, box: tuple[float, float, float]) -> Make:
        learner = dqn_learner(c, "gc-greedy", weights, goal_conditioned=True)
        return with_policy(GoalPolicy(learner, box, c.actions, learning=False), goal_box(*box), c.params)

    def zero(c: Context, carry: Mapping[str, Any], advance: Advance | None) -> tuple[Data, Data]:
        weights = carry["study 1"]["weights"]
        return zero_shot(c.seed, "peer-study2-zero-shot", greedy(c, weights, GOAL_BOX), GOAL_BOX, c.params,
                         c.budget, advance), {}  # fmt: skip

    def study2(c: Context, carry: Mapping[str, Any], advance: Advance | None) -> tuple[Data, Data]:
        learner = dqn_learner(c, "gc-study2", carry["study 1"]["weights"], goal_conditioned=True)
        policy = GoalPolicy(learner, GOAL_BOX, c.actions)
        section, _ = learn(c.seed, "peer-study2", with_policy(policy, BOX, c.params), BOX, c.params,
                           c.budget, c.bounds["study2"], advance)  # fmt: skip
        return section, {}

    def held_out(c: Context, carry: Mapping[str, Any], advance: Advance | None) -> tuple[Data, Data]:
        weights = carry["study 1"]["weights"]
        boxes = [
            zero_shot(c.seed, f"peer-held-out-{k}", greedy(c, weights, box), box, c.params, c.budget, advance)
            for k, box in enumerate(HELD_OUT)
        ]
        return {"boxes": boxes}, {}

    return [
        Part("study 1", study1), Part("study 2, zero-shot", zero, ("study 1",)),
        Part("study 2", study2, ("study 1",)), Part("held-out", held_out, ("study 1",)),
    ]  # fmt: skip


def _table(c: Context, name: str, kind: str, table: Data | None) -> QLearner:
    learner = learner_for(c.seed, f"learner-{kind}-{name}", c.params, kind)  # not a set-up's stream
    if table is not None:
        set_table(learner, table)
    return learner


def get_table(learner: QLearner) -> Data:
    """A tabular learner's values (and Dyna's model) as JSON data."""
    data: Data = {"q": learner.q.tolist()}
    if isinstance(learner, DynaQ):
        data["model"] = [
            [s, a, [[r, nxt, n] for (r, nxt), n in learner.model[(s, a)].items()]] for s, a in learner._pairs
        ]
    return data


def set_table(learner: QLearner, data: Mapping[str, Any]) -> None:
    """Restore ``get_table`` into a fresh learner of the same kind."""
    learner.q = np.array(data["q"], dtype=float).reshape(learner.q.shape)
    if isinstance(learner, DynaQ):
        learner.model, learner._pairs = {}, []
        for s, a, outcomes in data["model"]:
            learner._pairs.append((int(s), int(a)))
            learner.model[(int(s), int(a))] = {
                (float(r), None if nxt is None else int(nxt)): int(n) for r, nxt, n in outcomes
            }


def _table_parts(kind: str) -> list[Part]:
    def run(c: Context, name: str, goal: Goal, study: str, table: Data | None,
            advance: Advance | None) -> tuple[Data, Data]:  # fmt: skip
        learner = _table(c, name, kind, table)
        make = with_policy(TablePolicy(learner, c.params.q_cell_px), goal, c.params)
        section, _ = learn(c.seed, f"peer-{name}", make, goal, c.params, c.budget, c.bounds[study], advance)
        return section, {"table": get_table(learner)}

    def study1(c: Context, carry: Mapping[str, Any], advance: Advance | None) -> tuple[Data, Data]:
        return run(c, "study1", HAPTIC, "study1", None, advance)

    def study2(c: Context, carry: Mapping[str, Any], advance: Advance | None) -> tuple[Data, Data]:
        return run(c, "study2", BOX, "study2", carry["study 1"]["table"], advance)

    def fresh(c: Context, carry: Mapping[str, Any], advance: Advance | None) -> tuple[Data, Data]:
        return run(c, "study2-fresh", BOX, "study2", None, advance)[0], {}

    def study3(c: Context, carry: Mapping[str, Any], advance: Advance | None) -> tuple[Data, Data]:
        learner = _table(c, "study3", kind, carry["study 2"]["table"])
        policy = TablePolicy(learner, c.params.q_cell_px)
        training = train_in_arena(c.seed, c.params, c.budget, policy, advance)
        greedy = TablePolicy(learner, c.params.q_cell_px, learning=False)

        def steer(name: str) -> Data:
            return policy_trial(c.seed, name, c.params, c.budget.duration_s, greedy)

        return {"training": training, **arena(c.seed, c.params, c.budget, steer, advance)}, {}

    return [
        Part("study 1", study1), Part("study 2", study2, ("study 1",)), Part("study 2, fresh", fresh),
        Part("study 3", study3, ("study 2",)),
    ]  # fmt: skip


def parts(method: str) -> list[Part]:
    """A learner's parts, in an order in which each follows the parts it starts from."""
    if method == "en":
        return _en_parts()
    if method == "dqn":
        return _dqn_parts()
    if method == "gcdqn":
        return _gcdqn_parts()
    if method in ("dyna", "q"):
        return _table_parts(method)
    raise ExpnetError(f"peer method {method!r}: one of {', '.join(METHODS)}")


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
        if part.name == "held-out":
            total += len(HELD_OUT) * zero
        elif part.name == "study 2, zero-shot":
            total += zero
        elif part.name == "study 3":
            trained = 0.0 if method == "en" else budget.seconds
            total += trained + 2 * budget.trials * budget.duration_s
        else:
            total += budget.seconds + budget.run_limit_s  # a run in progress ends past the budget
    return total


def bounds_for(seed: int, params: Params) -> dict[str, float]:
    """The hand-written controller's mean time per run on studies 1 and 2 (the criterion's bound)."""
    return {
        study: float(bound(seed, study, params, Budget())["mean_time_s"]) for study in ("study1", "study2")
    }

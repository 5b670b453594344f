"""Two objects, one network: the paper's future work (§6) as a study of our own.

The open floor holds the blue marker, which fits between the paddles and slides, and a red drum,
0.30 m across, too wide for the gripper, which the paddles' tips can only push
(``sim/assets/drum.xml``). The robot senses each hue's largest blob and the break-beam: 2 × 3 + 1
elements, a ``SensorSpec`` of Table 4's variances (``specs``); nothing in the core changes.

- **Learning**: study 1's goal (the break-beam, which only the marker can break) with both objects
  in the scene, from an empty network; beside it, study 1 itself (one object, the same seed and
  budget), for the network's growth with one object against two.
- **Transfer**: three goals the network was never given, each run from a copy of the learned
  network (pre-grounded) and from an empty one (fresh), with no new learning rule (``GOALS``).

The experimenter places both objects in view (``Experimenter.place_objects``) at the start of every
run, and again whenever the goal's object leaves the view. A run entry is study 1's.

- **Against the peers** (``run_gcdqn``, optional): the goal-conditioned DQN with hindsight, its goals
  target sensations and masks (``expnet.peers.masked``), learning the gripper goal in the same
  set-up for ``PeerArm.learn_hours`` of robot time, then on each new goal zero-shot (greedy) and
  fine-tuned, in the pre-grounded EN's set-ups (the same placements).
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from expnet.core.errors import ExpnetError
from expnet.core.goals import Columns, Goal, goal
from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params
from expnet.core.spec import Continuous, SensorSpec, pioneer_specs
from expnet.io.files import read_json, write_atomic
from expnet.io.network_file import network_from_dict, network_to_dict
from expnet.robot.control import EnController
from expnet.robot.perception import BlobDetector, Vision
from expnet.sim.experimenter import GRIPPER_REACH
from expnet.studies.diagnostics import diagnostics
from expnet.studies.protocol import RunRecord, run_dict, runs_to_goal
from expnet.studies.setup import Budget, Progress, Setup
from expnet.studies.study1 import run_study1

SCENE = "two_objects"
BLUE, RED = "blue", "red"  # the hues' names: the marker's, the drum's (in World.objects' order)
RED_HUE = 2.0  # degrees: drum.xml's rgb (217, 38, 31)
DRUM_RADIUS = 0.15  # m (drum.xml)
OPENING_HALF = 0.10  # m: the paddles' inner faces (pioneer.xml)
TOUCH_GAP_M = 0.02  # the drum this near the paddles' tips counts as touching: 2 frames at 100 mm/s
MIDDLE = (160.0, 120.0, 15.0)  # the middle of the 320 × 240 image, ± study 2's half-width


def vision(params: Params) -> Vision:
    """The two hues: the marker's (Table 4's) and the drum's, with Table 4's other settings."""
    blue = BlobDetector.from_params(params)
    return Vision(((BLUE, blue), (RED, dataclasses.replace(blue, hue=RED_HUE))))


def sensor_spec(params: Params) -> SensorSpec:
    """Each hue's (detected, x, y), x and y gated by detected, with Table 4's position variance;
    and the break-beam."""
    v = params.position_variance
    return SensorSpec(
        flags=(f"{BLUE}_detected", f"{RED}_detected", "haptic"),
        continuous=tuple(
            Continuous(f"{hue}_{axis}", v, gate=f"{hue}_detected") for hue in (BLUE, RED) for axis in "xy"
        ),
    )


def empty_network(params: Params) -> ExperienceNetwork:
    """An empty network over the two objects' senses (the Pioneer's links, Table 2)."""
    return ExperienceNetwork(sensor_spec(params), pioneer_specs(params)[1], params)


@cache
def touch_y(params: Params) -> float:
    """The red blob's centroid row (px), without noise, with the drum straight ahead ``TOUCH_GAP_M``
    short of touching both paddles' tips: its centre then lies √(r² − 0.10²) beyond the tips (it
    reaches between them) and 2 cm more. The nearer the drum, the lower its blob, so the robot
    touches the drum's face when its blob is at least this low in the image."""
    from expnet.sim.camera import make_renderer
    from expnet.sim.world import World

    world = World(SCENE, control_hz=params.frame_rate_hz)
    camera = make_renderer(world, noise=0.0)
    world.reset(marker=(-3.0, 0.0))  # behind the robot, out of view
    ahead = GRIPPER_REACH + math.sqrt(DRUM_RADIUS**2 - OPENING_HALF**2) + TOUCH_GAP_M
    world.place_object_relative("drum", ahead, 0.0)
    blob = vision(params).detector(RED).detect(camera.render())
    return float(blob.y)


def _goal(
    description: str,
    elements: tuple[str, ...],
    test: Callable[[Mapping[str, Any]], bool],
    mask: Callable[[Columns], Any],
) -> Goal:
    """A goal whose vectorised form compares gated-off values (NaN) as false, quietly."""

    def quiet(columns: Columns) -> Any:
        with np.errstate(invalid="ignore"):
            return np.asarray(mask(columns), dtype=bool)

    return Goal(test, description, quiet, elements)


@dataclass(frozen=True)
class Task:
    """A goal of the study: its predicate and the flag that says its object is in view."""

    name: str
    goal: Goal
    watch: str


def learning_task() -> Task:
    """Study 1's goal with both objects in the scene: the break-beam (only the marker breaks it)."""
    return Task("learn", goal(haptic=True), f"{BLUE}_detected")


def transfer_tasks(params: Params) -> tuple[Task, ...]:
    """The three goals the network was never trained on.

    - ``red-touched``: the drum at the paddles' tips (its blob at least ``touch_y`` low);
    - ``blue-alone``: the marker in the gripper with the drum out of view;
    - ``blue-middle-red-left``: the marker in the middle of the image (``MIDDLE``) with the drum in
      view to its left.
    """
    y = touch_y(params)
    bd, bx, by, rd, rx, ry = (f"{h}_{k}" for h in (BLUE, RED) for k in ("detected", "x", "y"))
    cx, cy, half = MIDDLE
    touched = _goal(
        f"{rd} and {ry} >= {y:.1f}", (rd, ry),
        lambda f: bool(f[rd]) and f[ry] >= y,
        lambda c: c[rd] & (c[ry] >= y),
    )  # fmt: skip
    alone = _goal(
        f"haptic and not {rd}", ("haptic", rd),
        lambda f: bool(f["haptic"]) and not f[rd],
        lambda c: c["haptic"] & ~c[rd],
    )  # fmt: skip
    middle = _goal(
        f"{bd}, {bx}={cx:g}±{half:g}, {by}={cy:g}±{half:g}, {rd} and {rx} < {bx}", (bd, bx, by, rd, rx),
        lambda f: bool(f[bd]) and abs(f[bx] - cx) <= half and abs(f[by] - cy) <= half
        and bool(f[rd]) and f[rx] < f[bx],
        lambda c: c[bd] & (np.abs(c[bx] - cx) <= half) & (np.abs(c[by] - cy) <= half) & c[rd] & (c[rx] < c[bx]),
    )  # fmt: skip
    return (
        Task("red-touched", touched, rd),
        Task("blue-alone", alone, bd),
        Task("blue-middle-red-left", middle, bd),
    )


def separation(network: ExperienceNetwork) -> dict[str, Any]:
    """Whether Eq. 1's threshold still tells the network's experiences apart.

    ``close_pairs``: pairs of experiences with the same flags whose Eq. 1 score (the prior times
    the Gaussians of their continuous elements) reaches E_t, so that a sensation at one would be
    recognised as the other (consolidation can bring two means this close); ``flag_sets``: the
    flag combinations the experiences hold, each with its count."""
    p, spec = network.params, network.sensor
    columns = network.columns()
    flags = np.column_stack([columns[f] for f in spec.flags]) if network.n_experiences else np.zeros((0, 0))
    values = np.column_stack([columns[c.name] for c in spec.continuous]) if network.n_experiences else flags
    close = 0
    sets: dict[str, int] = {}
    for key in sorted({tuple(row) for row in flags.tolist()}):
        rows = np.flatnonzero((flags == key).all(axis=1))
        label = ",".join(f for f, on in zip(spec.flags, key, strict=True) if on) or "none"
        sets[label] = len(rows)
        x = values[rows]
        d = np.nan_to_num(x[:, None, :] - x[None, :, :]) ** 2 / spec.variances  # gated-off: 0
        score = p.experience_prior * np.exp(-d.sum(axis=2))
        close += int(np.triu(score >= p.experience_threshold, k=1).sum())
    return {
        "experiences": network.n_experiences,
        "links": network.n_links,
        "close_pairs": close,
        "flag_sets": sets,
    }


def run_goal(
    setup: Setup, network: ExperienceNetwork, task: Task, budget: Budget, progress: Progress | None
) -> dict[str, Any]:
    """``budget.runs`` runs to ``task``'s goal in ``setup``, grounding ``network`` (changed in
    place); returns ``{"runs", "diagnostics"}``."""
    agent = setup.agent(network, task.goal)
    hz = setup.params.frame_rate_hz

    def entry(run: int, record: RunRecord) -> dict[str, Any]:
        return run_dict(run, record, network, hz)

    runs = runs_to_goal(
        setup, agent, EnController(agent, task.goal), task.goal, budget, entry, state=None,
        checkpoint=None, progress=progress, watch=task.watch,
    )  # fmt: skip
    return {"runs": runs, "diagnostics": diagnostics(agent.health, network)}


CHECKPOINT = "checkpoint.json"


class PartFile:
    """The study's checkpoint in ``folder`` (``checkpoint.json``): the parts done, under the seed,
    parameters and budget that made them; written atomically after each part."""

    def __init__(self, folder: Path, seed: int, params: Params, budget: Budget) -> None:
        self.folder, self.path = folder, folder / CHECKPOINT
        self.settings = {"seed": seed, "params": params.to_dict(), "budget": budget.to_dict()}

    def state(self) -> dict[str, Any] | None:
        """The parts done, if the file holds a checkpoint of the same settings (a damaged one, or
        another settings', is started afresh and replaced)."""
        if not self.path.exists():
            return None
        try:
            data = read_json(self.path, ExpnetError, missing="", unreadable="")
        except ExpnetError:
            return None
        if not isinstance(data, dict) or any(data.get(k) != v for k, v in self.settings.items()):
            return None
        return {"parts": data.get("parts", {})}

    def save(self, state: dict[str, Any]) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        write_atomic(self.path, json.dumps({**self.settings, **state}, allow_nan=False))

    def remove(self) -> None:
        self.path.unlink(missing_ok=True)


def part_names(params: Params, peers: PeerArm | None = None) -> list[str]:
    """The study's eight parts, in the order it runs them (``run_two_objects``, ``checkpoint``);
    with ``peers``, the goal-conditioned DQN's ninth."""
    sides = ("pregrounded", "fresh")
    transfer = [f"{t.name}-{side}" for t in transfer_tasks(params) for side in sides]
    return ["learning", "one_object", *transfer, *([] if peers is None else ["gcdqn"])]


def steps(budget: Budget, peers: PeerArm | None = None) -> int:
    """How many times the study reports progress: once per run (the DQN's learning runs, as many
    as its hours take, are not counted in advance)."""
    return budget.runs * (2 + 2 * 3) + (0 if peers is None else 2 * 3 * peers.runs)


def run_two_objects(
    seed: int,
    params: Params,
    budget: Budget,
    *,
    progress: Progress | None = None,
    peers: PeerArm | None = None,
    state: dict[str, Any] | None = None,
    checkpoint: Callable[[dict[str, Any]], None] | None = None,
) -> tuple[dict[str, Any], ExperienceNetwork]:
    """The study; returns (its results.json section, the network learned with both objects). With
    ``peers``, the goal-conditioned DQN too (``run_gcdqn``; section ``gcdqn``).

    The study is eight parts (learning, study 1, each goal's pre-grounded and fresh runs), each
    seeded by its own name and started from data (the learned network's file dictionary), so
    ``checkpoint(state)`` after each part and ``state`` to resume give the same results as one
    uninterrupted run; the parts done are ``state["parts"]``, by name."""
    eyes = vision(params)
    done: dict[str, Any] = dict((state or {}).get("parts", {}))
    if progress:
        progress(sum(len(part["runs"]) for part in done.values() if "runs" in part))

    def part(name: str, compute: Callable[[], dict[str, Any]]) -> dict[str, Any]:
        if name not in done:
            done[name] = compute()
            if checkpoint:
                checkpoint({"parts": done})
        return done[name]

    def setup(name: str) -> Setup:
        return Setup(seed, f"two-objects-{name}", params, scene=SCENE, vision=eyes)

    def learned() -> dict[str, Any]:
        net = empty_network(params)
        out = run_goal(setup(learn.name), net, learn, budget, progress)
        return {**out, "separation": separation(net), "network": network_to_dict(net)}

    def study1() -> dict[str, Any]:
        one, one_net, _ = run_study1(seed, params, budget, progress=progress)
        return {"runs": one["runs"], "separation": separation(one_net)}

    learn = learning_task()
    learning = dict(part("learning", learned))
    net_data = learning.pop("network")
    one = part("one_object", study1)
    transfer = {}
    for task in transfer_tasks(params):

        def pre(task: Task = task) -> dict[str, Any]:
            start = network_from_dict(net_data)
            return run_goal(setup(f"{task.name}-pregrounded"), start, task, budget, progress)

        def fresh(task: Task = task) -> dict[str, Any]:
            return run_goal(setup(f"{task.name}-fresh"), empty_network(params), task, budget, progress)

        transfer[task.name] = {
            "goal": task.goal.description,
            "pregrounded": part(f"{task.name}-pregrounded", pre),
            "fresh": part(f"{task.name}-fresh", fresh),
        }
    net = network_from_dict(net_data)
    section = {
        "objects": {
            BLUE: "marker: cylinder 0.12 m across, fits the gripper",
            RED: "drum: cylinder 0.30 m across, too wide for the gripper",
        },
        "touch_y": touch_y(params),
        "learning": {"goal": learn.goal.description, **learning},
        "one_object": one,
        "transfer": transfer,
    }
    if peers is not None:
        section["gcdqn"] = part("gcdqn", lambda: run_gcdqn(seed, params, peers, progress=progress))
    return section, net


# -- the goal-conditioned DQN on the same goals --------------------------------------------------


class MaskedPolicy:
    """The masked-goal DQN's policy towards ``goal``: ε-greedy and learning, or greedy."""

    def __init__(
        self, learner: Any, goal: Any, actions: list[tuple[float, float]], *, learning: bool
    ) -> None:
        self.learner, self.goal, self.actions, self.learning = learner, goal, actions, learning

    def begin(self) -> None:
        self.learner.begin(self.goal)

    def act(self, sensation: Mapping[str, Any]) -> tuple[float, float]:
        from expnet.peers.masked import encode

        obs = encode(sensation, self.learner.elements)
        return self.actions[self.learner.act(obs) if self.learning else self.learner.greedy(obs, self.goal)]

    def end(self, sensation: Mapping[str, Any] | None, outcome: str) -> None:
        from expnet.peers.masked import encode

        if self.learning:
            self.learner.end(None if sensation is None else encode(sensation, self.learner.elements), outcome)


def targets(params: Params) -> dict[str, Any]:
    """Each goal as the masked-goal DQN is told it (``expnet.peers.masked.target``): the beam; the
    drum at ``touch_y``; the beam with no drum; the marker at the image's middle with the drum in
    view (that it is to the left is not said: the family has no "left of")."""
    from expnet.peers.masked import target

    elements = (*vision(params).elements, "haptic")
    cx, cy, _ = MIDDLE
    return {
        "learn": target(elements, haptic=True),
        "red-touched": target(elements, red_y=touch_y(params)),
        "blue-alone": target(elements, haptic=True, red_detected=False),
        "blue-middle-red-left": target(elements, blue_x=cx, blue_y=cy, red_detected=True),
    }


@dataclass(frozen=True)
class PeerArm:
    """The goal-conditioned DQN's budget: robot hours learning the gripper goal, then each new goal
    ``runs`` runs cut off at ``limit_s``, zero-shot (greedy, frozen) and fine-tuned (learning)."""

    learn_hours: float = 1.0
    runs: int = 10
    limit_s: float = 120.0


def run_gcdqn(
    seed: int, params: Params, arm: PeerArm = PeerArm(), *, progress: Progress | None = None
) -> dict[str, Any]:
    """The goal-conditioned DQN with masked-goal hindsight on the study's goals, in the EN's set-ups
    (the same placements); returns the results.json section ``gcdqn``."""
    from expnet.core.seeds import generators
    from expnet.peers.masked import MaskedGoalDQN
    from expnet.studies.peers import PolicyController
    from expnet.studies.protocol import frames_for, run_to_goal

    eyes, told = vision(params), targets(params)
    elements, actions = (*eyes.elements, "haptic"), list(params.actions)
    hz = params.frame_rate_hz

    def learner(name: str, frames: int, weights: Any = None) -> MaskedGoalDQN:
        rng = generators(seed, f"learner-gcdqn-two-objects-{name}", 1)[0]
        settings: dict[str, Any] = {"failure_frames": params.failure_time}
        if weights is not None:  # fine-tuning: exploit what was learned, update from the first batch
            settings.update(initial_epsilon=0.05, learning_starts=64)
        out = MaskedGoalDQN(
            elements, len(actions), rng, int(rng.integers(2**31)), budget_frames=frames, **settings
        )
        if weights is not None:
            out.dqn.load(weights)
        return out

    def runs(
        task: Task,
        name: str,
        dqn: MaskedGoalDQN,
        learning: bool,
        n: int,
        limit_frames: int,
        total_frames: int,
        tick: bool = True,
    ) -> list[dict[str, Any]]:
        """Up to ``n`` runs to ``task``, each cut off at ``limit_frames``, within ``total_frames``
        of robot time; ``tick``: report each to ``progress``."""
        setup = Setup(seed, f"two-objects-{name}", params, scene=SCENE, vision=eyes)
        agent = setup.agent(empty_network(params), None)  # for its perception only
        controller = PolicyController(
            MaskedPolicy(dqn, told[task.name], actions, learning=learning), task.goal
        )
        out: list[dict[str, Any]] = []
        place, spent = setup.placer(task.goal), 0
        while len(out) < n and spent < total_frames:
            record = run_to_goal(
                agent, controller, place, min(limit_frames, total_frames - spent), watch=task.watch
            )
            spent += record.frames
            out.append({"time_s": record.frames / hz, "reached": record.reached, "robot_s": spent / hz})
            if progress and tick:
                progress(1)
        return out

    learn = learning_task()
    total = frames_for(arm.learn_hours * 3600.0, params)
    dqn = learner("learn", total)
    learned = runs(learn, learn.name, dqn, True, 10**9, frames_for(600.0, params), total, tick=False)
    weights = dqn.dqn.weights()
    limit = frames_for(arm.limit_s, params)
    zero, tuned = {}, {}
    for task in transfer_tasks(params):
        frozen = learner(f"{task.name}-zero-shot", limit)
        frozen.dqn.load(weights)
        zero[task.name] = runs(task, f"{task.name}-pregrounded", frozen, False, arm.runs, limit, 10**12)
        fine = learner(f"{task.name}-fine-tuned", arm.runs * limit, weights)
        tuned[task.name] = runs(task, f"{task.name}-pregrounded", fine, True, arm.runs, limit, 10**12)
    return {
        "budget": dataclasses.asdict(arm),
        "learning": {"runs": learned, "reached": sum(r["reached"] for r in learned)},
        "zero_shot": zero,
        "fine_tuned": tuned,
    }

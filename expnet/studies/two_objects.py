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

- **Against the peers** (``two_objects_dqn.run_gcdqn``, optional): the goal-conditioned DQN with hindsight, its goals
  target sensations and masks (``expnet.peers.masked``), learning the gripper goal in the same
  set-up for ``PeerArm.learn_hours`` of robot time, then on each new goal zero-shot (greedy) and
  fine-tuned, in the pre-grounded EN's set-ups (the same placements).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from functools import cache, partial
from pathlib import Path
from typing import Any

import numpy as np

from expnet.core.goals import Columns, Goal, goal
from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params
from expnet.core.spec import Continuous, SensorSpec, pioneer_specs
from expnet.core.state import FIELDS, StateError
from expnet.io.network_file import network_from_dict, network_to_dict
from expnet.robot.control import EnController
from expnet.robot.perception import BlobDetector, Vision
from expnet.sim.experimenter import GRIPPER_REACH
from expnet.studies.diagnostics import diagnostics
from expnet.studies.engine import Call, Checkpoint, Output, Part, trusted
from expnet.studies.protocol import RunRecord, run_dict, runs_to_goal
from expnet.studies.setup import Budget, Progress, Setup
from expnet.studies.study1 import run_study1
from expnet.studies.workers import Progress as PartProgress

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


@dataclass(frozen=True)
class PeerArm:
    """The goal-conditioned DQN's budget: robot hours learning the gripper goal, then each new goal
    ``runs`` runs cut off at ``limit_s``, zero-shot (greedy, frozen) and fine-tuned (learning)
    (``expnet.studies.two_objects_dqn``)."""

    learn_hours: float = 1.0
    runs: int = 10
    limit_s: float = 120.0


GOALS = ("red-touched", "blue-alone", "blue-middle-red-left")  # transfer_tasks' names, in order
SIDES = ("pregrounded", "fresh")
LEARNING, ONE_OBJECT, GCDQN = "learning", "one_object", "gcdqn"


def _setup(call: Call, name: str) -> Setup:
    return Setup(call.seed, f"two-objects-{name}", call.params, scene=SCENE, vision=vision(call.params))


def _learning(call: Call) -> Output:
    def compute() -> Output:
        net, learn = empty_network(call.params), learning_task()
        out = run_goal(_setup(call, learn.name), net, learn, call.budget, call.progress)
        return {**out, "separation": separation(net), "network": network_to_dict(net)}

    return call.once(compute, _check_learning)


def _check_learning(value: Any, where: str) -> Output:
    FIELDS.keys(value, {"runs", "diagnostics", "separation", "network"}, where)
    network_from_dict(value["network"], where=f"{where}.network")
    return value


def _one_object(call: Call) -> Output:
    def compute() -> Output:
        one, one_net, _ = run_study1(replace(call, state=None, save=None))  # saved whole, by once
        return {"runs": one["runs"], "separation": separation(one_net)}

    return call.once(compute, trusted)


def _transfer(goal: str, side: str, call: Call) -> Output:
    (task,) = (t for t in transfer_tasks(call.params) if t.name == goal)

    def compute() -> Output:
        if side == "fresh":
            start = empty_network(call.params)
        else:
            start = network_from_dict(call.inputs[LEARNING]["network"])
        return run_goal(_setup(call, f"{goal}-{side}"), start, task, call.budget, call.progress)

    return call.once(compute, trusted)


def _gcdqn(arm: PeerArm, call: Call) -> Output:
    from expnet.studies.two_objects_dqn import run_gcdqn

    def check(value: Any, where: str) -> Output:
        if trusted(value, where).get("budget") != dataclasses.asdict(arm):
            raise StateError(
                f"{where}.budget: {value.get('budget')}, but this run's is {dataclasses.asdict(arm)}"
            )
        return value

    return call.once(lambda: run_gcdqn(call.seed, call.params, arm, progress=call.progress), check)


def _line(output: Output) -> str:
    runs = output["runs"] if "runs" in output else output["learning"]["runs"]
    return f"{len(runs)} runs, {sum(r['time_s'] for r in runs):,.0f} s of robot time"


@dataclass(frozen=True)
class TwoObjects:
    """The study's parts under ``budget``: learning, study 1, each goal pre-grounded and fresh, and
    with ``arm`` the goal-conditioned DQN."""

    budget: Budget
    arm: PeerArm | None = None

    def parts(self) -> list[Part]:
        runs = self.budget.runs
        listed = [
            Part(LEARNING, _learning, (), runs, summary=_line),
            Part(ONE_OBJECT, _one_object, (), runs, summary=_line),
        ]
        for name in GOALS:
            for side in SIDES:
                needs = (LEARNING,) if side == "pregrounded" else ()
                listed.append(
                    Part(f"{name}-{side}", partial(_transfer, name, side), needs, runs, summary=_line)
                )
        if self.arm is not None:
            listed.append(
                Part(GCDQN, partial(_gcdqn, self.arm), (), 2 * len(GOALS) * self.arm.runs, summary=_line)
            )
        return listed

    def steps(self) -> int:
        """How many times the study ticks its progress: once per run (the DQN's learning runs,
        as many as its hours take, are not counted in advance)."""
        return sum(p.steps for p in self.parts())

    def section(self, outputs: dict[str, Output], params: Params) -> tuple[dict[str, Any], ExperienceNetwork]:
        """results.json's ``two_objects`` section, and the network learned with both objects."""
        learning = dict(outputs[LEARNING])
        net = network_from_dict(learning.pop("network"))
        tasks = {t.name: t for t in transfer_tasks(params)}
        section = {
            "objects": {
                BLUE: "marker: cylinder 0.12 m across, fits the gripper",
                RED: "drum: cylinder 0.30 m across, too wide for the gripper",
            },
            "touch_y": touch_y(params),
            "learning": {"goal": learning_task().goal.description, **learning},
            "one_object": outputs[ONE_OBJECT],
            "transfer": {
                name: {
                    "goal": tasks[name].goal.description,
                    **{side: outputs[f"{name}-{side}"] for side in SIDES},
                }
                for name in GOALS
            },
        }
        if GCDQN in outputs:
            section[GCDQN] = outputs[GCDQN]
        return section, net


COMMAND, CHECKPOINT = "expnet study two-objects", "checkpoint.json"


def run_two_objects(
    folder: Path, seed: int, params: Params, budget: Budget, *, peers: PeerArm | None = None,
    progress: PartProgress | None = None,
) -> tuple[dict[str, Any], ExperienceNetwork]:  # fmt: skip
    """The study, checkpointed after each part in ``folder/checkpoint.json`` and resumed from it
    when it holds a run of the same seed, parameters and budget (an unfinished run of others is
    refused, not replaced); returns (its results.json section, the network learned with both
    objects). The checkpoint is removed when the study ends."""
    from expnet.studies.workers import run_parts

    study = TwoObjects(budget, peers)
    folder.mkdir(parents=True, exist_ok=True)
    settings = {"seed": seed, "params": params.to_dict(), "budget": budget.to_dict()}
    names = {p.name for p in TwoObjects(budget, PeerArm()).parts()}
    ck = Checkpoint.open(folder / CHECKPOINT, COMMAND, settings, names)
    outputs = run_parts(study, Call(seed, params, budget), ck, progress=progress)
    ck.remove()
    return study.section(outputs, params)

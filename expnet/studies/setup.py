"""What every study sets up: seeded generators, the simulated robot, the experimenter, the agent, and
the loop of runs that checkpoints after every run.

A study's checkpoint state is ``{"runs": [...], "live": {...}}`` plus what the study adds: the runs
done so far and the live state after the last of them (the network, the robot's physics and sensor
generators, the experimenter's and the behaviour's generators and counts). Restored, it continues
bit for bit as the uninterrupted study would have.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar, TypeVar

import numpy as np

from expnet.core.behaviour import Behaviour
from expnet.core.errors import ExpnetError
from expnet.core.goals import Goal
from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params
from expnet.core.seeds import generators
from expnet.core.state import FIELDS, StateError
from expnet.core.validate import is_finite, shorten
from expnet.io.network_file import network_from_dict, network_to_dict
from expnet.robot.agent import Agent
from expnet.robot.observer import Observer
from expnet.robot.perception import Blob, BlobDetector, Vision
from expnet.sim.experimenter import Experimenter, arena_start
from expnet.sim.pioneer import SimPioneer
from expnet.sim.world import MARKER
from expnet.studies.engine import SaveState, State  # a part's checkpoint state, one definition

Progress = Callable[[int], None]


class Limits:
    """What a budget shares: its integer fields (``INTEGERS``, each >= 1) and its other fields
    (numbers > 0) checked when it is made, and its round trip through a checkpoint's dictionary.
    Subclasses are frozen dataclasses; ``LABEL`` names them in errors."""

    __dataclass_fields__: ClassVar[dict[str, Any]]
    LABEL: ClassVar[str]
    INTEGERS: ClassVar[tuple[str, ...]]

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if field.name in self.INTEGERS:
                if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                    raise ExpnetError(
                        f"{self.LABEL}: {field.name} must be an integer >= 1, got {shorten(value)}"
                    )
            elif not is_finite(value) or value <= 0:
                raise ExpnetError(f"{self.LABEL}: {field.name} must be a number > 0, got {shorten(value)}")

    def to_dict(self) -> dict[str, float]:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls: type[L], data: Any, where: str = "budget") -> L:
        FIELDS.keys(data, {f.name for f in dataclasses.fields(cls)}, where)
        try:
            return cls(**data)
        except ExpnetError as err:
            raise StateError(f"{where}: {err}") from None


L = TypeVar("L", bound=Limits)


@dataclass(frozen=True)
class Budget(Limits):
    """How much each study runs: full (the paper's numbers) or quick (a smoke test of the pipeline)."""

    LABEL: ClassVar[str] = "budget"
    INTEGERS: ClassVar[tuple[str, ...]] = ("runs", "random_trials", "trials")

    runs: int = 20
    random_trials: int = 3
    trials: int = 3
    duration_s: float = 300.0
    run_limit_s: float = 600.0

    @classmethod
    def quick(cls) -> Budget:
        return cls(runs=4, random_trials=1, trials=1, duration_s=30.0, run_limit_s=120.0)


class Setup:
    """A simulated Pioneer on the open floor with its experimenter, seeded.

    ``placer(goal)`` gives a function that pauses the robot and puts the object somewhere in view that is not already a goal.
    A scene of several objects needs a ``vision`` of as many hues, in the order of the scene's
    objects (``World.objects``); the experimenter then places them all at once.
    """

    def __init__(
        self,
        seed: int,
        name: str,
        params: Params,
        scene: str = "open_floor",
        observer: Observer | None = None,
        vision: Vision | None = None,
    ) -> None:
        sensor_rng, experimenter_rng, self.behaviour_rng = generators(seed, name, 3)
        self.name, self.params, self.observer = name, params, observer
        self.robot = SimPioneer(scene, rng=sensor_rng, params=params)
        self.detector = BlobDetector.from_params(params)
        self.vision = vision or Vision.of(self.detector)
        self.objects = tuple(self.robot.world.objects)
        if len(self.objects) != len(self.vision.hues):
            raise ExpnetError(
                f"scene {scene!r} has {len(self.objects)} objects but the vision {len(self.vision.hues)} hues"
            )
        self.experimenter = Experimenter(
            self.robot, experimenter_rng, self.detector, distance=(params.place_min_m, params.place_max_m)
        )

    @classmethod
    def arena(
        cls, seed: int, name: str, params: Params, observer: Observer | None = None
    ) -> tuple[Setup, np.random.Generator]:
        """Study 3's arena: the robot at a seeded start pose (``arena_start``), the object at the
        centre; returns the setup and the generator of its wander."""
        setup = cls(seed, name, params, scene="arena", observer=observer)
        pose_rng, wander_rng = generators(seed, name + "-pose", 2)
        setup.robot.reset(robot=arena_start(pose_rng, params), marker=(0.0, 0.0))
        if params.object_anchored:
            setup.robot.world.anchor(MARKER)
        return setup, wander_rng

    def agent(
        self, network: ExperienceNetwork, goal: Goal | None, exploration: str = "least-performed"
    ) -> Agent:
        """An agent grounding ``network`` on this robot, its behaviour towards ``goal`` (§3.2.3)."""
        behaviour = Behaviour(network, goal, self.behaviour_rng, self.params, exploration=exploration)
        return Agent(self.robot, network, behaviour, self.vision)

    def placer(self, goal: Goal) -> Callable[[], object]:
        def reject(*blobs: Blob) -> bool:
            return goal(self.vision.sensation(blobs))

        if len(self.objects) == 1:
            return lambda: self.experimenter.place(reject=reject)
        return lambda: self.experimenter.place_objects(self.objects, self.vision, lambda b: reject(*b))

    def get_state(self, agent: Agent) -> State:
        """Everything that changes during a study (see the module's docstring)."""
        return {
            "network": network_to_dict(agent.network),
            "robot": self.robot.get_state(),
            "experimenter": self.experimenter.get_state(),
            "agent": agent.get_state(),
        }

    def set_state(self, agent: Agent, state: Any, where: str = "live") -> None:
        """Restore a ``get_state`` into this setup and ``agent`` (built on ``network_of(state)``)."""
        FIELDS.keys(state, {"network", "robot", "experimenter", "agent"}, where)
        self.robot.set_state(state["robot"], f"{where}.robot")
        self.experimenter.set_state(state["experimenter"], f"{where}.experimenter")
        agent.set_state(state["agent"], f"{where}.agent")


def network_of(state: State | None, default: ExperienceNetwork) -> ExperienceNetwork:
    """The network of a checkpoint state, or ``default`` when starting afresh."""
    if state is None:
        return default
    live = FIELDS.get(state, "live", "state")
    return network_from_dict(FIELDS.get(live, "network", "live"), where="live.network")


def repeat_runs(
    n: int,
    run_one: Callable[[int], dict[str, Any]],
    setup: Setup,
    agent: Agent,
    *,
    state: State | None,
    check: Callable[[Any, str], dict[str, Any]] | None,
    checkpoint: SaveState | None,
    progress: Progress | None,
    extra: Callable[[], State] = dict,
) -> list[dict[str, Any]]:
    """Runs 1..n of a study (``run_one(k)`` gives run k's entry), resuming after the runs in
    ``state`` (each validated by ``check``); after every run ``checkpoint`` gets the state to save
    (with ``extra()`` merged in)."""
    runs: list[dict[str, Any]] = []
    if state is not None:
        if check is None:
            raise StateError("runs: this study cannot be resumed (it has no check of its runs)")
        done = FIELDS.list(FIELDS.get(state, "runs", "state"), "runs")
        runs = [check(r, f"runs[{k}]") for k, r in enumerate(done)]
        if not 1 <= len(runs) <= n:  # a state is saved after a run, and only during the study
            raise StateError(f"runs: {len(runs)} runs saved, but the study has 1 to {n}")
        for k, r in enumerate(runs):
            if r.get("run", k + 1) != k + 1:
                raise StateError(f"runs[{k}].run: must be {k + 1} (runs are numbered in order)")
        setup.set_state(agent, state["live"])
        if progress and runs:
            progress(len(runs))
    for k in range(len(runs) + 1, n + 1):
        runs.append(run_one(k))
        if checkpoint:
            checkpoint({"runs": runs, "live": setup.get_state(agent), **extra()})
        if progress:
            progress(1)
    return runs

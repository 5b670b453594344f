"""What every study sets up: seeded generators, the simulated robot, the experimenter, a run record."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from expnet.agent import RunRecord
from expnet.params import Params
from expnet.perception import Blob, BlobDetector
from expnet.planning import Goal
from expnet.sim.experimenter import Experimenter
from expnet.sim.pioneer import SimPioneer


@dataclass(frozen=True)
class Budget:
    """How much each study runs: full (the paper's numbers) or quick (a smoke test of the pipeline)."""

    runs: int = 20
    random_trials: int = 3
    trials: int = 3
    duration_s: float = 300.0
    run_limit_s: float = 600.0

    @classmethod
    def quick(cls) -> Budget:
        return cls(runs=4, random_trials=1, trials=1, duration_s=30.0, run_limit_s=120.0)


def generators(seed: int, name: str, n: int) -> list[np.random.Generator]:
    """``n`` independent generators for one named part of a seeded experiment."""
    entropy = [seed, *name.encode()]
    return [np.random.default_rng(s) for s in np.random.SeedSequence(entropy).spawn(n)]


class Setup:
    """A simulated Pioneer on the open floor with its experimenter, seeded.

    ``place(goal)`` pauses the robot and puts the object somewhere in view that is not already a goal.
    """

    def __init__(self, seed: int, name: str, params: Params, scene: str = "open_floor") -> None:
        sensor_rng, experimenter_rng, self.behaviour_rng = generators(seed, name, 3)
        self.params = params
        self.robot = SimPioneer(scene, rng=sensor_rng)
        self.detector = BlobDetector.from_params(params)
        self.experimenter = Experimenter(self.robot, experimenter_rng, self.detector)

    def placer(self, goal: Goal) -> Callable[[], Blob]:
        def reject(blob: Blob) -> bool:
            return goal({"detected": blob.detected, "x": blob.x, "y": blob.y, "haptic": False})

        return lambda: self.experimenter.place(reject=reject)


def run_dict(run: int, record: RunRecord, network: Any, hz: float) -> dict[str, Any]:
    """A RUN entry of results.json (DESIGN §7)."""
    return {
        "run": run,
        "time_s": record.frames / hz,
        "explore_s": record.explore_frames / hz,
        "follow_s": record.follow_frames / hz,
        "reached": record.reached,
        "experiences": network.n_experiences,
        "links": network.n_links,
    }

"""The experimenter of §3.3: puts the object back at a random place in the robot's view (studies 1
and 2), and puts the robot at a random start in the arena (study 3)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from expnet.core.errors import ExpnetError
from expnet.core.params import Params
from expnet.core.state import FIELDS, rng_state, set_rng_state
from expnet.robot.perception import Blob, BlobDetector, Vision
from expnet.sim.camera import WIDTH
from expnet.sim.pioneer import SimPioneer
from expnet.sim.world import MARKER

GRIPPER_REACH = 0.42  # m ahead of the axle: the paddles' tips (pioneer.xml)
GRIPPER_HALF_WIDTH = 0.115  # m: the paddles' outer faces


def arena_start(rng: np.random.Generator, params: Params) -> tuple[float, float, float]:
    """A start pose (x, y, yaw) in the arena: x, y uniform in ±``arena_start_half_m`` and at least
    ``arena_start_min_m`` from the object at the centre, the heading uniform."""
    half, least = params.arena_start_half_m, params.arena_start_min_m
    x, y = rng.uniform(-half, half, size=2)
    while math.hypot(x, y) < least:  # not on top of the object
        x, y = rng.uniform(-half, half, size=2)
    return float(x), float(y), float(rng.uniform(-math.pi, math.pi))


class Experimenter:
    """Places the object at a random floor point in view: blob ≥ ``min_area`` px and clear of the
    left and right image edges, not in the gripper, not touching the robot. The robot pauses first.

    Args:
        robot: the simulated Pioneer.
        rng: draws the placements.
        detector: judges "in view" exactly as the robot's perception will.
        distance: range of distances ahead of the axle, metres.
        max_tries: placements tried before giving up with an error.
    """

    def __init__(
        self,
        robot: SimPioneer,
        rng: np.random.Generator,
        detector: BlobDetector | None = None,
        *,
        distance: tuple[float, float] = (Params.place_min_m, Params.place_max_m),
        max_tries: int = 1000,
    ) -> None:
        self.robot = robot
        self.rng = rng
        self.detector = detector or BlobDetector.from_params(robot.params)
        self.distance = distance
        self.max_tries = max_tries
        self._half_fov = math.atan(WIDTH / 2 / robot.camera.pinhole.f)

    def get_state(self) -> dict[str, Any]:
        return {"rng": rng_state(self.rng)}

    def set_state(self, state: Any, where: str = "experimenter") -> None:
        set_rng_state(self.rng, FIELDS.keys(state, {"rng"}, where)["rng"], f"{where}.rng")

    def acceptable(self, blob: Blob) -> bool:
        """In view: detected, large enough, and not cut by the image's left or right edge."""
        if not blob.detected:
            return False
        left, _, width, _ = blob.bbox
        return left > 0 and left + width < WIDTH

    def place(self, reject: Callable[[Blob], bool] | None = None) -> Blob:
        """Pause the robot and place the object; returns the blob the robot will see.

        ``reject(blob)`` refuses placements for a task's own reasons (study 2: already in the goal box).
        """
        self.robot.pause()
        world = self.robot.world
        radius = world.objects[MARKER].footprint
        for _ in range(self.max_tries):
            spot = self._spot(radius)
            if spot is None:
                continue  # in or against the gripper
            world.place_marker_relative(*spot)
            if world.marker_contacts_robot() or self.robot.break_beam.read():
                continue
            camera = self.robot.camera
            blob = self.detector.detect(camera.render(self.rng), plain=camera.plain)
            if self.acceptable(blob) and not (reject is not None and reject(blob)):
                return blob
        raise ExpnetError(f"the experimenter found no place in view after {self.max_tries} tries")

    def place_objects(
        self,
        names: tuple[str, ...],
        vision: Vision,
        reject: Callable[[tuple[Blob, ...]], bool] | None = None,
        gap: float = 0.05,
    ) -> tuple[Blob, ...]:
        """Pause the robot and place every object of ``names`` in view at once, each seen by its
        hue of ``vision`` (in the same order); returns their blobs.

        Each object is placed as ``place`` places one, and at least ``gap`` metres apart from the
        others' footprints; the whole placement is drawn again until every blob is acceptable (one
        object may hide another) and ``reject(blobs)`` does not refuse it.
        """
        self.robot.pause()
        world = self.robot.world
        things = [world.objects[name] for name in names]
        for _ in range(self.max_tries):
            spots = [self._spot(thing.footprint) for thing in things]
            if any(spot is None for spot in spots):
                continue
            if any(
                math.dist(spots[i], spots[j]) < things[i].footprint + things[j].footprint + gap  # type: ignore[arg-type]
                for i in range(len(things))
                for j in range(i)
            ):
                continue
            for thing, spot in zip(things, spots, strict=True):
                world.place_object_relative(thing.name, *spot)  # type: ignore[misc]
            if any(world.object_contacts_robot(n) for n in names) or self.robot.break_beam.read():
                continue
            camera = self.robot.camera
            blobs = vision.look(camera.render(self.rng), checked=True, plain=camera.plain)
            if all(self.acceptable(b) for b in blobs) and not (reject is not None and reject(blobs)):
                return blobs
        raise ExpnetError(
            f"the experimenter found no place in view for {', '.join(names)} after {self.max_tries} tries"
        )

    def _spot(self, radius: float) -> tuple[float, float] | None:
        """A random floor point in view (forward, left) m, or ``None`` when an object of footprint
        ``radius`` there would be in or against the gripper."""
        forward = float(self.rng.uniform(*self.distance))
        spread = forward * math.tan(self._half_fov)
        left = float(self.rng.uniform(-spread, spread))
        if forward < GRIPPER_REACH + radius and abs(left) < GRIPPER_HALF_WIDTH + radius:
            return None
        return forward, left

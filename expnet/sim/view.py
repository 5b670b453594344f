"""Where the object can be seen: the blob of every placement of the object, in front of a robot
standing still, that does not overlap the robot. An image region no placement reaches (one the
paddles fill, say) cannot be a goal."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from numpy.typing import NDArray

from expnet.core.goals import goal_box
from expnet.robot.perception import BlobDetector
from expnet.sim.camera import make_renderer
from expnet.sim.world import World


def placement_blobs(forward_m: Iterable[float], left_m: Iterable[float]) -> NDArray[np.float64]:
    """(x, y) px of the blob for each placement (forward, left) m in the robot's frame, over the
    grid of the two, that is clear of the robot and seen; shape (n, 2)."""
    world, detector = World(), BlobDetector()
    camera = make_renderer(world)
    lefts = [float(left) for left in left_m]
    seen = []
    for forward in forward_m:
        for left in lefts:
            world.reset()
            world.place_marker_relative(float(forward), left)
            if world.marker_contacts_robot():
                continue
            blob = detector.detect(camera.render())
            if blob.detected:
                seen.append((blob.x, blob.y))
    return np.array(seen, dtype=np.float64).reshape(-1, 2)


def in_box(xy: NDArray[np.float64], box: tuple[float, float, float]) -> NDArray[np.bool_]:
    """Which of the blobs ``xy`` lie in ``box`` (x, y, half) px: study 2's goal box, judged as it
    judges the robot's experiences."""
    detected = np.ones(len(xy), dtype=bool)
    return goal_box(*box).mask({"detected": detected, "x": xy[:, 0], "y": xy[:, 1]})

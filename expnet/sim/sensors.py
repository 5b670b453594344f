"""The Pioneer's non-visual sensors, read from a ``World``: break-beam, laser range finder, encoders.

Each sensor sees only what its real counterpart does: the infrared break-beam is a ray between the
paddles that sees only the object (geom group 2); the Hokuyo URG-04LX sees walls only (group 1; the
paper's object was invisible to it); the encoders measure the wheels' rotation over the last frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np
from numpy.typing import NDArray

from expnet.core.params import Params
from expnet.sim.world import GROUP_OBJECT, GROUP_WALLS, TRACK, WHEEL_RADIUS, World


def _group_mask(group: int) -> NDArray[np.uint8]:
    mask = np.zeros(6, dtype=np.uint8)
    mask[group] = 1
    return mask


class BreakBeam:
    """The gripper's infrared beam: true exactly when the object lies across the ray between the paddles."""

    def __init__(self, world: World) -> None:
        self.world = world
        self._left = world.model.site("beam_left").id
        self._right = world.model.site("beam_right").id
        self._mask = _group_mask(GROUP_OBJECT)
        self._geom = np.zeros(1, dtype=np.int32)

    def read(self) -> bool:
        d = self.world.data
        start, end = d.site_xpos[self._left], d.site_xpos[self._right]
        span = end - start
        length = math.sqrt(span.dot(span))  # np.linalg.norm's own arithmetic, without its checks
        hit = mujoco.mj_ray(self.world.model, d, start, span / length, self._mask, 1, -1, self._geom)
        return 0.0 <= hit <= length


@dataclass
class Laser:
    """Hokuyo URG-04LX: 240° field, 0.02–4 m, 0.36° steps (``step_deg`` may down-sample), σ noise in m."""

    world: World
    fov_deg: float = 240.0
    step_deg: float = 0.36
    min_range: float = 0.02
    max_range: float = 4.0
    noise: float = Params.laser_noise_m
    angles: NDArray[np.float64] = field(init=False)

    def __post_init__(self) -> None:
        n = round(self.fov_deg / self.step_deg) + 1
        self.angles = np.radians(np.linspace(-self.fov_deg / 2, self.fov_deg / 2, n))
        self._site = self.world.model.site("laser").id
        self._mask = _group_mask(GROUP_WALLS)
        self._local = np.stack([np.cos(self.angles), np.sin(self.angles), np.zeros(n)], axis=1)
        self._geoms = np.zeros(n, dtype=np.int32)
        self._dist = np.zeros(n)
        # a scene with nothing the laser can see (the open floor) needs no rays: every one misses
        self._anything = bool((self.world.model.geom_group == GROUP_WALLS).any())
        self._nothing = np.full(n, self.max_range)

    def read(self, rng: np.random.Generator | None = None) -> NDArray[np.float64]:
        """Ranges in metres, one per angle (right to left); ``max_range`` where nothing is seen."""
        if self._anything:
            d = self.world.data
            xmat = d.site_xmat[self._site].reshape(3, 3)
            dirs = self._local @ xmat.T
            mujoco.mj_multiRay(
                self.world.model, d, d.site_xpos[self._site], dirs.ravel(), self._mask, 1, -1,
                self._geoms, self._dist, None, len(self.angles), self.max_range,
            )  # fmt: skip
            ranges = np.where(self._dist < 0, self.max_range, self._dist)
        else:
            ranges = self._nothing
        if rng is not None and self.noise > 0:
            ranges = ranges + rng.normal(0.0, self.noise, ranges.shape)
        elif ranges is self._nothing:
            ranges = ranges.copy()  # never hand out (nor clip in place) the shared array
        return np.minimum(np.maximum(ranges, self.min_range, out=ranges), self.max_range, out=ranges)


@dataclass
class Encoders:
    """Wheel encoders → (v mm/s, w deg/s) over the last frame, with Gaussian noise of σ (v, w)."""

    world: World
    noise_v: float = Params.encoder_noise_v
    noise_w: float = Params.encoder_noise_w

    def read(self, rng: np.random.Generator | None = None) -> tuple[float, float]:
        left, right = self.world.wheel_travel * WHEEL_RADIUS / self.world.dt  # m/s at each wheel
        v = 1000.0 * (left + right) / 2.0
        w = math.degrees((right - left) / TRACK)
        if rng is not None:
            v += float(rng.normal(0.0, self.noise_v))
            w += float(rng.normal(0.0, self.noise_w))
        return float(v), float(w)

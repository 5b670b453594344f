"""A camera-space toy of the Pioneer's view, numpy only: for demos, docs and fast tests of the core.

The object sits on the floor at distance ``d`` (m) and bearing ``b`` (deg, left positive) from the
gripper. Forward motion shortens d, turning left moves the object right. The image position is a simple
linear map (the real projection lives in ``expnet.sim``): x = 160 − 160 · b / 30, y = 240 · (1.5 − d)/1.5.
The break-beam is on when d < 0.05 m and |b| < 8°; an object at the paddles is pushed along.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class ToyWorld:
    """The toy world. ``rng`` places the object and adds pixel and encoder noise."""

    rng: np.random.Generator
    pixel_noise: float = 1.0
    v_noise: float = 1.0
    w_noise: float = 0.1
    distance: float = 1.0
    bearing: float = 0.0

    def place(self) -> None:
        """The experimenter: put the object at a random point in view, outside the gripper."""
        self.distance = float(self.rng.uniform(0.2, 1.4))
        self.bearing = float(self.rng.uniform(-28.0, 28.0))

    def step(
        self, v: float, w: float, dt: float = 0.1
    ) -> tuple[dict[str, float | bool], tuple[float, float]]:
        """Move by (v mm/s, w deg/s) for ``dt`` s; return the sensation and the measured motor."""
        self.bearing -= w * dt
        self.distance = max(self.distance - v * dt / 1000.0, 0.0)  # at 0 the paddles push it along
        return self.sense(), (
            v + float(self.rng.normal(0.0, self.v_noise)),
            w + float(self.rng.normal(0.0, self.w_noise)),
        )

    def sense(self) -> dict[str, float | bool]:
        x = 160.0 - 160.0 * self.bearing / 30.0 + self.rng.normal(0.0, self.pixel_noise)
        y = 240.0 * (1.5 - self.distance) / 1.5 + self.rng.normal(0.0, self.pixel_noise)
        detected = bool(0.0 <= x < 320.0 and 0.0 <= y <= 240.0)
        haptic = bool(self.distance < 0.05 and abs(self.bearing) < 8.0)
        return {"detected": detected, "x": float(x), "y": float(y), "haptic": haptic}

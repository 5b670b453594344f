"""A synthetic network of any size, for timing the equations at scale (``bench/``).

``grid_network(n, rng)``: ``n`` experiences on a square grid one and a half recognition radii
apart (none recognises another), each linked to its four neighbours by Table 3's actions with
noisy motors, times and counts, a fifth of them with a noisy second outcome; the goal (the beam)
at two corner experiences.
"""

from __future__ import annotations

import math

import numpy as np

from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params
from expnet.core.similarity import recognition_radius


def grid_network(n: int, rng: np.random.Generator) -> ExperienceNetwork:
    """The grid of the module docstring."""
    p = Params()
    net = ExperienceNetwork.pioneer(p)
    step = recognition_radius(p.position_variance, p.experience_prior, p.experience_threshold) * 1.5
    side = math.ceil(math.sqrt(n))
    for i in range(n):
        r, c = divmod(i, side)
        net.add_experience({"detected": True, "x": c * step, "y": r * step, "haptic": r == 0 and c < 2})
    actions = p.actions
    for i in range(n):
        r, c = divmod(i, side)
        for (dr, dc), a in zip(((-1, 0), (1, 0), (0, -1), (0, 1)), actions, strict=True):
            j = (r + dr) * side + (c + dc)
            if r + dr >= 0 and 0 <= c + dc < side and j < n:
                motor = (a[0] + rng.normal(0, 5), a[1] + rng.normal(0, 0.2))
                net.add_link(i, j, motor, float(rng.integers(3, 20)), int(rng.integers(1, 6)))
            if rng.random() < 0.2 and j < n and j >= 0 and j != i:  # a noisy second outcome
                net.add_link(i, max(0, min(n - 1, j + 1)) if j + 1 != i else j, a, 10.0, 1)
    return net

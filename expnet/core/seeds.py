"""Named, independent random generators from one seed: every source of randomness in expnet."""

from __future__ import annotations

import numpy as np


def generators(seed: int, name: str, n: int) -> list[np.random.Generator]:
    """``n`` independent generators for one named part of a seeded experiment."""
    entropy = [seed, *name.encode()]
    return [np.random.default_rng(s) for s in np.random.SeedSequence(entropy).spawn(n)]

"""The mutable state of a running experiment as plain JSON, for checkpoints.

Every stateful part of a run (the world's physics, the robot's sensors, the experimenter, the
behaviour) has ``get_state()``, returning JSON-ready data, and ``set_state(state)``, which restores
it exactly: a run resumed from a checkpoint continues bit for bit as if it had never stopped.
``set_state`` validates what it is given and raises ``StateError`` naming the field at fault.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from expnet.core.errors import ExpnetError
from expnet.core.validate import Fields


class StateError(ExpnetError, ValueError):
    """A saved state does not fit the object it is restored into."""


FIELDS = Fields(StateError)


def rng_state(rng: np.random.Generator) -> dict[str, Any]:
    """A generator's exact position (its bit generator's state; integers of any size)."""
    return dict(rng.bit_generator.state)


def set_rng_state(rng: np.random.Generator, state: Any, where: str) -> None:
    """Put ``rng`` back at a position saved by ``rng_state``."""
    name = FIELDS.get(state, "bit_generator", where)
    if name != type(rng.bit_generator).__name__:
        raise StateError(f"{where}: a {name!r} state cannot restore a {type(rng.bit_generator).__name__}")
    if name == "PCG64":  # numpy takes bools and out-of-range integers here; refuse them first
        FIELDS.keys(state, {"bit_generator", "state", "has_uint32", "uinteger"}, where)
        inner = FIELDS.keys(state["state"], {"state", "inc"}, f"{where}.state")
        for key in ("state", "inc"):
            FIELDS.integer(inner[key], f"{where}.state.{key}", 0, 2**128)
        FIELDS.integer(state["has_uint32"], f"{where}.has_uint32", 0, 2)
        FIELDS.integer(state["uinteger"], f"{where}.uinteger", 0, 2**32)
    try:
        rng.bit_generator.state = state
    except (TypeError, ValueError, KeyError, OverflowError) as err:
        raise StateError(f"{where}: not a valid generator state ({err})") from None

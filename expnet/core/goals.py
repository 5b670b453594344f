"""Goals: predicates over an experience's features, with a vectorised form over many experiences.

A leaf module (numpy only): the network keeps goals apart in recognition and planning plans to them,
but a goal knows nothing of either. Its vectorised form reads *columns*, one array per element name
(what ``ExperienceNetwork.columns()`` returns), so it works on any table of experiences.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from expnet.core.column import Column
from expnet.core.errors import ExpnetError

Columns = Mapping[str, NDArray[Any]]
"""One array per element name, all of the same length N (gated-off continuous values are NaN)."""


class GoalError(ExpnetError, ValueError):
    """A goal is malformed, or refers to elements the network does not have."""


class Goal:
    """A predicate over an experience's features, with a vectorised form over columns.

    Args:
        predicate: features mapping → bool.
        description: a short human-readable form, e.g. ``haptic=True``.
        mask: optional vectorised form, columns → bool array of length N.
        elements: the element names the goal reads (checked against the columns given to ``mask``).
        centre: optional features of the goal's middle (a box's centre), for planning to the
            experience that Eq. 1 would recognise it as before any experience lies inside the goal
            (``Params.goal_centre``); flags it does not name are false.
    """

    def __init__(
        self,
        predicate: Callable[[Mapping[str, Any]], bool],
        description: str,
        mask: Callable[[Columns], NDArray[np.bool_]] | None = None,
        elements: tuple[str, ...] = (),
        centre: Mapping[str, Any] | None = None,
    ) -> None:
        self._predicate = predicate
        self.description = description
        self._mask = mask
        self.elements = elements
        self.centre = centre

    def __call__(self, features: Mapping[str, Any]) -> bool:
        return bool(self._predicate(features))

    def mask(self, columns: Columns) -> NDArray[np.bool_]:
        """Which rows of ``columns`` satisfy the goal, as a bool array of their length N."""
        n = len(next(iter(columns.values()))) if columns else 0
        missing = [name for name in self.elements if name not in columns]
        if missing:
            raise GoalError(
                f"goal {self.description} refers to {missing[0]!r}, but the elements are {list(columns)}"
            )
        if self._mask is not None:
            out = np.asarray(self._mask(columns), dtype=bool)
        else:
            out = np.array(
                [self({k: col[i].item() for k, col in columns.items()}) for i in range(n)], dtype=bool
            )
        if out.shape != (n,):
            raise GoalError(f"goal {self.description} gave a mask of shape {out.shape}, expected ({n},)")
        return out

    def __repr__(self) -> str:
        return f"Goal({self.description})"


GoalLike = Goal | Callable[[Mapping[str, Any]], bool]


class KeptMask:
    """Which experiences of a growing table satisfy one goal, kept up to date one experience at a
    time (``update``) rather than evaluated again over every experience."""

    def __init__(self, goal: Goal, columns: Columns) -> None:
        self.goal = goal
        self._mask = Column((), np.bool_)
        self._mask.extend(goal.mask(columns))

    @property
    def view(self) -> NDArray[np.bool_]:
        return self._mask.view

    def update(self, i: int, features: Mapping[str, Any]) -> None:
        """Experience ``i`` was added (``i`` is the next row) or changed: its features now."""
        value = self.goal(features)
        if i == self._mask.size:
            self._mask.append(value)
        else:
            self._mask.view[i] = value


def goal(**equal: Any) -> Goal:
    """A goal of equal features, e.g. ``goal(haptic=True)`` or ``goal(detected=False)``.

    Examples:
        >>> beam = goal(haptic=True)
        >>> beam({"detected": True, "x": 1.0, "y": 2.0, "haptic": True})
        True
        >>> beam({"detected": True, "x": 1.0, "y": 2.0, "haptic": False})
        False
    """
    if not equal:
        raise GoalError("goal() needs at least one element=value, e.g. goal(haptic=True)")

    def predicate(features: Mapping[str, Any]) -> bool:
        return all(features[k] == v for k, v in equal.items())

    def mask(columns: Columns) -> NDArray[np.bool_]:
        out = np.ones(len(next(iter(columns.values()))), dtype=bool)
        for k, v in equal.items():
            out &= columns[k] == v
        return out

    text = ", ".join(f"{k}={v!r}" for k, v in equal.items())
    return Goal(predicate, text, mask, tuple(equal))


def goal_box(x: float, y: float, half: float, *, flag: str = "detected") -> Goal:
    """A goal of detected experiences inside the box x ± half, y ± half (inclusive), as in study 2.

    Examples:
        >>> box = goal_box(50, 80, 15)
        >>> box({"detected": True, "x": 60.0, "y": 70.0, "haptic": False})
        True
        >>> box({"detected": True, "x": 70.0, "y": 70.0, "haptic": False})
        False
    """
    if not all(math.isfinite(v) for v in (x, y, half)) or half <= 0:
        raise GoalError(f"goal_box needs finite x, y and half > 0, got ({x}, {y}, {half})")

    def predicate(f: Mapping[str, Any]) -> bool:
        return bool(f[flag]) and abs(f["x"] - x) <= half and abs(f["y"] - y) <= half

    def mask(c: Columns) -> NDArray[np.bool_]:
        with np.errstate(invalid="ignore"):
            return np.asarray(c[flag] & (np.abs(c["x"] - x) <= half) & (np.abs(c["y"] - y) <= half))

    return Goal(
        predicate,
        f"box x={x:g}±{half:g}, y={y:g}±{half:g}",
        mask,
        (flag, "x", "y"),
        {flag: True, "x": x, "y": y},
    )


def parse_box(text: str) -> tuple[float, float, float]:
    """``box:X,Y,HALF`` as (x, y, half); ``GoalError`` for anything else."""
    try:
        if not text.startswith("box:"):
            raise ValueError
        x, y, half = (float(v) for v in text[4:].split(","))
    except ValueError:
        raise GoalError(f"goal {text!r}: expected box:X,Y,HALF, e.g. box:50,80,15") from None
    if not all(math.isfinite(v) for v in (x, y, half)) or half <= 0:
        raise GoalError(f"goal {text!r}: X, Y must be finite and HALF > 0")
    return x, y, half


def parse_goal(text: str) -> Goal:
    """A goal from the command line's syntax: ``haptic``, ``undetected`` or ``box:X,Y,HALF``.

    Examples:
        >>> parse_goal("box:50,80,15")({"detected": True, "x": 60.0, "y": 70.0, "haptic": False})
        True
    """
    if text == "haptic":
        return goal(haptic=True)
    if text in ("undetected", "unseen"):
        return goal(detected=False)
    if text.startswith("box:"):
        return goal_box(*parse_box(text))
    raise GoalError(f"goal {text!r}: expected 'haptic', 'undetected' or 'box:X,Y,HALF'")


def as_goal(g: GoalLike) -> Goal:
    """A ``Goal`` from a Goal or any predicate over features."""
    if isinstance(g, Goal):
        return g
    if callable(g):
        return Goal(g, getattr(g, "__name__", "predicate"))
    raise GoalError(f"a goal must be a Goal or a predicate over features, got {g!r}")

"""A goal-conditioned DQN whose goal is a target sensation and a mask, with hindsight replay.

The goal-conditioned DQN of ``expnet.peers.her`` is given boxes of the image (and the beam): a family
of goals with a few numbers each. Goals over several objects ("the marker in the gripper while the
drum is out of view") are not boxes. Here a goal is what the learner should sense: a value for each
element of the sensation and a mask of the elements that count (``Target``). The learner sees the
observation, the target's values and the mask (3 × the sensation's length).

**Hindsight** (the future strategy, k = 4): each step is stored again towards targets made of a
sensation sensed later in the episode and a random mask (each element kept with probability ½,
never none), rewarded 0 and terminal where the step's sensation matches it (``matches``: a flag
equal, a position within ``tolerance_px``), −1 before. The episode's own goal is rewarded by the
study's predicate (the protocol's reached / lost / cut off, ``DQNLearner.end``): a target is only the
goal's description to the network, and some goals (the drum to the left of the marker) it describes
only in part.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from expnet.peers.dqn import HEIGHT, WIDTH, DQNLearner
from expnet.peers.hindsight import HindsightDQN, Step, Transition


def encode(sensation: Mapping[str, Any], elements: Sequence[str]) -> NDArray[np.float32]:
    """The sensation as numbers, element by element: a flag 0 or 1, an ``…_x`` over 320 and an
    ``…_y`` over 240 (0 when its hue is not detected).

    >>> encode({"a_detected": True, "a_x": 160.0, "a_y": 60.0, "haptic": False},
    ...        ("a_detected", "a_x", "a_y", "haptic")).tolist()
    [1.0, 0.5, 0.25, 0.0]
    """
    out = []
    for name in elements:
        value = sensation[name]
        if name.endswith("_x") or name.endswith("_y"):
            flag = sensation[name[:-2] + "_detected"]
            out.append(float(value) / (WIDTH if name.endswith("_x") else HEIGHT) if flag else 0.0)
        else:
            out.append(float(bool(value)))
    return np.array(out, dtype=np.float32)


@dataclass(frozen=True)
class Target:
    """A goal as the learner sees it: ``values`` (encoded as ``encode`` does) and ``mask``."""

    values: tuple[float, ...]
    mask: tuple[bool, ...]

    def code(self) -> NDArray[np.float32]:
        return np.array([*self.values, *map(float, self.mask)], dtype=np.float32)


def target(elements: Sequence[str], **wanted: float | bool) -> Target:
    """A target of the named elements' wanted values (positions in pixels), the others masked out.

    >>> target(("a_detected", "a_x", "a_y", "haptic"), haptic=True)
    Target(values=(0.0, 0.0, 0.0, 1.0), mask=(False, False, False, True))
    """
    unknown = set(wanted) - set(elements)
    if unknown:
        raise ValueError(f"no element {sorted(unknown)[0]!r} in {list(elements)}")
    sensation: dict[str, Any] = dict.fromkeys(elements, 0.0)
    for name in elements:
        if name.endswith("_detected") or name == "haptic":
            sensation[name] = False
    for name, value in wanted.items():
        sensation[name] = value
        if name[-2:] in ("_x", "_y"):
            sensation[name[:-2] + "_detected"] = True  # a position is wanted of a seen blob
    values = encode(sensation, elements)
    return Target(tuple(values.tolist()), tuple(name in wanted for name in elements))


def matches(achieved: NDArray[np.float32], goal: Target, scale: NDArray[np.float32]) -> bool:
    """Whether an encoded sensation meets a target: every masked element within ``scale`` of its
    value (½ for a flag; the tolerance over the image's size for a position)."""
    mask = np.array(goal.mask)
    return bool((np.abs(achieved - np.array(goal.values, dtype=np.float32))[mask] <= scale[mask]).all())


class MaskedGoalDQN(HindsightDQN):
    """DQN over (observation, target values, mask), with hindsight towards masked later sensations.

    Args:
        elements: the sensation's element names, in order.
        n_actions: the number of actions.
        rng: the learner's generator.
        seed: seeds the network's weights.
        budget_frames: the learning budget, in frames (``DQNLearner``'s: ε's schedule).
        tolerance_px: how near a hindsight target's positions must be met (study 2's half-width).
        k: hindsight targets per step.
        **kw: ``DQNLearner``'s other settings.
    """

    def __init__(
        self,
        elements: Sequence[str],
        n_actions: int,
        rng: np.random.Generator,
        seed: int,
        *,
        budget_frames: int,
        tolerance_px: float = 15.0,
        k: int = 4,
        **kw: Any,
    ) -> None:
        self.elements = tuple(elements)
        n = len(self.elements)
        dqn = DQNLearner(n_actions, rng, seed, budget_frames=budget_frames, size=3 * n, **kw)
        super().__init__(dqn, Target((0.0,) * n, (True,) * n))
        self.k = k
        self.scale = np.array(
            [tolerance_px / WIDTH if e.endswith("_x") else tolerance_px / HEIGHT if e.endswith("_y") else 0.5
             for e in self.elements], dtype=np.float32,
        )  # fmt: skip

    def conditioned(self, observation: NDArray[np.float32], goal: Target) -> NDArray[np.float32]:
        return np.concatenate([observation, goal.code()])

    def hindsight(self, episode: list[Step]) -> list[Transition]:
        """Each step towards ``k`` targets: a later step's sensation under a random mask."""
        rng, n = self.dqn.rng, len(self.elements)
        out: list[Transition] = []
        for i, step in enumerate(episode):
            for j in rng.integers(i, len(episode), size=self.k):
                mask = rng.random(n) < 0.5
                if not mask.any():
                    mask[int(rng.integers(n))] = True
                goal = Target(tuple(episode[int(j)].next_observation.tolist()), tuple(mask.tolist()))
                reached = matches(step.next_observation, goal, self.scale)
                out.append((self.conditioned(step.observation, goal), step.action, 0.0 if reached else -1.0,
                            self.conditioned(step.next_observation, goal), reached))  # fmt: skip
        return out

"""Read-only views of one experience and one link, as ``ExperienceNetwork.experience`` and
``ExperienceNetwork.link`` return them (the network keeps its storage in arrays)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass


@dataclass(frozen=True)
class Experience:
    """A read-only view of one experience node: e_i = ⟨features, count n⟩."""

    id: int
    count: int
    features: Mapping[str, bool | float]


@dataclass(frozen=True)
class Link:
    """A read-only view of one link: l_i = <motor m, time t (frames), traversal count n>."""

    id: int
    source: int
    target: int
    motor: tuple[float, ...]
    time: float
    count: int

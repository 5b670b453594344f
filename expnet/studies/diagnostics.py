"""What results.json and report.md say about a network's health (docs/design.md, "Diagnostics").

From the network: the share of traversals on links of 2 frames or fewer (flicker at experience
boundaries, credited to whatever action ran), and, for study 3, how often the best action at an
edge experience leaves the view through the nearest edge of the image, as the paper's "remove the
obstacle from vision via the closest visual edge" says it should. From the agent's ``Health``: the
share of experience changes that go straight back, following episodes over 15 s, and the P(goal)
seen at decisions. From each run (``RunTrace``): its loops between two experiences (A–B–A–B, at
least two returns), the episodes that ended with the object lost, and the final approach.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from expnet.core.goals import Goal
from expnet.core.network import ExperienceNetwork
from expnet.core.planning import plan
from expnet.robot.health import Health
from expnet.sim.camera.pinhole import HEIGHT, WIDTH

FLICKER_FRAMES = 2.0  # a link this short is noise at a boundary, not an action's effect
LOOP_SEGMENTS = 4  # A, B, A, B: two returns make a loop


def loop_frames(segments: list[list[int]]) -> tuple[int, int, int]:
    """Of an episode's ``segments`` (``[experience, frames, following frames]``, one per stay in an
    experience, in order), the loops: maximal runs of at least ``LOOP_SEGMENTS`` stays alternating
    between two experiences. Returns (loops, their frames, their following frames); a stay shared
    by two loops counts once.

    >>> loop_frames([[1, 5, 5], [2, 3, 0], [1, 4, 4], [2, 2, 2], [3, 9, 0]])
    (1, 14, 11)
    >>> loop_frames([[1, 5, 5], [2, 3, 0], [1, 4, 4], [3, 9, 0]])  # one return: no loop
    (0, 0, 0)
    """
    loops = frames = following = 0
    counted = 0  # stays before this index are counted already
    start = 0
    for end in range(1, len(segments) + 1):
        alternating = end < len(segments) and (end - start < 2 or segments[end][0] == segments[end - 2][0])
        if alternating:
            continue
        if end - start >= LOOP_SEGMENTS:
            loops += 1
            for stay in segments[max(start, counted) : end]:
                frames, following = frames + stay[1], following + stay[2]
            counted = end
        start = end - 1  # the last stay may begin the next alternation
    return loops, frames, following


class RunTrace:
    """One run's loops, lost episodes and final approach, counted frame by frame (``frame``) and
    episode by episode (``lost``, ``reached``). ``near(sensation)``: whether the blob is within one
    experience radius of the goal (``None``: the goal is not in the image; no approach is timed).
    The final approach runs from the frame the blob was first near the goal, in the episode that
    reached it, to the goal."""

    def __init__(self, near: Callable[[Mapping[str, Any]], bool] | None = None) -> None:
        self.near = near
        self.loops, self.loop_frames, self.loop_follow_frames = 0, 0, 0
        self.lost_episodes, self.lost_frames = 0, 0
        self.approach_frames: int | None = None
        self._stays: list[list[int]] = []
        self._frames = 0  # this episode's
        self._near_at: int | None = None

    def frame(self, experience: int | None, sensation: Mapping[str, Any], following: bool) -> None:
        """One driven frame in ``experience`` (``None``: the learner has none)."""
        if experience is not None:
            if not self._stays or self._stays[-1][0] != experience:
                self._stays.append([experience, 0, 0])
            self._stays[-1][1] += 1
            self._stays[-1][2] += following
        if self._near_at is None and self.near is not None and self.near(sensation):
            self._near_at = self._frames
        self._frames += 1

    def lost(self) -> None:
        """The episode ended with the object out of view."""
        self.lost_episodes += 1
        self.lost_frames += self._frames
        self._end()

    def reached(self) -> None:
        if self.near is not None:
            self.approach_frames = self._frames - (
                self._near_at if self._near_at is not None else self._frames
            )
        self._end()

    def cut_off(self) -> None:
        """The run's time ran out mid-episode: that episode's loops count too."""
        self._end()

    def _end(self) -> None:
        loops, frames, following = loop_frames(self._stays)
        self.loops, self.loop_frames = self.loops + loops, self.loop_frames + frames
        self.loop_follow_frames += following
        self._stays, self._frames, self._near_at = [], 0, None

    def to_dict(self, hz: float) -> dict[str, Any]:
        """A run entry's diagnostics: loops (how many, s, s following), lost episodes (how many, s)
        and the final approach (s; ``None`` when not reached or not timed)."""
        return {
            "loops": self.loops,
            "loop_s": self.loop_frames / hz,
            "loop_follow_s": self.loop_follow_frames / hz,
            "lost_episodes": self.lost_episodes,
            "lost_s": self.lost_frames / hz,
            "approach_s": None if self.approach_frames is None else self.approach_frames / hz,
        }


def flicker_share(network: ExperienceNetwork) -> float:
    """The share of all link traversals on links of ``FLICKER_FRAMES`` frames or fewer (0 with no
    links)."""
    a = network.arrays()
    total = int(a["link_counts"].sum())
    return float(a["link_counts"][a["time"] <= FLICKER_FRAMES].sum()) / total if total else 0.0


def exit_edge(action: tuple[float, ...], x: float) -> int:
    """The image edge (0 left, 1 right, 2 top, 3 bottom) through which ``action`` takes a blob at
    column ``x`` out of view, in this camera's geometry: turning left moves it out through the right
    edge, turning right through the left; driving forward it grows and slides out through the nearer
    side edge (never the bottom: the camera looks down between the paddles); backing away it shrinks
    towards the horizon, out through the top.

    >>> exit_edge((100.0, 0.0), 30.0), exit_edge((100.0, 0.0), 250.0), exit_edge((-100.0, 0.0), 30.0)
    (0, 1, 2)
    """
    v, w = action[0], action[1]
    if w != 0:
        return 1 if w > 0 else 0
    if v > 0:
        return 0 if x < (WIDTH - 1) / 2 else 1
    return 2


def nearest_edge_share(network: ExperienceNetwork, goal: Goal) -> float | None:
    """Of the edge experiences (seen ones with a link to an unseen one) that have a best action
    towards ``goal``, the share whose best action takes the blob out through the image's nearest
    edge (``exit_edge``)."""
    route = plan(network, goal)
    cols = network.columns()
    seen = cols["detected"]
    a = network.arrays()
    edge = np.zeros(network.n_experiences, dtype=bool)
    edge[a["source"][seen[a["source"]] & ~seen[a["target"]]]] = True
    hits = total = 0
    for i in np.flatnonzero(edge).tolist():
        action = route.best_action(i)
        if action is None:
            continue
        x, y = float(cols["x"][i]), float(cols["y"][i])
        nearest = int(np.argmin([x, WIDTH - 1 - x, y, HEIGHT - 1 - y]))  # left, right, top, bottom
        through = exit_edge(action, x)
        total += 1
        hits += through == nearest
    return hits / total if total else None


def diagnostics(health: Health, network: ExperienceNetwork) -> dict[str, Any]:
    """One study's (or study part's) diagnostics for results.json."""
    return {"short_link_share": flicker_share(network), **health.to_dict()}

"""A run as video: each frame is the camera with the blob | the floor from above | the network, drawn
with OpenCV and written as H.264 MP4 through ``imageio-ffmpeg``.

``VideoClip`` is an ``Observer``: it draws only the runs its ``wanted(name)`` accepts (all, by
default), at most ``max_frames`` frames, at ``10 × speed`` frames per second, so robot time plays
at ``speed`` times real time. The file is written under a temporary name and renamed by ``close``.
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

from expnet.robot.agent import Agent, Perceived
from expnet.robot.control import Command
from expnet.viz.scene import UNSEEN_AT, current_plan, graph, p_colour, top_down

PANEL = 240  # the height of every panel and the width of the top-down one
NETWORK_W = 320
WHITE, GREY, YELLOW = (255, 255, 255), (120, 120, 120), (255, 230, 0)


def camera_panel(seen: Perceived, agent: Agent, command: Command) -> NDArray[np.uint8]:
    """The camera image with the blob, the experience, the mode and the command drawn on it."""
    image = seen.frame.image
    panel = np.zeros((PANEL, 320, 3), np.uint8) if image is None else cv2.resize(image, (320, PANEL))
    panel = np.ascontiguousarray(panel, dtype=np.uint8)
    blob = agent.blob
    if image is not None and blob is not None and blob.detected:
        left, top, width, height = blob.bbox
        sy = PANEL / image.shape[0]
        sx = 320 / image.shape[1]
        cv2.rectangle(
            panel,
            (int(left * sx), int(top * sy)),
            (int((left + width) * sx), int((top + height) * sy)),
            YELLOW,
            1,
        )
        cv2.circle(panel, (int(blob.x * sx), int(blob.y * sy)), 3, (255, 0, 0), -1)
    beam = "beam" if seen.sensation["haptic"] else ""
    v, w = command.motor
    text = f"{command.mode} v={v:.0f} w={w:.0f} {beam}"
    cv2.putText(panel, text, (4, PANEL - 6), cv2.FONT_HERSHEY_SIMPLEX, 0.45, WHITE, 1, cv2.LINE_AA)
    return panel


def world_panel(
    world: Any, agent: Agent, seen: Perceived, path: list[tuple[float, float]]
) -> NDArray[np.uint8]:
    """The floor from above with the robot's path so far."""
    panel = np.full((PANEL, PANEL, 3), 40, np.uint8)
    if world is None:
        cv2.putText(panel, "no simulated world", (20, PANEL // 2), cv2.FONT_HERSHEY_SIMPLEX, 0.45, GREY, 1)
        return panel
    laser = getattr(agent.robot, "laser", None)
    view = top_down(world, seen.frame.scan, getattr(laser, "angles", None), getattr(laser, "max_range", 4.0))
    x, y, yaw = view.robot
    half = view.arena + 0.1 if view.arena is not None else 1.5
    centre = (0.0, 0.0) if view.arena is not None else (x, y)
    scale = PANEL / (2 * half)

    def px(wx: float, wy: float) -> tuple[int, int]:  # world metres → pixels, north up
        return int((wx - centre[0] + half) * scale), int((half - (wy - centre[1])) * scale)

    if view.arena is not None:
        h = view.arena
        cv2.rectangle(panel, px(-h, h), px(h, -h), GREY, 2)
    for hx, hy in view.hits[::4]:
        cv2.circle(panel, px(hx, hy), 1, (255, 120, 0), -1)
    if len(path) > 1:
        cv2.polylines(panel, [np.array([px(*p) for p in path], np.int32)], False, (90, 90, 160), 1)
    cv2.circle(panel, px(*view.marker), max(2, int(0.05 * scale)), (40, 80, 255), -1)
    cv2.circle(panel, px(x, y), max(3, int(0.2 * scale)), WHITE, 1)
    cv2.line(panel, px(x, y), px(x + 0.3 * math.cos(yaw), y + 0.3 * math.sin(yaw)), WHITE, 2)
    return panel


def _network_px(p: NDArray[np.float64]) -> tuple[int, int]:
    top = 50  # room above the image's area for the 'not detected' experience
    gy = p[1] if p[1] >= 0 else UNSEEN_AT[1] + 15
    return int(p[0] * NETWORK_W / 320), int(top + gy * (PANEL - top - 4) / 240)


def network_base(agent: Agent) -> tuple[NDArray[np.uint8], NDArray[np.float64], Any]:
    """The network panel without the current experience (drawn again only when the links change),
    the node positions and the plan."""
    panel = np.full((PANEL, NETWORK_W, 3), 20, np.uint8)
    route = current_plan(agent)
    g = graph(agent.network, route)
    for s, t in g.edges:
        cv2.line(panel, _network_px(g.positions[s]), _network_px(g.positions[t]), (70, 70, 70), 1)
    for s, t in g.best:
        cv2.arrowedLine(
            panel, _network_px(g.positions[s]), _network_px(g.positions[t]), (200, 200, 60), 1, tipLength=0.2
        )
    for i, position in enumerate(g.positions):
        cv2.circle(panel, _network_px(position), 4, p_colour(g.p_goal[i]), -1)
    return panel, g.positions, route


def network_panel(
    base: tuple[NDArray[np.uint8], NDArray[np.float64], Any], agent: Agent, seen: Perceived
) -> NDArray[np.uint8]:
    """The network panel: ``base`` (drawn once per change of links) with the current experience ringed."""
    drawn, positions, route = base
    panel = drawn.copy()
    current = seen.experience
    if current < len(positions):
        cv2.circle(panel, _network_px(positions[current]), 8, WHITE, 1)
    label = f"{agent.network.n_experiences} exp, {agent.network.n_links} links"
    if route is not None:
        label += f"  P={route.p_goal(current):.2f}"
    cv2.putText(panel, label, (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.42, WHITE, 1, cv2.LINE_AA)
    return panel


def compose(seen: Perceived, agent: Agent, command: Command, world: Any, path: list[tuple[float, float]],
            base: tuple[NDArray[np.uint8], NDArray[np.float64], Any] | None = None) -> NDArray[np.uint8]:  # fmt: skip
    """One video frame, 240 × 880 RGB (``base``: the network panel's cached drawing)."""
    base = base if base is not None else network_base(agent)
    return np.hstack([camera_panel(seen, agent, command), world_panel(world, agent, seen, path),
                      network_panel(base, agent, seen)])  # fmt: skip


class VideoClip:
    """Writes the wanted runs' frames to ``path`` (MP4, H.264) until ``close``."""

    def __init__(
        self,
        path: str | Path,
        *,
        speed: float = 1.0,
        wanted: Callable[[str], bool] = lambda name: True,
        max_frames: int | None = None,
    ) -> None:
        import imageio.v2 as imageio

        self.path = Path(path)
        self.tmp = self.path.with_name(f".{self.path.name}.part.mp4")
        self.writer = imageio.get_writer(str(self.tmp), fps=10 * speed, codec="libx264", quality=5,
                                         macro_block_size=8, ffmpeg_log_level="error")  # fmt: skip
        self.wanted, self.max_frames = wanted, max_frames
        self.frames = 0
        self._on = False
        self._agent: Agent | None = None
        self._world: Any = None
        self._path: list[tuple[float, float]] = []
        self._base: tuple[int, Any] | None = None

    def start(self, name: str, agent: Agent, world: Any | None) -> None:
        self._on = self.wanted(name)
        self._agent, self._world, self._path, self._base = agent, world, [], None

    def frame(self, seen: Perceived, command: Command) -> None:
        if not self._on or (self.max_frames is not None and self.frames >= self.max_frames):
            return
        assert self._agent is not None
        if self._world is not None:
            x, y, _ = self._world.robot_pose()
            self._path.append((x, y))
        version = self._agent.network.link_version
        if self._base is None or self._base[0] != version:
            self._base = (version, network_base(self._agent))
        self.writer.append_data(compose(seen, self._agent, command, self._world, self._path, self._base[1]))
        self.frames += 1

    def end(self) -> None:
        self._on = False

    def close(self) -> None:
        """Finish the file and put it in place; a clip of no frames (nothing wanted ran, e.g. a
        resumed study that had already finished) leaves no file."""
        if self.frames == 0:
            self.abandon()
            return
        self.writer.close()
        os.replace(self.tmp, self.path)

    def abandon(self) -> None:
        with contextlib.suppress(Exception):
            self.writer.close()
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.tmp)

"""``Ros2Robot``: the ``Robot`` protocol over a ROS 2 robot's topics, through Zenoh.

``sense`` waits for a camera image newer than the last one it returned (so the loop runs at the
camera's rate, and in lockstep with ``expnet sim-robot --lockstep``), then takes the latest
odometry, break-beam and scan. No new image within ``image_timeout_s`` is a dropped frame (the
agent holds the last view); odometry or a break-beam older than ``stale_s`` is refused with one line
(``FrameError``), and whoever runs the robot sends zero velocity. ``act`` refuses a command beyond
the robot's limits, caps it at ``max_speed``, and publishes ``cmd_vel``.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from expnet.core.errors import ExpnetError
from expnet.robot.protocol import Frame, FrameError
from expnet.ros2 import messages as m
from expnet.ros2.config import RobotConfig, open_session
from expnet.ros2.node import Node

DECODERS: dict[str, Callable[[Any], Any]] = {
    m.ODOMETRY: m.from_odometry,
    m.GRIPPER: m.from_gripper_state,
    m.LASER_SCAN: m.from_laser_scan,
    m.IMAGE: m.from_image,
    m.COMPRESSED_IMAGE: m.from_compressed_image,
    m.COUNT: lambda message: int(message.data),
}


def stamp_of(message: Any) -> float | None:
    """A message's header stamp in seconds, or ``None`` for a message without a header."""
    head = getattr(message, "header", None)
    return None if head is None else m.seconds(head.stamp)


class Ros2Robot:
    """A robot behind ROS 2 topics (``RobotConfig``), over a Zenoh session it opens (or is given).

    Args:
        config: topics, keys, connection, staleness and limits.
        max_speed: (mm/s, deg/s): every command is capped at these (``--max-speed``).
        session: an open Zenoh session to use instead of opening one.
        clock: seconds, monotonic (for ages and timeouts).
    """

    def __init__(
        self,
        config: RobotConfig | None = None,
        *,
        max_speed: tuple[float, float] | None = None,
        session: Any = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.config = config or RobotConfig()
        self.max_speed = max_speed
        self.clock = clock
        self._own = session is None
        self.session = open_session(self.config, listen=False) if session is None else session
        self._lock = threading.Condition()
        self._latest: dict[str, tuple[Any, float, float | None]] = {}  # role → (value, arrival, stamp)
        self._error: str | None = None
        self._image_seen: float | None = None  # stamp (or arrival) of the last image returned
        self._start = clock()
        self.dropped = 0
        self.node = Node(self.session, self.config, "expnet")
        self._publish = self.node.publisher("cmd_vel")
        # the inputs in the order they were sent, so a frame's odometry and break-beam (sent
        # before its image) are in when the image comes
        self.node.subscribe(["odometry", "gripper", "scan", "image", "placed"], self._receive)

    @property
    def sequence_gaps(self) -> int:
        """Messages that never arrived, by their publishers' sequence numbers (``rmw_zenoh`` keys)."""
        return self.node.sequence_gaps

    @property
    def bad_attachments(self) -> int:
        """Samples dropped for a damaged attachment (``rmw_zenoh`` keys)."""
        return self.node.bad_attachments

    def _receive(self, role: str, data: bytes) -> None:
        topic = self.config.topics[role]
        try:
            message = m.decode(data, topic.type)
            value, stamp = DECODERS[topic.type](message), stamp_of(message)
        except ExpnetError as err:
            with self._lock:
                self._error = f"{self.config.key(role)}: {err}"
                self._lock.notify_all()
            return
        with self._lock:
            self._latest[role] = (value, self.clock(), stamp)
            self._lock.notify_all()

    def _fresh_image(self) -> bool:
        entry = self._latest.get("image")
        if entry is None:
            return False
        mark = entry[2] if entry[2] is not None else entry[1]
        return self._image_seen is None or mark > self._image_seen

    @property
    def placements(self) -> int:
        """How often an experimenter has moved the object (announced by ``sim-robot``; 0 otherwise)."""
        with self._lock:
            entry = self._latest.get("placed")
            return 0 if entry is None else int(entry[0])

    def wait_ready(self, timeout_s: float) -> None:
        """Wait until every input has been heard once; refuse with the ones still silent."""
        end = self.clock() + timeout_s
        with self._lock:
            while True:
                missing = [r for r in ("odometry", "gripper", "image") if r not in self._latest]
                if not missing or self.clock() >= end:
                    break
                self._lock.wait(min(0.05, max(0.0, end - self.clock())))
        if missing:
            keys = ", ".join(repr(self.config.key(r)) for r in missing)
            raise FrameError(
                f"no message on {keys} within {timeout_s:g} s: is the robot (or sim-robot) running?"
            )

    def sense(self) -> Frame:
        end = self.clock() + self.config.image_timeout_s
        with self._lock:
            while not self._fresh_image() and self._error is None and self.clock() < end:
                self._lock.wait(min(0.05, max(0.0, end - self.clock())))
            if self._error is None and self.node.error is not None:
                self._error = self.node.error
            if self._error is not None:
                raise FrameError(self._error)
            now = self.clock()
            image: NDArray[np.uint8] | None = None
            if self._fresh_image():
                value, arrival, stamp = self._latest["image"]
                image, self._image_seen = value, stamp if stamp is not None else arrival
            else:
                self.dropped += 1
            for role in ("odometry", "gripper"):
                entry = self._latest.get(role)
                age = math.inf if entry is None else now - entry[1]
                if age > self.config.stale_s:
                    heard = "never" if entry is None else f"{age:.1f} s ago"
                    raise FrameError(
                        f"{self.config.key(role)}: last message {heard} (stale after {self.config.stale_s:g} s)"
                    )
            odometry = self._latest["odometry"]
            scan = self._latest.get("scan")
            return Frame(
                image=image,
                break_beam=bool(self._latest["gripper"][0]),
                scan=np.zeros(0) if scan is None else scan[0],
                odometry=odometry[0],
                time=odometry[2] if odometry[2] is not None else now - self._start,
            )

    def act(self, v: float, w: float) -> None:
        v_max, w_max = self.config.limits
        if not (math.isfinite(v) and math.isfinite(w)) or abs(v) > v_max or abs(w) > w_max:
            raise ExpnetError(
                f"command ({v:g} mm/s, {w:g} deg/s) is beyond the robot's limits ({v_max:g}, {w_max:g})"
            )
        if self.max_speed is not None:
            v = max(-self.max_speed[0], min(self.max_speed[0], v))
            w = max(-self.max_speed[1], min(self.max_speed[1], w))
        self._publish(m.encode(m.twist(v, w), m.TWIST))

    def pause(self) -> None:
        """Zero velocity."""
        self._publish(m.encode(m.twist(0.0, 0.0), m.TWIST))

    def close(self) -> None:
        """Send zero velocity, then let go of the topics (and the session, if opened here)."""
        try:
            self.pause()
        finally:
            self.node.close()
            if self._own:
                self.session.close()

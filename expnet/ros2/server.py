"""``expnet sim-robot``: the simulated Pioneer as a ROS 2 robot on Zenoh, with p2os2's topics.

It publishes ``experimenter/placed`` (``std_msgs/UInt32``, when the experimenter has just moved the
object), ``pose`` (``nav_msgs/Odometry``), ``gripper_state`` (``p2os_msgs/GripperState``),
``scan`` (``sensor_msgs/LaserScan``) and ``image_raw`` (``sensor_msgs/Image``, rgb8), in that order,
each frame, and drives by ``cmd_vel`` (``geometry_msgs/Twist``).

- **Lockstep** (``lockstep=True``): one 10 Hz frame per ``cmd_vel``. Until the first command the
  first frame is published again every half second, for subscribers that come late. Runs in two
  processes are then as deterministic as in one.
- **Wall clock**: a frame every 100 ms of real time, with the latest command; p2os2's watchdog
  applies: no ``cmd_vel`` for ``watchdog_s`` (200 ms) and the robot is driven at zero velocity.

Commands are quantised to 10⁻⁶ mm/s and deg/s, as a driver's integer units would, so that the
float round trip through SI units changes nothing.
"""

from __future__ import annotations

import queue
import time
from collections.abc import Callable
from typing import Any

from expnet.core.errors import ExpnetError
from expnet.ros2 import messages as m
from expnet.ros2.config import RobotConfig
from expnet.ros2.node import Node
from expnet.sim.staged import StagedPioneer


def quantise(v: float, w: float) -> tuple[float, float]:
    """A command rounded to 10⁻⁶ mm/s and deg/s, as a driver's integer units would (see above)."""
    return round(v, 6), round(w, 6)


class SimRobotServer:
    """Serves a ``StagedPioneer`` on ``config``'s topics over an open Zenoh ``session``."""

    def __init__(
        self,
        staged: StagedPioneer,
        config: RobotConfig,
        session: Any,
        *,
        watchdog_s: float = 0.2,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.staged, self.config, self.watchdog_s, self.clock = staged, config, watchdog_s, clock
        self.commands: queue.Queue[tuple[float, float, float]] = queue.Queue()
        self.frames = 0
        self.refused = 0
        self._announced = 0
        self._sent: list[tuple[str, bytes]] = []
        self.node = Node(session, config, "expnet_sim_robot")
        self._publishers = {
            role: self.node.publisher(role) for role in ("placed", "odometry", "gripper", "scan", "image")
        }
        self.node.subscribe(["cmd_vel"], self._command)

    def _command(self, role: str, data: bytes) -> None:
        try:
            v, w = m.from_twist(m.decode(data, m.TWIST))
        except m.MessageError:
            self.refused += 1
            return
        self.commands.put((v, w, self.clock()))

    def check(self) -> None:
        """Stop, in one line, on a ``cmd_vel`` sample with another type or type hash (rmw_zenoh
        keys): the node drops such samples, so a client with other definitions would otherwise
        drive nothing, silently."""
        if self.node.error is not None:
            raise ExpnetError(f"sim-robot: {self.node.error}")

    @property
    def damaged(self) -> int:
        """``cmd_vel`` samples whose attachment was damaged (counted and dropped)."""
        return self.node.bad_attachments

    def publish(self) -> None:
        """Sense the current frame and publish it on the sensor topics (the image last)."""
        frame = self.staged.sense()
        robot, t = self.staged.robot, frame.time
        assert frame.image is not None  # the simulated camera never drops a frame
        self._sent = [
            ("placed", m.encode(m.count(self.staged.placements), m.COUNT)),
            ("odometry", m.encode(m.odometry(*frame.odometry, t, self.staged.pose()), m.ODOMETRY)),
            ("gripper", m.encode(m.gripper_state(frame.break_beam), m.GRIPPER)),
            (
                "scan",
                m.encode(
                    m.laser_scan(frame.scan, robot.laser.angles, t, robot.laser.max_range), m.LASER_SCAN
                ),
            ),
            ("image", m.encode(m.image(frame.image, t), m.IMAGE)),
        ]
        if self.staged.placements == self._announced:
            self._sent.pop(0)  # announce a placement once, before the frame it changed
        self._announced = self.staged.placements
        self.republish()
        self.frames += 1

    def republish(self) -> None:
        """The last frame's messages again, unchanged (sensing again would draw new noise)."""
        for role, data in self._sent:
            self._publishers[role](data)

    def serve_lockstep(self, idle_timeout_s: float, max_frames: int | None = None) -> int:
        """Publish a frame, then one frame per command, until no command comes for
        ``idle_timeout_s`` or ``max_frames`` frames have been stepped. Returns the frames stepped."""
        self.publish()
        stepped, waited = 0, 0.0
        while max_frames is None or stepped < max_frames:
            try:
                v, w, _ = self.commands.get(timeout=0.5)
            except queue.Empty:
                self.check()
                waited += 0.5
                if waited >= idle_timeout_s:
                    break
                if stepped == 0:
                    self.republish()  # for a subscriber that came after the first frame
                continue
            waited = 0.0
            self.check()
            self.staged.act(*quantise(v, w))
            stepped += 1
            self.publish()
        return stepped

    def serve_clock(self, duration_s: float, rate_hz: float = 10.0) -> int:
        """Step at ``rate_hz`` of real time for ``duration_s``, with the latest command, or zero
        velocity once none has come for ``watchdog_s``. Returns the frames stepped."""
        period, command, heard = 1.0 / rate_hz, (0.0, 0.0), -float("inf")
        start = self.clock()
        stepped = 0
        while self.clock() - start < duration_s:
            self.check()
            tick = start + (stepped + 1) * period
            while True:
                try:
                    v, w, at = self.commands.get_nowait()
                    command, heard = (v, w), at
                except queue.Empty:
                    break
            if self.clock() - heard > self.watchdog_s:
                command = (0.0, 0.0)  # p2os2's watchdog: the driver stops a robot nobody commands
            self.staged.act(*quantise(*command))
            stepped += 1
            self.publish()
            time.sleep(max(0.0, tick - self.clock()))
        return stepped

    def close(self) -> None:
        self.node.close()

"""The Pioneer's 10 Hz loop, through the ``Robot`` protocol only, and study 3's wander and avoidance.

Each frame: sense → perception (hue blob) and break-beam → ``observe`` → behaviour (explore or follow,
§3.2.3) → act. The wander behaviour (drive forward, turning left and right at random intervals) and
laser wall avoidance serve study 3 (§3.3.3).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from expnet.behaviour import Behaviour, Decision, Mode
from expnet.network import ExperienceNetwork
from expnet.params import Params
from expnet.perception import BlobDetector, FrameError
from expnet.planning import GoalLike, as_goal
from expnet.robot import Frame, Robot, check_frame
from expnet.state import FIELDS
from expnet.validate import json_number


@dataclass(frozen=True)
class Perceived:
    """One sensed frame as the EN sees it."""

    frame: Frame
    sensation: dict[str, bool | float]
    experience: int


class Agent:
    """Grounds a network from a robot's frames and drives it with a ``Behaviour``.

    Args:
        robot: anything implementing the ``Robot`` protocol.
        network: the EN to ground (it keeps growing in every behaviour).
        behaviour: explore or follow towards a goal.
        detector: the hue segmentation (Table 4's hue and minimum size by default).

    Three choices come from the behaviour's ``Params`` (README, "Where we differ"):
    ``motor_source`` — links ground the (v, w) the agent sent over the frame (``"commanded"``) or the
    encoders' odometry (``"measured"``, whose transients at each change of action ground motors the
    robot never commanded); ``separate_goal`` — keep the behaviour's goal apart in recognition
    (``observe(separate=goal)``) so that a goal region smaller than the recognition radius (study 2's
    30 px box against a 34.3 px radius) gets goal experiences once the robot has sensed it;
    ``restart_links`` — when E_timeout brings another action without a change of experience, restart
    the link's timing (``ExperienceNetwork.restart_link``) so that each link holds one action.
    """

    def __init__(
        self,
        robot: Robot,
        network: ExperienceNetwork,
        behaviour: Behaviour,
        detector: BlobDetector | None = None,
    ) -> None:
        self.robot = robot
        self.network = network
        self.behaviour = behaviour
        self.detector = detector or BlobDetector.from_params(network.params)
        p = behaviour.params
        self.restart_links = p.restart_links
        self.separate_goal = p.separate_goal
        self.motor_source = p.motor_source
        self._command: tuple[float, float] = (0.0, 0.0)  # sent over the frame now ending
        self._view: tuple[bool, float, float] | None = None  # the last camera frame's (detected, x, y)
        self._held = 0  # dropped camera frames in a row, each holding ``_view``
        self._odometry: tuple[float, float] = (0.0, 0.0)  # the last plausible encoder reading
        self.dropped_frames = 0  # camera frames dropped (and held) so far
        self.encoder_glitches = 0  # encoder readings refused (and held) so far

    def get_state(self) -> dict[str, Any]:
        """The behaviour's state, the command in force and the held readings (the robot and the
        network save their own)."""
        view = None if self._view is None else [self._view[0], *(json_number(v) for v in self._view[1:])]
        return {
            "behaviour": self.behaviour.get_state(),
            "command": list(self._command),
            "view": view,
            "held": self._held,
            "odometry": list(self._odometry),
            "dropped_frames": self.dropped_frames,
            "encoder_glitches": self.encoder_glitches,
        }

    def set_state(self, state: Any, where: str = "agent") -> None:
        F = FIELDS
        keys = {"behaviour", "command", "view", "held", "odometry", "dropped_frames", "encoder_glitches"}
        F.keys(state, keys, where)
        v, w = F.numbers(state["command"], f"{where}.command", 2)
        view = None
        if state["view"] is not None:
            detected, x, y = F.list(state["view"], f"{where}.view", 3)
            xy = [
                math.nan if c is None else F.number(c, f"{where}.view[{k + 1}]") for k, c in enumerate((x, y))
            ]
            view = (F.boolean(detected, f"{where}.view[0]"), xy[0], xy[1])
        held = F.integer(state["held"], f"{where}.held", 0, MAX_HELD_FRAMES + 1)
        ov, ow = F.numbers(state["odometry"], f"{where}.odometry", 2)
        dropped = F.integer(state["dropped_frames"], f"{where}.dropped_frames")
        glitches = F.integer(state["encoder_glitches"], f"{where}.encoder_glitches")
        self.behaviour.set_state(state["behaviour"], f"{where}.behaviour")
        self._command, self._view, self._held, self._odometry = (v, w), view, held, (ov, ow)
        self.dropped_frames, self.encoder_glitches = dropped, glitches

    def perceive(self) -> Perceived:
        """Sense one frame, turn it into a sensation and ground it (Eq. 1–4).

        A frame with parts of the wrong type, shape or dtype, or NaN laser ranges, is refused
        (``FrameError``). Two transient faults are handled instead:

        - a dropped camera frame (``image is None``) holds the last frame's (detected, x, y), with
          the current break-beam; with nothing to hold (just after a pause) it reads as nothing
          seen. More than ``MAX_HELD_FRAMES`` dropped in a row is refused: the camera is gone.
        - an encoder reading that is not finite or beyond the Pioneer's top speed
          (``MAX_SPEED_MM_S``, ``MAX_TURN_DEG_S``) holds the last plausible reading.

        ``dropped_frames`` and ``encoder_glitches`` count them.
        """
        frame = self.robot.sense()
        check_frame(frame)
        if frame.image is not None:
            blob = self.detector.detect(frame.image)
            self._view, self._held = (blob.detected, blob.x, blob.y), 0
        else:
            if self._held >= MAX_HELD_FRAMES:
                raise FrameError(f"the camera dropped more than {MAX_HELD_FRAMES} frames in a row")
            self._held += 1
            self.dropped_frames += 1
        detected, x, y = self._view or (False, math.nan, math.nan)
        sensation = {"detected": detected, "x": x, "y": y, "haptic": bool(frame.break_beam)}
        if plausible_odometry(frame.odometry):
            self._odometry = (float(frame.odometry[0]), float(frame.odometry[1]))
        else:
            self.encoder_glitches += 1
        motor = self._command if self.motor_source == "commanded" else self._odometry
        separate = self.behaviour.goal if self.separate_goal else None
        experience = self.network.observe(sensation, motor, separate=separate)
        return Perceived(frame, sensation, experience)

    def decide(self, experience: int) -> Decision:
        """The behaviour's decision for this frame (§3.2.3), without acting on it."""
        decision = self.behaviour.step(experience)
        if self.restart_links and self.behaviour.timed_out and tuple(decision.motor) != self._command:
            self.network.restart_link()  # a new action: the same one kept on is still one action
        return decision

    def act(self, experience: int) -> Decision:
        """Decide (§3.2.3) and drive for one frame."""
        decision = self.decide(experience)
        self.robot.act(*decision.motor)
        self._command = (float(decision.motor[0]), float(decision.motor[1]))
        return decision

    def drive(self, v: float, w: float) -> None:
        """Send a command that no EN behaviour chose (study 3's wander and wall avoidance)."""
        self.robot.act(v, w)
        self._command = (float(v), float(w))

    def interrupt(self) -> None:
        """The world was changed under the robot (object moved, robot paused): no link across it."""
        self.network.break_chain()
        self.behaviour.reset()
        self._command = (0.0, 0.0)
        self._view, self._held, self._odometry = None, 0, (0.0, 0.0)


MAX_HELD_FRAMES = 10  # dropped camera frames in a row (1 s at 10 Hz) before the camera counts as gone
MAX_SPEED_MM_S = (
    1500.0  # above the Pioneer 3-DX's top speed (1.2 m/s): an encoder reading this fast is a glitch
)
MAX_TURN_DEG_S = 400.0  # likewise above its top turn rate (300 deg/s)


def plausible_odometry(odometry: tuple[float, float]) -> bool:
    """Whether an encoder reading could be real motion (finite, within the robot's top speeds)."""
    v, w = odometry
    return bool(np.isfinite(v) and np.isfinite(w) and abs(v) <= MAX_SPEED_MM_S and abs(w) <= MAX_TURN_DEG_S)


@dataclass(frozen=True)
class RunRecord:
    """What one run to a goal took: frames of active robot time, split by behaviour."""

    frames: int
    explore_frames: int
    follow_frames: int
    reached: bool


def run_to_goal(
    agent: Agent,
    target: GoalLike,
    place_object: Callable[[], object],
    max_frames: int,
) -> RunRecord:
    """Study 1's protocol for one run: place the object, then act until the current experience is a
    goal experience; whenever the object leaves the view, the robot pauses and it is placed again.

    ``place_object()`` pauses the robot and moves the object; its time is not counted.
    """
    goal = as_goal(target)
    place_object()
    agent.interrupt()
    frames = explore = follow = 0
    while frames < max_frames:
        seen = agent.perceive()
        if goal(agent.network.features(seen.experience)):
            return RunRecord(frames, explore, follow, True)
        if not seen.sensation["detected"]:
            place_object()
            agent.interrupt()
            continue
        decision = agent.act(seen.experience)
        frames += 1
        explore += decision.mode is Mode.EXPLORE
        follow += decision.mode is Mode.FOLLOW
    return RunRecord(frames, explore, follow, False)


# --- study 3: wander and laser avoidance ---------------------------------------------------------


@dataclass(frozen=True)
class AvoidParams:
    """Laser wall avoidance: look over ±``sector_deg``; slow from ``slow_m`` and turn hard below it,
    and once turning keep turning until ±``clear_sector_deg`` is free out to ``clear_m``."""

    sector_deg: float = 70.0
    slow_m: float = 0.6
    stop_m: float = 0.3
    turn_deg_s: float = 25.0
    clear_sector_deg: float = 15.0
    clear_m: float = 1.5
    hold_frames: int = 20  # after a turn away from a wall, drive on this long before the EN steers again


def avoid_walls(
    scan: NDArray[np.float64], angles: NDArray[np.float64], p: AvoidParams = AvoidParams()
) -> tuple[float, float]:
    """(speed factor in [0, 1], turn in deg/s) away from the nearest wall ahead; (1, 0) when clear.

    The nearest range within the front sector sets the speed: 1 beyond ``slow_m``, 0 at ``stop_m``.
    The turn goes towards the side (left: angle > 0) whose sector half has more room.
    """
    front = np.abs(angles) <= math.radians(p.sector_deg)
    nearest = float(scan[front].min())
    if nearest >= p.slow_m:
        return 1.0, 0.0
    factor = min(1.0, max(0.0, (nearest - p.stop_m) / (p.slow_m - p.stop_m)))
    left_room = float(scan[front & (angles > 0)].mean())
    right_room = float(scan[front & (angles < 0)].mean())
    return factor, p.turn_deg_s if left_room >= right_room else -p.turn_deg_s


class Wander:
    """Drive forward while turning left and right at random intervals (§3.3.3).

    Args:
        rng: draws the turn changes.
        speed: forward speed, mm/s.
        turn: turn rate while wandering, deg/s.
        interval: range of frames between changes of turning direction.
    """

    def __init__(
        self,
        rng: np.random.Generator,
        speed: float = 100.0,
        turn: float = 5.0,
        interval: tuple[int, int] = (20, 60),
    ) -> None:
        self.rng = rng
        self.speed = speed
        self.turn = turn
        self.interval = interval
        self.direction = 0
        self.avoiding = 0  # the direction of a wall-avoiding turn in progress, or 0
        self.hold = 0  # frames left in which the EN may not steer (just turned away from a wall)
        self._left = 0

    def influence(self, w: float) -> None:
        """A turn commanded by the laser or the EN sets the wander's own direction (smooth hand-over)."""
        if w != 0.0:
            self.direction = 1 if w > 0 else -1

    def step(self) -> tuple[float, float]:
        if self._left <= 0:
            self.direction = -self.direction if self.direction else int(self.rng.choice((-1, 1)))
            self._left = int(self.rng.integers(*self.interval))
        self._left -= 1
        return self.speed, self.direction * self.turn


def study3_command(
    wander: Wander,
    scan: NDArray[np.float64],
    angles: NDArray[np.float64],
    en_motor: tuple[float, ...] | None,
    avoid: AvoidParams = AvoidParams(),
) -> tuple[float, float]:
    """Blend study 3's behaviours into one (v, w): the EN's motor while the object is seen (else the
    wander), with laser avoidance overriding the turn and scaling the speed near walls. A turn away
    from a wall lasts until the way ahead is clear, and the wander then drives on for
    ``hold_frames`` before the EN may steer again."""
    factor, away = avoid_walls(scan, angles, avoid)
    if wander.hold > 0:
        wander.hold -= 1
        en_motor = None  # drive away from the wall first, or the EN may steer straight back to it
    if en_motor is not None:
        v, w = en_motor[0], en_motor[1]
        wander.influence(w)
    else:
        v, w = wander.step()
    if wander.avoiding:
        ahead = np.abs(angles) <= math.radians(avoid.clear_sector_deg)
        if float(scan[ahead].min()) >= avoid.clear_m:
            wander.avoiding = 0  # facing open floor again
            wander.hold = avoid.hold_frames
    elif away != 0.0:
        wander.avoiding = 1 if away > 0 else -1
    if wander.avoiding:
        wander.influence(wander.avoiding)
        w = wander.avoiding * avoid.turn_deg_s
        v = v * factor if v > 0 else v
    return float(v), float(w)


def frames_for(seconds: float, params: Params) -> int:
    """A duration in frames at the robot's rate."""
    return round(seconds * params.frame_rate_hz)

"""The agent: the EN grounded from a robot's frames, through the ``Robot`` protocol only.

Each frame: sense → perception (hue blob) and break-beam → ``observe`` (Eq. 1–4) → a controller's
command (``expnet.robot.control``) → drive. The agent handles the faults a real robot's frames have
(dropped camera frames, encoder glitches) and never talks to MuJoCo.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from expnet.core.behaviour import Behaviour, Decision
from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params
from expnet.core.state import FIELDS
from expnet.core.validate import json_number
from expnet.robot.health import LONG_FOLLOW_S, Health
from expnet.robot.perception import Blob, BlobDetector, Vision
from expnet.robot.protocol import Frame, FrameError, Robot, check_frame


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
        detector: the hue segmentation (Table 4's hue and minimum size by default), or a ``Vision``
            of several named hues (each hue's blob gives three elements of the sensation).

    Three choices come from the behaviour's ``Params`` (docs/paper.md, "Where we differ"):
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
        detector: BlobDetector | Vision | None = None,
    ) -> None:
        self.robot = robot
        self.network = network
        self.behaviour = behaviour
        if not isinstance(detector, Vision):
            detector = Vision.of(detector or BlobDetector.from_params(network.params))
        self.vision = detector
        self.detector = detector.hues[0][1]  # the first hue's
        self._unseen = (False, math.nan, math.nan) * len(detector.hues)
        p = self.params = behaviour.params
        self.restart_links = p.restart_links
        self.separate_goal = p.separate_goal
        self.motor_source = p.motor_source
        self._command: tuple[float, float] = (0.0, 0.0)  # sent over the frame now ending
        self._view: tuple[Any, ...] | None = None  # the last camera frame's (detected, x, y) per hue
        self._held = 0  # dropped camera frames in a row, each holding ``_view``
        self._odometry: tuple[float, float] = (0.0, 0.0)  # the last plausible encoder reading
        self.dropped_frames = 0  # camera frames dropped (and held) so far
        self.encoder_glitches = 0  # encoder readings refused (and held) so far
        self.blob: Blob | None = None  # the last frame's blob (for observers), None before the first
        self.blobs: tuple[Blob, ...] = ()  # the last frame's blob of each hue
        self.health = Health(round(LONG_FOLLOW_S * p.frame_rate_hz))

    def get_state(self) -> dict[str, Any]:
        """The behaviour's state, the command in force and the held readings (the robot and the
        network save their own)."""
        view = None
        if self._view is not None:  # (detected, x, y) of each hue, one flat list
            view = [v if k % 3 == 0 else json_number(v) for k, v in enumerate(self._view)]
        return {
            "behaviour": self.behaviour.get_state(),
            "command": list(self._command),
            "view": view,
            "held": self._held,
            "odometry": list(self._odometry),
            "dropped_frames": self.dropped_frames,
            "encoder_glitches": self.encoder_glitches,
            "health": self.health.get_state(),
        }

    def set_state(self, state: Any, where: str = "agent") -> None:
        F = FIELDS
        keys = {
            "behaviour",
            "command",
            "view",
            "held",
            "odometry",
            "dropped_frames",
            "encoder_glitches",
            "health",
        }
        F.keys(state, keys, where)
        v, w = F.numbers(state["command"], f"{where}.command", 2)
        view = None
        if state["view"] is not None:
            at = f"{where}.view"
            view = tuple(
                F.boolean(v, f"{at}[{k}]")
                if k % 3 == 0
                else math.nan
                if v is None
                else F.number(v, f"{at}[{k}]")
                for k, v in enumerate(F.list(state["view"], at, len(self._unseen)))
            )
        held = F.integer(state["held"], f"{where}.held", 0, self.params.max_held_frames + 1)
        ov, ow = F.numbers(state["odometry"], f"{where}.odometry", 2)
        dropped = F.integer(state["dropped_frames"], f"{where}.dropped_frames")
        glitches = F.integer(state["encoder_glitches"], f"{where}.encoder_glitches")
        self.behaviour.set_state(state["behaviour"], f"{where}.behaviour")
        self.health.set_state(state["health"], f"{where}.health")
        self._command, self._view, self._held, self._odometry = (v, w), view, held, (ov, ow)
        self.dropped_frames, self.encoder_glitches = dropped, glitches

    def perceive(self, frame: Frame | None = None) -> Perceived:
        """Sense one frame (or take ``frame``, already sensed), turn it into a sensation and ground
        it (Eq. 1–4).

        A frame with parts of the wrong type, shape or dtype, or NaN laser ranges, is refused
        (``FrameError``). Two transient faults are handled instead:

        - a dropped camera frame (``image is None``) holds the last frame's (detected, x, y), with
          the current break-beam; with nothing to hold (just after a pause) it reads as nothing
          seen. More than ``params.max_held_frames`` dropped in a row is refused: the camera is gone.
        - an encoder reading that is not finite or beyond the Pioneer's top speed
          (``params.max_speed_mm_s``, ``params.max_turn_deg_s``) holds the last plausible reading.

        ``dropped_frames`` and ``encoder_glitches`` count them.
        """
        frame = self.robot.sense() if frame is None else frame
        check_frame(frame)
        if frame.image is not None:
            blobs = self.blobs = self.vision.look(frame.image, checked=True, plain=frame.plain)
            self.blob = blobs[0]
            self._view, self._held = tuple(v for b in blobs for v in (b.detected, b.x, b.y)), 0
        else:
            if self._held >= self.params.max_held_frames:
                limit = self.params.max_held_frames
                raise FrameError(f"the camera dropped more than {limit} frames in a row")
            self._held += 1
            self.dropped_frames += 1
        sensation: dict[str, bool | float] = dict(
            zip(self.vision.elements, self._view or self._unseen, strict=True)
        )
        sensation["haptic"] = bool(frame.break_beam)
        if plausible_odometry(frame.odometry, self.params):
            self._odometry = (float(frame.odometry[0]), float(frame.odometry[1]))
        else:
            self.encoder_glitches += 1
        motor = self._command if self.motor_source == "commanded" else self._odometry
        separate = self.behaviour.goal if self.separate_goal else None
        experience = self.network.observe(sensation, motor, separate=separate)
        self.health.observed(experience)
        return Perceived(frame, sensation, experience)

    def decide(self, experience: int) -> Decision:
        """The behaviour's decision for this frame (§3.2.3), without acting on it.

        With ``stall_outcomes``, an action that ran E_timeout without a change of experience is
        grounded as an outcome of its own before the behaviour decides again, so that the new
        decision's plan knows the stall.
        """
        stalled = self.params.stall_outcomes and self.behaviour.times_out(experience)
        if stalled:
            self.network.ground_stall()  # the action ran E_timeout and stayed: an outcome of its own
        decision = self.behaviour.step(experience)
        if (
            not stalled
            and self.restart_links
            and self.behaviour.timed_out
            and tuple(decision.motor) != self._command
        ):
            self.network.restart_link()  # a new action: the same one kept on is still one action
        self.health.decided(decision, self.behaviour.decided)
        return decision

    def drive(self, v: float, w: float) -> None:
        """Drive at (v mm/s, w deg/s) for one frame: what links ground when ``motor_source`` is
        ``"commanded"``."""
        self.robot.act(v, w)
        self._command = (float(v), float(w))

    def interrupt(self) -> None:
        """The world was changed under the robot (object moved, robot paused): no link across it."""
        self.network.break_chain()
        self.behaviour.reset()
        self.health.interrupted()
        self._command = (0.0, 0.0)
        self._view, self._held, self._odometry = None, 0, (0.0, 0.0)


def plausible_odometry(odometry: tuple[float, float], params: Params) -> bool:
    """Whether an encoder reading could be real motion (finite, within ``max_speed_mm_s`` and
    ``max_turn_deg_s``, which lie above the robot's top speeds)."""
    v, w = odometry
    return bool(
        np.isfinite(v)
        and np.isfinite(w)
        and abs(v) <= params.max_speed_mm_s
        and abs(w) <= params.max_turn_deg_s
    )

"""What the agent needs of a robot: the ``Robot`` protocol and the ``Frame`` it senses.

The simulated Pioneer (``expnet.sim.SimPioneer``) is one implementation; a bridge to a real robot
(ROS, ARIA) would be another. The agent never talks to MuJoCo directly.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class Frame:
    """One frame of the robot's senses.

    Attributes:
        image: the camera image, H×W×3 RGB uint8 (240×320 on the Pioneer), or ``None`` if dropped.
        break_beam: the gripper's infrared break-beam.
        scan: laser ranges in metres, right to left over the field of view.
        odometry: (v mm/s, w deg/s) measured by the encoders over the frame that led here.
        time: seconds of robot time since the start.
    """

    image: NDArray[np.uint8] | None
    break_beam: bool
    scan: NDArray[np.float64]
    odometry: tuple[float, float]
    time: float


@runtime_checkable
class Robot(Protocol):
    """A robot driven frame by frame at a constant rate."""

    def sense(self) -> Frame:
        """The current frame."""
        ...

    def act(self, v: float, w: float) -> None:
        """Drive at v mm/s forward and w deg/s to the left for one frame period."""
        ...

    def pause(self) -> None:
        """Stop and stand still (while the experimenter moves the object)."""
        ...

"""What the agent needs of a robot: the ``Robot`` protocol, the ``Frame`` it senses, and its checks.

This is the seam a bridge to a real robot implements; it needs numpy only (no OpenCV, no MuJoCo).

The simulated Pioneer (``expnet.sim.SimPioneer``) is one implementation; a bridge to a real robot
(ROS, ARIA) would be another. The agent never talks to MuJoCo directly.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from expnet.core.errors import ExpnetError
from expnet.core.validate import is_finite, shorten


class FrameError(ExpnetError, ValueError):
    """A camera frame has the wrong shape, dtype or content."""


def check_image(image: object) -> None:
    """Refuse anything but an H×W×3 uint8 image with a clear error."""
    if not isinstance(image, np.ndarray):
        raise FrameError(f"a camera frame must be a numpy array, got {type(image).__name__}")
    if image.ndim != 3 or image.shape[2] != 3 or image.shape[0] < 1 or image.shape[1] < 1:
        raise FrameError(f"a camera frame must be H×W×3 (RGB), got shape {image.shape}")
    if image.dtype != np.uint8:
        raise FrameError(f"a camera frame must be uint8, got {image.dtype}")


@dataclass(frozen=True)
class Plain:
    """What a simulated camera knows of its image, that perception may skip: outside ``box`` (left,
    top, width, height, in pixels) every pixel is of a plain colour (the floor's, or beyond it) whose
    saturation, after the camera's noise, is at most ``saturation`` (OpenCV's HSV, 0–255).

    A detector whose least saturation is above it can find no pixel of its hue outside the box, so
    it looks inside the box alone and finds the same blob (``BlobDetector.detect``). A real camera
    knows nothing of the kind: its frames have no ``Plain``.
    """

    box: tuple[int, int, int, int]
    saturation: int


@dataclass(frozen=True)
class Frame:
    """One frame of the robot's senses.

    Attributes:
        image: the camera image, H×W×3 RGB uint8 (240×320 on the Pioneer), or ``None`` if dropped.
        break_beam: the gripper's infrared break-beam.
        scan: laser ranges in metres, right to left over the field of view.
        odometry: (v mm/s, w deg/s) measured by the encoders over the frame that led here.
        time: seconds of robot time since the start.
        plain: where a simulated camera's image is plain (``Plain``), or ``None`` (look at it all).
    """

    image: NDArray[np.uint8] | None
    break_beam: bool
    scan: NDArray[np.float64]
    odometry: tuple[float, float]
    time: float
    plain: Plain | None = None


def check_frame(frame: Frame) -> None:
    """Refuse a frame whose parts have the wrong type, shape or dtype (``FrameError``, one line).

    A dropped image (``None``) and non-finite odometry are not refused: they are transient faults
    that the agent handles (``expnet.robot.agent.Agent.perceive``). NaN laser ranges are refused; +inf
    means "no return" and is allowed.
    """
    if not isinstance(frame, Frame):
        raise FrameError(f"a robot must sense a Frame, got {type(frame).__name__}")
    if frame.image is not None:
        check_image(frame.image)
        if frame.plain is not None:
            check_plain(frame.plain, frame.image)
    if not isinstance(frame.break_beam, (bool, np.bool_)):
        raise FrameError(f"break_beam must be a bool, got {shorten(frame.break_beam)}")
    scan = frame.scan
    if not isinstance(scan, np.ndarray) or scan.ndim != 1 or scan.dtype.kind != "f":
        raise FrameError(f"scan must be a 1-D float array, got {shorten(scan)}")
    if np.isnan(scan).any():
        raise FrameError(f"scan has {int(np.isnan(scan).sum())} NaN ranges")
    odometry = frame.odometry
    if (
        not isinstance(odometry, (tuple, list))
        or len(odometry) != 2
        or not all(
            isinstance(v, (int, float, np.number)) and not isinstance(v, (bool, np.bool_)) for v in odometry
        )
    ):
        raise FrameError(f"odometry must be two numbers (v mm/s, w deg/s), got {shorten(odometry)}")
    if not is_finite(frame.time):
        raise FrameError(f"time must be a finite number, got {shorten(frame.time)}")


def check_plain(plain: object, image: NDArray[np.uint8]) -> None:
    """Refuse a ``Plain`` whose box is not whole pixels inside ``image`` or whose saturation is not
    an integer in 0–255 (``FrameError``, one line)."""
    if not isinstance(plain, Plain):
        raise FrameError(f"plain must be a Plain or None, got {type(plain).__name__}")
    box = plain.box
    whole = isinstance(box, tuple) and len(box) == 4 and all(type(v) is int for v in box)
    height, width = image.shape[:2]
    if not whole or min(box) < 0 or box[0] + box[2] > width or box[1] + box[3] > height:
        raise FrameError(f"plain.box must be (left, top, width, height) inside the image, got {shorten(box)}")
    if type(plain.saturation) is not int or not 0 <= plain.saturation <= 255:
        raise FrameError(f"plain.saturation must be an integer in 0–255, got {shorten(plain.saturation)}")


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

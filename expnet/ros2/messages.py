"""The ROS 2 messages a Pioneer speaks, as CDR bytes, through ``rosbags``' pure-Python typestore.

ROS 2 uses SI units (REP 103): m/s, rad/s, metres, radians; expnet uses mm/s and deg/s (Table 3).
The conversions happen here and nowhere else. Every ``read_*`` refuses bytes that do not decode as
the expected type with one line (``MessageError``).

``p2os_msgs/msg/GripperState`` (the p2os2 driver's gripper, break-beam in ``grip.inner_beam``) is
not in the standard typestore: it is registered from its ``.msg`` definitions below.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from expnet.core.errors import ExpnetError

GRIP_STATE = """\
uint32 state
int32 dir
bool inner_beam
bool outer_beam
bool left_contact
bool right_contact
"""
LIFT_STATE = """\
int32 state
int32 dir
float32 position
"""
GRIPPER_STATE = """\
p2os_msgs/GripState grip
p2os_msgs/LiftState lift
"""

TWIST = "geometry_msgs/msg/Twist"
ODOMETRY = "nav_msgs/msg/Odometry"
LASER_SCAN = "sensor_msgs/msg/LaserScan"
IMAGE = "sensor_msgs/msg/Image"
COMPRESSED_IMAGE = "sensor_msgs/msg/CompressedImage"
GRIPPER = "p2os_msgs/msg/GripperState"
COUNT = "std_msgs/msg/UInt32"


class MessageError(ExpnetError, ValueError):
    """Bytes that are not the message they should be."""


def _p2os_types() -> dict[str, Any]:
    types: dict[str, Any] = {}
    for name, text in (("GripState", GRIP_STATE), ("LiftState", LIFT_STATE), ("GripperState", GRIPPER_STATE)):
        types.update(get_types_from_msg(text, f"p2os_msgs/msg/{name}"))
    return types


P2OS_TYPES = _p2os_types()  # p2os_msgs' definitions, for any distribution's typestore


def _typestore() -> Any:
    store = get_typestore(Stores.ROS2_HUMBLE)
    store.register(P2OS_TYPES)
    return store


STORE = _typestore()
T = STORE.types


def encode(message: Any, msgtype: str) -> bytes:
    """A message as CDR bytes (little endian, with the 4-byte encapsulation header)."""
    return bytes(STORE.serialize_cdr(message, msgtype))


def decode(data: bytes, msgtype: str) -> Any:
    """CDR bytes as a message of ``msgtype``; ``MessageError`` if they are not one."""
    try:
        return STORE.deserialize_cdr(data, msgtype)
    except Exception as err:  # rosbags raises assorted errors on truncated or foreign bytes
        raise MessageError(f"{len(data)} bytes are not a {msgtype}: {err}") from None


def stamp(seconds: float) -> Any:
    """A ``builtin_interfaces/msg/Time``."""
    sec, nanosec = divmod(round(seconds * 1e9), 10**9)
    return T["builtin_interfaces/msg/Time"](sec=int(sec), nanosec=int(nanosec))


def seconds(time: Any) -> float:
    """A ``builtin_interfaces/Time`` in seconds."""
    return float(time.sec) + float(time.nanosec) * 1e-9


def header(time_s: float, frame_id: str) -> Any:
    """A ``std_msgs/Header`` stamped ``time_s`` seconds, in frame ``frame_id``."""
    return T["std_msgs/msg/Header"](stamp=stamp(time_s), frame_id=frame_id)


def _vector(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> Any:
    return T["geometry_msgs/msg/Vector3"](x=float(x), y=float(y), z=float(z))


def twist(v_mm_s: float, w_deg_s: float) -> Any:
    """A ``Twist`` for (v mm/s forward, w deg/s left)."""
    return T[TWIST](linear=_vector(x=v_mm_s / 1000.0), angular=_vector(z=math.radians(w_deg_s)))


def from_twist(message: Any) -> tuple[float, float]:
    """(v mm/s, w deg/s) of a ``Twist``."""
    return float(message.linear.x) * 1000.0, math.degrees(float(message.angular.z))


def odometry(v_mm_s: float, w_deg_s: float, time_s: float, pose: tuple[float, float, float]) -> Any:
    """An ``Odometry`` whose twist is the encoders' (v, w) and whose pose is (x, y, yaw)."""
    x, y, yaw = pose
    quaternion = T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))
    point = T["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=0.0)
    pose_msg = T["geometry_msgs/msg/PoseWithCovariance"](
        pose=T["geometry_msgs/msg/Pose"](position=point, orientation=quaternion), covariance=np.zeros(36)
    )
    twist_msg = T["geometry_msgs/msg/TwistWithCovariance"](
        twist=twist(v_mm_s, w_deg_s), covariance=np.zeros(36)
    )
    return T[ODOMETRY](
        header=header(time_s, "odom"), child_frame_id="base_link", pose=pose_msg, twist=twist_msg
    )


def from_odometry(message: Any) -> tuple[float, float]:
    """An ``Odometry``'s twist as (v mm/s, w deg/s)."""
    return from_twist(message.twist.twist)


def laser_scan(
    ranges: NDArray[np.float64], angles: NDArray[np.float64], time_s: float, range_max: float
) -> Any:
    """A ``LaserScan`` of ``ranges`` at evenly spaced ``angles`` (radians, right to left)."""
    step = float(angles[1] - angles[0]) if len(angles) > 1 else 0.0
    return T[LASER_SCAN](
        header=header(time_s, "laser"), angle_min=float(angles[0]), angle_max=float(angles[-1]),
        angle_increment=step, time_increment=0.0, scan_time=0.1, range_min=0.02, range_max=float(range_max),
        ranges=np.asarray(ranges, dtype=np.float32), intensities=np.zeros(0, dtype=np.float32),
    )  # fmt: skip


def from_laser_scan(message: Any) -> NDArray[np.float64]:
    """The ranges in metres, right to left; returns beyond ``range_max`` (or none) are +inf."""
    ranges = np.asarray(message.ranges, dtype=np.float64)
    return np.where(np.isfinite(ranges) & (ranges <= message.range_max), ranges, np.inf)


def image(rgb: NDArray[np.uint8], time_s: float) -> Any:
    """An ``rgb8`` ``Image``."""
    height, width = rgb.shape[:2]
    return T[IMAGE](
        header=header(time_s, "camera"), height=height, width=width, encoding="rgb8", is_bigendian=0,
        step=3 * width, data=np.ascontiguousarray(rgb, dtype=np.uint8).reshape(-1),
    )  # fmt: skip


def from_image(message: Any) -> NDArray[np.uint8]:
    """An ``Image`` (``rgb8`` or ``bgr8``) as H×W×3 RGB; other encodings are refused."""
    encoding = str(message.encoding)
    if encoding not in ("rgb8", "bgr8"):
        raise MessageError(f"camera image encoding {encoding!r} is not supported (rgb8 or bgr8)")
    h, w, step = int(message.height), int(message.width), int(message.step)
    data = np.asarray(message.data, dtype=np.uint8)
    if h < 1 or w < 1 or step < 3 * w or data.size < h * step:
        raise MessageError(f"camera image of {w}×{h}, step {step}, has {data.size} bytes")
    rows = data[: h * step].reshape(h, step)[:, : 3 * w].reshape(h, w, 3)
    return np.ascontiguousarray(rows if encoding == "rgb8" else rows[:, :, ::-1])


def from_compressed_image(message: Any) -> NDArray[np.uint8]:
    """A ``CompressedImage`` (JPEG or PNG) decoded by OpenCV, as H×W×3 RGB."""
    import cv2

    bgr = cv2.imdecode(np.asarray(message.data, dtype=np.uint8), cv2.IMREAD_COLOR)
    if bgr is None:
        raise MessageError(f"compressed camera image ({message.format!r}) does not decode")
    return np.ascontiguousarray(bgr[:, :, ::-1])


def gripper_state(inner_beam: bool) -> Any:
    """A ``p2os_msgs/GripperState`` with the inner break-beam set (paddles open, lift down)."""
    grip = T["p2os_msgs/msg/GripState"](
        state=1, dir=0, inner_beam=bool(inner_beam), outer_beam=False, left_contact=False, right_contact=False
    )
    return T[GRIPPER](grip=grip, lift=T["p2os_msgs/msg/LiftState"](state=0, dir=0, position=0.0))


def from_gripper_state(message: Any) -> bool:
    """A ``p2os_msgs/GripperState``'s inner break-beam."""
    return bool(message.grip.inner_beam)


def count(n: int) -> Any:
    """A ``std_msgs/UInt32``: the experimenter's placements so far (``sim-robot`` only)."""
    return T[COUNT](data=int(n))

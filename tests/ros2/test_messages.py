"""CDR bytes of the ROS 2 messages, checked by hand and round-tripped."""

import math
import struct

import numpy as np
import pytest

from expnet.ros2 import messages as m


def test_twist_is_the_encapsulation_header_then_six_little_endian_doubles():
    data = m.encode(m.twist(100.0, 5.0), m.TWIST)
    # CDR_LE encapsulation (0x0001) and two option bytes, then linear xyz and angular xyz in SI units
    expected = bytes([0, 1, 0, 0]) + struct.pack("<6d", 0.1, 0.0, 0.0, 0.0, 0.0, math.radians(5.0))
    assert data == expected
    assert len(data) == 52


def test_twist_round_trip_gives_mm_per_s_and_deg_per_s():
    v, w = m.from_twist(m.decode(m.encode(m.twist(-100.0, -25.0), m.TWIST), m.TWIST))
    assert v == pytest.approx(-100.0, abs=1e-12) and w == pytest.approx(-25.0, abs=1e-12)


def test_odometry_round_trip_keeps_twist_pose_and_stamp():
    msg = m.decode(m.encode(m.odometry(96.5, -4.9, 12.3, (1.0, -2.0, 0.5)), m.ODOMETRY), m.ODOMETRY)
    assert m.from_odometry(msg) == pytest.approx((96.5, -4.9))
    assert m.seconds(msg.header.stamp) == pytest.approx(12.3, abs=1e-9)
    assert msg.pose.pose.orientation.z == pytest.approx(math.sin(0.25))
    assert msg.header.frame_id == "odom"


def test_stamp_never_rounds_backwards():
    # 1.9999999999 s must not become sec=1, nanosec=0
    assert m.seconds(m.stamp(1.9999999999)) == pytest.approx(2.0, abs=1e-9)
    assert (m.stamp(2.5).sec, m.stamp(2.5).nanosec) == (2, 500_000_000)


def test_laser_scan_round_trip_is_float32_and_right_to_left():
    angles = np.linspace(-math.radians(120), math.radians(120), 7)
    ranges = np.array([0.5, 1.0, 1.5, 4.0, 2.0, 0.25, 3.0])
    msg = m.decode(m.encode(m.laser_scan(ranges, angles, 1.0, 4.0), m.LASER_SCAN), m.LASER_SCAN)
    assert msg.angle_min == pytest.approx(angles[0]) and msg.angle_increment == pytest.approx(
        angles[1] - angles[0]
    )
    np.testing.assert_allclose(m.from_laser_scan(msg), ranges)  # all exact in float32


def test_laser_ranges_beyond_range_max_or_nan_read_as_no_return():
    msg = m.decode(m.encode(m.laser_scan(np.array([1.0, 9.0, np.nan]), np.array([-1.0, 0.0, 1.0]), 0.0, 4.0),
                            m.LASER_SCAN), m.LASER_SCAN)  # fmt: skip
    assert m.from_laser_scan(msg).tolist() == [1.0, math.inf, math.inf]


def test_image_round_trip_is_exact_and_bgr8_is_swapped():
    rgb = np.random.default_rng(0).integers(0, 256, (24, 32, 3), dtype=np.uint8)
    msg = m.decode(m.encode(m.image(rgb, 0.1), m.IMAGE), m.IMAGE)
    assert (msg.width, msg.height, msg.step, msg.encoding) == (32, 24, 96, "rgb8")
    np.testing.assert_array_equal(m.from_image(msg), rgb)
    bgr = m.T[m.IMAGE](header=m.header(0.0, "c"), height=24, width=32, encoding="bgr8", is_bigendian=0, step=96,
                       data=rgb[:, :, ::-1].reshape(-1).copy())  # fmt: skip
    np.testing.assert_array_equal(m.from_image(bgr), rgb)


def test_image_with_row_padding_drops_the_padding():
    rgb = np.arange(2 * 3 * 3, dtype=np.uint8).reshape(2, 3, 3)
    padded = np.concatenate([rgb.reshape(2, 9), np.zeros((2, 3), np.uint8)], axis=1).reshape(-1)
    msg = m.T[m.IMAGE](header=m.header(0.0, "c"), height=2, width=3, encoding="rgb8", is_bigendian=0, step=12,
                       data=padded)  # fmt: skip
    np.testing.assert_array_equal(m.from_image(msg), rgb)


def test_unsupported_encoding_and_short_data_are_refused():
    msg = m.T[m.IMAGE](header=m.header(0.0, "c"), height=2, width=2, encoding="mono8", is_bigendian=0, step=2,
                       data=np.zeros(4, np.uint8))  # fmt: skip
    with pytest.raises(m.MessageError, match="mono8"):
        m.from_image(msg)
    short = m.T[m.IMAGE](header=m.header(0.0, "c"), height=2, width=2, encoding="rgb8", is_bigendian=0, step=6,
                         data=np.zeros(5, np.uint8))  # fmt: skip
    with pytest.raises(m.MessageError, match="5 bytes"):
        m.from_image(short)


def test_compressed_jpeg_decodes_through_opencv():
    cv2 = pytest.importorskip("cv2")
    rgb = np.zeros((16, 16, 3), np.uint8)
    rgb[:, :8] = (0, 0, 255)  # blue left half
    ok, jpeg = cv2.imencode(".jpg", rgb[:, :, ::-1])
    assert ok
    msg = m.T[m.COMPRESSED_IMAGE](header=m.header(0.0, "c"), format="jpeg", data=jpeg.reshape(-1))
    out = m.from_compressed_image(m.decode(m.encode(msg, m.COMPRESSED_IMAGE), m.COMPRESSED_IMAGE))
    assert out.shape == (16, 16, 3)
    assert out[8, 2, 2] > 200 and out[8, 2, 0] < 50  # still blue, in RGB order
    bad = m.T[m.COMPRESSED_IMAGE](header=m.header(0.0, "c"), format="jpeg", data=np.zeros(10, np.uint8))
    with pytest.raises(m.MessageError, match="does not decode"):
        m.from_compressed_image(bad)


def test_gripper_state_is_registered_from_its_msg_and_carries_the_inner_beam():
    data = m.encode(m.gripper_state(True), m.GRIPPER)
    # header, uint32 state, int32 dir, 4 bools, then (aligned to 4) int32 state, int32 dir, float32 position
    assert data == bytes([0, 1, 0, 0]) + struct.pack(
        "<Ii4?ii f".replace(" ", ""), 1, 0, True, False, False, False, 0, 0, 0.0
    )
    assert m.from_gripper_state(m.decode(data, m.GRIPPER)) is True
    assert m.from_gripper_state(m.decode(m.encode(m.gripper_state(False), m.GRIPPER), m.GRIPPER)) is False


@pytest.mark.parametrize("data", [b"", b"\x00\x01\x00\x00", b"\x00\x01\x00\x00\x01\x02", b"garbage!" * 3])
def test_bytes_that_are_not_a_twist_are_refused_in_one_line(data):
    with pytest.raises(m.MessageError) as err:
        m.from_twist(m.decode(data, m.TWIST))
    assert "\n" not in str(err.value) and "Twist" in str(err.value)

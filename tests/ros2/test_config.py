"""The robot config: p2os2's topics by default, keys as zenoh-bridge-ros2dds maps them."""

import pytest

from expnet.ros2 import messages as m
from expnet.ros2.config import ConfigError, RobotConfig


def test_defaults_are_p2os2s_topics_on_loopback():
    c = RobotConfig()
    assert [c.key(r) for r in ("cmd_vel", "odometry", "gripper", "scan", "image")] == [
        "cmd_vel", "pose", "gripper_state", "scan", "image_raw"]  # fmt: skip
    assert c.topics["image"].type == m.IMAGE and c.topics["odometry"].type == m.ODOMETRY
    assert c.endpoints == ("tcp/127.0.0.1:7447",) and c.multicast_scouting is False
    assert c.limits == (1200.0, 300.0) and c.stale_s == 0.5


def test_keys_drop_the_leading_slash_and_go_under_the_namespace(tmp_path):
    f = tmp_path / "robot.toml"
    f.write_text('namespace = "/pioneer1/"\nzenoh_config = "z.json5"\n[topics]\nodometry = "/odom"\n'
                 'image = {name = "/camera/image/compressed", type = "sensor_msgs/msg/CompressedImage"}\n')  # fmt: skip
    c = RobotConfig.from_toml(f)
    assert c.key("odometry") == "pioneer1/odom" and c.key("cmd_vel") == "pioneer1/cmd_vel"
    assert (
        c.key("image") == "pioneer1/camera/image/compressed" and c.topics["image"].type == m.COMPRESSED_IMAGE
    )
    assert c.zenoh_config == tmp_path / "z.json5"  # relative to the robot config


def test_a_missing_zenoh_config_file_is_refused():
    from expnet.ros2.config import open_session

    with pytest.raises(ConfigError, match="zenoh config"):
        open_session(RobotConfig(zenoh_config="/nonexistent/z.json5"), listen=False)  # type: ignore[arg-type]


def test_an_endpoint_replaces_the_configs_own():
    assert RobotConfig().with_endpoint("tcp/127.0.0.1:9000").endpoints == ("tcp/127.0.0.1:9000",)
    assert RobotConfig().with_endpoint(None) == RobotConfig()

"""Ros2Robot and sim-robot over real Zenoh sessions on loopback (never multicast)."""

import json
import math
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

from expnet.core.errors import ExpnetError
from expnet.core.params import Params
from expnet.core.seeds import generators
from expnet.robot.protocol import FrameError
from expnet.ros2 import messages as m
from expnet.ros2.config import RobotConfig, declare_publisher, open_session
from expnet.ros2.robot import Ros2Robot
from expnet.ros2.server import SimRobotServer
from expnet.sim.staged import StagedPioneer


def free_endpoint() -> str:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return f"tcp/127.0.0.1:{s.getsockname()[1]}"


@pytest.fixture
def pair():
    """A listening session (the robot's side) and the config to reach it."""
    config = RobotConfig().with_endpoint(free_endpoint())
    robot_side = open_session(config, listen=True)
    yield config, robot_side
    robot_side.close()


def wait_for(condition, timeout=5.0):
    end = time.monotonic() + timeout
    while not condition() and time.monotonic() < end:
        time.sleep(0.01)
    return condition()


def test_commands_are_refused_beyond_the_pioneers_limits_and_capped_at_max_speed(pair):
    config, side = pair
    heard = []
    sub = side.declare_subscriber(
        "cmd_vel", lambda s: heard.append(m.from_twist(m.decode(s.payload.to_bytes(), m.TWIST)))
    )
    robot = Ros2Robot(config, max_speed=(50.0, 3.0))
    try:
        assert wait_for(lambda: (robot.act(100.0, -5.0), len(heard) > 0)[1])
        assert heard[-1] == pytest.approx((50.0, -3.0))  # capped, sign kept
        for v, w in ((1300.0, 0.0), (0.0, -301.0), (math.nan, 0.0)):
            with pytest.raises(ExpnetError, match="beyond the robot's limits"):
                robot.act(v, w)
    finally:
        robot.close()
    assert wait_for(lambda: heard[-1] == (0.0, 0.0))  # close sends zero velocity
    sub.undeclare()


def test_a_robot_whose_odometry_stops_is_refused_in_one_line(pair):
    config, side = pair
    robot = Ros2Robot(config)
    pubs = {r: declare_publisher(side, config.key(r)) for r in ("odometry", "gripper", "image")}
    image = m.encode(m.image(np.zeros((24, 32, 3), np.uint8), 0.0), m.IMAGE)
    try:
        time.sleep(0.3)
        pubs["odometry"].put(m.encode(m.odometry(0, 0, 0.0, (0, 0, 0)), m.ODOMETRY))
        pubs["gripper"].put(m.encode(m.gripper_state(False), m.GRIPPER))
        pubs["image"].put(image)
        robot.wait_ready(5.0)
        frame = robot.sense()
        assert frame.image.shape == (24, 32, 3) and frame.break_beam is False and frame.scan.size == 0
        time.sleep(0.6)  # odometry and beam now older than stale_s = 0.5 s
        pubs["image"].put(m.encode(m.image(np.zeros((24, 32, 3), np.uint8), 0.1), m.IMAGE))
        with pytest.raises(FrameError) as err:
            robot.sense()
        assert "pose: last message" in str(err.value) and "\n" not in str(err.value)
    finally:
        robot.close()


def test_no_new_image_is_a_dropped_frame_not_an_error(pair):
    config, side = pair
    robot = Ros2Robot(RobotConfig(**{**config.__dict__, "image_timeout_s": 0.2}))
    pubs = {r: declare_publisher(side, config.key(r)) for r in ("odometry", "gripper", "image")}
    try:
        time.sleep(0.3)
        for p, data in ((pubs["odometry"], m.encode(m.odometry(0, 0, 0.0, (0, 0, 0)), m.ODOMETRY)),
                        (pubs["gripper"], m.encode(m.gripper_state(True), m.GRIPPER)),
                        (pubs["image"], m.encode(m.image(np.zeros((4, 4, 3), np.uint8), 0.0), m.IMAGE))):  # fmt: skip
            p.put(data)
        robot.wait_ready(5.0)
        assert robot.sense().image is not None
        frame = robot.sense()  # the same image again: none new within 0.2 s
        assert frame.image is None and frame.break_beam is True and robot.dropped == 1
    finally:
        robot.close()


def test_bytes_that_are_not_the_topics_type_are_refused(pair):
    config, side = pair
    robot = Ros2Robot(config)
    try:
        time.sleep(0.3)
        declare_publisher(side, "pose").put(b"\x00\x01\x00\x00garbage")
        assert wait_for(lambda: robot._error is not None)
        with pytest.raises(FrameError, match=r"pose: .* not a nav_msgs/msg/Odometry"):
            robot.sense()
    finally:
        robot.close()


def test_sim_robot_watchdog_stops_a_robot_nobody_commands():
    params = Params()
    config = RobotConfig().with_endpoint(free_endpoint())
    session = open_session(config, listen=True)
    staged = StagedPioneer("open_floor", generators(0, "watchdog", 3), params)
    server = SimRobotServer(staged, config, session)
    start = staged.pose()
    server.commands.put((200.0, 0.0, time.monotonic()))  # one command, then silence
    try:
        frames = server.serve_clock(duration_s=1.0)
    finally:
        server.close()
        session.close()
    travelled = math.hypot(staged.pose()[0] - start[0], staged.pose()[1] - start[1])
    assert frames >= 8
    # at 200 mm/s the robot would go 0.2 m in 1 s; the watchdog stops it after 0.2 s (≈ 4 cm + braking)
    assert travelled < 0.08


def run_cli(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "expnet.cli", *args], capture_output=True, text=True,
                          timeout=timeout)  # fmt: skip


def test_run_over_ros2_against_sim_robot_gives_the_network_run_sim_gives(tmp_path):
    grounded = tmp_path / "grounded.json"
    done = run_cli("run", "--robot", "sim", "--seed", "5", "--duration", "900", "--reaches", "10",
                   "--save-network", str(grounded))  # fmt: skip
    assert done.returncode == 0, done.stderr
    endpoint = free_endpoint()
    server = subprocess.Popen([sys.executable, "-m", "expnet.cli", "sim-robot", "--lockstep", "--seed", "9",
                               "--listen", endpoint, "--idle-timeout", "5"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    try:
        over = run_cli("run", "--robot", "ros2", "--endpoint", endpoint, "--seed", "9", "--network",
                       str(grounded), "--reaches", "2", "--save-network", str(tmp_path / "ros2.json"))  # fmt: skip
    finally:
        _, err = server.communicate(timeout=30)
    assert over.returncode == 0, over.stderr
    assert "reached haptic 2 time(s)" in over.stdout
    local = run_cli("run", "--robot", "sim", "--seed", "9", "--network", str(grounded), "--reaches", "2",
                    "--save-network", str(tmp_path / "sim.json"))  # fmt: skip
    assert local.returncode == 0, local.stderr
    said = lambda done: " ".join(done.stdout.split()).split(", saved to")[0]  # noqa: E731
    assert said(over) == said(local)
    ros2, sim = (json.loads((tmp_path / f).read_text()) for f in ("ros2.json", "sim.json"))
    assert ros2 == sim
    # the runs went on grounding the loaded network: its experiences kept, visited again, links traversed
    before = json.loads(grounded.read_text())
    n = len(before["experiences"])
    assert [e["id"] for e in sim["experiences"][:n]] == [e["id"] for e in before["experiences"]]
    assert sum(e["count"] for e in sim["experiences"][:n]) > sum(e["count"] for e in before["experiences"])
    assert sum(link["count"] for link in sim["links"]) > sum(link["count"] for link in before["links"])
    assert server.returncode == 0, err


def test_run_over_ros2_with_no_robot_fails_in_one_line():
    done = run_cli("run", "--robot", "ros2", "--endpoint", free_endpoint(), "--ready-timeout", "0.5")
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "is the robot (or sim-robot) running?" in done.stderr

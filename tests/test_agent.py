import math

import numpy as np
import pytest

from expnet import Behaviour, ExperienceNetwork, Params, goal, goal_box
from expnet.agent import Agent, AvoidParams, Wander, avoid_walls, run_to_goal, study3_command
from expnet.robot import Frame, Robot

BLUE = (40, 122, 230)
ANGLES = np.radians(np.linspace(-120, 120, 241))


class ScriptedRobot:
    """A robot whose blob moves down the image by 10 px per frame of forward motion."""

    def __init__(self) -> None:
        self.y = 20.0
        self.sent: list[tuple[float, float]] = []
        self.paused = 0

    def sense(self) -> Frame:
        image = np.full((240, 320, 3), 120, dtype=np.uint8)
        top = int(self.y)
        image[max(top - 15, 0) : top + 15, 145:175] = BLUE
        return Frame(image, self.y >= 225, np.full(241, 4.0), (0.0, 0.0), 0.0)

    def act(self, v: float, w: float) -> None:
        self.sent.append((v, w))
        self.y += 10.0 * np.sign(v)

    def pause(self) -> None:
        self.paused += 1


def test_scripted_robot_is_a_robot():
    assert isinstance(ScriptedRobot(), Robot)


def test_agent_reaches_the_goal_and_grounds_commanded_motors():
    robot = ScriptedRobot()
    net = ExperienceNetwork.pioneer()
    params = Params()
    behaviour = Behaviour(net, goal(haptic=True), np.random.default_rng(0), params)
    agent = Agent(robot, net, behaviour)

    def place():
        robot.y = 20.0
        robot.pause()

    record = run_to_goal(agent, goal(haptic=True), place, max_frames=5000)
    assert record.reached and record.frames == record.explore_frames + record.follow_frames
    assert {tuple(m) for m in net.arrays()["motor"]} <= set(params.actions)  # commanded, exactly
    # a second run from the top follows the grounded path: 21 frames of forward motion
    record = run_to_goal(agent, goal(haptic=True), place, max_frames=5000)
    assert record.reached and record.follow_frames > 0


def test_restart_link_on_a_timeout_with_a_new_action():
    net = ExperienceNetwork.pioneer()
    net.observe({"detected": True, "x": 10.0, "y": 10.0, "haptic": False}, (0.0, 0.0))
    for _ in range(10):
        net.observe({"detected": True, "x": 10.0, "y": 10.0, "haptic": False}, (100.0, 0.0))
    net.restart_link()
    for _ in range(3):
        net.observe({"detected": True, "x": 10.0, "y": 10.0, "haptic": False}, (0.0, 5.0))
    net.observe({"detected": True, "x": 100.0, "y": 10.0, "haptic": False}, (0.0, 5.0))
    (link,) = net.links
    assert link.time == 4.0 and link.motor == pytest.approx((0.0, 5.0))


def test_separate_goal_creates_a_goal_experience_inside_a_small_box():
    # An experience at (50, 60) would claim (50, 80) (20 px < 34.3 px); kept apart, the box gets its own.
    target = goal_box(50, 80, 15)
    net = ExperienceNetwork.pioneer()
    a = net.observe({"detected": True, "x": 50.0, "y": 60.0, "haptic": False}, (0.0, 0.0), separate=target)
    b = net.observe({"detected": True, "x": 50.0, "y": 80.0, "haptic": False}, (0.0, 0.0), separate=target)
    assert a != b and net.plan(target).is_goal.tolist() == [False, True]
    plain = ExperienceNetwork.pioneer()
    plain.observe({"detected": True, "x": 50.0, "y": 60.0, "haptic": False}, (0.0, 0.0))
    assert plain.observe({"detected": True, "x": 50.0, "y": 80.0, "haptic": False}, (0.0, 0.0)) == 0


def wall_scan(ahead_m, left_m=4.0, right_m=4.0):
    scan = np.full(len(ANGLES), 4.0)
    scan[np.abs(ANGLES) <= math.radians(20)] = ahead_m
    scan[(math.radians(20) < ANGLES) & (math.radians(70) >= ANGLES)] = left_m
    scan[(-math.radians(20) > ANGLES) & (-math.radians(70) <= ANGLES)] = right_m
    return scan


def test_avoid_walls_on_hand_made_scans():
    p = AvoidParams()  # slow from 0.6 m, stop at 0.3 m
    assert avoid_walls(wall_scan(2.0), ANGLES, p) == (1.0, 0.0)
    factor, turn = avoid_walls(wall_scan(0.45, left_m=3.0, right_m=0.8), ANGLES, p)
    assert factor == pytest.approx(0.5) and turn == 25.0  # more room on the left
    factor, turn = avoid_walls(wall_scan(0.2, left_m=0.5, right_m=2.0), ANGLES, p)
    assert factor == 0.0 and turn == -25.0


def test_wander_alternates_its_turn_at_random_intervals():
    w = Wander(np.random.default_rng(0), speed=100.0, turn=5.0, interval=(20, 60))
    commands = [w.step() for _ in range(600)]
    assert all(v == 100.0 for v, _ in commands)
    turns = [t for _, t in commands]
    changes = [k for k in range(1, len(turns)) if turns[k] != turns[k - 1]]
    gaps = np.diff(changes)
    assert set(turns) == {5.0, -5.0} and gaps.min() >= 20 and gaps.max() < 60


def test_study3_command_blends_en_wander_and_avoidance():
    w = Wander(np.random.default_rng(0))
    assert study3_command(w, wall_scan(3.0), ANGLES, (0.0, -5.0)) == (0.0, -5.0)  # the EN's, when seen
    assert w.direction == -1  # ... and it steers the wander too
    v, turn = study3_command(w, wall_scan(0.45, left_m=3.0, right_m=0.8), ANGLES, None)
    assert turn == 25.0 and v == pytest.approx(50.0)  # avoidance overrides the turn, slows down
    v, turn = study3_command(w, wall_scan(1.2), ANGLES, None)
    assert turn == 25.0  # keeps turning until the way is clear to 1.5 m
    v, turn = study3_command(w, wall_scan(2.0), ANGLES, None)
    assert abs(turn) == 5.0 and w.avoiding == 0

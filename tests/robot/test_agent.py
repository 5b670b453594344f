import numpy as np
import pytest

import expnet
from expnet import Behaviour, ExperienceNetwork, Params, goal, goal_box
from expnet.robot.agent import Agent
from expnet.robot.control import EnController
from expnet.robot.protocol import Frame, Robot
from expnet.studies.protocol import run_to_goal

BLUE = (40, 122, 230)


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

    record = run_to_goal(agent, EnController(agent, goal(haptic=True)), place, max_frames=5000)
    assert record.reached and record.frames == record.explore_frames + record.follow_frames
    assert {tuple(m) for m in net.arrays()["motor"]} <= set(params.actions)  # commanded, exactly
    # the grounded path is 21 frames of forward motion (205 px at 10 px a frame); a few runs more
    # and it is followed all the way, every frame
    for _ in range(5):
        record = run_to_goal(agent, EnController(agent, goal(haptic=True)), place, max_frames=5000)
    assert record.reached and record.frames == record.follow_frames == 21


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
    assert a != b and expnet.plan(net, target).is_goal.tolist() == [False, True]
    plain = ExperienceNetwork.pioneer()
    plain.observe({"detected": True, "x": 50.0, "y": 60.0, "haptic": False}, (0.0, 0.0))
    assert plain.observe({"detected": True, "x": 50.0, "y": 80.0, "haptic": False}, (0.0, 0.0)) == 0


class StuckRobot(ScriptedRobot):
    """The blob never moves: every action stalls."""

    def act(self, v: float, w: float) -> None:
        self.sent.append((v, w))


def test_the_decision_at_a_timeout_plans_over_the_stall_it_grounds():
    # experience 0 (the blob at the top) has a grounded link forward to the goal; the robot is stuck
    net = ExperienceNetwork.pioneer()
    top = net.add_experience({"detected": True, "x": 159.5, "y": 19.5, "haptic": False})
    held = net.add_experience({"detected": True, "x": 159.5, "y": 230.0, "haptic": True})
    net.add_link(top, held, (100.0, 0.0), 21.0, count=5)
    params = Params()
    behaviour = Behaviour(net, goal(haptic=True), np.random.default_rng(0), params)
    agent = Agent(StuckRobot(), net, behaviour)
    seen = []  # the links the plan knew at each decision, and whether it was a timeout
    plan = behaviour.plan
    behaviour.plan = lambda: (seen.append((net.n_links, behaviour.times_out(agent_at[0]))), plan())[1]
    agent_at = [0]
    for _ in range(params.timeout_frames + 1):
        experience = agent.perceive().experience
        agent_at[0] = experience
        decision = agent.decide(experience)
        agent.drive(*decision.motor)
    assert experience == top and seen[0] == (1, False)
    # the timeout's decision: the stall (a link from ``top`` to itself) is already grounded
    (stall,) = [link for link in net.links if link.source == link.target == top]
    assert stall.time == params.timeout_frames and stall.motor == pytest.approx((100.0, 0.0))
    assert seen[1] == (2, True)


def test_the_en_controller_decides_afresh_after_its_episode_ends():
    """Study 3: when the object leaves the view, its next entry is a new episode. The decision in
    force is dropped (the next frame decides afresh, drawing on the behaviour's generator), not
    resumed on re-entry with the old command."""
    robot = ScriptedRobot()
    net = ExperienceNetwork.pioneer()
    behaviour = Behaviour(net, goal(detected=False), np.random.default_rng(0), Params())
    agent = Agent(robot, net, behaviour)
    controller = EnController(agent, goal(detected=False))
    seen = agent.perceive()
    controller.command(seen)
    draws = behaviour.get_state()["rng"]
    behaviour.step(seen.experience)  # the same experience, within E_timeout: the decision holds
    assert not behaviour.decided and behaviour.get_state()["rng"] == draws
    controller.end(True)
    behaviour.step(seen.experience)
    assert behaviour.decided and behaviour.get_state()["rng"] != draws

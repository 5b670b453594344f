"""Bad sensor frames: refused with one line when malformed; dropped images and encoder spikes held."""

import dataclasses
import math

import numpy as np
import pytest

from expnet import Behaviour, ExperienceNetwork, Params
from expnet.robot.agent import Agent, plausible_odometry
from expnet.robot.control import EnController
from expnet.robot.faults import FaultyRobot
from expnet.robot.protocol import Frame, FrameError, Plain
from expnet.studies.protocol import frames_for, run_to_goal

MAX_HELD_FRAMES = Params().max_held_frames

BLUE = (40, 122, 230)


def image_with_blob(y):
    image = np.full((240, 320, 3), 120, dtype=np.uint8)
    image[y - 15 : y + 15, 145:175] = BLUE
    return image


GOOD = Frame(image_with_blob(100), False, np.full(5, 4.0), (100.0, 0.0), 0.0)


class Replay:
    """A robot that senses the given frames in order (the Robot protocol, for frames no sensor makes)."""

    def __init__(self, frames):
        self.frames = list(frames)

    def sense(self):
        return self.frames.pop(0)

    def act(self, v, w):
        pass

    def pause(self):
        pass


def agent_for(frames, params=None):
    params = params or Params(motor_source="measured")
    net = ExperienceNetwork.pioneer(params)
    return Agent(Replay(frames), net, Behaviour(net, None, np.random.default_rng(0), params))


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"image": np.zeros((240, 320), np.uint8)}, "must be H×W×3"),
        ({"image": np.zeros((240, 320, 3), np.float32)}, "must be uint8"),
        ({"image": [[0, 0, 0]]}, "must be a numpy array"),
        ({"break_beam": 1}, "break_beam must be a bool"),
        ({"scan": np.array([1.0, np.nan])}, "scan has 1 NaN ranges"),
        ({"scan": np.ones((2, 2))}, "scan must be a 1-D float array"),
        ({"odometry": (1.0,)}, "odometry must be two numbers"),
        ({"odometry": ("fast", 0.0)}, "odometry must be two numbers"),
        ({"time": math.inf}, "time must be a finite number"),
        ({"plain": (0, 0, 10, 10)}, "plain must be a Plain or None"),
        ({"plain": Plain((300, 0, 30, 10), 60)}, r"plain.box must be .* inside the image"),
        ({"plain": Plain((0, 0, 10.0, 10), 60)}, r"plain.box must be .* inside the image"),
        ({"plain": Plain((0, 0, 10, 10), 256)}, "plain.saturation must be an integer in 0–255"),
    ],
)
def test_malformed_frames_are_refused_and_nothing_is_grounded(change, message):
    agent = agent_for([dataclasses.replace(GOOD, **change)])
    with pytest.raises(FrameError, match=message) as err:
        agent.perceive()
    assert "\n" not in str(err.value)
    assert agent.network.n_experiences == 0


def test_a_dropped_image_holds_the_last_view_with_the_current_break_beam():
    frames = [GOOD, dataclasses.replace(GOOD, image=None, break_beam=True)]
    agent = agent_for(frames)
    first = agent.perceive().sensation
    held = agent.perceive().sensation
    assert first["detected"] and held["detected"]
    assert (held["x"], held["y"]) == (first["x"], first["y"]) == pytest.approx((159.5, 99.5))
    assert held["haptic"] is True and agent.dropped_frames == 1


def test_a_dropped_image_with_nothing_to_hold_reads_as_nothing_seen():
    agent = agent_for([GOOD, dataclasses.replace(GOOD, image=None)])
    agent.perceive()
    agent.interrupt()  # the object was moved: the last view no longer holds
    assert agent.perceive().sensation["detected"] is False


def test_a_camera_that_stays_dark_is_refused():
    agent = agent_for([GOOD] + [dataclasses.replace(GOOD, image=None)] * (MAX_HELD_FRAMES + 1))
    for _ in range(MAX_HELD_FRAMES + 1):
        agent.perceive()
    with pytest.raises(FrameError, match=f"more than {MAX_HELD_FRAMES} frames in a row"):
        agent.perceive()


@pytest.mark.parametrize("spike", [(math.nan, 0.0), (0.0, math.inf), (1.0e4, 0.0), (0.0, -500.0)])
def test_an_encoder_spike_holds_the_last_plausible_reading(spike):
    frames = [
        GOOD,
        dataclasses.replace(GOOD, odometry=spike),
        dataclasses.replace(GOOD, image=image_with_blob(200)),
    ]
    agent = agent_for(frames)
    agent.perceive()
    agent.perceive()
    agent.perceive()  # a new experience: the link grounds the mean of the two held 100 mm/s readings
    assert agent.encoder_glitches == 1
    assert agent.network.arrays()["motor"].tolist() == [[100.0, 0.0]]


def test_plausible_odometry_bounds():
    p = Params()  # 1500 mm/s and 400 deg/s
    assert plausible_odometry((1200.0, 300.0), p) and plausible_odometry((-1500.0, -400.0), p)
    assert not plausible_odometry((1500.1, 0.0), p) and not plausible_odometry((0.0, 400.1), p)
    tight = Params(max_speed_mm_s=500.0, max_turn_deg_s=50.0)
    assert plausible_odometry((500.0, -50.0), tight) and not plausible_odometry((500.1, 0.0), tight)


def test_the_held_frames_limit_comes_from_params():
    agent = agent_for([GOOD] + [dataclasses.replace(GOOD, image=None)] * 3, Params(max_held_frames=2))
    agent.perceive()
    agent.perceive()
    agent.perceive()
    with pytest.raises(FrameError, match="more than 2 frames in a row"):
        agent.perceive()


def test_study1_with_5_percent_dropped_frames_and_encoder_spikes_still_reaches_the_goal():
    """Measured motors, so that the spikes would reach the links if they were not held."""
    from expnet.studies.setup import Setup, generators
    from expnet.studies.study1 import GOAL

    params = Params(motor_source="measured")
    setup = Setup(5, "faults", params)
    robot = FaultyRobot(setup.robot, generators(5, "faults-injected", 1)[0], drop_rate=0.05, spike_rate=0.05)
    net = ExperienceNetwork.pioneer(params)
    agent = Agent(robot, net, Behaviour(net, GOAL, setup.behaviour_rng, params), setup.detector)
    place = setup.placer(GOAL)
    en = EnController(agent, GOAL)
    records = [run_to_goal(agent, en, place, frames_for(600.0, params)) for _ in range(4)]
    assert all(r.reached for r in records), [r.frames for r in records]
    sensed = sum(r.frames for r in records)
    assert 0.03 * sensed < robot.dropped == agent.dropped_frames
    assert 0.03 * sensed < robot.spiked == agent.encoder_glitches
    motors = net.arrays()["motor"]
    assert np.isfinite(motors).all() and np.abs(motors[:, 0]).max() <= 1500.0  # no spike grounded


def test_faulty_robot_rates_are_checked():
    with pytest.raises(ValueError, match="drop_rate must lie in"):
        FaultyRobot(None, np.random.default_rng(0), drop_rate=1.5)

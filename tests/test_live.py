"""The live loop (``expnet run``): reaches, saves, and always leaves the robot stopped."""

import json

import numpy as np
import pytest

from expnet.core.behaviour import Behaviour
from expnet.core.goals import parse_goal
from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params
from expnet.core.seeds import generators
from expnet.io.network_file import load
from expnet.live import run_live
from expnet.robot.agent import Agent
from expnet.robot.perception import BlobDetector
from expnet.robot.protocol import Frame, FrameError
from expnet.sim.staged import StagedPioneer

HAPTIC = parse_goal("haptic")


class Recording:
    """A robot that records its commands, failing at frame ``fail_at`` if given."""

    def __init__(self, robot, fail_at=None):
        self.robot, self.fail_at, self.commands, self.frames = robot, fail_at, [], 0

    @property
    def placements(self):
        return self.robot.placements

    def sense(self):
        self.frames += 1
        if self.fail_at is not None and self.frames >= self.fail_at:
            raise FrameError("the camera is gone")
        return self.robot.sense()

    def act(self, v, w):
        self.commands.append((v, w))
        self.robot.act(v, w)

    def pause(self):
        self.commands.append((0.0, 0.0))
        self.robot.pause()


def agent_on(robot, params=None, seed=0):
    params = params or Params()
    net = ExperienceNetwork.pioneer(params)
    behaviour = Behaviour(net, HAPTIC, generators(seed, "live", 4)[3], params)
    return Agent(robot, net, behaviour, BlobDetector.from_params(params))


def staged(seed=0, scene="open_floor"):
    return StagedPioneer(scene, generators(seed, "live", 4)[:3], Params())


def test_any_ending_sends_zero_velocity_last_and_saves(tmp_path):
    robot = Recording(staged(), fail_at=40)
    agent = agent_on(robot)
    with pytest.raises(FrameError):
        run_live(agent, HAPTIC, max_frames=1000, save_to=str(tmp_path / "n.json"))
    assert robot.commands[-1] == (0.0, 0.0)
    assert len(robot.commands) == 39 + 1  # 39 frames driven, then the stop
    assert load(tmp_path / "n.json").n_experiences == agent.network.n_experiences


class Scripted:
    """A robot with no experimenter whose break-beam is cut on the frames of ``beam`` (a string of
    0s and 1s, one per frame), and whose camera sees nothing."""

    def __init__(self, beam):
        self.beam, self.frames, self.commands = beam, 0, []

    def sense(self):
        cut = self.beam[min(self.frames, len(self.beam) - 1)] == "1"
        self.frames += 1
        image = np.zeros((240, 320, 3), dtype=np.uint8)
        return Frame(image, cut, np.full(5, 4.0), (0.0, 0.0), self.frames / 10)

    def act(self, v, w):
        self.commands.append((v, w))

    def pause(self):
        self.commands.append((0.0, 0.0))


def test_a_reach_is_an_arrival_not_a_frame_at_the_goal():
    # in the goal for frames 3-9 (7 frames), out for 3, in again from frame 13: two arrivals
    beam = "000" + "1" * 7 + "000" + "1" * 20
    outcome = run_live(agent_on(Scripted(beam)), HAPTIC, max_frames=len(beam), reaches=10)
    assert outcome.reaches == 2
    assert outcome.frames == len(beam)  # every frame driven: the goal is left and entered again
    outcome = run_live(agent_on(Scripted(beam)), HAPTIC, max_frames=100, reaches=2)
    assert outcome.reaches == 2 and outcome.frames == 3 + 7 + 3  # stops at the second arrival


def test_the_loop_stops_at_max_frames():
    robot = Recording(staged())
    outcome = run_live(agent_on(robot), HAPTIC, max_frames=120, reaches=50)
    assert outcome.frames == 120
    assert robot.commands[-1] == (0.0, 0.0)


def test_a_placement_interrupts_the_agent_so_no_link_crosses_it():
    # The experimenter re-places whenever the object leaves the view: after each placement the
    # agent starts a new chain, so no link leads out of the 'undetected' experience.
    robot = Recording(staged(seed=2))
    agent = agent_on(robot, seed=2)
    run_live(agent, HAPTIC, max_frames=3000, reaches=1000)
    assert robot.robot.placements > 0
    net = agent.network
    unseen = [i for i in range(net.n_experiences) if not net.features(i)["detected"]]
    assert unseen, "the object left the view at least once"
    assert not [k for k in range(net.n_links) if net.link(k).source in unseen]


def test_saves_every_interval_of_wall_time(tmp_path, monkeypatch):
    ticks = iter(np.arange(0.0, 1e6, 1.0))  # every clock read is one second later
    saved = []
    import expnet.live as live

    monkeypatch.setattr(live, "save", lambda net, path: saved.append(net.n_links))
    run_live(agent_on(staged()), HAPTIC, max_frames=30, reaches=99, save_to=str(tmp_path / "n.json"),
             save_every_s=10.0, clock=lambda: float(next(ticks)))  # fmt: skip
    assert len(saved) >= 3  # at least every ten reads of the clock, and once at the end


def test_status_reports_mode_p_goal_and_time_to_goal():
    seen = []
    run_live(agent_on(staged()), HAPTIC, max_frames=20, reaches=99, status=seen.append)
    assert len(seen) == 20 and seen[-1].frame == 20
    assert {s.mode for s in seen} <= {"explore", "follow"}
    assert all(0.0 <= s.p_goal <= 1.0 for s in seen)
    assert "frames/s" in seen[-1].line() and "P(goal)" in seen[-1].line()


def test_same_seed_same_network(tmp_path):
    def once():
        agent = agent_on(staged(seed=4), seed=4)
        run_live(agent, HAPTIC, max_frames=400, reaches=99)
        from expnet.io.network_file import network_to_dict

        return json.dumps(network_to_dict(agent.network))

    assert once() == once()

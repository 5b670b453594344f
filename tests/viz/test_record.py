"""Recordings and clips of real seeded runs, read back with the Rerun SDK and imageio."""

import json

import numpy as np
import pytest

pytest.importorskip("rerun")
pytest.importorskip("imageio_ffmpeg")

from rerun.chunk import RrdReader

from expnet.core.behaviour import Behaviour
from expnet.core.goals import parse_goal
from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params
from expnet.core.seeds import generators
from expnet.live import run_live
from expnet.robot.agent import Agent
from expnet.robot.perception import BlobDetector
from expnet.sim.staged import StagedPioneer
from expnet.studies.engine import Call
from expnet.studies.setup import Budget
from expnet.studies.study1 import run_study1
from expnet.viz.record import RerunRecording
from expnet.viz.video import VideoClip
from expnet.viz.watch import watching

HAPTIC = parse_goal("haptic")
ENTITIES = {
    "/camera/image", "/camera/blob", "/camera/centroid", "/robot/beam", "/en/experience", "/en/action",
    "/en/p_goal", "/en/time_to_goal_s", "/en/mode", "/en/network", "/en/best", "/en/current",
    "/world/robot", "/world/object", "/world/scan", "/world/path", "/run",
}  # fmt: skip


def live_agent(seed=1):
    params = Params()
    robot = StagedPioneer("open_floor", generators(seed, "live", 4)[:3], params)
    net = ExperienceNetwork.pioneer(params)
    agent = Agent(robot, net, Behaviour(net, HAPTIC, generators(seed, "live", 4)[3], params),
                  BlobDetector.from_params(params))  # fmt: skip
    return agent, robot


def rows(path):
    counts = {}
    for chunk in RrdReader(path).stream().collect().stream():
        counts[chunk.entity_path] = counts.get(chunk.entity_path, 0) + chunk.num_rows
    return counts


def test_a_recording_holds_every_frame_and_the_expected_entities(tmp_path):
    agent, robot = live_agent()
    path = tmp_path / "run.rrd"
    with watching([RerunRecording(path, "test")]) as observer:
        outcome = run_live(agent, HAPTIC, max_frames=250, reaches=99, observer=observer, world=robot.world)
    counts = rows(path)
    assert set(counts) >= ENTITIES, sorted(ENTITIES - set(counts))
    assert outcome.frames == 250
    for entity in ("/camera/image", "/camera/blob", "/en/experience", "/en/action", "/world/robot"):
        assert counts[entity] == 250, (entity, counts[entity])
    assert not list(tmp_path.glob(".*part*"))  # the temporary file was renamed into place


def test_a_failed_run_leaves_no_recording(tmp_path):
    agent, robot = live_agent()
    path = tmp_path / "run.rrd"

    class Stop(Exception):
        pass

    with pytest.raises(Stop), watching([RerunRecording(path, "test")]) as observer:
        run_live(agent, HAPTIC, max_frames=50, reaches=99, observer=observer, world=robot.world)
        raise Stop
    assert list(tmp_path.iterdir()) == []  # neither the .rrd nor its temporary file


def test_a_clip_has_one_frame_per_robot_frame_of_the_composite_size(tmp_path):
    import imageio.v2 as imageio

    agent, robot = live_agent()
    path = tmp_path / "run.mp4"
    with watching([VideoClip(path, speed=2.0)]) as observer:
        run_live(agent, HAPTIC, max_frames=40, reaches=99, observer=observer, world=robot.world)
    reader = imageio.get_reader(str(path))
    assert reader.count_frames() == 40
    assert reader.get_data(0).shape == (240, 880, 3)  # camera | top-down | network
    assert reader.get_meta_data()["fps"] == pytest.approx(20.0)


def test_recording_changes_no_result(tmp_path):
    budget = Budget(runs=2, random_trials=1, trials=1, duration_s=5.0, run_limit_s=15.0)
    plain, _, _ = run_study1(Call(3, Params(), budget))
    with watching([RerunRecording(tmp_path / "s1.rrd", "s1"), VideoClip(tmp_path / "s1.mp4")]) as observer:
        watched, _, _ = run_study1(Call(3, Params(), budget, observer=observer))
    assert json.dumps(plain, sort_keys=True) == json.dumps(watched, sort_keys=True)
    assert rows(tmp_path / "s1.rrd")["/camera/image"] == round(sum(r["time_s"] for r in plain["runs"]) * 10)


def test_stories_count_each_runs_frames_and_modes(tmp_path):
    budget = Budget(runs=2, random_trials=1, trials=1, duration_s=5.0, run_limit_s=15.0)
    recording = RerunRecording(tmp_path / "s1.rrd", "s1")
    with watching([recording]) as observer:
        section, _, _ = run_study1(Call(3, Params(), budget, observer=observer))
    stories = recording.stories
    assert [s["name"] for s in stories] == ["study1 run 1", "study1 run 2"]
    for story, run in zip(stories, section["runs"], strict=True):
        assert story["frames"] == round(run["time_s"] * 10)
        assert story["explore"] == round(run["explore_s"] * 10) and story["follow"] == round(
            run["follow_s"] * 10
        )
        assert sum(e["frames"] for e in story["experiences"]) <= story["frames"]
    assert stories[1]["first_frame"] == stories[0]["last_frame"] + 1
    assert np.isfinite(stories[0]["experiences"][0]["x"]) or not stories[0]["experiences"][0]["detected"]

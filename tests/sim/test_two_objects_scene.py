"""The two-object scene: the marker fits the gripper, the drum does not; both placed in view."""

import math

import numpy as np
import pytest

from expnet.core.params import Params
from expnet.sim.experimenter import Experimenter
from expnet.sim.pioneer import SimPioneer
from expnet.studies import two_objects


def test_the_scene_holds_the_marker_and_the_drum_in_hue_order():
    world = SimPioneer("two_objects").world
    assert list(world.objects) == ["marker", "drum"]  # the vision's hues are in this order
    marker, drum = world.objects["marker"], world.objects["drum"]
    assert (marker.footprint, marker.half_height) == (0.06, 0.15)  # marker.xml
    assert (drum.footprint, drum.half_height) == (0.15, 0.1)  # drum.xml
    world.set_object("drum", 1.0, -0.5)
    assert np.allclose(world.object_position("drum"), (1.0, -0.5, 0.1))


def drive_into(scene_object: str, frames: int = 120) -> tuple[bool, float]:
    """Drive straight at 100 mm/s at an object 0.8 m ahead: (whether the beam broke, how far the
    object ended ahead of the axle)."""
    robot = SimPioneer("two_objects", rng=np.random.default_rng(0))
    robot.reset(marker=(-3.0, 0.0))
    robot.world.place_object_relative(scene_object, 0.8, 0.0)
    broke = False
    for _ in range(frames):
        robot.act(100.0, 0.0)
        broke |= robot.break_beam.read()
    return broke, float(robot.world.object_in_robot_frame(scene_object)[0])


def test_the_marker_slides_into_the_gripper_and_the_drum_is_pushed_at_the_tips():
    broke, ahead = drive_into("marker")
    assert broke and ahead < 0.33  # between the paddles, at the beam (0.32 m)
    broke, ahead = drive_into("drum")
    assert not broke  # it never reaches the beam
    # pushed in front of the tips: its centre sqrt(0.15² − 0.10²) = 0.112 m beyond them (0.42 m)
    assert ahead == pytest.approx(0.42 + math.sqrt(0.15**2 - 0.10**2), abs=0.005)


def test_both_objects_are_placed_in_view_apart_and_clear_of_the_robot():
    p = Params()
    robot = SimPioneer("two_objects", rng=np.random.default_rng(0))
    experimenter = Experimenter(robot, np.random.default_rng(3))
    vision = two_objects.vision(p)
    for _ in range(20):
        blue, red = experimenter.place_objects(("marker", "drum"), vision)
        assert experimenter.acceptable(blue) and experimenter.acceptable(red)
        world = robot.world
        gap = np.linalg.norm(world.object_in_robot_frame("marker") - world.object_in_robot_frame("drum"))
        assert gap >= 0.06 + 0.15 + 0.05  # the footprints and the experimenter's gap
        assert not robot.break_beam.read() and not world.object_contacts_robot("drum")
        seen = vision.look(robot.sense().image)
        assert seen[0].detected and seen[1].detected


def test_a_rejected_placement_is_drawn_again():
    robot = SimPioneer("two_objects", rng=np.random.default_rng(0))
    experimenter = Experimenter(robot, np.random.default_rng(3))
    vision = two_objects.vision(Params())
    for _ in range(10):  # refuse every placement with the drum left of the marker
        blue, red = experimenter.place_objects(("marker", "drum"), vision, reject=lambda b: b[1].x < b[0].x)
        assert red.x >= blue.x


def test_the_drum_is_low_in_the_image_exactly_when_it_is_near_the_tips():
    """touch_y separates the drum resting against the tips (below it) from the drum 5 cm away."""
    p = Params()
    y = two_objects.touch_y(p)
    robot = SimPioneer("two_objects")
    robot.reset(marker=(-3.0, 0.0))
    red = two_objects.vision(p).detector("red")
    touching = 0.42 + math.sqrt(0.15**2 - 0.10**2)
    for ahead, low in ((touching, True), (touching + 0.01, True), (touching + 0.05, False), (1.0, False)):
        robot.world.place_object_relative("drum", ahead, 0.0)
        assert (red.detect(robot.camera.render()).y >= y) is low


def test_a_scene_of_two_objects_needs_a_vision_of_two_hues():
    from expnet.core.errors import ExpnetError
    from expnet.studies.setup import Setup

    with pytest.raises(ExpnetError, match="scene 'two_objects' has 2 objects but the vision 1 hues"):
        Setup(0, "x", Params(), scene="two_objects")
    assert Setup(0, "x", Params(), scene="two_objects", vision=two_objects.vision(Params())).objects == (
        "marker",
        "drum",
    )

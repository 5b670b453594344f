"""The held-out boxes of the peers' protocol are boxes the object can be seen in: some placement of
it, clear of the robot, puts its blob inside each. The near-left corner cannot: there the object
would stand in the left paddle."""

import numpy as np
import pytest

from expnet.robot.perception import BlobDetector
from expnet.sim.camera import make_renderer
from expnet.sim.world import World
from expnet.studies.peers import HELD_OUT


def holds(box):
    """True if a placement of the object clear of the robot (a 2 cm grid, 0.2-1 m ahead, 0.3 m
    either side) puts the blob's centroid in ``box``."""
    world, detector = World(), BlobDetector()
    camera = make_renderer(world)
    x, y, half = box
    for forward in np.arange(0.2, 1.0, 0.02):
        for left in np.arange(-0.3, 0.3, 0.02):
            world.reset()
            world.place_marker_relative(float(forward), float(left))
            if world.marker_contacts_robot():
                continue
            blob = detector.detect(camera.render())
            if blob.detected and abs(blob.x - x) <= half and abs(blob.y - y) <= half:
                return True
    return False


@pytest.mark.parametrize("box", HELD_OUT)
def test_every_held_out_box_can_hold_the_object(box):
    assert holds(box)


def test_the_near_left_rows_are_the_paddles():
    # 0.7.0's third box: the object's blob there needs it 0.30-0.38 m ahead and 0.07-0.12 m left,
    # where the left paddle (inner face 0.10 m left, 0.24-0.42 m ahead) stands
    assert not holds((90.0, 190.0, 15.0))

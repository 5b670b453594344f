"""The held-out boxes of the peers' protocol are boxes the object can be seen in: some placement of
it, clear of the robot, puts its blob inside each. The near-left corner cannot: there the object
would stand in the left paddle."""

import numpy as np
import pytest

from expnet.sim.view import in_box, placement_blobs
from expnet.studies.peers import HELD_OUT


@pytest.fixture(scope="module")
def blobs():
    """The blob of every placement of the object clear of the robot: a 2 cm grid, 0.2-1 m ahead,
    0.3 m either side."""
    return placement_blobs(np.arange(0.2, 1.0, 0.02), np.arange(-0.3, 0.3, 0.02))


def test_a_blob_on_the_boxs_edge_is_in_it():
    xy = np.array([[75.0, 205.0], [74.9, 190.0], [90.0, 205.1], [105.0, 175.0]])
    assert in_box(xy, (90.0, 190.0, 15.0)).tolist() == [True, False, False, True]


@pytest.mark.parametrize("box", HELD_OUT)
def test_every_held_out_box_can_hold_the_object(blobs, box):
    assert in_box(blobs, box).any()


def test_the_near_left_rows_are_the_paddles(blobs):
    # 0.7.0's third box: the object's blob there needs it 0.30-0.38 m ahead and 0.07-0.12 m left,
    # where the left paddle (inner face 0.10 m left, 0.24-0.42 m ahead) stands
    assert not in_box(blobs, (90.0, 190.0, 15.0)).any()

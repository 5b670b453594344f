import math

import pytest

from expnet import ExperienceNetwork, goal
from expnet.studies.diagnostics import flicker_share, nearest_edge_share

FWD, BACK, LEFT, RIGHT = (100.0, 0.0), (-100.0, 0.0), (0.0, 5.0), (0.0, -5.0)
UNSEEN = {"detected": False, "x": math.nan, "y": math.nan, "haptic": False}


def seen(x, y):
    return {"detected": True, "x": float(x), "y": float(y), "haptic": False}


def test_the_short_link_share_counts_traversals():
    net = ExperienceNetwork.pioneer()
    for x in (10, 100, 200):
        net.add_experience(seen(x, 100))
    net.add_link(0, 1, FWD, 2.0, count=6)  # flicker
    net.add_link(1, 2, FWD, 30.0, count=4)
    assert flicker_share(net) == pytest.approx(0.6)
    assert flicker_share(ExperienceNetwork.pioneer()) == 0.0  # no links, no flicker


@pytest.mark.parametrize(
    ("xy", "action", "hit"),
    [
        ((10, 120), RIGHT, True),  # near the left edge: turning right moves the blob left, out
        ((10, 120), LEFT, False),
        ((310, 120), LEFT, True),
        ((160, 230), FWD, False),  # near the bottom, but driving on takes it out through a side
        ((30, 200), FWD, True),  # near the left edge: driving on, it slides out through the left
        ((290, 150), FWD, True),  # near the right edge: out through the right
        ((30, 200), BACK, False),  # backing off takes it out through the top, not the near left
        ((160, 8), BACK, True),  # near the top: backing off moves it up
        ((160, 8), FWD, False),
    ],
)
def test_the_best_action_at_an_edge_experience_leaves_through_the_nearest_edge(xy, action, hit):
    net = ExperienceNetwork.pioneer()
    net.add_experience(seen(*xy))
    net.add_experience(UNSEEN)
    net.add_link(0, 1, action, 5.0)
    assert nearest_edge_share(net, goal(detected=False)) == (1.0 if hit else 0.0)

import math

import pytest

from expnet import ExperienceNetwork, goal
from expnet.core.params import Params
from expnet.studies.diagnostics import RunTrace, flicker_share, loop_frames, nearest_edge_share
from expnet.studies.results import ResultsFileError, check_run
from expnet.studies.study2 import near_box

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


def test_a_loop_needs_two_returns_and_overlapping_loops_count_a_stay_once():
    # 1 2 1 2 | 3 2 3 2: two loops that share the stay in 2 (frames 4), counted once
    stays = [[1, 5, 5], [2, 4, 4], [1, 3, 0], [2, 4, 4], [3, 2, 2], [2, 1, 1], [3, 6, 6], [2, 9, 0]]
    assert loop_frames(stays) == (2, 5 + 4 + 3 + 4 + 2 + 1 + 6 + 9, 5 + 4 + 0 + 4 + 2 + 1 + 6 + 0)
    assert loop_frames([[1, 5, 5], [2, 3, 3], [1, 4, 4]]) == (0, 0, 0)  # one return
    assert loop_frames([[1, 5, 5], [2, 3, 3], [3, 4, 4], [1, 1, 1]]) == (0, 0, 0)
    assert loop_frames([]) == (0, 0, 0)


def test_a_run_trace_times_loops_losses_and_the_final_approach():
    """Episode 1: A A B A B (a loop of 5 frames, 2 following), then lost after 5 frames. Episode 2:
    C, D near the goal from its 2nd frame, reached after 4 frames: an approach of 3 frames."""
    near = {"near": True}
    trace = RunTrace(lambda s: s.get("near", False))
    for e, follow in [(0, True), (0, True), (1, False), (0, False), (1, False)]:
        trace.frame(e, {}, follow)
    trace.lost()
    for e, s in [(2, {}), (3, near), (3, near), (3, near)]:
        trace.frame(e, s, True)
    trace.reached()
    assert trace.to_dict(10.0) == {
        "loops": 1, "loop_s": 0.5, "loop_follow_s": 0.2, "lost_episodes": 1, "lost_s": 0.5, "approach_s": 0.3,
    }  # fmt: skip
    unreached = RunTrace()
    unreached.frame(None, {}, False)  # a learner without experiences: nothing to loop in
    assert unreached.to_dict(10.0)["approach_s"] is None and unreached.to_dict(10.0)["loops"] == 0


def test_the_approach_starts_within_one_experience_radius_of_the_box():
    """Table 4: r = sqrt(2000 · ln(0.9 / 0.5)) = 34.28 px from the box (50 ± 15, 80 ± 15)."""
    near = near_box((50.0, 80.0, 15.0), Params())
    assert near(seen(50 + 15 + 34.0, 80))  # 34.0 px right of the box's edge
    assert not near(seen(50 + 15 + 34.6, 80))
    assert near(seen(65 + 24.0, 95 + 24.0))  # the corner: hypot(24, 24) = 33.9
    assert not near(seen(65 + 24.5, 95 + 24.5))  # 34.6
    assert not near(UNSEEN)


def test_a_run_entrys_trace_is_checked():
    run = {"run": 1, "time_s": 10.0, "explore_s": 4.0, "follow_s": 6.0, "reached": False, "experiences": 3,
           "links": 2, "loops": 1, "loop_s": 3.0, "loop_follow_s": 2.0, "lost_episodes": 0, "lost_s": 0.0,
           "approach_s": None}  # fmt: skip
    assert check_run(dict(run), "r") == run
    with pytest.raises(ResultsFileError, match=r"r\.approach_s: a run that did not reach"):
        check_run({**run, "approach_s": 1.0}, "r")
    with pytest.raises(ResultsFileError, match=r"r\.loop_follow_s: more than the loops"):
        check_run({**run, "loop_follow_s": 4.0}, "r")
    with pytest.raises(ResultsFileError, match="r: missing lost_s"):
        check_run({k: v for k, v in run.items() if k != "lost_s"}, "r")

import numpy as np

from expnet.core.behaviour import Decision, Mode
from expnet.robot.health import Health

FOLLOW = Decision((100.0, 0.0), Mode.FOLLOW, 0, 0.95)
EXPLORE = Decision((0.0, 5.0), Mode.EXPLORE, None, 0.42)


def test_changes_straight_back_are_counted():
    h = Health(long_follow_frames=150)
    for e in (0, 1, 0, 1, 2, 3, 2):  # 6 changes: 1→0, 0→1, 3→2 go straight back
        h.observed(e)
    h.observed(2)  # no change
    d = h.to_dict()
    assert (d["experience_changes"], d["returns_to_previous"]) == (6, 3) and d["returns_share"] == 0.5


def test_an_interruption_breaks_the_sequence():
    h = Health(long_follow_frames=150)
    for e in (0, 1):
        h.observed(e)
    h.interrupted()
    h.observed(0)  # not a return: the object was moved in between
    assert h.to_dict()["experience_changes"] == 1 and h.to_dict()["returns_to_previous"] == 0


def test_long_following_episodes_and_p_goal_at_new_decisions():
    h = Health(long_follow_frames=3)
    for k in range(4):
        h.decided(FOLLOW, new=k == 0)  # one episode of 4 frames: long
    h.decided(EXPLORE, new=True)
    for k in range(3):
        h.decided(FOLLOW, new=k == 0)  # 3 frames: not long
    h.interrupted()
    for k in range(5):
        h.decided(FOLLOW, new=k == 0)  # still following at the end: 5 frames, long
    d = h.to_dict()
    assert d["following_over_15s"] == 2
    assert d["p_goal_at_decisions"] == [0, 0, 0, 0, 1, 0, 0, 0, 0, 3]  # 0.42 once, 0.95 three times


def test_state_round_trips():
    h = Health(long_follow_frames=3)
    for e in (0, 1, 0):
        h.observed(e)
    h.decided(FOLLOW, new=True)
    g = Health(long_follow_frames=3)
    g.set_state(h.get_state())
    assert g.get_state() == h.get_state() and g.to_dict() == h.to_dict()


def test_a_p_goal_a_hair_either_side_of_a_tenth_counts_as_that_tenth():
    h = Health(long_follow_frames=3)
    below = np.nextafter(0.5, 0.0)  # 0.49999999999999994: what another CPU's solve may give for 0.5
    for p in (0.5 + 1e-13, below, 0.3 - 1e-6, 1.0):
        h.decided(Decision((0.0, 0.0), Mode.FOLLOW, 0, p), new=True)
    assert h.to_dict()["p_goal_at_decisions"] == [0, 0, 1, 0, 0, 2, 0, 0, 0, 1]  # 0.3 − 10⁻⁶ stays below

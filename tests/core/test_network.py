import math

import numpy as np
import pytest

from expnet import ExperienceNetwork, Params, SpecError
from expnet.core.spec import Continuous, MotorSpec, SensorSpec


def seen(x, y, haptic=False):
    return {"detected": True, "x": float(x), "y": float(y), "haptic": haptic}


UNSEEN = {"detected": False, "x": math.nan, "y": math.nan, "haptic": False}
STILL = (0.0, 0.0)


def test_34_px_away_is_recognised():
    # 0.9 · exp(−34²/2000) = 0.9 · 0.5610 = 0.5049 ≥ E_t = 0.5
    net = ExperienceNetwork.pioneer()
    assert net.observe(seen(100, 100), STILL) == 0
    assert net.observe(seen(134, 100), STILL) == 0
    assert net.n_experiences == 1


def test_35_px_away_is_a_new_experience():
    # 0.9 · exp(−35²/2000) = 0.9 · 0.5420 = 0.4878 < E_t
    net = ExperienceNetwork.pioneer()
    net.observe(seen(100, 100), STILL)
    assert net.observe(seen(100, 135), STILL) == 1
    assert net.n_experiences == 2


def test_radius_is_euclidean_over_x_and_y():
    # 24² + 24² = 1152 → 0.9 · exp(−0.576) = 0.506: recognised; 25² + 25² = 1250 → 0.482: new
    net = ExperienceNetwork.pioneer()
    net.observe(seen(100, 100), STILL)
    assert net.observe(seen(124, 124), STILL) == 0
    net = ExperienceNetwork.pioneer()
    net.observe(seen(100, 100), STILL)
    assert net.observe(seen(125, 125), STILL) == 1


def test_flags_separate_experiences():
    net = ExperienceNetwork.pioneer()
    a = net.observe(seen(160, 230, haptic=False), STILL)
    b = net.observe(seen(160, 230, haptic=True), STILL)
    assert a != b and net.n_experiences == 2


def test_all_undetected_frames_are_one_experience_whatever_x_and_y_say():
    net = ExperienceNetwork.pioneer()
    ids = {
        net.observe({"detected": False, "x": x, "y": -x, "haptic": False}, STILL) for x in (0.0, 500.0, 1e6)
    }
    ids.add(net.observe(UNSEEN, STILL))
    assert ids == {0}
    assert net.experiences[0].count == 4
    assert math.isnan(net.experiences[0].features["x"])


def test_eq2_running_means_and_counts():
    # n=1: 100; n=2: 100 + (110 − 100)/2 = 105; n=3: 105 + (120 − 105)/3 = 110
    net = ExperienceNetwork.pioneer()
    for x in (100, 110, 120):
        net.observe(seen(x, 50), STILL)
    e = net.experiences[0]
    assert e.count == 3
    assert e.features["x"] == pytest.approx(110.0) and e.features["y"] == pytest.approx(50.0)


def test_link_time_is_frames_since_entering_and_motor_is_their_mean():
    net = ExperienceNetwork.pioneer()
    net.observe(seen(100, 50), (999.0, 999.0))  # the motor that led *into* A does not count
    net.observe(seen(100, 55), (100.0, 1.0))
    net.observe(seen(100, 60), (100.0, 2.0))
    net.observe(seen(100, 120), (130.0, 3.0))  # 3 frames after entering A: now in B
    (link,) = net.links
    assert (link.source, link.target, link.count) == (0, 1, 1)
    assert link.time == 3.0
    assert link.motor == pytest.approx((110.0, 2.0))


def go(net, a, b, motor, frames):
    """Sit in experience at ``a`` then take ``frames`` frames at ``motor`` to reach ``b``."""
    net.break_chain()
    net.observe(seen(*a), STILL)
    for _ in range(frames - 1):
        net.observe(seen(*a), motor)
    net.observe(seen(*b), motor)


def test_eq3_forward_and_backward_are_two_links():
    net = ExperienceNetwork.pioneer()
    go(net, (100, 50), (100, 150), (100.0, 0.0), 2)
    go(net, (100, 50), (100, 150), (-100.0, 0.0), 2)
    assert net.n_links == 2


def test_eq4_100_then_110_consolidate_to_105_with_count_2():
    net = ExperienceNetwork.pioneer()
    go(net, (100, 50), (100, 150), (100.0, 0.0), 2)
    go(net, (100, 50), (100, 150), (110.0, 0.0), 4)
    (link,) = net.links
    assert link.count == 2
    assert link.motor == pytest.approx((105.0, 0.0))
    assert link.time == pytest.approx(3.0)  # 2 then 4 frames


def test_no_self_links():
    net = ExperienceNetwork.pioneer()
    for _ in range(100):
        net.observe(seen(100, 100), (100.0, 0.0))
    assert net.n_links == 0


def test_no_link_across_break_chain():
    net = ExperienceNetwork.pioneer()
    net.observe(seen(100, 50), STILL)
    net.observe(seen(100, 50), (100.0, 0.0))
    net.break_chain()
    net.observe(seen(300, 200), (100.0, 0.0))
    assert net.n_experiences == 2 and net.n_links == 0
    net.observe(seen(100, 50), (0.0, 5.0))  # the chain resumes from here
    assert [(lk.source, lk.target, lk.time) for lk in net.links] == [(1, 0, 1.0)]


def test_bad_frames_are_refused_with_a_clear_error():
    net = ExperienceNetwork.pioneer()
    with pytest.raises(SpecError, match="lacks element 'haptic'"):
        net.observe({"detected": True, "x": 1.0, "y": 2.0}, STILL)
    with pytest.raises(SpecError, match="'x' must be finite"):
        net.observe(seen(math.nan, 2.0), STILL)
    with pytest.raises(SpecError, match="'detected' must be a bool"):
        net.observe({"detected": 1, "x": 1.0, "y": 2.0, "haptic": False}, STILL)
    with pytest.raises(SpecError, match="motor must be 2 numbers"):
        net.observe(seen(1, 2), (1.0,))
    with pytest.raises(SpecError, match="motor values must be finite"):
        net.observe(seen(1, 2), (math.inf, 0.0))
    assert net.n_experiences == 0  # nothing half-done


def test_generic_spec_other_sensors_fit():
    sensor = SensorSpec(flags=("bumper",), continuous=(Continuous("range", 0.01),))
    motor = MotorSpec((Continuous("speed", 1.0),))
    net = ExperienceNetwork(sensor, motor)
    net.observe({"bumper": False, "range": 1.0}, (0.0,))
    net.observe({"bumper": False, "range": 1.05}, (0.2,))  # 0.9 · e^(−0.25) = 0.70: same
    net.observe({"bumper": False, "range": 1.5}, (0.2,))
    assert net.n_experiences == 2 and net.links[0].motor == pytest.approx((0.2,))


def test_arrays_are_read_only_views():
    net = ExperienceNetwork.pioneer()
    net.observe(seen(1, 2), STILL)
    a = net.arrays()
    with pytest.raises(ValueError):
        a["counts"][0] = 5
    np.testing.assert_array_equal(a["values"], [[1.0, 2.0]])


def test_growing_past_the_initial_capacity():
    net = ExperienceNetwork.pioneer()
    for i in range(100):
        net.observe(seen(i * 40 % 320, (i * 40 // 320) * 40), (100.0, 0.0))
    assert net.n_experiences == 100 and net.n_links == 99  # points 40 px apart: all new
    assert sum(e.count for e in net.experiences) == 100


def test_a_huge_integer_in_a_frame_is_refused_not_overflowed():
    net = ExperienceNetwork.pioneer()
    with pytest.raises(SpecError, match=r"'x' must be finite, got 100000000000… \(401 characters\)"):
        net.observe({"detected": True, "x": 10**400, "y": 2.0, "haptic": False}, STILL)
    with pytest.raises(SpecError, match="motor must be 2 numbers"):
        net.observe(seen(1, 2), (10**400, 0.0))


def seen_at(x):
    return {"detected": True, "x": float(x), "y": 100.0, "haptic": False}


@pytest.mark.parametrize(("prior", "expected"), [("uniform", 0), ("transition", 1)])
def test_the_transition_prior_keeps_the_current_experience_while_it_matches(prior, expected):
    """A at x=100, then B at x=150 (d² = 50²/2000 = 1.25 > ln(0.9/0.5) = 0.588: new). At x=120,
    d²_A = 0.2 and d²_B = 0.45 both match. The uniform prior takes the nearer, A; read as a transition,
    0.9 · exp(−0.45) = 0.574 for staying in B beats 0.1 · exp(−0.2) = 0.082 for moving to A."""
    net = ExperienceNetwork.pioneer(Params(recognition_prior=prior))
    assert net.observe(seen_at(100), (0.0, 0.0)) == 0
    assert net.observe(seen_at(150), (100.0, 0.0)) == 1
    assert net.observe(seen_at(120), (100.0, 0.0)) == expected


def test_the_transition_prior_lets_go_when_the_current_no_longer_matches_or_the_chain_breaks():
    net = ExperienceNetwork.pioneer(Params(recognition_prior="transition"))
    net.observe(seen_at(100), (0.0, 0.0))
    net.observe(seen_at(150), (100.0, 0.0))
    assert net.observe(seen_at(110), (100.0, 0.0)) == 0  # d²_B = 40²/2000 = 0.8 > 0.588: B no longer matches
    net.observe(seen_at(150), (100.0, 0.0))  # back in B (its centre now 150)
    net.break_chain()  # the object was moved: no transition from B
    assert net.observe(seen_at(120), (0.0, 0.0)) == 0


@pytest.mark.parametrize(("held", "x_after"), [(False, 100.0), (True, 100.0 + (125.0 - 100.0) / 3)])
def test_an_experience_held_by_the_transition_prior_is_not_pulled_towards_its_neighbour(held, x_after):
    # A at x = 100 and B at x = 130 both match a sensation at 125 (d² 0.31 and 0.01); the prior
    # keeps the robot in A (0.9 e^−0.31 ≥ 0.1 e^−0.01). The frame counts as a visit of A; by
    # default A's centre does not move towards B, which the sensation resembles best
    net = ExperienceNetwork.pioneer(Params(consolidate_held=held))
    seen = {"detected": True, "y": 80.0, "haptic": False}
    a = net.add_experience({**seen, "x": 100.0})
    net.add_experience({**seen, "x": 130.0})
    net.observe({**seen, "x": 100.0}, (0.0, 0.0))  # in A: A's count 2, its centre stays at 100
    assert net.observe({**seen, "x": 125.0}, (0.0, 5.0)) == a  # held in A by the prior
    assert net.experience(a).count == 3
    assert net.features(a)["x"] == pytest.approx(x_after)  # with consolidate_held: 100 + 25/3


def test_a_frozen_network_recognises_and_grows_nothing():
    """Frozen (the peers' zero-shot reading "frozen"): a known sensation is its experience, an
    unknown one the nearest with its flags (here x = 100 is 60 px from 40 and 180 from 280, beyond
    Eq. 1's radius of either), flags it has never seen leave it where it was; nothing is added,
    consolidated or linked, and a stall grounds nothing."""
    net = ExperienceNetwork.pioneer()
    seen = lambda x, beam=False: {"detected": True, "x": x, "y": 60.0, "haptic": beam}  # noqa: E731
    assert [net.observe(seen(x), (100.0, 0.0)) for x in (40.0, 280.0)] == [0, 1]
    before = (net.n_experiences, net.n_links, dict(net.features(0)), net.experience(0).count)
    net.freeze()
    assert net.observe(seen(100.0), (100.0, 0.0)) == 0
    assert net.observe(seen(41.0), (100.0, 0.0)) == 0
    assert net.observe(seen(275.0), (100.0, 0.0)) == 1
    assert net.observe(seen(275.0, beam=True), (100.0, 0.0)) == 1  # no experience with the beam
    assert net.ground_stall() is None
    assert (net.n_experiences, net.n_links, dict(net.features(0)), net.experience(0).count) == before
    net.freeze(False)
    net.observe(seen(40.0), (100.0, 0.0))  # the chain broke at the change: no link 1 → 0
    assert net.n_links == 1
    net.observe(seen(280.0), (100.0, 0.0))  # growing again: 0 → 1 traversed a second time
    assert net.n_links == 1 and net.link(0).count == 2
    net.observe(seen(40.0), (100.0, 0.0))
    assert net.n_links == 2

import math

import numpy as np
import pytest

import expnet
from expnet import ExperienceNetwork, GoalError, goal, goal_box, parse_goal


def five_experiences():
    net = ExperienceNetwork.pioneer()
    for x, y in ((50, 80), (65, 95), (66, 80), (160, 120)):
        net.add_experience({"detected": True, "x": float(x), "y": float(y), "haptic": False})
    net.add_experience({"detected": False, "x": 0.0, "y": 0.0, "haptic": False})
    return net


def test_masks_over_columns_agree_with_the_predicates():
    net = five_experiences()
    box = goal_box(50, 80, 15)
    np.testing.assert_array_equal(box.mask(net.columns()), [True, True, False, False, False])  # inclusive
    np.testing.assert_array_equal(goal(detected=False).mask(net.columns()), [False] * 4 + [True])
    assert box(net.features(1)) and not box(net.features(4))
    left_half = expnet.plan(net, lambda f: f["detected"] and f["x"] < 100)
    np.testing.assert_array_equal(left_half.is_goal, [True, True, True, False, False])


def test_a_goal_on_an_element_the_network_lacks_is_refused():
    with pytest.raises(GoalError, match="'colour'"):
        goal(colour=True).mask(five_experiences().columns())


@pytest.mark.parametrize(
    ("text", "inside", "outside"),
    [
        ("haptic", {"detected": True, "x": 160.0, "y": 230.0, "haptic": True}, {"detected": True, "x": 1.0, "y": 1.0, "haptic": False}),
        ("undetected", {"detected": False, "x": math.nan, "y": math.nan, "haptic": False}, {"detected": True, "x": 1.0, "y": 1.0, "haptic": False}),
        ("box:50,80,15", {"detected": True, "x": 65.0, "y": 65.0, "haptic": False}, {"detected": True, "x": 65.5, "y": 80.0, "haptic": False}),
    ],
)  # fmt: skip
def test_parse_goal_reads_the_command_line_syntax(text, inside, outside):
    g = parse_goal(text)
    assert g(inside) and not g(outside)


@pytest.mark.parametrize("text", ["box:1,2", "box:a,b,c", "box:1,2,0", "touch", ""])
def test_parse_goal_refuses_what_it_cannot_read(text):
    with pytest.raises(GoalError):
        parse_goal(text)


def test_the_separated_goal_mask_follows_consolidation():
    """observe(separate=) keeps the goal's mask up to date as experiences move, as a full recompute."""
    target = goal_box(50, 80, 15)
    net = ExperienceNetwork.pioneer()
    rng = np.random.default_rng(3)
    for _ in range(400):
        x, y = rng.uniform(0, 120, size=2)
        net.observe({"detected": True, "x": x, "y": y, "haptic": False}, (0.0, 0.0), separate=target)
        np.testing.assert_array_equal(net._goal_mask(target), target.mask(net.columns()))

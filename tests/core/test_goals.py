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


def test_a_boxs_centre_as_eq1_recognises_it_is_a_goal_experience_with_goal_centre():
    # study 2's box (50 ± 15, 80 ± 15): no experience inside it; (80, 80) is 30 px from the centre,
    # inside the recognition radius (34.3 px), (120, 80) is not. With goal_centre, the plan's goal
    # experiences are the box's and (80, 80), so the robot can plan towards the box at once
    box = goal_box(50, 80, 15)
    assert box.centre == {"detected": True, "x": 50, "y": 80}
    for centre, expected in ((True, [False, True, False]), (False, [False, False, False])):
        net = ExperienceNetwork.pioneer(expnet.Params(goal_centre=centre, unseen_outcomes=0.0))
        for x in (160.0, 80.0, 120.0):
            net.add_experience({"detected": True, "x": x, "y": 80.0, "haptic": False})
        net.add_link(0, 2, (0.0, 5.0), 4.0)
        net.add_link(2, 1, (0.0, 5.0), 4.0)
        plan = expnet.plan(net, box)
        assert plan.is_goal.tolist() == expected
        assert plan.time_to_goal(0) == (8.0 if centre else math.inf)
    assert net.recognised({"detected": True, "x": 50.0, "y": 80.0}) == 1  # the nearest, within E_t
    assert net.recognised({"detected": True, "x": 300.0, "y": 200.0}) is None
    assert net.n_experiences == 3  # recognising changed nothing


def test_the_kept_plan_follows_the_centres_experience():
    from expnet import Planner

    box = goal_box(50, 80, 15)
    net = ExperienceNetwork.pioneer(expnet.Params(goal_centre=True))
    for x in (160.0, 120.0):
        net.add_experience({"detected": True, "x": x, "y": 80.0, "haptic": False})
    net.add_link(0, 1, (0.0, 5.0), 4.0)
    planner = Planner(net, box)
    assert planner.plan().is_goal.tolist() == [False, False]
    near = net.observe({"detected": True, "x": 78.0, "y": 82.0, "haptic": False}, (0.0, 0.0))  # a new one
    assert planner.plan().is_goal.tolist() == [False, False, True] and near == 2
    assert planner.how == "full"

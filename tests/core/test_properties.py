"""Invariants of the network and its plans over random sensorimotor streams."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import expnet
from expnet import ExperienceNetwork, goal, goal_box

frame = st.tuples(
    st.booleans(),  # detected
    st.floats(0, 320),
    st.floats(0, 240),
    st.booleans(),  # haptic
    st.sampled_from([(100.0, 0.0), (-100.0, 0.0), (0.0, 5.0), (0.0, -5.0), (0.0, 0.0)]),
    st.booleans(),  # break the chain before this frame
)


def replay(frames):
    net = ExperienceNetwork.pioneer()
    changes = 0
    previous = None
    for detected, x, y, haptic, motor, broken in frames:
        if broken:
            net.break_chain()
            previous = None
        current = net.observe({"detected": detected, "x": x, "y": y, "haptic": haptic}, motor)
        changes += previous is not None and current != previous
        previous = current
    return net, changes


@settings(max_examples=150, deadline=None, derandomize=True)
@given(st.lists(frame, min_size=1, max_size=120))
def test_counts_add_up_and_links_are_sane(frames):
    net, changes = replay(frames)
    a = net.arrays()
    assert a["counts"].sum() == len(frames)  # every frame consolidates exactly one experience
    assert a["link_counts"].sum() == changes  # every chained change grounds exactly one link
    assert np.all(a["source"] != a["target"])  # no self-links
    assert np.all(a["time"] >= 1.0)
    undetected = ~a["flags"][:, 0]
    assert undetected.sum() <= 2  # one per haptic value
    assert np.all(np.isnan(a["values"][undetected])) and not np.any(np.isnan(a["values"][~undetected]))


@settings(max_examples=100, deadline=None, derandomize=True)
@given(st.lists(frame, min_size=1, max_size=120), st.sampled_from(["haptic", "box", "unseen"]))
def test_plans_are_probabilities_and_non_negative_times(frames, which):
    net, _ = replay(frames)
    target = {"haptic": goal(haptic=True), "box": goal_box(50, 80, 15), "unseen": goal(detected=False)}[which]
    plan = expnet.plan(net, target)
    assert np.all((plan.probability >= 0) & (plan.probability <= 1))
    assert np.all(plan.time >= 0)
    assert np.all(plan.time[plan.is_goal] == 0) and np.all(plan.probability[plan.is_goal] == 1)
    unreachable = np.isinf(plan.time)
    assert np.all(plan.probability[unreachable] == 0)
    for i in range(net.n_experiences):
        action = plan.best_action(i)
        assert (action is None) == (plan.is_goal[i] or math.isinf(plan.time[i]))

"""Invariants of the network and its plans over random sensorimotor streams."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import expnet
from expnet import ExperienceNetwork, Params, goal, goal_box

frame = st.tuples(
    st.booleans(),  # detected
    st.floats(0, 320),
    st.floats(0, 240),
    st.booleans(),  # haptic
    st.sampled_from([(100.0, 0.0), (-100.0, 0.0), (0.0, 5.0), (0.0, -5.0), (0.0, 0.0)]),
    st.booleans(),  # break the chain before this frame
)


def replay(frames, params=None):
    net = ExperienceNetwork.pioneer(params)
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


def bellman(net, plan, i, a):
    """Eq. 5's Q_i(a) and Eq. 8's sum for action ``a`` at ``i``, from the network's links one by
    one (Eq. 6 with the unseen weight where the reading counts it, an outcome with no path costing
    F), with T and P read from
    ``plan`` (0 and 1 at goals): an independent statement of the equations the plan must satisfy."""
    p = net.params
    F = p.failure_time
    in_time = p.unseen_in_time  # Eq. 5 with the unseen share (0.4), or over the outcomes seen
    in_p = p.p_goal_unseen == "every step"  # Eq. 8 likewise ("none": over the outcomes seen)
    out = [link for link in net.links if link.source == i]
    weights = [
        float(expnet.link_similarity(np.array(a), np.array(link.motor), net.motor.variances)) * link.count
        for link in out
    ]
    norm_t = sum(weights) + (p.unseen_outcomes if in_time else 0.0)
    norm_p = sum(weights) + (p.unseen_outcomes if in_p else 0.0)
    q, p_goal = (norm_t - sum(weights)) / norm_t * F, 0.0
    for link, w in zip(out, weights, strict=True):
        at_goal = plan.is_goal[link.target]  # T = 0 and P = 1 there, whatever the plan says
        T = 0.0 if at_goal else plan.time[link.target]
        q += w / norm_t * (link.time + (T if math.isfinite(T) else F))
        p_goal += w / norm_p * (1.0 if at_goal else plan.probability[link.target])
    return q, p_goal


def check_plan(net, target):
    """Assert Eq. 5, 7 and 8 at every plannable experience; returns how many were checked."""
    plan = expnet.plan(net, target)
    checked = 0
    for i in range(net.n_experiences):
        if plan.is_goal[i] or math.isinf(plan.time[i]):
            continue
        actions = {link.motor for link in net.links if link.source == i}
        assert actions  # an experience that reaches the goal has links out
        q = {m: bellman(net, plan, i, m) for m in actions}
        best = plan.best_action(i)
        assert best is not None
        # Eq. 5 and Eq. 7: T_i is the least Q_i(a), and a* attains it
        assert plan.time[i] == pytest.approx(min(v[0] for v in q.values()), rel=1e-7, abs=1e-6)
        assert q[best][0] == pytest.approx(plan.time[i], rel=1e-7, abs=1e-6)
        # Eq. 8 under a*: P(goal | i) = Σ_l P_l(a*) P(goal | dst(l))
        assert plan.probability[i] == pytest.approx(q[best][1], abs=1e-7)
        checked += 1
    return checked


READINGS = (  # Eq. 8 recurses as Eq. 5 does in both; the default's first-step P is tested by hand
    {"p_goal_unseen": "every step", "unseen_in_time": True},  # 0.4's
    {"p_goal_unseen": "none", "unseen_in_time": False},  # the paper's Eq. 6 in both
)
TARGETS = {"haptic": goal(haptic=True), "box": goal_box(80, 80, 30), "unseen": goal(detected=False)}
grid_frame = st.tuples(  # blobs on a 40 px grid, so that experiences are revisited and linked
    st.booleans(),
    st.sampled_from([40.0 * k for k in range(1, 8)]),
    st.sampled_from([40.0 * k for k in range(1, 6)]),
    st.booleans(),
    st.sampled_from([(100.0, 0.0), (-100.0, 0.0), (0.0, 5.0), (0.0, -5.0)]),
    st.just(False),
)


@settings(max_examples=100, deadline=None, derandomize=True)
@given(
    st.lists(grid_frame, min_size=1, max_size=150),
    st.sampled_from(sorted(TARGETS)),
    st.sampled_from([0.0, 1.0]),
)
def test_plans_satisfy_eq_5_to_8_at_every_experience(frames, which, unseen):
    for reading in READINGS:
        net, _ = replay(frames, Params(unseen_outcomes=unseen, **reading))
        check_plan(net, TARGETS[which])


def test_the_equations_hold_on_a_long_stream_at_many_experiences():
    rng = np.random.default_rng(7)
    actions = [(100.0, 0.0), (-100.0, 0.0), (0.0, 5.0), (0.0, -5.0)]
    frames = [
        (bool(rng.random() < 0.9), 40.0 * rng.integers(1, 8), 40.0 * rng.integers(1, 6),
         bool(rng.random() < 0.1), actions[rng.integers(4)], False)
        for _ in range(600)
    ]  # fmt: skip
    for unseen in (0.0, 1.0):
        for reading in READINGS:
            net, _ = replay(frames, Params(unseen_outcomes=unseen, **reading))
            assert sum(check_plan(net, t) for t in TARGETS.values()) > 60

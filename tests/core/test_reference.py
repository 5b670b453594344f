"""The reference (Eq. 1–8 as the paper writes them): hand-worked cases, and every fast path held
to it on random networks (grid recognition; the dense, sparse, compiled and value-iteration plans;
the incremental re-plan)."""

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from expnet.core import reference, replan, solvers
from expnet.core.goals import goal, goal_box
from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params
from expnet.core.planning import goal_experiences, plan

ACTIONS = ((100.0, 0.0), (-100.0, 0.0), (0.0, 5.0), (0.0, -5.0))
SLOW = settings(  # the patched solver settings are the same for every example
    max_examples=int(os.environ.get("EXPNET_REFERENCE_EXAMPLES", "25")),  # more to search harder
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)


def test_eq1_scores_the_prior_times_the_gaussians_and_needs_the_threshold():
    # 0.9 · exp(−10²/1000) = 0.8144 for the second; the first is exact (0.9)
    experiences = [
        ((True, False), (100.0, 100.0)),
        ((True, False), (110.0, 100.0)),
        ((False, False), (math.nan,) * 2),
    ]
    assert reference.recognise((True, False), (101.0, 100.0), experiences, (1000.0, 1000.0), 0.9, 0.5) == 0
    assert reference.recognise((True, False), (108.0, 100.0), experiences, (1000.0, 1000.0), 0.9, 0.5) == 1
    # 0.9 · exp(−40²/1000) = 0.18 < 0.5: nothing is recognised
    assert reference.recognise((True, False), (140.0, 140.0), experiences, (1000.0, 1000.0), 0.9, 0.5) is None
    # flags decide first: the gated-off experience is the only one with these flags
    assert reference.recognise((False, False), (math.nan,) * 2, experiences, (1000.0, 1000.0), 0.9, 0.5) == 2


def test_eq2_and_eq4_are_the_running_mean():
    assert reference.running_mean(10.0, 1, 20.0) == 15.0  # (10 + 20) / 2
    assert reference.running_mean(15.0, 2, 30.0) == 20.0  # (10 + 20 + 30) / 3


def test_eq6_weighs_each_outcome_by_eq3_and_its_traversals():
    # from experience 0: link 0 forward 3 times, link 1 turning once; the forward action
    links = [(0, 1, (100.0, 0.0), 4.0, 3), (0, 2, (0.0, 5.0), 6.0, 1), (1, 2, (100.0, 0.0), 2.0, 1)]
    p = reference.outcomes(0, (100.0, 0.0), links, (750.0, 1.5))
    sim = math.exp(-(100.0**2) / 750.0 - 25.0 / 1.5)  # Eq. 3 between the two motors
    assert (
        p[0] == pytest.approx(3 / (3 + sim)) and p[1] == pytest.approx(sim / (3 + sim)) and set(p) == {0, 1}
    )
    assert reference.unseen_share(0, (100.0, 0.0), links, (750.0, 1.5), 1.0) == pytest.approx(1 / (4 + sim))


def test_eq5_and_eq8_on_a_chain_with_a_dead_end():
    # 0 → 1 → 2 (goal) forward, 4 + 2 frames; 0 → 3 turning, 3 a dead end (F = 600)
    links = [(0, 1, (100.0, 0.0), 4.0, 1), (1, 2, (100.0, 0.0), 2.0, 1), (0, 3, (0.0, 5.0), 1.0, 1)]
    goal_ = [False, False, True, False]
    T, P, best, _ = reference.plan(4, links, goal_, (750.0, 1.5), 600.0)
    sim = math.exp(-(100.0**2) / 750.0 - 25.0 / 1.5)
    # the forward action at 0 reaches 1 with 1/(1 + sim), else the dead end: 1 frame + F
    p = 1 / (1 + sim)
    assert best == [0, 1, -1, -1]
    assert T[1] == 2.0 and T[0] == pytest.approx(p * (4 + 2) + (1 - p) * (1 + 600))
    assert P[0] == pytest.approx(p) and P[1] == 1.0 and P[2] == 1.0 and P[3] == 0.0 and math.isinf(T[3])


def walk(seed: int, frames: int, params: Params) -> ExperienceNetwork:
    """A network grown on a random walk of the blob through the image, with the beam at the bottom."""
    rng = np.random.default_rng(seed)
    net = ExperienceNetwork.pioneer(params)
    x, y = rng.uniform(40, 280), rng.uniform(40, 200)
    for _ in range(frames):
        v, w = ACTIONS[int(rng.integers(4))]
        x = float(np.clip(x - 3.0 * w + rng.normal(0, 6), 0, 319))
        y = float(np.clip(y + 0.3 * v + rng.normal(0, 6), 0, 239))
        seen = rng.random() > 0.05
        net.observe({"detected": seen, "x": x if seen else math.nan, "y": y if seen else math.nan,
                     "haptic": seen and y > 200}, (v, w))  # fmt: skip
    return net


def reference_plan(net: ExperienceNetwork, target, policy=None):
    a, p = net.arrays(), net.params
    links = [
        (int(s), int(t), tuple(m), float(tm), int(c))
        for s, t, m, tm, c in zip(
            a["source"], a["target"], a["motor"], a["time"], a["link_counts"], strict=True
        )
    ]
    is_goal = goal_experiences(net, target).tolist()
    return reference.plan(net.n_experiences, links, is_goal, tuple(net.motor.variances), p.failure_time,
                          p.unseen_outcomes, policy=policy)  # fmt: skip


def assert_same_plan(found, net, target):
    """T is Eq. 5's; each a* is an argmin of Eq. 5's Q (Eq. 7: the plans may break a tie between
    equally quick actions differently); P is Eq. 8's under the plan's own a*."""
    T, _, best, Q = reference_plan(net, target)
    np.testing.assert_allclose(found.time, T, rtol=1e-6, atol=1e-6)
    for i, k in enumerate(found.best_link.tolist()):
        if best[i] < 0:
            assert k == -1
        else:
            assert Q[k] <= Q[best[i]] + 1e-6 * max(1.0, abs(Q[best[i]])), (
                f"experience {i}: link {k} is no argmin"
            )
    _, P, _, _ = reference_plan(net, target, policy=found.best_link.tolist())
    np.testing.assert_allclose(found.probability, P, rtol=1e-6, atol=1e-9)


@SLOW
@given(seed=st.integers(0, 10_000), frames=st.integers(20, 300))
def test_grid_recognition_is_eq1(seed, frames):
    net = walk(seed, frames, Params())
    a = net.arrays()
    experiences = list(zip(a["flags"].tolist(), a["values"].tolist(), strict=True))
    p, rng = net.params, np.random.default_rng(seed + 1)
    for _ in range(20):
        seen = bool(rng.random() > 0.1)
        features = {"detected": seen, "x": float(rng.uniform(0, 320)) if seen else math.nan,
                    "y": float(rng.uniform(0, 240)) if seen else math.nan, "haptic": bool(rng.random() < 0.2)}  # fmt: skip
        flags, values = net.sensor.encode(features)
        expected = reference.recognise(flags, values.tolist(), experiences, tuple(net.sensor.variances),
                                       p.experience_prior, p.experience_threshold)  # fmt: skip
        assert net.recognised(features) == expected


@SLOW
@given(seed=st.integers(0, 10_000), frames=st.integers(20, 300), box=st.booleans())
@pytest.mark.parametrize("path", ["dense", "sparse, compiled", "sparse, SuperLU", "value iteration"])
def test_every_plan_is_eq5_to_eq8(monkeypatch, path, seed, frames, box):
    net = walk(seed, frames, Params())
    target = goal_box(160.0, 120.0, 15.0) if box else goal(haptic=True)
    if path != "dense":
        monkeypatch.setattr(solvers, "DENSE_LIMIT", 0)
    if path == "sparse, SuperLU":
        monkeypatch.setattr(solvers, "COMPILED", False)
    if path == "value iteration":
        monkeypatch.setattr(solvers, "SPARSE", False)
    assert_same_plan(plan(net, target), net, target)


@SLOW
@given(seed=st.integers(0, 10_000), frames=st.integers(40, 200))
def test_the_incremental_replan_is_eq5_to_eq8_after_every_frame(monkeypatch, seed, frames):
    monkeypatch.setattr(replan, "INCREMENTAL_FROM", 0)
    net = walk(seed, frames, Params())
    target = goal(haptic=True)
    planner = replan.Planner(net, target)
    planner.plan()
    rng = np.random.default_rng(seed)
    for _ in range(15):  # more frames of the same walk's kind, each followed by a re-plan
        v, w = ACTIONS[int(rng.integers(4))]
        net.observe({"detected": True, "x": float(rng.uniform(0, 320)), "y": float(rng.uniform(0, 240)),
                     "haptic": bool(rng.random() < 0.1)}, (v, w))  # fmt: skip
        assert_same_plan(planner.plan(), net, target)


def test_the_incremental_replan_is_what_those_checks_exercised(monkeypatch):
    """On the walks above, most re-plans after a frame are updates, not full solves (so the
    property test holds the update, not only the solve, to the reference)."""
    monkeypatch.setattr(replan, "INCREMENTAL_FROM", 0)
    hows = []
    for seed in range(3):
        net = walk(seed, 150, Params())
        planner = replan.Planner(net, goal(haptic=True))
        planner.plan()
        rng = np.random.default_rng(seed)
        for _ in range(15):
            v, w = ACTIONS[int(rng.integers(4))]
            net.observe({"detected": True, "x": float(rng.uniform(0, 320)), "y": float(rng.uniform(0, 240)),
                         "haptic": bool(rng.random() < 0.1)}, (v, w))  # fmt: skip
            planner.plan()
            hows.append(planner.how)
    assert hows.count("updated") > len(hows) / 3

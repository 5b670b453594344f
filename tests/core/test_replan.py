"""The kept plan (``Planner``): updated after each change of the network, it is the plan from scratch."""

import math

import numpy as np
import pytest

import expnet.core.planning as planning
import expnet.core.replan as replan
import expnet.core.waves as waves
from expnet import ExperienceNetwork, Params, Planner, goal
from expnet.core.outcomes import Outcomes
from tests.core.test_planning import random_network

HAPTIC = goal(haptic=True)
ACTIONS = Params().actions


def change(net, rng):
    """One random change a frame could make: a new link, a consolidated one (through observe), a
    stall, a new experience with a link, or (rarely) a new goal experience."""
    n = net.n_experiences
    r = rng.random()
    if r < 0.35:
        s, d = (int(v) for v in rng.choice(n, size=2, replace=False))
        net.add_link(s, d, ACTIONS[rng.integers(4)], float(rng.integers(1, 30)), int(rng.integers(1, 4)))
    elif r < 0.7:  # two frames through observe: consolidates the experiences and grounds a link
        k = int(rng.integers(net.n_links))
        link = net.link(k)
        net.break_chain()
        for i, motor in ((link.source, (0.0, 0.0)), (link.target, link.motor)):
            f = dict(net.features(i))
            net.observe({**f, "x": f["x"] + rng.normal(0, 2)}, motor)
    elif r < 0.8:
        s = int(rng.integers(n))
        net.add_link(s, s, ACTIONS[rng.integers(4)], 50.0, 1)
    elif r < 0.97:
        j = net.add_experience(
            {"detected": True, "x": float(rng.uniform(0, 1200)), "y": 0.0, "haptic": False}
        )
        s = int(rng.integers(n))
        net.add_link(s, j, ACTIONS[rng.integers(4)], float(rng.integers(1, 30)), 1)
        if rng.random() < 0.5:
            net.add_link(j, int(rng.integers(n)), ACTIONS[rng.integers(4)], float(rng.integers(1, 30)), 1)
    else:
        net.add_experience({"detected": True, "x": float(rng.uniform(0, 1200)), "y": 0.0, "haptic": True})


def assert_same_plan(kept, cold, net):
    np.testing.assert_allclose(kept.time, cold.time, rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(kept.probability, cold.probability, atol=1e-9)
    reach = np.isfinite(cold.time)
    out = Outcomes(net, reach, net.params.failure_time, net.params.unseen_outcomes)
    q = out.q(np.where(reach, cold.time, 0.0))
    assert np.array_equal(kept.best_link >= 0, cold.best_link >= 0)
    for i in np.flatnonzero(cold.best_link >= 0):
        assert q[kept.best_link[i]] == pytest.approx(q[cold.best_link[i]], rel=1e-9, abs=1e-6)  # ties only


READINGS = {  # the readings of the unseen share that plans are updated under (``replan.updatable``)
    "0.5": {},  # Eq. 5 and 8 over the outcomes seen, the first step's share in P(goal)
    "seen only": {"p_goal_unseen": "none"},
    "0.4": {"p_goal_unseen": "every step", "unseen_in_time": True},
    "literal": {"p_goal_unseen": "every step", "unseen_in_time": True, "unseen_outcomes": 0.0},
}


@pytest.mark.parametrize("reading", sorted(READINGS))
@pytest.mark.parametrize("seed", range(6))
def test_the_updated_plan_is_the_plan_from_scratch(seed, reading, monkeypatch):
    monkeypatch.setattr(waves, "EXTRA_LINKS", 8)  # fold new links into the adjacency often
    monkeypatch.setattr(waves, "SLACK_PAIRS", 0)  # and compact the pairs often
    rng = np.random.default_rng(seed)
    net = random_network(rng, n=30, m=110, params=Params(**READINGS[reading]))
    assert replan.updatable(net.params)
    planner = Planner(net, HAPTIC)
    planner.plan()
    hows = []
    for _ in range(60):
        change(net, rng)
        kept = planner.plan()
        hows.append(planner.how)
        assert_same_plan(kept, planning.plan(net, HAPTIC), net)
        if planner._state is not None:  # the count of live pairs, kept by updates, is right
            assert planner._state.live_pairs == planner._state.pair_count.view.sum()
    assert hows.count("updated") >= 40  # the update, not a full solve, is what was checked


def test_nothing_changed_is_the_same_plan_and_a_change_is_a_new_one():
    net = random_network(np.random.default_rng(0), n=30, m=110, params=Params())
    planner = Planner(net, HAPTIC)
    first = planner.plan()
    assert planner.plan() is first
    before = first.time.copy()
    net.add_link(5, 0, ACTIONS[0], 1.0, 50)  # a quick, well-worn link into the goal
    second = planner.plan()
    assert second is not first and np.array_equal(first.time, before)  # a plan is a snapshot
    assert second.time_to_goal(5) < first.time_to_goal(5)


def test_a_new_goal_experience_is_planned_from_scratch():
    net = random_network(np.random.default_rng(1), n=30, m=110, params=Params())
    planner = Planner(net, HAPTIC)
    planner.plan()
    net.add_link(7, 9, ACTIONS[1], 3.0, 1)
    planner.plan()
    assert planner.how == "updated"
    g = net.add_experience({"detected": True, "x": 3000.0, "y": 0.0, "haptic": True})
    net.add_link(8, g, ACTIONS[0], 2.0, 1)
    plan = planner.plan()
    assert planner.how == "full" and plan.time_to_goal(g) == 0.0 and math.isfinite(plan.time_to_goal(8))


def test_a_consolidation_that_changes_no_goal_keeps_the_same_plan():
    # Eq. 2 moves the current experience every frame; only a change of links or goals re-plans
    net = random_network(np.random.default_rng(2), n=30, m=110, params=Params())
    planner = Planner(net, HAPTIC)
    first = planner.plan()
    features = dict(net.features(3))
    net.break_chain()
    for dx in (1.0, -2.0, 0.5):  # three frames at experience 3: consolidated, no link formed
        net.observe({**features, "x": features["x"] + dx}, (0.0, 0.0))
        assert planner.plan() is first and planner.how == "kept"
    net.add_experience({"detected": True, "x": 2500.0, "y": 0.0, "haptic": False})  # not a goal
    assert planner.plan() is first and planner.how == "kept"


def test_the_network_writes_only_the_logs_still_read():
    net = random_network(np.random.default_rng(2), n=30, m=110, params=Params())
    planners = [Planner(net, HAPTIC) for _ in range(10)]
    del planners[:8]
    import gc

    gc.collect()
    net.add_link(5, 0, ACTIONS[0], 1.0, 50)
    assert sum(ref() is not None for ref in net._readers) == 2
    assert all(p.changes.touched == {5} for p in planners)


def test_the_link_chains_give_every_link_between_two_experiences_after_a_load_and_after_growth():
    rng = np.random.default_rng(3)
    net = random_network(rng, n=12, m=80, params=Params())
    a = net.arrays()
    loaded = ExperienceNetwork.pioneer(Params())
    loaded.extend(
        a["flags"].copy(),
        a["values"].copy(),
        a["counts"].copy(),
        (
            a["source"].copy(),
            a["target"].copy(),
            a["motor"].copy(),
            a["time"].copy(),
            a["link_counts"].copy(),
        ),
    )
    for _ in range(40):  # links added after the load join the rebuilt chains
        s, d = (int(v) for v in rng.integers(12, size=2))
        loaded.add_link(s, d, ACTIONS[rng.integers(4)], 5.0, 1)
    src, dst = loaded.arrays()["source"], loaded.arrays()["target"]
    for i in range(12):
        for j in range(12):
            assert loaded._links_between(i, j) == np.flatnonzero((src == i) & (dst == j)).tolist()


def test_a_copied_network_sees_its_own_changes_and_plans_afresh():
    import copy
    import pickle

    net = random_network(np.random.default_rng(4), n=30, m=110, params=Params())
    Planner(net, HAPTIC).plan()
    net.arrays()
    for twin in (copy.deepcopy(net), pickle.loads(pickle.dumps(net))):
        assert twin._readers == []
        link = twin.link(0)
        twin.break_chain()
        twin.observe(dict(twin.features(link.source)), (0.0, 0.0))
        twin.observe(dict(twin.features(link.target)), link.motor)  # consolidates link 0, in place
        assert twin.arrays()["link_counts"][0] == link.count + 1 == net.link(0).count + 1
        twin.add_link(5, 0, ACTIONS[0], 1.0, 50)
        assert twin.arrays()["link_counts"][-1] == 50 and net.n_links == twin.n_links - 1
        assert_same_plan(Planner(twin, HAPTIC).plan(), planning.plan(twin, HAPTIC), twin)

import math

import numpy as np
import pytest

import expnet.core.planning as planning
from expnet import ExperienceNetwork, Params, goal
from expnet.core import solvers
from expnet.core.outcomes import Outcomes, ranges

FWD, BACK, LEFT = (100.0, 0.0), (-100.0, 0.0), (0.0, 5.0)
HAPTIC = goal(haptic=True)


PAPER = Params(unseen_outcomes=0.0)  # Eq. 6 as printed: the hand-computed cases below are of it
EVERY = {"p_goal_unseen": "every step", "unseen_in_time": True}  # 0.4's reading of the unseen share


def net_of(n, links, params=None, goal_nodes=()):
    """n experiences (goal ones haptic) and links given as (src, dst, motor, time, count)."""
    net = ExperienceNetwork.pioneer(params or PAPER)
    for i in range(n):
        net.add_experience({"detected": True, "x": 10.0 * i, "y": 0.0, "haptic": i in goal_nodes})
    for s, d, m, t, c in links:
        net.add_link(s, d, m, t, c)
    return net


def test_chain_has_known_times():
    net = net_of(3, [(0, 1, FWD, 5, 1), (1, 2, FWD, 7, 1)], goal_nodes={2})
    plan = planning.plan(net, HAPTIC)
    assert [plan.time_to_goal(i) for i in range(3)] == [12.0, 7.0, 0.0]
    assert [plan.p_goal(i) for i in range(3)] == [1.0, 1.0, 1.0]
    assert plan.best_action(0) == FWD and plan.best_action(2) is None


def test_branch_eq6_probabilities_give_the_expected_time():
    # One action from 0 (both links forward): P = 3/4 to the goal in 4, 1/4 to node 2 in 6, then 10.
    # Q = 0.75 · (4 + 0) + 0.25 · (6 + 10) = 7
    net = net_of(3, [(0, 1, FWD, 4, 3), (0, 2, FWD, 6, 1), (2, 1, LEFT, 10, 1)], goal_nodes={1})
    plan = planning.plan(net, HAPTIC)
    assert plan.time_to_goal(0) == pytest.approx(7.0)
    assert plan.time_to_goal(2) == pytest.approx(10.0)
    assert plan.p_goal(0) == pytest.approx(1.0)


def risky_or_safe(failure_time):
    # 0 --FWD--> goal 1 (t 2) or dead end 2 (t 2), equally often; 0 --LEFT--> 3 (t 20) --> goal (t 20)
    links = [(0, 1, FWD, 2, 1), (0, 2, FWD, 2, 1), (0, 3, LEFT, 20, 1), (3, 1, FWD, 20, 1)]
    return planning.plan(
        net_of(4, links, Params(failure_time=failure_time, unseen_outcomes=0.0), goal_nodes={1}), HAPTIC
    )


def test_risky_short_loses_to_safe_long_when_failure_is_costly():
    # Q(FWD) = 0.5 · 2 + 0.5 · (2 + 600) = 302; Q(LEFT) = 20 + 20 = 40
    plan = risky_or_safe(600)
    assert plan.best_action(0) == LEFT
    assert plan.time_to_goal(0) == pytest.approx(40.0)
    assert plan.p_goal(0) == pytest.approx(1.0)


def test_risky_short_wins_when_failure_is_cheap():
    # Q(FWD) = 0.5 · 2 + 0.5 · (2 + 10) = 7 < 40; P(goal | 0) = 0.5 (Eq. 8)
    plan = risky_or_safe(10)
    assert plan.best_action(0) == FWD
    assert plan.time_to_goal(0) == pytest.approx(7.0)
    assert plan.p_goal(0) == pytest.approx(0.5)


def test_unreachable_experiences_have_infinite_time_and_zero_probability():
    plan = risky_or_safe(600)
    assert plan.time_to_goal(2) == math.inf and plan.p_goal(2) == 0.0 and plan.best_action(2) is None


def test_eq8_on_a_small_graph():
    # 0 --FWD--> goal 1 (count 1) or 2 (count 3); 2 --LEFT--> goal 3 or dead 4, equally.
    # P(2) = 0.5; P(0) = 0.25 · 1 + 0.75 · 0.5 = 0.625
    # T(2) = 0.5 · 1 + 0.5 · (1 + 600) = 301; T(0) = 0.25 · 1 + 0.75 · (1 + 301) = 226.75
    links = [(0, 1, FWD, 1, 1), (0, 2, FWD, 1, 3), (2, 3, LEFT, 1, 1), (2, 4, LEFT, 1, 1)]
    plan = planning.plan(net_of(5, links, goal_nodes={1, 3}), HAPTIC)
    assert plan.p_goal(2) == pytest.approx(0.5) and plan.p_goal(0) == pytest.approx(0.625)
    assert plan.time_to_goal(2) == pytest.approx(301.0)
    assert plan.time_to_goal(0) == pytest.approx(226.75)


def test_eq6_uses_eq3_between_close_motors():
    # Links 100 → goal and 110 → dead: P(a=100 | l=110) = e^(−100/750) = 0.87517.
    # P_goal(a=100) = 1 / (1 + 0.87517) = 0.53329, the better of the two actions.
    links = [(0, 1, (100.0, 0.0), 1, 1), (0, 2, (110.0, 0.0), 1, 1)]
    plan = planning.plan(net_of(3, links, goal_nodes={1}), HAPTIC)
    s = math.exp(-100 / 750)
    assert plan.best_action(0) == (100.0, 0.0)
    assert plan.p_goal(0) == pytest.approx(1 / (1 + s))
    assert plan.time_to_goal(0) == pytest.approx(1 + s / (1 + s) * 600)


def test_unknown_goal_means_infinite_time_everywhere():
    plan = planning.plan(net_of(3, [(0, 1, FWD, 1, 1), (1, 2, FWD, 1, 1)]), HAPTIC)
    assert all(plan.time_to_goal(i) == math.inf and plan.p_goal(i) == 0.0 for i in range(3))


def test_experiences_added_after_the_plan_are_unknown_to_it():
    net = net_of(2, [(0, 1, FWD, 1, 1)], goal_nodes={1})
    plan = planning.plan(net, HAPTIC)
    net.add_experience({"detected": False, "x": 0.0, "y": 0.0, "haptic": False})
    assert plan.time_to_goal(2) == math.inf and plan.best_action(2) is None
    with pytest.raises(IndexError):
        plan.p_goal(-1)


def random_network(rng, n=25, m=90, params=PAPER):
    net = ExperienceNetwork.pioneer(params)
    for i in range(n):
        net.add_experience({"detected": True, "x": 40.0 * i, "y": 0.0, "haptic": i < 2})
    actions = Params().actions
    for _ in range(m):
        s, d = rng.choice(n, size=2, replace=False)
        a = actions[rng.integers(4)]
        motor = (a[0] + rng.normal(0, 10), a[1] + rng.normal(0, 0.5))
        net.add_link(int(s), int(d), motor, float(rng.integers(1, 30)), int(rng.integers(1, 5)))
    return net


@pytest.mark.parametrize("seed", range(8))
def test_dense_sparse_and_value_iteration_agree(seed, monkeypatch):
    net = random_network(np.random.default_rng(seed))
    exact = planning.plan(net, HAPTIC)  # dense policy iteration (≤ DENSE_LIMIT experiences)
    monkeypatch.setattr(solvers, "DENSE_LIMIT", 0)
    sparse = planning.plan(net, HAPTIC)  # policy iteration, SciPy's sparse solves
    np.testing.assert_allclose(sparse.time, exact.time, rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(sparse.probability, exact.probability, atol=1e-9)
    assert np.array_equal(sparse.best_link, exact.best_link)
    monkeypatch.setattr(solvers, "SPARSE", False)
    swept = planning.plan(net, HAPTIC)  # value iteration, as without SciPy
    np.testing.assert_allclose(swept.time, exact.time, rtol=1e-5, atol=1e-3)
    np.testing.assert_allclose(swept.probability, exact.probability, atol=1e-6)


def test_greedy_takes_the_least_q_and_the_lower_id_on_ties():
    # links 0..4: node 0 has links 0, 2, 4 (Q 5, 3, 3), node 1 has 1, 3 (Q 2, 1); node 2 none
    net = net_of(3, [(0, 1, FWD, 1, 1), (1, 0, FWD, 1, 1), (0, 2, BACK, 1, 1), (1, 2, BACK, 1, 1),
                     (0, 2, LEFT, 1, 1)], goal_nodes={2})  # fmt: skip
    out = Outcomes(net, np.ones(3, bool), 600.0)
    q = np.array([5.0, 2.0, 3.0, 1.0, 3.0])
    assert out.greedy(q, np.array([True, True, False])).tolist() == [2, 3, -1]
    assert out.greedy(q, np.array([False, True, False])).tolist() == [-1, 3, -1]


@pytest.mark.parametrize("seed", range(8))
def test_plan_is_a_fixed_point_of_eq5(seed):
    net = random_network(np.random.default_rng(seed))
    plan = planning.plan(net, HAPTIC)
    a = net.arrays()
    T = plan.time
    for i in range(net.n_experiences):
        out = np.flatnonzero(a["source"] == i)
        if plan.is_goal[i] or not np.isfinite(T[i]):
            continue
        qs = []
        for k in out:
            w = (
                np.exp(-(((a["motor"][out] - a["motor"][k]) ** 2) @ [1 / 750, 1 / 1.5]))
                * a["link_counts"][out]
            )
            P = w / w.sum()
            cost = np.where(np.isfinite(T[a["target"][out]]), T[a["target"][out]], 600.0)
            qs.append(P @ (a["time"][out] + cost))
        assert T[i] == pytest.approx(min(qs), rel=1e-9)


def two_step(links, params):
    """Experience 0 (seen) and 1 (the haptic goal), with the given links (src, dst, time, count), all
    driving forward."""
    net = ExperienceNetwork.pioneer(params)
    net.add_experience({"detected": True, "x": 160.0, "y": 100.0, "haptic": False})
    net.add_experience({"detected": True, "x": 160.0, "y": 230.0, "haptic": True})
    for src, dst, time, count in links:
        net.add_link(src, dst, FWD, time, count)
    return planning.plan(net, HAPTIC)


@pytest.mark.parametrize(
    ("count", "unseen", "T", "P"),
    [
        (1, 0.0, 10.0, 1.0),  # the paper's Eq. 6: the one outcome seen is certain
        (1, 1.0, 0.5 * 10 + 0.5 * 600, 0.5),  # one traversal against one unseen: F for the unseen half
        (3, 1.0, 0.75 * 10 + 0.25 * 600, 0.75),
    ],
)
def test_a_share_for_unseen_outcomes_lowers_p_goal_and_costs_the_failure_time(count, unseen, T, P):
    plan = two_step([(0, 1, 10.0, count)], Params(unseen_outcomes=unseen, failure_time=600.0, **EVERY))
    assert plan.time_to_goal(0) == pytest.approx(T) and plan.p_goal(0) == pytest.approx(P)


@pytest.mark.parametrize(("count", "P"), [(1, 0.5), (3, 0.75)])
def test_the_default_counts_the_unseen_share_in_the_first_steps_p_goal_only(count, P):
    # Eq. 5 over the outcomes seen: T is the link's 10 frames; P(goal) keeps the share n / (n + 1)
    plan = two_step([(0, 1, 10.0, count)], Params())
    assert plan.time_to_goal(0) == pytest.approx(10.0) and plan.p_goal(0) == pytest.approx(P)


@pytest.mark.parametrize(("unseen", "T", "P"), [(0.0, 60.0, 1.0), (1.0, 330.0, 0.5)])
def test_a_stall_outcome_costs_its_frames_and_loops_back(unseen, T, P):
    """Forward from 0 stayed put for 50 frames once and reached the goal in 10 once: each 1/2
    (1/3 with one unseen). T = ½(50 + T) + ½·10 → 60; with the unseen: T = ⅓(50 + T) + ⅓·10 + ⅓·600
    → 330, P = ⅓ P + ⅓ → ½."""
    plan = two_step(
        [(0, 0, 50.0, 1), (0, 1, 10.0, 1)], Params(unseen_outcomes=unseen, failure_time=600.0, **EVERY)
    )
    assert plan.time_to_goal(0) == pytest.approx(T) and plan.p_goal(0) == pytest.approx(P)
    assert plan.best_action(0) == FWD
    # the default: T over the outcomes seen (60), and P(goal) = ⅓ · 1 + ⅓ · 1 from the first step on,
    # over the outcomes seen P = 1 from both outcomes
    plan = two_step([(0, 0, 50.0, 1), (0, 1, 10.0, 1)], Params(failure_time=600.0))
    assert plan.time_to_goal(0) == pytest.approx(60.0) and plan.p_goal(0) == pytest.approx(2 / 3)


def test_ground_stall_links_the_experience_to_itself_with_the_frames_it_ran():
    net = ExperienceNetwork.pioneer(PAPER)
    for _ in range(10):
        net.observe({"detected": True, "x": 50.0, "y": 50.0, "haptic": False}, (0.0, 5.0))
    assert net.ground_stall() == 0
    (link,) = net.links
    assert (link.source, link.target, link.time, link.motor) == (
        0,
        0,
        9.0,
        (0.0, 5.0),
    )  # 9 frames after entering
    net.break_chain()
    net.observe({"detected": True, "x": 50.0, "y": 50.0, "haptic": False}, (0.0, 0.0))
    assert net.ground_stall() is None  # nothing ran since the chain broke


@pytest.mark.parametrize("seed", range(6))
def test_a_warm_started_plan_is_the_plan_from_scratch(seed, monkeypatch):
    monkeypatch.setattr(solvers, "DENSE_LIMIT", 3)  # the sparse path, on small networks
    rng = np.random.default_rng(seed)
    net = random_network(rng, n=30, m=110)
    earlier = planning.plan(net, HAPTIC)
    actions = Params().actions
    for _ in range(15):  # the network grows and changes; each plan warm-starts from the last
        s, d = (int(v) for v in rng.choice(net.n_experiences, size=2, replace=False))
        if rng.random() < 0.3:
            d = net.add_experience(
                {"detected": True, "x": float(rng.uniform(0, 900)), "y": 0.0, "haptic": False}
            )
        net.add_link(s, d, actions[rng.integers(4)], float(rng.integers(1, 30)), int(rng.integers(1, 4)))
        warm = planning.plan(net, HAPTIC, earlier)
        cold = planning.plan(net, HAPTIC)
        np.testing.assert_allclose(warm.time, cold.time, rtol=1e-9, atol=1e-6)
        np.testing.assert_allclose(warm.probability, cold.probability, atol=1e-9)
        q = Outcomes(net, np.isfinite(cold.time), net.params.failure_time, net.params.unseen_outcomes)
        qs = q.q(np.where(np.isfinite(cold.time), cold.time, 0.0))
        for i in np.flatnonzero((cold.best_link >= 0) & (warm.best_link >= 0)):
            assert qs[warm.best_link[i]] == pytest.approx(qs[cold.best_link[i]], abs=1e-6)  # ties only
        earlier = warm


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("unseen", [0.0, 1.0])
@pytest.mark.parametrize("compiled", [True, False])
def test_the_large_network_path_is_the_small_one(seed, unseen, compiled, monkeypatch):
    """Beyond the limits: hops by csgraph, Eq. 5 as one sparse product, rough then exact sparse
    evaluations (preconditioned by the compiled sweep, or as without numba by SuperLU). On small
    networks forced down that path, the same plan as the dense one."""
    net = random_network(np.random.default_rng(seed), params=Params(unseen_outcomes=unseen))
    dense = planning.plan(net, HAPTIC)
    monkeypatch.setattr(solvers, "COMPILED", compiled)
    monkeypatch.setattr(solvers, "DENSE_LIMIT", 0)
    monkeypatch.setattr(solvers, "SPARSE_FROM", 0)
    large = planning.plan(net, HAPTIC)
    np.testing.assert_allclose(large.time, dense.time, rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(large.probability, dense.probability, atol=1e-9)
    assert np.array_equal(large.best_link, dense.best_link)


@pytest.mark.parametrize("seed", range(4))
def test_hops_by_csgraph_are_the_breadth_first_hops(seed, monkeypatch):
    rng = np.random.default_rng(seed)
    n, m = 60, 150
    source, target = rng.integers(n, size=m), rng.integers(n, size=m)
    goal_mask = rng.random(n) < 0.05
    by_levels = planning.hops_to_goal(n, source, target, goal_mask)
    monkeypatch.setattr(solvers, "SPARSE_FROM", 0)
    assert np.array_equal(planning.hops_to_goal(n, source, target, goal_mask), by_levels)


def test_ranges_concatenates_aranges():
    starts, counts = np.array([5, 0, 9, 2]), np.array([2, 0, 3, 1])
    assert ranges(starts, counts).tolist() == [5, 6, 9, 10, 11, 2]
    assert ranges(np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)).size == 0


def test_good_turing_keeps_the_share_of_outcomes_seen_once():
    # one action from 0 with three outcomes seen 3, 1 and 1 times: W = 5, W₁ = 2, so m = 0.4 and
    # each outcome keeps (1 − 0.4) n / 5: 0.36, 0.12, 0.12; Q = 0.36 · 4 + 0.12 · 6 + 0.12 · (8 + F)
    # + 0.4 · F with F = 600 (node 3 has no path: it is a failure)
    links = [(0, 1, FWD, 4, 3), (0, 2, FWD, 6, 1), (0, 3, FWD, 8, 1), (2, 1, LEFT, 1, 2)]
    params = Params(unseen_share="good-turing", **EVERY)
    plan = planning.plan(net_of(4, links, params, goal_nodes={1}), HAPTIC)
    assert plan.time_to_goal(0) == pytest.approx(0.36 * 4 + 0.12 * (6 + 1) + 0.12 * (8 + 600) + 0.4 * 600)
    assert plan.p_goal(0) == pytest.approx(0.36 + 0.12)  # the unseen share and node 3 fail
    # node 2's one action was seen twice, always to the goal: nothing unseen is left
    assert plan.time_to_goal(2) == pytest.approx(1.0) and plan.p_goal(2) == pytest.approx(1.0)
    # P(goal) over the outcomes seen (the paper's Eq. 6 for Eq. 8): 3/5 + 1/5, node 3 still fails
    seen = planning.plan(net_of(4, links, params.replace(p_goal_unseen="none"), goal_nodes={1}), HAPTIC)
    assert seen.p_goal(0) == pytest.approx(0.8) and seen.time_to_goal(0) == pytest.approx(
        plan.time_to_goal(0)
    )


def test_the_prior_share_and_p_goal_over_the_outcomes_seen():
    # 0 --FWD--> goal, seen twice; a weight of 1 for the unseen: share 1/3, so
    # T = 2/3 · 5 + 1/3 · 600 and P(goal) = 2/3; over the outcomes seen, P(goal) = 1, T the same
    links = [(0, 1, FWD, 5, 2)]
    counted = planning.plan(net_of(2, links, Params(**EVERY), goal_nodes={1}), HAPTIC)
    seen = planning.plan(
        net_of(2, links, Params(p_goal_unseen="none", unseen_in_time=True), goal_nodes={1}), HAPTIC
    )
    assert counted.time_to_goal(0) == pytest.approx(2 / 3 * 5 + 600 / 3)
    assert counted.p_goal(0) == pytest.approx(2 / 3)
    assert seen.p_goal(0) == pytest.approx(1.0) and seen.time_to_goal(0) == counted.time_to_goal(0)


def test_over_the_outcomes_seen_a_loop_that_never_reaches_the_goal_has_p_zero():
    # FWD cycles 0 → 1 → 0 (t 1, seen 50 times each); 0's LEFT reaches the goal in 2000 half the
    # time, else a dead end. With a unit prior for the unseen, the loop leaks 1/51 a step into F:
    # T_0 = a(1 + T_1) + (1 − a)F, T_1 = a(1 + T_0) + (1 − a)F, a = 50/51, so T_0 = 650.5, against
    # Q(LEFT) = ⅓ 2000 + ⅓ (2000 + F) + ⅓ F ≈ 1733: a* is the loop. Over the outcomes seen, Eq. 8 on
    # the loop is singular; following a* never reaches the goal, so P(goal) = 0 there
    links = [(0, 1, FWD, 1, 50), (1, 0, FWD, 1, 50), (0, 2, LEFT, 2000, 1), (0, 3, LEFT, 2000, 1)]
    plan = planning.plan(
        net_of(4, links, Params(p_goal_unseen="none", unseen_in_time=True), goal_nodes={2}), HAPTIC
    )
    a = 50 / 51
    assert plan.best_action(0) == FWD
    assert plan.time_to_goal(0) == pytest.approx((a + a * a + (1 - a) * 600 * (1 + a)) / (1 - a * a))
    assert plan.p_goal(0) == 0.0 and plan.p_goal(1) == 0.0

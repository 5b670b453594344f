"""Dyna-Q: Q-learning with a learned model and planning, checked on a corridor whose optimum value
iteration gives."""

import numpy as np
import pytest

from expnet.baselines.dyna import DynaQ
from expnet.baselines.qlearning import QLearner

RIGHT, LEFT = (100.0, 0.0), (-100.0, 0.0)
GOAL, TIMEOUT, HZ = 6, 3, 10.0  # a corridor of cells 0..6; the goal at 6


def episode(learner, start, max_frames=200):
    """Drive ``learner`` along the corridor from ``start`` until the goal; returns the frames."""
    s = start
    learner.reset()
    for frame in range(1, max_frames + 1):
        v, _ = learner.step(s)
        s = min(max(s + (1 if v > 0 else -1), 0), GOAL)
        if s == GOAL:
            learner.end(reached=True)
            return frame
    learner.end(reached=False)
    return max_frames


def optimum():
    """Q* by value iteration on the corridor's true model, in the learner's units (−seconds)."""
    q = np.zeros((GOAL + 1, 2))
    for _ in range(200):
        for s in range(GOAL):
            for a, step in enumerate((1, -1)):
                nxt = min(max(s + step, 0), GOAL)
                if nxt == s:  # against the wall: the decision runs until the timeout, in place
                    q[s, a] = -TIMEOUT / HZ + q[s].max()
                elif nxt == GOAL:
                    q[s, a] = -1 / HZ
                else:
                    q[s, a] = -1 / HZ + q[nxt].max()
    return q[:GOAL]


def learners(planning_steps, seed=0):
    rng = np.random.default_rng(seed)
    kw = {"states": GOAL + 1, "timeout_frames": TIMEOUT, "frame_rate_hz": HZ}
    return DynaQ([RIGHT, LEFT], rng, planning_steps=planning_steps, **kw)


def test_value_iteration_on_the_corridor_is_what_we_worked_out():
    q = optimum()
    assert q[:, 0] == pytest.approx([-0.6, -0.5, -0.4, -0.3, -0.2, -0.1])  # right: one frame a cell
    assert q[1:, 1] == pytest.approx([-0.7, -0.6, -0.5, -0.4, -0.3])  # left, then back
    assert q[0, 1] == pytest.approx(-0.3 - 0.6)  # left at the wall: the timeout, then the way out


def test_dyna_reaches_the_optimum_value_iteration_gives():
    dyna = learners(planning_steps=20)
    rng = np.random.default_rng(1)
    for _ in range(80):
        episode(dyna, int(rng.integers(GOAL)))
    assert dyna.q[:GOAL] == pytest.approx(optimum(), abs=1e-9)


def test_one_planned_update_by_hand():
    """One terminal outcome of reward −1, α = 0.3: the real update gives −0.3; each of k planning
    steps replays it, so Q = −(1 − 0.7^(k+1))."""
    for k in (0, 1, 4):
        dyna = DynaQ([RIGHT], np.random.default_rng(0), states=2, planning_steps=k, alpha=0.3)
        dyna.learn(0, 0, -1.0, None)
        assert dyna.q[0, 0] == pytest.approx(-(1 - 0.7 ** (k + 1)))
        assert dyna.model == {(0, 0): {(-1.0, None): 1}}


def test_without_planning_it_is_the_q_learner():
    kw = {"states": GOAL + 1, "timeout_frames": TIMEOUT, "frame_rate_hz": HZ}
    q = QLearner([RIGHT, LEFT], np.random.default_rng(5), **kw)
    dyna = DynaQ([RIGHT, LEFT], np.random.default_rng(5), planning_steps=0, **kw)
    frames = [(episode(q, 2), episode(dyna, 2)) for _ in range(20)]
    assert all(a == b for a, b in frames)
    assert np.array_equal(q.q, dyna.q)


def test_planning_finds_the_way_in_fewer_episodes_than_q_learning():
    """Episodes until every cell's greedy action is right (the optimum), from the far end."""

    def episodes_to_optimum(learner):
        for n in range(1, 500):
            episode(learner, 0)
            if (learner.q[:GOAL].argmax(axis=1) == 0).all():
                return n
        return 500

    kw = {"states": GOAL + 1, "timeout_frames": TIMEOUT, "frame_rate_hz": HZ}
    q_needs = episodes_to_optimum(QLearner([RIGHT, LEFT], np.random.default_rng(3), **kw))
    dyna_needs = episodes_to_optimum(DynaQ([RIGHT, LEFT], np.random.default_rng(3), planning_steps=20, **kw))
    assert dyna_needs < q_needs, (dyna_needs, q_needs)


def test_a_negative_planning_count_is_refused():
    with pytest.raises(ValueError, match="planning_steps must be >= 0"):
        DynaQ([RIGHT], np.random.default_rng(0), planning_steps=-1)


def test_dyna_runs_the_baselines_protocol_end_to_end_on_the_q_learners_set_up():
    """Studies 1–3 on a tiny budget: the same document as the Q-learner's, with its own learner."""
    from expnet.core.params import Params
    from expnet.studies.baseline import learner_for, run_baseline
    from expnet.studies.setup import Budget

    tiny = Budget(runs=2, random_trials=1, trials=1, duration_s=10.0, run_limit_s=40.0)
    dyna = run_baseline(4, Params(), tiny, kind="dyna")
    q = run_baseline(4, Params(), tiny)
    assert dyna["learner"] == "Dyna-Q, 50 states, epsilon 0.1, alpha 0.3, 10 planning steps"
    assert q["learner"] == "tabular Q-learning, 50 states, epsilon 0.1, alpha 0.3"
    assert len(dyna["study1"]["runs"]) == 2 and len(dyna["study3"]["trials"]) == 1
    assert set(dyna) == set(q)
    assert isinstance(learner_for(4, "x", Params(), "dyna"), DynaQ)
    with pytest.raises(ValueError, match="learner 'dqn': one of q, dyna"):
        learner_for(4, "x", Params(), "dqn")

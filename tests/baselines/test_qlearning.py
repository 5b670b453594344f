"""The Q-learning baseline's discretisation and updates, worked by hand."""

import math

import numpy as np
import pytest

from expnet import Params
from expnet.baselines.qlearning import QLearner, discretise, n_states, q_update
from expnet.studies.baseline import learner_for

NONE = {"detected": False, "x": math.nan, "y": math.nan, "haptic": False}


def seen(x, y, haptic=False):
    return {"detected": True, "x": x, "y": y, "haptic": haptic}


def test_discretisation_cells():
    assert n_states() == 50  # nothing seen, break-beam, 8 × 6 cells of 40 px
    assert discretise(NONE) == 0
    assert discretise(seen(100, 100, haptic=True)) == 1 == discretise({**NONE, "haptic": True})
    assert discretise(seen(0, 0)) == 2
    assert discretise(seen(45, 85)) == 2 + 1 * 6 + 2 == 10
    assert discretise(seen(319.9, 239.9)) == 2 + 7 * 6 + 5 == 49
    assert discretise(seen(320.0, 240.0)) == 49  # the image's far edge stays in the last cell


def test_q_update_by_hand():
    q = np.zeros((3, 2))
    q[1] = (-1.0, -3.0)
    # target −2 + max(−1, −3) = −3; Q ← 0 + 0.5 (−3 − 0)
    assert q_update(q, 0, 1, -2.0, 1, alpha=0.5) == -1.5
    # at the goal the target is the reward alone: −1.5 + 0.5 (−4 + 1.5)
    assert q_update(q, 0, 1, -4.0, None, alpha=0.5) == -2.75
    assert q[0, 0] == 0.0 and q[2].tolist() == [0.0, 0.0]


def greedy(**kw):
    return QLearner(Params().actions, np.random.default_rng(0), epsilon=0.0, **kw)


def test_a_decision_is_rewarded_minus_its_seconds_when_the_state_changes():
    learner = greedy()
    for _ in range(3):
        learner.step(2)
    a = learner._action
    learner.step(3)  # 3 frames in state 2: r = −0.3 s, max Q(3) = 0: Q = 0.3 × −0.3
    assert learner.q[2, a] == pytest.approx(-0.09)
    b = learner._action
    learner.step(3)
    learner.end(reached=True)  # 2 frames in state 3, then the goal: Q = 0.3 × −0.2
    assert learner.q[3, b] == pytest.approx(-0.06)


def test_a_failed_run_costs_the_failure_time():
    learner = greedy()
    learner.step(5)
    a = learner._action
    learner.end(reached=False)  # 1 frame, then failure: 0.3 × (−0.1 − 60)
    assert learner.q[5, a] == pytest.approx(-18.03)


def test_the_studies_charge_the_ens_failure_time_in_seconds():
    # F = 600 frames is 60 s at 10 Hz, 30 s at 20 Hz: the learner's reward is in seconds
    assert learner_for(0, "q", Params()).failure_s == pytest.approx(60.0)
    assert learner_for(0, "q", Params(frame_rate_hz=20.0)).failure_s == pytest.approx(30.0)


def test_the_timeout_makes_a_new_decision_in_the_same_state():
    learner = greedy(timeout_frames=50)
    for _ in range(50):
        learner.step(7)
    a = learner._action
    learner.step(7)  # the 51st frame: the 50-frame decision ends, s' = s
    assert learner.q[7, a] == pytest.approx(0.3 * -5.0)


def test_greedy_prefers_the_best_action_and_epsilon_explores():
    learner = greedy()
    learner.q[4] = (-5.0, -1.0, -9.0, -9.0)
    assert {learner.choose(4) for _ in range(20)} == {1}
    explorer = QLearner(Params().actions, np.random.default_rng(1), epsilon=1.0)
    explorer.q[4] = learner.q[4]
    picks = [explorer.choose(4) for _ in range(4000)]
    assert np.bincount(picks, minlength=4) / 4000 == pytest.approx([0.25] * 4, abs=0.04)

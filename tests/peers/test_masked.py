"""The masked-goal DQN: its encoding, its targets, what meets them, and its hindsight copies."""

import numpy as np
import pytest

from expnet.peers.dqn import LOST, REACHED
from expnet.peers.masked import MaskedGoalDQN, Target, encode, matches, target

ELEMENTS = ("blue_detected", "blue_x", "blue_y", "red_detected", "red_x", "red_y", "haptic")


def seen(bx=None, by=0.0, rx=None, ry=0.0, haptic=False):
    return {"blue_detected": bx is not None, "blue_x": bx or 0.0, "blue_y": by,
            "red_detected": rx is not None, "red_x": rx or 0.0, "red_y": ry, "haptic": haptic}  # fmt: skip


def test_a_sensation_is_flags_and_positions_over_the_image_size():
    assert encode(seen(bx=80.0, by=60.0, haptic=True), ELEMENTS).tolist() == [1, 0.25, 0.25, 0, 0, 0, 1]
    # an undetected hue's position reads 0 whatever the sensation holds (NaN, say)
    nan = {**seen(bx=32.0, by=24.0), "red_x": float("nan"), "red_y": float("nan")}
    assert encode(nan, ELEMENTS).tolist() == pytest.approx([1, 0.1, 0.1, 0, 0, 0, 0])


def test_a_target_names_its_elements_and_a_wanted_position_wants_its_blob_seen():
    t = target(ELEMENTS, red_y=150.0)
    assert t.mask == (False, False, False, False, False, True, False)
    assert t.values[3] == 1.0 and t.values[5] == pytest.approx(150.0 / 240)
    assert target(ELEMENTS, haptic=True, red_detected=False).mask == (False,) * 3 + (True, False, False, True)
    with pytest.raises(ValueError, match="no element 'green_x'"):
        target(ELEMENTS, green_x=1.0)


def test_matching_is_within_the_tolerance_on_the_masked_elements_only():
    scale = np.array([0.5, 15 / 320, 15 / 240, 0.5, 15 / 320, 15 / 240, 0.5], dtype=np.float32)
    t = target(ELEMENTS, blue_x=160.0, blue_y=120.0)
    assert matches(encode(seen(bx=175.0, by=105.0, rx=3.0), ELEMENTS), t, scale)  # on the corner
    assert not matches(encode(seen(bx=176.0, by=120.0), ELEMENTS), t, scale)
    alone = target(ELEMENTS, haptic=True, red_detected=False)
    assert matches(encode(seen(bx=1.0, haptic=True), ELEMENTS), alone, scale)
    assert not matches(encode(seen(bx=1.0, rx=1.0, haptic=True), ELEMENTS), alone, scale)


def test_each_step_is_stored_again_towards_k_later_sensations():
    """An episode of 3 steps ending at the goal: 3 real transitions and 3 × k hindsight copies; a
    copy whose target is the step's own next sensation is rewarded 0 and terminal."""
    dqn = MaskedGoalDQN(ELEMENTS, 4, np.random.default_rng(0), 0, budget_frames=1000, k=2)
    goal = target(ELEMENTS, haptic=True)
    dqn.begin(goal)
    frames = [encode(seen(bx=100.0 + 10 * k, by=100.0), ELEMENTS) for k in range(3)]
    for obs in frames:
        dqn.act(obs)
    dqn.end(encode(seen(bx=130.0, by=100.0, haptic=True), ELEMENTS), REACHED)
    memory = dqn.dqn.agent.memory
    stored = memory.memory_index
    assert stored == 3 + 3 * 2
    rewards = np.asarray(memory.tensors_view["rewards"][:stored]).ravel()
    terminated = np.asarray(memory.tensors_view["terminated"][:stored]).ravel()
    assert set(rewards[3:].tolist()) <= {0.0, -1.0} and (terminated[3:] == (rewards[3:] == 0.0)).all()
    assert rewards[2] == 0.0 and terminated[2]  # the real last transition reached the goal
    assert (rewards[3:] == 0.0).any()  # some copies target the step's own outcome


def test_a_greedy_choice_learns_nothing():
    dqn = MaskedGoalDQN(ELEMENTS, 4, np.random.default_rng(1), 1, budget_frames=100)
    goal = Target((0.0,) * 7, (False,) * 6 + (True,))
    for k in range(5):
        assert 0 <= dqn.greedy(encode(seen(bx=10.0 * k), ELEMENTS), goal) < 4
    assert dqn.dqn.frames == 0 and dqn.dqn.agent.memory.memory_index == 0


def test_a_lost_episode_costs_the_failure_price():
    dqn = MaskedGoalDQN(ELEMENTS, 4, np.random.default_rng(2), 2, budget_frames=100, k=1)
    dqn.begin(target(ELEMENTS, haptic=True))
    dqn.act(encode(seen(bx=50.0), ELEMENTS))
    dqn.end(encode(seen(), ELEMENTS), LOST)
    rewards = np.asarray(dqn.dqn.agent.memory.tensors_view["rewards"][:1]).ravel()
    assert rewards[0] == pytest.approx(-99.76, abs=0.01)  # −(1 − 0.99⁶⁰⁰)/(1 − 0.99)

"""DQN learns, for real, on a corridor small enough to learn in seconds."""

import logging

import numpy as np
import pytest

pytest.importorskip("skrl")

from expnet.peers.dqn import CUT_OFF, LOST, REACHED, DQNLearner, failure_reward, observation

GOAL = 6


def sensed(cell):
    """The corridor as the Pioneer would sense it: the blob moves across the image as the robot
    moves along; the beam closes at the end."""
    return {"detected": True, "x": 320.0 * cell / GOAL, "y": 120.0, "haptic": cell == GOAL}


def episodes(choose, end, frames, limit=50):
    """Lengths of the corridor's episodes from cell 0 under ``choose(obs) -> 0 (right) | 1 (left)``."""
    lengths, cell, steps = [], 0, 0
    for _ in range(frames):
        cell = min(max(cell + (1 if choose(observation(sensed(cell))) == 0 else -1), 0), GOAL)
        steps += 1
        if cell == GOAL or steps >= limit:
            if cell == GOAL:
                end(observation(sensed(cell)), REACHED)
            else:
                end(None, CUT_OFF)  # the time limit: nothing sensed after the last action
            lengths.append(steps)
            cell, steps = 0, 0
    return lengths


def test_the_observation_is_the_blob_and_the_beam_scaled():
    assert observation({"detected": True, "x": 160.0, "y": 60.0, "haptic": False}).tolist() == [
        1.0,
        0.5,
        0.25,
        0.0,
    ]
    assert observation({"detected": False, "x": float("nan"), "y": float("nan"), "haptic": True}).tolist() == [
        0.0, 0.0, 0.0, 1.0,
    ]  # fmt: skip


def test_dqn_beats_random_within_a_few_thousand_frames():
    rng = np.random.default_rng(0)
    random = episodes(lambda obs: int(rng.integers(2)), lambda obs, outcome: None, 3000)
    dqn = DQNLearner(  # a memory that just holds every frame
        2,
        np.random.default_rng(1),
        0,
        budget_frames=10_000,
        learning_starts=200,
        explore_fraction=0.4,
        memory_size=10_240,
    )
    learned = episodes(dqn.act, dqn.end, 10_000)
    assert np.mean(random) > 20  # a random walk needs ~GOAL² frames
    assert np.mean(learned[-10:]) < np.mean(random) / 2, learned[-10:]  # still exploring 5% of frames
    greedy = episodes(dqn.greedy, lambda obs, outcome: None, 6)
    assert greedy == [GOAL]  # the learned policy walks straight to the goal: the optimum


def test_the_same_seed_learns_the_same():
    runs = []
    for _ in range(2):
        dqn = DQNLearner(2, np.random.default_rng(7), 7, budget_frames=600, learning_starts=100)
        runs.append(episodes(dqn.act, dqn.end, 600))
    assert runs[0] == runs[1]


def test_weights_carry_a_network_exactly():
    """A learner started from another's weights chooses as it does, for every observation tried."""
    a = DQNLearner(4, np.random.default_rng(0), 3, budget_frames=500, learning_starts=50)
    episodes(a.act, a.end, 300)
    b = DQNLearner(4, np.random.default_rng(1), 9, budget_frames=500, initial_epsilon=0.05)
    b.load(a.weights())
    assert b.epsilon() == 0.05
    probes = np.random.default_rng(2).uniform(0, 1, size=(50, 4)).astype(np.float32)
    assert [a.greedy(o) for o in probes] == [b.greedy(o) for o in probes]


def test_losing_the_object_is_a_failure_dqn_learns_to_avoid():
    """A corridor whose left end loses the object (terminal, at the EN's failure cost): DQN must
    value stepping into it below walking to the goal. With a lost object stored as truncated with
    reward −1, as in 0.7, it bootstraps from an observation no transition trains and values losing
    (≈ −1) above the walk (≈ −3)."""
    dqn = DQNLearner(2, np.random.default_rng(3), 3, budget_frames=6000, learning_starts=200,
                     explore_fraction=0.5, memory_size=8192)  # fmt: skip
    lost = {"detected": False, "x": 0.0, "y": 0.0, "haptic": False}
    cell, steps = 2, 0
    for _ in range(6000):
        action = dqn.act(observation(sensed(cell)))
        cell, steps = cell + (1 if action == 0 else -1), steps + 1
        if cell < 0:
            dqn.end(observation(lost), LOST)
        elif cell == GOAL:
            dqn.end(observation(sensed(cell)), REACHED)
        elif steps < 40:
            continue
        else:
            dqn.end(None, CUT_OFF)
        cell, steps = 2, 0
    # next to the loss, and one step from the goal, the learned policy steps right
    assert dqn.greedy(observation(sensed(0))) == 0
    assert dqn.greedy(observation(sensed(GOAL - 1))) == 0


def test_an_unknown_outcome_is_refused():
    dqn = DQNLearner(2, np.random.default_rng(0), 0, budget_frames=10)
    with pytest.raises(ValueError, match="outcome 'timeout'"):
        dqn.end(None, "timeout")


def test_a_lost_object_is_stored_at_the_discounted_price_of_f_frames():
    """Losing costs F = 600 more frames: at γ = 0.99 that is −(1 − 0.99⁶⁰⁰)/0.01 = −99.76 (0.99⁶⁰⁰ =
    e^(600 ln 0.99) = 0.002405), not −600, which exceeds the discounted cost of any path (at most
    −100) and made 0.8.0's DQN keep the object in view without approaching it."""
    assert failure_reward(600, 0.99) == pytest.approx(-99.7595, abs=1e-4)
    dqn = DQNLearner(2, np.random.default_rng(0), 0, budget_frames=10, failure_frames=600)
    dqn.act(observation(sensed(1)))
    dqn.end(observation({"detected": False, "x": 0.0, "y": 0.0, "haptic": False}), LOST)
    memory = dqn.agent.memory
    stored = memory.tensors["rewards"][memory.memory_index - 1].ravel()
    assert stored == pytest.approx([-99.7595], abs=1e-4)
    assert bool(memory.tensors["terminated"][memory.memory_index - 1].ravel()[0])


def test_making_a_learner_logs_nothing(caplog):
    """skrl logs the seed of every learner, and without CUDA it warns of its default device "cuda:0"
    (once a process) before it falls back to the CPU: neither reaches the user."""
    caplog.set_level(logging.DEBUG, logger="skrl")
    DQNLearner(4, np.random.default_rng(0), 0, budget_frames=10)
    DQNLearner(4, np.random.default_rng(1), 1, budget_frames=10)
    assert [r.getMessage() for r in caplog.records if r.name == "skrl"] == []

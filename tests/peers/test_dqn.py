"""DQN learns, for real, on a corridor small enough to learn in seconds."""

import logging

import numpy as np
import pytest

pytest.importorskip("skrl")

from dataclasses import replace

from expnet.peers.dqn import (
    CUT_OFF,
    LOST,
    REACHED,
    SKRL_DEFAULTS,
    DQNLearner,
    DQNSettings,
    failure_reward,
    fine_tuning,
    observation,
)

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
    b = DQNLearner(4, np.random.default_rng(1), 9, budget_frames=500, settings=fine_tuning(DQNSettings()))
    b.load(a.weights())
    assert b.epsilon() == 0.1  # the Zoo's floor, from the first frame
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


def test_the_target_lags_250_frames_where_skrls_defaults_lag_8000():
    """The Zoo copies the target every 250 steps (frames here): at one gradient step a frame that
    is skrl's ``target_update_interval`` of 250. 0.14 averaged it by τ = 0.005 every 10 updates at
    one update per 4 frames: every 40 frames, a time constant of 40 / 0.005 = 8,000 frames, 800 s
    (13.3 robot minutes) at 10 Hz."""
    chosen = DQNSettings()
    assert (chosen.updates_per_frame, chosen.target_updates, chosen.target_lag_frames) == (1.0, 250, 250.0)
    assert (SKRL_DEFAULTS.updates_per_frame, SKRL_DEFAULTS.target_updates) == (0.25, 10)
    assert SKRL_DEFAULTS.target_lag_frames == pytest.approx(8000.0)
    dqn = DQNLearner(2, np.random.default_rng(0), 0, budget_frames=10)
    cfg = dqn.agent.cfg
    assert (cfg.update_interval, cfg.gradient_steps, cfg.target_update_interval, cfg.polyak) == (
        4,
        4,
        250,
        1.0,
    )
    assert (cfg.batch_size, cfg.learning_rate, cfg.discount_factor) == (128, 6.3e-4, 0.99)
    assert dqn.settings.as_data()["target_lag_frames"] == 250.0


def test_settings_that_do_not_make_sense_are_refused():
    with pytest.raises(ValueError, match="loss 'l1'"):
        DQNSettings(loss="l1")
    with pytest.raises(ValueError, match="not a whole number of gradient steps"):
        DQNSettings(gradient_steps=1, target_period_frames=250)  # 62.5 updates


def _value_of_the_start(settings, frames=2000, length=12):
    """Trains on a corridor ``length`` steps long (−1 a step, the goal terminal) for ``frames``
    and returns the learned Q-values at the start."""
    dqn = DQNLearner(2, np.random.default_rng(1), 1, budget_frames=frames, settings=settings)

    def obs(cell):
        return np.array([1.0, cell / length, 0.5, 0.0], np.float32)

    cell, steps = 0, 0
    for _ in range(frames):
        cell = min(cell + 1, length) if dqn.act(obs(cell)) == 0 else max(cell - 1, 0)
        steps += 1
        if cell == length or steps >= 4 * length:
            dqn.end(obs(cell), REACHED) if cell == length else dqn.end(None, CUT_OFF)
            cell, steps = 0, 0
    q = dqn.agent.q_network.act({"observations": obs(0)[None, :], "states": None}, role="q_network")[0]
    return np.asarray(q).ravel()


def test_a_slow_target_cannot_carry_the_goal_back_along_a_corridor_in_the_budget():
    """Each target update lets the goal's value travel at most one step further back, so after
    2,000 frames the 250-frame copy (8 copies) can value the start, 12 steps out, at up to
    −(1 − 0.99⁹)/0.01 = −8.6 (the truth is −(1 − 0.99¹²)/0.01 = −11.4). A target averaged with a
    time constant of 8,000 frames has moved 1 − 0.995⁵⁰ = 22% of the way by then, and values the
    start as if the goal were a step or two away."""
    chosen = _value_of_the_start(DQNSettings())
    lagged = _value_of_the_start(replace(DQNSettings(), target_period_frames=40, tau=0.005))
    assert chosen.min() < -5.0, chosen
    assert lagged.min() > -2.5, lagged


def test_every_setting_names_its_source():
    from dataclasses import fields

    from expnet.peers.dqn import SOURCES

    assert set(SOURCES) == {f.name for f in fields(DQNSettings)}


def test_one_jitted_step_is_skrls_own_arithmetic_bit_for_bit():
    """The update runs the target network, the TD gradient and the optimiser in one compiled call.
    From the same weights and batch it gives exactly what skrl's pieces called one by one give:
    the target's ``act``, the gradient, then ``Adam.step``. The greedy action is ``DQN.act``'s."""
    import jax

    from expnet.peers.dqn import _td_grad

    dqn = DQNLearner(3, np.random.default_rng(4), 4, budget_frames=2_000, learning_starts=64)
    episodes(dqn.act, dqn.end, 300)  # weights and a memory that are not the initial ones
    agent = dqn.agent
    np.random.seed(11)  # noqa: NPY002 (skrl samples from numpy's global generator)
    batch = agent.memory.sample(names=agent._tensors_names, batch_size=agent.cfg.batch_size)[0]
    obs, _, actions, rewards, next_obs, _, terminated = batch
    inputs, next_inputs = {"observations": obs, "states": None}, {"observations": next_obs, "states": None}
    q, target = agent.q_network, agent.target_q_network
    before, optimiser = q.state_dict, agent.optimizer

    # skrl's way: the target's values, then the gradient, then the optimiser's own step
    next_target, _ = target.act(next_inputs, role="target_q_network")
    plain = lambda act, p, i, n, a, r, t: _td_grad(  # noqa: E731
        act, lambda *_, **__: (next_target, {}), p, None, i, n, a, r, t, 0.99, "huber", False
    )
    grad = jax.jit(plain, static_argnames=("act",))(q.act, before.params, inputs, next_inputs, actions,
                                                   rewards, terminated)  # fmt: skip
    optimiser.step(grad=grad, model=q)
    expected = jax.tree_util.tree_leaves(q.state_dict.params)

    q.state_dict, agent.optimizer = before, optimiser  # ours, from the same point, on the one batch
    agent.cfg.gradient_steps = 1
    np.random.seed(11)  # noqa: NPY002 (skrl samples from numpy's global generator)
    agent.update(timestep=0, timesteps=1)
    got = jax.tree_util.tree_leaves(q.state_dict.params)
    assert all(np.array_equal(np.asarray(a), np.asarray(b)) for a, b in zip(got, expected, strict=True))

    probes = np.random.default_rng(5).uniform(0, 1, size=(40, 4)).astype(np.float32)
    skrl = [
        int(np.asarray(agent.act(o[None, :], None, timestep=0, timesteps=1)[0]).ravel()[0]) for o in probes
    ]
    assert [dqn.greedy(o) for o in probes] == skrl

"""Hindsight relabelling by hand, and a goal-conditioned DQN reaching goals it never trained on."""

import numpy as np
import pytest

pytest.importorskip("skrl")

from expnet.peers.dqn import CUT_OFF, REACHED, observation
from expnet.peers.her import GoalDQN, in_box, relabel, relabel_future, with_goal
from expnet.peers.hindsight import Step

CELLS = 6
HALF = 320.0 / (2 * CELLS)  # a box one cell wide


def x(cell):
    return 320.0 * cell / CELLS


def seen(cell):
    return observation({"detected": True, "x": x(cell), "y": 120.0, "haptic": False})


def walk(cells, actions):
    return [
        Step(seen(a), act, seen(b), (x(b), 120.0))
        for a, b, act in zip(cells, cells[1:], actions, strict=False)
    ]


def test_a_missed_episode_is_relabelled_towards_where_it_ended():
    """Three steps 0 → 1 → 2 → 3 towards a goal at cell 5: relabelled towards cell 3's box, two
    steps of −1 and a last of 0 that ends the episode."""
    out = relabel(walk([0, 1, 2, 3], [0, 0, 0]), HALF)
    box = (x(3), 120.0, HALF)
    assert [(a, r, t) for _, a, r, _, t in out] == [(0, -1.0, False), (0, -1.0, False), (0, 0.0, True)]
    for (obs, _, _, after, _), (a, b) in zip(out, ((0, 1), (1, 2), (2, 3)), strict=True):
        assert np.array_equal(obs, with_goal(seen(a), box)) and np.array_equal(after, with_goal(seen(b), box))
    assert out[0][0].tolist() == pytest.approx([1.0, 0.0, 0.5, 0.0, 0.5, 0.5, HALF / 320.0, 0.0])
    assert with_goal(seen(0), None)[4:].tolist() == [0.0, 0.0, 0.0, 1.0]  # the beam as the goal


def test_the_relabelled_episode_ends_where_it_first_reached_its_end():
    out = relabel(walk([0, 1, 2, 1], [0, 0, 1]), HALF)  # ends at cell 1, first reached on step 1
    assert [(r, t) for _, _, r, _, t in out] == [(0.0, True)]


def test_an_episode_that_ended_out_of_view_teaches_nothing():
    lost = [Step(seen(0), 1, observation({"detected": False, "x": 0, "y": 0, "haptic": False}), None)]
    assert relabel(lost, HALF) == [] and relabel([], HALF) == []
    assert not in_box(None, (0.0, 0.0, 10.0)) and in_box((5.0, 5.0), (0.0, 0.0, 5.0))


def test_future_relabelling_draws_goals_from_the_step_on():
    """0 → 1 → 2 → 3 with k = 2: step i's goals are cells i+1..3 (where the blob was after steps
    i..end); the reward is 0 exactly when the step's own next cell is its goal's, and that ends it."""
    episode = walk([0, 1, 2, 3], [0, 0, 1])
    out = relabel_future(episode, HALF, 2, np.random.default_rng(4))
    assert len(out) == 6
    for n, (obs, action, reward, after, terminated) in enumerate(out):
        i = n // 2
        goal_cell = round(float(obs[4]) * CELLS)
        assert i + 1 <= goal_cell <= 3 and action == [0, 0, 1][i]
        assert (reward, terminated) == ((0.0, True) if goal_cell == i + 1 else (-1.0, False))
        assert np.array_equal(after, with_goal(seen(i + 1), (x(goal_cell), 120.0, HALF)))
    lost = [Step(seen(0), 1, observation({"detected": False, "x": 0, "y": 0, "haptic": False}), None)]
    assert relabel_future(lost, HALF, 4, np.random.default_rng(0)) == []


def test_one_network_reaches_goals_it_never_trained_on():
    """Trained on the corridor's cells 2, 4 and 6 as goals, its greedy policy walks straight to
    cells 1, 3 and 5 too."""
    rng = np.random.default_rng(0)
    gc = GoalDQN(  # a memory that just holds every transition (5 a frame): skrl copies it on each write
        2,
        np.random.default_rng(1),
        0,
        budget_frames=8000,
        learning_starts=200,
        explore_fraction=0.4,
        memory_size=40_960,
    )
    frames = 0
    while frames < 8000:
        goal = int(rng.choice([2, 4, 6]))
        gc.begin((x(goal), 120.0, HALF))
        cell, steps = 0, 0
        while True:
            action = gc.act(seen(cell), (x(cell), 120.0))
            frames, steps = frames + 1, steps + 1
            cell = min(max(cell + (1 if action == 0 else -1), 0), CELLS)
            if cell == goal or steps >= 30:
                if cell == goal:
                    gc.end(seen(cell), REACHED, (x(cell), 120.0))
                else:
                    gc.end(None, CUT_OFF)
                break

    def greedy_steps(goal):
        cell = 0
        for step in range(1, 20):
            cell = min(
                max(cell + (1 if gc.greedy(seen(cell), (x(goal), 120.0, HALF)) == 0 else -1), 0), CELLS
            )
            if cell == goal:
                return step
        return None

    assert {goal: greedy_steps(goal) for goal in (1, 3, 5)} == {1: 1, 3: 3, 5: 5}

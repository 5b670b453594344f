"""DQN's frames per second with learning, skrl's JAX memory against the in-place one, in one run.

Run: python bench/dqn_memory.py [--frames 20000] [--memory 100000]

The same learner (seed, settings) on the corridor of tests/peers/test_dqn.py, one frame a step as in
the studies' loop; both memories sample the same batches, so both learners act the same. Prints
frames/s for each, their ratio, and whether the two runs chose the same actions.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import expnet.peers.dqn as dqn_module
from expnet.peers.dqn import CUT_OFF, REACHED, DQNLearner, observation

GOAL = 6


def sensed(cell: int) -> dict:
    return {"detected": True, "x": 320.0 * cell / GOAL, "y": 120.0, "haptic": cell == GOAL}


def run(frames: int, memory: int) -> tuple[float, list[int]]:
    dqn = DQNLearner(4, np.random.default_rng(1), 0, budget_frames=frames, memory_size=memory)
    chosen, cell, steps = [], 0, 0
    began = time.perf_counter()
    for _ in range(frames):
        action = dqn.act(observation(sensed(cell)))
        chosen.append(action)
        cell, steps = min(max(cell + (1 if action == 0 else -1 if action == 1 else 0), 0), GOAL), steps + 1
        if cell == GOAL:
            dqn.end(observation(sensed(cell)), REACHED)
        elif steps >= 60:
            dqn.end(None, CUT_OFF)
        else:
            continue
        cell, steps = 0, 0
    return frames / (time.perf_counter() - began), chosen


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=20_000)
    parser.add_argument("--memory", type=int, default=100_000)
    args = parser.parse_args()
    fast, fast_actions = run(args.frames, args.memory)
    from skrl.memories.jax import RandomMemory

    original = dqn_module.in_place_memory
    dqn_module.in_place_memory = lambda size: RandomMemory(memory_size=size, num_envs=1, device="cpu")
    try:
        slow, slow_actions = run(args.frames, args.memory)
    finally:
        dqn_module.in_place_memory = original
    print(f"{args.frames} frames, memory of {args.memory}:")
    print(f"  skrl's JAX memory   {slow:8.0f} frames/s")
    print(f"  in-place memory     {fast:8.0f} frames/s  ({fast / slow:.2f}x)")
    print(f"  the same actions: {fast_actions == slow_actions}")


if __name__ == "__main__":
    main()

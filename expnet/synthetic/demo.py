"""The EN on a synthetic stream: grow a network in the toy world until the goal is reached N times."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from expnet.core.behaviour import Behaviour, Mode
from expnet.core.goals import goal
from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params
from expnet.core.planning import Plan, plan
from expnet.synthetic.world import ToyWorld


@dataclass(frozen=True)
class DemoResult:
    network: ExperienceNetwork
    plan: Plan
    run_frames: list[int]
    follow_frames: list[int]


def run_demo(
    seed: int = 0, goals: int = 10, max_frames: int = 3000, params: Params | None = None
) -> DemoResult:
    """Ground a Pioneer-spec network in the toy world with goal ``haptic=True``, ``goals`` times."""
    rng = np.random.default_rng(seed)
    params = params or Params()
    net = ExperienceNetwork.pioneer(params)
    target = goal(haptic=True)
    behaviour = Behaviour(net, target, rng, params)
    world = ToyWorld(rng)
    run_frames: list[int] = []
    follow_frames: list[int] = []
    for _ in range(goals):
        world.place()
        net.break_chain()
        behaviour.reset()
        sensation, motor = world.sense(), (0.0, 0.0)
        frames = follows = 0
        while frames < max_frames:
            current = net.observe(sensation, motor)
            if sensation["haptic"]:
                break
            if not sensation["detected"]:  # out of view: the experimenter puts it back
                world.place()
                net.break_chain()
                behaviour.reset()
                sensation, motor = world.sense(), (0.0, 0.0)
                continue
            decision = behaviour.step(current)
            follows += decision.mode is Mode.FOLLOW
            sensation, motor = world.step(*decision.motor)
            frames += 1
        run_frames.append(frames)
        follow_frames.append(follows)
    return DemoResult(net, plan(net, target), run_frames, follow_frames)

"""The controls: study 1's random exploration (§4.1) and study 3's wander-only behaviour (§4.3)."""

from __future__ import annotations

from typing import Any

from expnet.agent import Agent, frames_for, run_to_goal
from expnet.behaviour import Behaviour
from expnet.network import ExperienceNetwork
from expnet.params import Params
from expnet.studies.setup import Budget, Setup
from expnet.studies.study1 import GOAL, Progress


def run_random_control(
    seed: int, params: Params, budget: Budget, *, progress: Progress | None = None
) -> dict[str, Any]:
    """Random exploration only: a uniformly drawn Table 3 action at every change of experience and
    every timeout, never following; ``budget.random_trials`` runs to the haptic goal."""
    setup = Setup(seed, "random", params)
    net = ExperienceNetwork.pioneer(params)  # recognises experiences only to know when to re-draw
    behaviour = Behaviour(net, None, setup.behaviour_rng, params, exploration="uniform")
    agent = Agent(setup.robot, net, behaviour, setup.detector)
    place = setup.placer(GOAL)
    trials = []
    for _ in range(budget.random_trials):
        record = run_to_goal(agent, GOAL, place, frames_for(budget.run_limit_s, params))
        trials.append({"time_s": record.frames / params.frame_rate_hz, "reached": record.reached})
        if progress:
            progress(1)
    return {"trials": trials, "mean_time_s": sum(t["time_s"] for t in trials) / len(trials)}

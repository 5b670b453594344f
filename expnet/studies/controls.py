"""The controls: study 1's random exploration (§4.1) and study 3's wander-only behaviour (§4.3)."""

from __future__ import annotations

from typing import Any

from expnet.agent import Agent, frames_for, run_to_goal
from expnet.behaviour import Behaviour
from expnet.network import ExperienceNetwork
from expnet.params import Params
from expnet.studies.results import check_random_trial
from expnet.studies.setup import Budget, Progress, SaveState, Setup, State, network_of, repeat_runs
from expnet.studies.study1 import GOAL


def run_random_control(
    seed: int,
    params: Params,
    budget: Budget,
    *,
    progress: Progress | None = None,
    state: State | None = None,
    checkpoint: SaveState | None = None,
) -> dict[str, Any]:
    """Random exploration only: a uniformly drawn Table 3 action at every change of experience and
    every timeout, never following; ``budget.random_trials`` runs to the haptic goal."""
    setup = Setup(seed, "random", params)
    net = network_of(state, ExperienceNetwork.pioneer(params))  # only to know when to re-draw
    behaviour = Behaviour(net, None, setup.behaviour_rng, params, exploration="uniform")
    agent = Agent(setup.robot, net, behaviour, setup.detector)
    place = setup.placer(GOAL)

    def run_one(_: int) -> dict[str, Any]:
        record = run_to_goal(agent, GOAL, place, frames_for(budget.run_limit_s, params))
        return {"time_s": record.frames / params.frame_rate_hz, "reached": record.reached}

    trials = repeat_runs(
        budget.random_trials, run_one, setup, agent, state=state, check=check_random_trial,
        checkpoint=checkpoint, progress=progress,
    )  # fmt: skip
    return {"trials": trials, "mean_time_s": sum(t["time_s"] for t in trials) / len(trials)}

"""The controls: study 1's random exploration (§4.1) and study 3's wander-only behaviour (§4.3)."""

from __future__ import annotations

from typing import Any

from expnet.core.network import ExperienceNetwork
from expnet.robot.control import EnController
from expnet.studies.engine import Call
from expnet.studies.protocol import RunRecord, runs_to_goal
from expnet.studies.results import check_random_trial
from expnet.studies.setup import Setup, network_of
from expnet.studies.study1 import GOAL


def run_random_control(call: Call) -> dict[str, Any]:
    """Random exploration only: a uniformly drawn Table 3 action at every change of experience and
    every timeout, never following; ``budget.random_trials`` runs to the haptic goal (resumed from
    ``call.state``, saved through ``call.save`` after every run)."""
    seed, params, budget, state, checkpoint = call.seed, call.params, call.budget, call.state, call.save
    progress, observer = call.progress, call.observer
    setup = Setup(seed, "random", params, observer=observer)
    net = network_of(state, ExperienceNetwork.pioneer(params))  # only to know when to re-draw
    agent = setup.agent(net, None, exploration="uniform")

    def entry(_: int, record: RunRecord) -> dict[str, Any]:
        return {"time_s": record.frames / params.frame_rate_hz, "reached": record.reached}

    trials = runs_to_goal(
        setup, agent, EnController(agent, GOAL), GOAL, budget, entry, n=budget.random_trials,
        check=check_random_trial, state=state, checkpoint=checkpoint, progress=progress,
    )  # fmt: skip
    return {"trials": trials, "mean_time_s": sum(t["time_s"] for t in trials) / len(trials)}

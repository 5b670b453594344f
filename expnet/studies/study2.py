"""Study 2 (§3.3.2): a second goal, the object at image box (50 ± 15, 80 ± 15), with the network
grounded in study 1 and with an empty one."""

from __future__ import annotations

from typing import Any

from expnet.agent import Agent, frames_for, run_to_goal
from expnet.behaviour import Behaviour
from expnet.network import ExperienceNetwork
from expnet.params import Params
from expnet.persist import network_from_dict, network_to_dict
from expnet.planning import goal_box
from expnet.studies.setup import Budget, Setup, run_dict
from expnet.studies.study1 import Progress

GOAL_BOX = (50.0, 80.0, 15.0)


def _runs(
    seed: int,
    name: str,
    net: ExperienceNetwork,
    params: Params,
    budget: Budget,
    box: tuple[float, float, float],
    progress: Progress | None,
) -> list[dict[str, Any]]:
    target = goal_box(*box)
    setup = Setup(seed, name, params)
    agent = Agent(setup.robot, net, Behaviour(net, target, setup.behaviour_rng, params), setup.detector)
    place = setup.placer(target)
    runs = []
    for run in range(1, budget.runs + 1):
        record = run_to_goal(agent, target, place, frames_for(budget.run_limit_s, params))
        runs.append(run_dict(run, record, net, params.frame_rate_hz))
        if progress:
            progress(1)
    return runs


def run_study2(
    seed: int,
    params: Params,
    budget: Budget,
    pregrounded: ExperienceNetwork,
    *,
    box: tuple[float, float, float] = GOAL_BOX,
    progress: Progress | None = None,
) -> tuple[dict[str, Any], ExperienceNetwork]:
    """Study 2. ``pregrounded`` (study 1's network) is copied, not changed. Returns (the results.json
    section, the pre-grounded network after study 2)."""
    net = network_from_dict(network_to_dict(pregrounded))
    before = (net.n_experiences, net.n_links)
    grounded_runs = _runs(seed, "study2-pregrounded", net, params, budget, box, progress)
    fresh = ExperienceNetwork.pioneer(params)
    fresh_runs = _runs(seed, "study2-fresh", fresh, params, budget, box, progress)
    section = {
        "goal_box": list(box),
        "pregrounded": {
            "runs": grounded_runs,
            "experiences_before": before[0],
            "experiences_after": net.n_experiences,
            "links_before": before[1],
            "links_after": net.n_links,
        },
        "fresh": {"runs": fresh_runs},
    }
    return section, net

"""Study 1 (§3.3.1): learn to bring the object into the gripper (goal ``haptic``) from an empty EN.

Until the goal is reached ``runs`` times; the experimenter places the object in view at the start of
every run and whenever it leaves the view. Networks are kept after runs 1, 5 and the last (Figure 5).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from expnet.agent import Agent, frames_for, run_to_goal
from expnet.behaviour import Behaviour
from expnet.network import ExperienceNetwork
from expnet.params import Params
from expnet.persist import network_to_dict
from expnet.planning import goal
from expnet.studies.setup import Budget, Setup, run_dict

GOAL = goal(haptic=True)
SNAPSHOT_RUNS = (1, 5, 20)

Progress = Callable[[int], None]


def run_study1(
    seed: int,
    params: Params,
    budget: Budget,
    *,
    network: ExperienceNetwork | None = None,
    progress: Progress | None = None,
) -> tuple[dict[str, Any], ExperienceNetwork, dict[int, dict[str, Any]]]:
    """Study 1. Returns (its results.json section without the random control, the network,
    network snapshots by run number)."""
    setup = Setup(seed, "study1", params)
    net = network if network is not None else ExperienceNetwork.pioneer(params)
    agent = Agent(setup.robot, net, Behaviour(net, GOAL, setup.behaviour_rng, params), setup.detector)
    place = setup.placer(GOAL)
    runs, snapshots = [], {}
    snapshot_at = {min(r, budget.runs) for r in SNAPSHOT_RUNS}
    for run in range(1, budget.runs + 1):
        record = run_to_goal(agent, GOAL, place, frames_for(budget.run_limit_s, params))
        runs.append(run_dict(run, record, net, params.frame_rate_hz))
        if run in snapshot_at:
            snapshots[run] = network_to_dict(net)
        if progress:
            progress(1)
    last = runs[-5:]
    section = {"runs": runs, "grounded_time_s": sum(r["time_s"] for r in last) / len(last)}
    return section, net, snapshots

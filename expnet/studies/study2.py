"""Study 2 (§3.3.2): a second goal, the object at image box (50 ± 15, 80 ± 15), with the network
grounded in study 1 and with an empty one."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

from expnet.core.goals import goal_box
from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params
from expnet.core.similarity import recognition_radius
from expnet.robot.control import EnController
from expnet.studies.diagnostics import diagnostics
from expnet.studies.engine import Call
from expnet.studies.protocol import RunRecord, run_dict, runs_to_goal
from expnet.studies.results import check_run
from expnet.studies.setup import Setup, network_of

GOAL_BOX = (50.0, 80.0, 15.0)


def near_box(box: tuple[float, float, float], params: Params) -> Callable[[Mapping[str, Any]], bool]:
    """Whether a sensation's blob lies within one experience radius (Eq. 1's, ``recognition_radius``:
    34.3 px under Table 4) of the square ``box`` (x, y, half side), px: where the final approach
    begins."""
    x0, y0, half = box
    radius = recognition_radius(
        params.position_variance, params.experience_prior, params.experience_threshold
    )

    def near(sensation: Mapping[str, Any]) -> bool:
        if not sensation["detected"]:
            return False
        dx = max(abs(float(sensation["x"]) - x0) - half, 0.0)
        dy = max(abs(float(sensation["y"]) - y0) - half, 0.0)
        return math.hypot(dx, dy) <= radius

    return near


def run_part(
    call: Call, name: str, net: ExperienceNetwork, box: tuple[float, float, float]
) -> tuple[list[dict[str, Any]], ExperienceNetwork, dict[str, Any]]:
    """One part of study 2 (``name``: ``"study2-pregrounded"`` or ``"study2-fresh"``): its runs to
    ``box`` with ``net``, resumed from ``call.state`` and saved through ``call.save`` after every
    run; returns (the runs, the network after them, its diagnostics)."""
    seed, params, budget, state = call.seed, call.params, call.budget, call.state
    observer, progress, checkpoint = call.observer, call.progress, call.save
    target = goal_box(*box)
    setup = Setup(seed, name, params, observer=observer)
    net = network_of(state, net)
    agent = setup.agent(net, target)

    def entry(run: int, record: RunRecord) -> dict[str, Any]:
        return run_dict(run, record, net, params.frame_rate_hz)

    runs = runs_to_goal(
        setup, agent, EnController(agent, target), target, budget, entry, check=check_run, state=state,
        checkpoint=checkpoint, progress=progress, near=near_box(box, params),
    )  # fmt: skip
    return runs, net, diagnostics(agent.health, net)


def section(
    box: tuple[float, float, float],
    before: tuple[int, int],
    after: tuple[int, int],
    pregrounded: dict[str, Any],
    fresh: dict[str, Any],
) -> dict[str, Any]:
    """Study 2's results.json section from its two parts (each ``{"runs", "diagnostics"}``) and the
    pre-grounded network's (experiences, links) before and after them."""
    return {
        "goal_box": list(box),
        "pregrounded": {
            "runs": pregrounded["runs"],
            "experiences_before": before[0],
            "experiences_after": after[0],
            "links_before": before[1],
            "links_after": after[1],
            "diagnostics": pregrounded["diagnostics"],
        },
        "fresh": {"runs": fresh["runs"], "diagnostics": fresh["diagnostics"]},
    }

"""Study 3 (§3.3.3): avoid the object in a walled arena with the network from studies 1 and 2
(goal ``not detected``), against wander only. Metrics: time with the object in view (split into
carried, the object held between the paddles, and not), and front-on collisions: onsets of contact
between the object and the robot's front (the chassis' front face or the gripper), merged when less
than 1 s apart.

Trials are paired: EN trial k and wander trial k start from the same pose with the same wander
draws and sensor noise (both are seeded by ``trial_name(k)``), so each pair differs only in the EN's
steering. The EN grounds as it goes ("learnt and used simultaneously", §3): trial k starts from the
network trial k − 1 ended with, the first from study 2's."""

from __future__ import annotations

from typing import Any

from expnet.core.goals import goal
from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params
from expnet.robot.control import EnController
from expnet.robot.observer import Observer
from expnet.robot.wander import Wander
from expnet.studies.diagnostics import diagnostics, nearest_edge_share
from expnet.studies.protocol import arena_trial
from expnet.studies.setup import Setup

GOAL = goal(detected=False)


def run_trial(
    seed: int,
    name: str,
    params: Params,
    duration_s: float,
    network: ExperienceNetwork | None,
    observer: Observer | None = None,
) -> dict[str, Any]:
    """One trial in the arena: the wander steered by the EN (when ``network`` is given), or alone.
    An EN trial grounds ``network`` in place (the caller copies it to keep the one it started from)."""
    setup, wander_rng = Setup.arena(seed, name, params)
    if network is None:  # wander only: the network is grown but never consulted
        agent, steer = setup.agent(ExperienceNetwork.pioneer(params), None), None
    else:
        agent = setup.agent(network, GOAL)
        agent.interrupt()  # the robot was just placed: no link from the last trial's last experience
        steer = EnController(agent, GOAL)
    wander = Wander(wander_rng, params, setup.robot.laser.angles, steer)
    side = "wander" if network is None else "en"
    trial = arena_trial(agent, wander, setup.robot.world, duration_s, observer, run_label(side, name))
    if network is not None:
        trial["diagnostics"] = diagnostics(agent.health, agent.network)
    return trial


def trial_name(trial: int) -> str:
    """The name that seeds pair ``trial``'s generators, the same for its EN and wander trials."""
    return f"study3-{trial}"


def run_label(side: str, name: str) -> str:
    """What observers call a trial: ``"study3-en-0"``, ``"study3-wander-2"``."""
    return name.replace("study3-", f"study3-{side}-", 1)


def section(
    duration_s: float, en: list[dict[str, Any]], wander: list[dict[str, Any]], network: ExperienceNetwork
) -> dict[str, Any]:
    """Study 3's results.json section from its trials and the network they started from."""
    return {
        "duration_s": duration_s,
        "en": {"trials": en, "diagnostics": combined(en, network)},
        "wander": {"trials": wander},
    }


def combined(trials: list[dict[str, Any]], network: ExperienceNetwork) -> dict[str, Any]:
    """The EN trials' diagnostics together (counts summed, the short-link share averaged), and how
    often the best action at an edge of study 3's starting network leaves through the nearest edge."""
    each = [t["diagnostics"] for t in trials]
    changes = sum(d["experience_changes"] for d in each)
    returns = sum(d["returns_to_previous"] for d in each)
    return {
        "short_link_share": sum(d["short_link_share"] for d in each) / len(each),
        "experience_changes": changes,
        "returns_to_previous": returns,
        "returns_share": returns / changes if changes else None,
        "following_over_15s": sum(d["following_over_15s"] for d in each),
        "p_goal_at_decisions": [sum(c) for c in zip(*(d["p_goal_at_decisions"] for d in each), strict=True)],
        "nearest_edge_share": nearest_edge_share(network, GOAL),
    }

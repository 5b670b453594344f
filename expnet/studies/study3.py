"""Study 3 (§3.3.3): avoid the object in a walled arena with the network from studies 1 and 2
(goal ``not detected``), against wander only. Metrics: time with the object in view, and front-on
collisions: onsets of contact between the object and the robot's front (the chassis' front face or
the gripper), merged when less than 1 s apart."""

from __future__ import annotations

import math
from typing import Any

from expnet.agent import Agent, Wander, frames_for, study3_command
from expnet.behaviour import Behaviour
from expnet.network import ExperienceNetwork
from expnet.params import Params
from expnet.persist import network_from_dict, network_to_dict
from expnet.planning import goal
from expnet.state import FIELDS, StateError
from expnet.studies.results import check_trial
from expnet.studies.setup import Budget, Progress, SaveState, Setup, State, generators

GOAL = goal(detected=False)


def count_onsets(flags: list[bool], gap: int) -> int:
    """Rising edges of a per-frame flag, merging onsets fewer than ``gap`` frames after the last
    true frame (one collision, however long the contact lasts or flickers)."""
    onsets, last_true = 0, -(10**9)
    for k, flag in enumerate(flags):
        if flag:
            if k - last_true > gap:
                onsets += 1
            last_true = k
    return onsets


def arena(seed: int, name: str, params: Params) -> tuple[Setup, Wander]:
    """A trial's arena: the robot at a seeded pose at least 0.6 m from the object at the centre,
    and its seeded wander behaviour."""
    setup = Setup(seed, name, params, scene="arena")
    (pose_rng, wander_rng) = generators(seed, name + "-pose", 2)
    x, y = pose_rng.uniform(-0.9, 0.9, size=2)
    while math.hypot(x, y) < 0.6:
        x, y = pose_rng.uniform(-0.9, 0.9, size=2)
    setup.robot.reset(
        robot=(float(x), float(y), float(pose_rng.uniform(-math.pi, math.pi))), marker=(0.0, 0.0)
    )
    return setup, Wander(wander_rng, speed=params.forward_speed)


def run_trial(
    seed: int, name: str, params: Params, duration_s: float, network: ExperienceNetwork | None
) -> dict[str, Any]:
    """One trial in the arena: the EN (when ``network`` is given) or wander only."""
    setup, wander = arena(seed, name, params)
    net = network if network is not None else ExperienceNetwork.pioneer(params)
    behaviour = Behaviour(net, GOAL if network is not None else None, setup.behaviour_rng, params)
    agent = Agent(setup.robot, net, behaviour, setup.detector)
    laser = setup.robot.laser
    in_view, contacts = 0, []
    for _ in range(frames_for(duration_s, params)):
        seen = agent.perceive()
        detected = bool(seen.sensation["detected"])
        in_view += detected
        en_motor = None
        if network is not None and detected:
            en_motor = agent.decide(seen.experience).motor
        v, w = study3_command(wander, seen.frame.scan, laser.angles, en_motor)
        agent.drive(v, w)
        contacts.append(setup.robot.world.marker_contacts_robot(front_only=True))
    return trial_dict(in_view, contacts, params)


def trial_dict(in_view: int, contacts: list[bool], params: Params) -> dict[str, Any]:
    """A trial entry of results.json from its frames in view and per-frame front-on contacts."""
    return {"time_in_view_s": in_view / params.frame_rate_hz, "collisions": count_onsets(contacts, gap=10)}


def run_study3(
    seed: int,
    params: Params,
    budget: Budget,
    network: ExperienceNetwork,
    *,
    progress: Progress | None = None,
    state: State | None = None,
    checkpoint: SaveState | None = None,
) -> dict[str, Any]:
    """Study 3: ``budget.trials`` trials of ``budget.duration_s`` each, EN and wander only.

    Trials are independent (each starts from ``network`` and its own seed), so the checkpoint state
    is just the trials done: ``{"en": [...], "wander": [...]}``.
    """
    done: dict[str, list[dict[str, Any]]] = {"en": [], "wander": []}
    if state is not None:
        FIELDS.keys(state, set(done), "state")
        for side in done:
            done[side] = [
                check_trial(t, f"{side}[{k}]") for k, t in enumerate(FIELDS.list(state[side], side))
            ]
        if not 0 <= len(done["en"]) - len(done["wander"]) <= 1 or len(done["en"]) > budget.trials:
            raise StateError(f"en, wander: {len(done['en'])} and {len(done['wander'])} trials do not fit")
        if progress:
            progress(len(done["en"]) + len(done["wander"]))
    for trial in range(budget.trials):
        for side in ("en", "wander"):
            if len(done[side]) > trial:
                continue
            net = network_from_dict(network_to_dict(network)) if side == "en" else None
            done[side].append(run_trial(seed, f"study3-{side}-{trial}", params, budget.duration_s, net))
            if checkpoint:
                checkpoint({k: list(v) for k, v in done.items()})
            if progress:
                progress(1)
    return {
        "duration_s": budget.duration_s,
        "en": {"trials": done["en"]},
        "wander": {"trials": done["wander"]},
    }

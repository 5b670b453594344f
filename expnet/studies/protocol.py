"""The studies' two protocols, each one loop whatever drives the robot (a ``Controller``).

``run_to_goal`` is studies 1 and 2's run (§3.3.1–2): the experimenter places the object in view, the
controller drives until the goal is reached, and whenever the object leaves the view the robot pauses
and the object is placed again (that time is not counted). The EN, the random control and the
Q-learner all run through it. ``arena_trial`` is study 3's trial (§3.3.3): the wander (steered by the
EN or the Q-learner while the object is in view, or alone) drives for a fixed time in the arena, and
the time with the object in view and the front-on collisions are counted.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from expnet.core.goals import Goal
from expnet.core.params import Params
from expnet.robot.agent import Agent
from expnet.robot.control import Controller
from expnet.robot.observer import Observer
from expnet.sim.world import World
from expnet.studies.setup import Budget, Progress, SaveState, Setup, State, repeat_runs

STEERING = ("explore", "follow")  # commands chosen by the steering controller, not the wander or avoidance


@dataclass(frozen=True)
class RunRecord:
    """What one run to a goal took: frames of active robot time, split by behaviour."""

    frames: int
    explore_frames: int
    follow_frames: int
    reached: bool


def frames_for(seconds: float, params: Params) -> int:
    """A duration in frames at the robot's rate."""
    return round(seconds * params.frame_rate_hz)


def run_to_goal(
    agent: Agent,
    controller: Controller,
    place_object: Callable[[], object],
    max_frames: int,
    observer: Observer | None = None,
) -> RunRecord:
    """One run: place the object, then drive until ``controller.reached``; whenever the object leaves
    the view, the episode fails, the robot pauses and the object is placed again.

    ``place_object()`` pauses the robot and moves the object; its time is not counted. A run that
    reaches ``max_frames`` of active time is cut off (``reached`` false).
    """
    place_object()
    agent.interrupt()
    controller.begin()
    frames = explore = follow = 0
    while frames < max_frames:
        seen = agent.perceive()
        if controller.reached(seen):
            controller.end(True)
            return RunRecord(frames, explore, follow, True)
        if not seen.sensation["detected"]:
            controller.end(False)
            place_object()
            agent.interrupt()
            controller.begin()
            continue
        command = controller.command(seen)
        if observer is not None:
            observer.frame(seen, command)
        agent.drive(*command.motor)
        frames += 1
        explore += command.mode == "explore"
        follow += command.mode == "follow"
    controller.end(None)
    return RunRecord(frames, explore, follow, False)


def run_dict(run: int, record: RunRecord, network: Any, hz: float) -> dict[str, Any]:
    """A run entry of results.json (docs/design.md, "results.json")."""
    return {
        "run": run,
        "time_s": record.frames / hz,
        "explore_s": record.explore_frames / hz,
        "follow_s": record.follow_frames / hz,
        "reached": record.reached,
        "experiences": network.n_experiences,
        "links": network.n_links,
    }


def runs_to_goal(
    setup: Setup,
    agent: Agent,
    controller: Controller,
    goal: Goal,
    budget: Budget,
    entry: Callable[[int, RunRecord], dict[str, Any]],
    *,
    n: int | None = None,
    check: Callable[[Any, str], dict[str, Any]] | None = None,
    state: State | None = None,
    checkpoint: SaveState | None = None,
    progress: Progress | None = None,
    extra: Callable[[], State] = dict,
) -> list[dict[str, Any]]:
    """``n`` (default ``budget.runs``) runs to ``goal`` in ``setup``, each made into a results entry
    by ``entry(run, record)``; resumed from ``state`` and checkpointed after every run."""
    place = setup.placer(goal)
    limit = frames_for(budget.run_limit_s, setup.params)

    def run_one(run: int) -> dict[str, Any]:
        observer = setup.observer
        if observer is None:
            return entry(run, run_to_goal(agent, controller, place, limit))
        observer.start(f"{setup.name} run {run}", agent, setup.robot.world)
        try:
            return entry(run, run_to_goal(agent, controller, place, limit, observer))
        finally:
            observer.end()

    return repeat_runs(
        budget.runs if n is None else n, run_one, setup, agent, state=state, check=check,
        checkpoint=checkpoint, progress=progress, extra=extra,
    )  # fmt: skip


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


def trial_dict(in_view: int, steered: int, contacts: list[bool], params: Params) -> dict[str, Any]:
    """A trial entry of results.json from its frames in view, those of them the steering controller
    drove (not the wander or the wall avoidance), and per-frame front-on contacts."""
    gap = frames_for(params.collision_merge_s, params)
    return {
        "time_in_view_s": in_view / params.frame_rate_hz,
        "steered_in_view_s": steered / params.frame_rate_hz,
        "collisions": count_onsets(contacts, gap),
    }


def arena_trial(
    agent: Agent,
    controller: Controller,
    world: World,
    duration_s: float,
    observer: Observer | None = None,
    name: str = "trial",
) -> dict[str, Any]:
    """One study-3 trial: ``controller`` drives for ``duration_s``; returns its results entry."""
    if observer is None:
        return _arena_trial(agent, controller, world, duration_s, None)
    observer.start(name, agent, world)
    try:
        return _arena_trial(agent, controller, world, duration_s, observer)
    finally:
        observer.end()


def _arena_trial(
    agent: Agent, controller: Controller, world: World, duration_s: float, observer: Observer | None
) -> dict[str, Any]:
    params = agent.params
    controller.begin()
    in_view, steered, contacts = 0, 0, []
    for _ in range(frames_for(duration_s, params)):
        seen = agent.perceive()
        detected = bool(seen.sensation["detected"])
        command = controller.command(seen)
        if observer is not None:
            observer.frame(seen, command)
        in_view += detected
        steered += detected and command.mode in STEERING
        agent.drive(*command.motor)
        contacts.append(world.marker_contacts_robot(front_only=True))
    return trial_dict(in_view, steered, contacts, params)

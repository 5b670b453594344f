"""The studies' two protocols, each one loop whatever drives the robot (a ``Controller``).

``run_to_goal`` is studies 1 and 2's run (§3.3.1–2): the experimenter places the object in view, the
controller drives until the goal is reached, and whenever the object leaves the view the robot pauses
and the object is placed again (that time is not counted). The EN, the random control and the
Q-learner all run through it. ``arena_trial`` is study 3's trial (§3.3.3): the wander (steered by the
EN or the Q-learner while the object is in view, or alone) drives for a fixed time in the arena, and
the time with the object in view and the front-on collisions are counted.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from expnet.core.goals import Goal
from expnet.core.params import Params
from expnet.robot.agent import Agent
from expnet.robot.control import Controller
from expnet.robot.observer import Observer
from expnet.sim.world import World
from expnet.studies.diagnostics import RunTrace
from expnet.studies.setup import Budget, Progress, SaveState, Setup, State, repeat_runs

STEERING = ("explore", "follow")  # commands chosen by the steering controller, not the wander or avoidance


@dataclass(frozen=True)
class RunRecord:
    """What one run to a goal took: frames of active robot time, split by behaviour."""

    frames: int
    explore_frames: int
    follow_frames: int
    reached: bool
    trace: RunTrace | None = None  # its loops, lost episodes and final approach


def frames_for(seconds: float, params: Params) -> int:
    """A duration in frames at the robot's rate."""
    return round(seconds * params.frame_rate_hz)


def run_to_goal(
    agent: Agent,
    controller: Controller,
    place_object: Callable[[], object],
    max_frames: int,
    observer: Observer | None = None,
    watch: str = "detected",
    near: Callable[[Mapping[str, Any]], bool] | None = None,
) -> RunRecord:
    """One run: place the object, then drive until ``controller.reached``; whenever the object leaves
    the view, the episode fails, the robot pauses and the object is placed again.

    ``place_object()`` pauses the robot and moves the object; its time is not counted. A run that
    reaches ``max_frames`` of active time is cut off (``reached`` false). ``watch`` is the flag of
    the sensation that says the task's object is in view (with several objects, the goal's).
    ``near``: whether a sensation's blob is within one experience radius of the goal, for the
    record's ``RunTrace`` (``None``: the goal is not in the image).
    """
    place_object()
    agent.interrupt()
    controller.begin()
    trace = RunTrace(near)
    frames = explore = follow = 0
    while frames < max_frames:
        seen = agent.perceive()
        if controller.reached(seen):
            controller.end(True)
            trace.reached()
            return RunRecord(frames, explore, follow, True, trace)
        if not seen.sensation[watch]:
            controller.end(False)
            trace.lost()
            place_object()
            agent.interrupt()
            controller.begin()
            continue
        command = controller.command(seen)
        if observer is not None:
            observer.frame(seen, command)
        agent.drive(*command.motor)
        trace.frame(seen.experience, seen.sensation, command.mode == "follow")
        frames += 1
        explore += command.mode == "explore"
        follow += command.mode == "follow"
    controller.end(None)
    trace.cut_off()
    return RunRecord(frames, explore, follow, False, trace)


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
        **(record.trace.to_dict(hz) if record.trace is not None else {}),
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
    watch: str = "detected",
    near: Callable[[Mapping[str, Any]], bool] | None = None,
) -> list[dict[str, Any]]:
    """``n`` (default ``budget.runs``) runs to ``goal`` in ``setup``, each made into a results entry
    by ``entry(run, record)``; resumed from ``state`` and checkpointed after every run. ``watch``
    and ``near``: as in ``run_to_goal``."""
    place = setup.placer(goal)
    limit = frames_for(budget.run_limit_s, setup.params)

    def run_one(run: int) -> dict[str, Any]:
        observer = setup.observer
        if observer is None:
            return entry(run, run_to_goal(agent, controller, place, limit, watch=watch, near=near))
        observer.start(f"{setup.name} run {run}", agent, setup.robot.world)
        try:
            return entry(run, run_to_goal(agent, controller, place, limit, observer, watch, near))
        finally:
            observer.end()

    return repeat_runs(
        budget.runs if n is None else n, run_one, setup, agent, state=state, check=check,
        checkpoint=checkpoint, progress=progress, extra=extra,
    )  # fmt: skip


def spans(flags: list[bool], gap: int) -> list[tuple[int, int]]:
    """The stretches ``[start, stop)`` of a per-frame flag, merging a stretch that starts fewer than
    ``gap`` frames after the last true frame into the one before (a contact that flickers is one).

    >>> spans([False, True, True, False, True, False, False, False, True], gap=2)
    [(1, 5), (8, 9)]
    """
    found: list[tuple[int, int]] = []
    last_true = -(10**9)
    for k, flag in enumerate(flags):
        if flag:
            if k - last_true > gap:
                found.append((k, k + 1))
            else:
                found[-1] = (found[-1][0], k + 1)
            last_true = k
    return found


def count_onsets(flags: list[bool], gap: int) -> int:
    """Rising edges of a per-frame flag, merging onsets fewer than ``gap`` frames after the last
    true frame (one collision, however long the contact lasts or flickers)."""
    return len(spans(flags, gap))


def carries(beam: list[bool], params: Params) -> list[tuple[int, int]]:
    """The carries of a trial: stretches of break-beam (gaps shorter than ``collision_merge_s``
    bridged) lasting at least ``carry_min_s``, the object held between the paddles and pushed."""
    gap, least = frames_for(params.collision_merge_s, params), frames_for(params.carry_min_s, params)
    return [(a, b) for a, b in spans(beam, gap) if b - a >= least]


LASTING_EXIT_S = 2.0  # an exit after which the object stays out of view this long has cleared it


EXIT_ACTIONS = ("backward", "forward", "turn")


def action_kind(motor: tuple[float, float]) -> str:
    """Which of Table 3's kinds of action a command is: ``"turn"`` (in place, or any turn with no
    translation), ``"backward"`` or ``"forward"``."""
    v = motor[0]
    if v < 0:
        return "backward"
    return "forward" if v > 0 else "turn"


def exits(seen: list[bool], steered: list[str | None], params: Params) -> dict[str, list[int]]:
    """The steering controller's exits, by the kind of action that made them (the object leaving
    the view on a frame it drove with that action; ``steered[k]`` is the kind, or ``None`` when it did
    not drive), each as [exits, those that lasted ``LASTING_EXIT_S``: the object not back in view
    within that time, before the trial's end].

    >>> exits([True, False, True, True, False, False, False], ["turn", None, "backward", "backward", None, None, None],
    ...       Params(frame_rate_hz=1.0))
    {'backward': [1, 1], 'forward': [0, 0], 'turn': [1, 0]}
    """
    lasting = frames_for(LASTING_EXIT_S, params)
    made = {kind: [0, 0] for kind in EXIT_ACTIONS}
    for k in range(1, len(seen)):
        kind = steered[k - 1]
        if seen[k - 1] and not seen[k] and kind is not None:
            made[kind][0] += 1
            made[kind][1] += k + lasting <= len(seen) and not any(seen[k : k + lasting])
    return made


DRIVERS = ("follow", "explore", "avoid", "hold", "wander")  # who drove a frame: Command.mode


def trial_dict(
    seen: list[bool], steered: list[str | None], contacts: list[bool], beam: list[bool], params: Params,
    drivers: list[str] | None = None, head_on: list[bool] | None = None,
) -> dict[str, Any]:  # fmt: skip
    """A trial entry of results.json from per-frame records: the object in view; the kind of action
    the steering controller drove with (``action_kind``; ``None`` when the wander or the wall
    avoidance drove); a front-on contact; the break-beam. Time in view is split into carried (during
    a carry) and not; the steering's exits are counted by kind of action (``exits``).

    With ``drivers`` (each frame's ``Command.mode``) and ``head_on`` (each front contact's kind,
    ``World.marker_contact_is_head_on``), the attribution too (``attribution``), and the collisions
    counted as ``Params.collision_count`` says: the head-on ones (Fig. 10's "front on collision"),
    or every front contact (``collisions_counted`` says which)."""
    gap, hz = frames_for(params.collision_merge_s, params), params.frame_rate_hz
    held = carries(beam, params)
    carried = sum(sum(seen[a:b]) for a, b in held)
    entry = {
        "time_in_view_s": sum(seen) / hz,
        "carried_in_view_s": carried / hz,
        "carries": len(held),
        "steered_in_view_s": sum(s is not None and v for s, v in zip(steered, seen, strict=True)) / hz,
        "collisions": count_onsets(contacts, gap),
        "exits": exits(seen, steered, params),
    }
    if drivers is not None and head_on is not None:
        entry["attribution"] = who = attribution(seen, contacts, head_on, drivers, gap, hz)
        entry["collisions_counted"] = params.collision_count  # Fig. 10's "front on": head-on by default
        if params.collision_count == "head-on":
            entry["collisions"] = who["head_on_collisions"]
    return entry


def attribution(
    seen: list[bool], contacts: list[bool], head_on: list[bool], drivers: list[str], gap: int, hz: float
) -> dict[str, Any]:
    """Who drove while the object was in view and at each collision (``DRIVERS``: the steering
    following or exploring, the wall avoidance, the hold after it, the wander), and what touched:
    time in view with the object against the robot's front (carried by contact, beam or not), and
    the collisions (front contacts, as counted) split into head-on and side ones, a collision
    head-on when any of its frames' contacts is."""
    frames = dict.fromkeys(DRIVERS, 0)
    by_driver = dict.fromkeys(DRIVERS, 0)
    for v, d in zip(seen, drivers, strict=True):
        frames[d] += v
    collisions = spans(contacts, gap)
    for a, _ in collisions:
        by_driver[drivers[a]] += 1
    head = sum(any(head_on[a:b]) for a, b in collisions)
    return {
        "in_view_s": {d: n / hz for d, n in frames.items()},
        "collisions": by_driver,
        "head_on_collisions": head,
        "side_collisions": len(collisions) - head,
        "contact_in_view_s": sum(c and v for c, v in zip(contacts, seen, strict=True)) / hz,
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
    in_view: list[bool] = []
    steered: list[str | None] = []
    contacts: list[bool] = []
    head_on: list[bool] = []
    drivers: list[str] = []
    beam: list[bool] = []
    for _ in range(frames_for(duration_s, params)):
        seen = agent.perceive()
        detected = bool(seen.sensation["detected"])
        command = controller.command(seen)
        if observer is not None:
            observer.frame(seen, command)
        in_view.append(detected)
        steered.append(action_kind(command.motor) if command.mode in STEERING else None)
        beam.append(bool(seen.sensation["haptic"]))
        drivers.append(command.mode)
        agent.drive(*command.motor)
        touching = world.marker_contacts_robot(front_only=True)
        contacts.append(touching)
        head_on.append(touching and world.marker_contact_is_head_on())
    return trial_dict(in_view, steered, contacts, beam, params, drivers, head_on)

"""The two-object study's peer: the goal-conditioned DQN with masked-goal hindsight
(``expnet.peers.masked``) on the study's goals, in the EN's set-ups (the same placements)."""

from __future__ import annotations

import dataclasses
from typing import Any

from expnet.core.params import Params
from expnet.studies.setup import Progress, Setup
from expnet.studies.two_objects import (
    MIDDLE,
    SCENE,
    PeerArm,
    Task,
    empty_network,
    learning_task,
    touch_y,
    transfer_tasks,
    vision,
)


def targets(params: Params) -> dict[str, Any]:
    """Each goal as the masked-goal DQN is told it (``expnet.peers.masked.target``): the beam; the
    drum at ``touch_y``; the beam with no drum; the marker at the image's middle with the drum in
    view (that it is to the left is not said: the family has no "left of")."""
    from expnet.peers.masked import target

    elements = (*vision(params).elements, "haptic")
    cx, cy, _ = MIDDLE
    return {
        "learn": target(elements, haptic=True),
        "red-touched": target(elements, red_y=touch_y(params)),
        "blue-alone": target(elements, haptic=True, red_detected=False),
        "blue-middle-red-left": target(elements, blue_x=cx, blue_y=cy, red_detected=True),
    }


def _learner(seed: int, params: Params, name: str, frames: int, weights: Any = None) -> Any:
    """A masked-goal DQN for ``name``'s runs, seeded by it; from ``weights`` (fine-tuning: it
    exploits what was learned and updates from the first batch) when given."""
    from expnet.core.seeds import generators
    from expnet.peers.dqn import DQNSettings, fine_tuning
    from expnet.peers.masked import MaskedGoalDQN

    rng = generators(seed, f"learner-gcdqn-two-objects-{name}", 1)[0]
    settings: dict[str, Any] = {"failure_frames": params.failure_time}
    if weights is not None:
        settings["settings"] = fine_tuning(DQNSettings())
    elements = (*vision(params).elements, "haptic")
    out = MaskedGoalDQN(
        elements, len(params.actions), rng, int(rng.integers(2**31)), budget_frames=frames, **settings
    )
    if weights is not None:
        out.dqn.load(weights)
    return out


def _runs(
    seed: int, params: Params, task: Task, name: str, dqn: Any, learning: bool, n: int, limit_frames: int,
    total_frames: int, progress: Progress | None,
) -> list[dict[str, Any]]:  # fmt: skip
    """Up to ``n`` runs to ``task`` in ``name``'s set-ups, each cut off at ``limit_frames``, within
    ``total_frames`` of robot time; each told to ``progress``."""
    from expnet.studies.policies import MaskedPolicy, PolicyController, perceiving
    from expnet.studies.protocol import run_to_goal

    setup = Setup(seed, f"two-objects-{name}", params, scene=SCENE, vision=vision(params))
    agent = perceiving(setup, params, empty_network(params))
    policy = MaskedPolicy(dqn, targets(params)[task.name], list(params.actions), learning=learning)
    controller, hz = PolicyController(policy, task.goal), params.frame_rate_hz
    out: list[dict[str, Any]] = []
    place, spent = setup.placer(task.goal), 0
    while len(out) < n and spent < total_frames:
        record = run_to_goal(
            agent, controller, place, min(limit_frames, total_frames - spent), watch=task.watch
        )
        spent += record.frames
        out.append({"time_s": record.frames / hz, "reached": record.reached, "robot_s": spent / hz})
        if progress:
            progress(1)
    return out


def run_gcdqn(seed: int, params: Params, arm: PeerArm, *, progress: Progress | None = None) -> dict[str, Any]:
    """The goal-conditioned DQN with masked-goal hindsight on the study's goals, in the EN's set-ups
    (the same placements); returns the results.json section ``gcdqn``."""
    from expnet.studies.protocol import frames_for

    learn = learning_task()
    total = frames_for(arm.learn_hours * 3600.0, params)
    dqn = _learner(seed, params, "learn", total)
    learned = _runs(seed, params, learn, learn.name, dqn, True, 10**9, frames_for(600.0, params), total, None)
    weights = dqn.dqn.weights()
    limit = frames_for(arm.limit_s, params)
    zero, tuned = {}, {}
    for task in transfer_tasks(params):
        frozen = _learner(seed, params, f"{task.name}-zero-shot", limit)
        frozen.dqn.load(weights)
        name = f"{task.name}-pregrounded"  # the pre-grounded EN's set-ups: the same placements
        zero[task.name] = _runs(seed, params, task, name, frozen, False, arm.runs, limit, 10**12, progress)
        fine = _learner(seed, params, f"{task.name}-fine-tuned", arm.runs * limit, weights)
        tuned[task.name] = _runs(seed, params, task, name, fine, True, arm.runs, limit, 10**12, progress)
    return {
        "budget": dataclasses.asdict(arm),
        "learning": {"runs": learned, "reached": sum(r["reached"] for r in learned)},
        "zero_shot": zero,
        "fine_tuned": tuned,
    }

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


def run_gcdqn(seed: int, params: Params, arm: PeerArm, *, progress: Progress | None = None) -> dict[str, Any]:
    """The goal-conditioned DQN with masked-goal hindsight on the study's goals, in the EN's set-ups
    (the same placements); returns the results.json section ``gcdqn``."""
    from expnet.core.seeds import generators
    from expnet.peers.masked import MaskedGoalDQN
    from expnet.studies.policies import MaskedPolicy, PolicyController, perceiving
    from expnet.studies.protocol import frames_for, run_to_goal

    eyes, told = vision(params), targets(params)
    elements, actions = (*eyes.elements, "haptic"), list(params.actions)
    hz = params.frame_rate_hz

    def learner(name: str, frames: int, weights: Any = None) -> MaskedGoalDQN:
        rng = generators(seed, f"learner-gcdqn-two-objects-{name}", 1)[0]
        settings: dict[str, Any] = {"failure_frames": params.failure_time}
        if weights is not None:  # fine-tuning: exploit what was learned, update from the first batch
            settings.update(initial_epsilon=0.05, learning_starts=64)
        out = MaskedGoalDQN(
            elements, len(actions), rng, int(rng.integers(2**31)), budget_frames=frames, **settings
        )
        if weights is not None:
            out.dqn.load(weights)
        return out

    def runs(
        task: Task,
        name: str,
        dqn: MaskedGoalDQN,
        learning: bool,
        n: int,
        limit_frames: int,
        total_frames: int,
        tick: bool = True,
    ) -> list[dict[str, Any]]:
        """Up to ``n`` runs to ``task``, each cut off at ``limit_frames``, within ``total_frames``
        of robot time; ``tick``: report each to ``progress``."""
        setup = Setup(seed, f"two-objects-{name}", params, scene=SCENE, vision=eyes)
        agent = perceiving(setup, params, empty_network(params))
        controller = PolicyController(
            MaskedPolicy(dqn, told[task.name], actions, learning=learning), task.goal
        )
        out: list[dict[str, Any]] = []
        place, spent = setup.placer(task.goal), 0
        while len(out) < n and spent < total_frames:
            record = run_to_goal(
                agent, controller, place, min(limit_frames, total_frames - spent), watch=task.watch
            )
            spent += record.frames
            out.append({"time_s": record.frames / hz, "reached": record.reached, "robot_s": spent / hz})
            if progress and tick:
                progress(1)
        return out

    learn = learning_task()
    total = frames_for(arm.learn_hours * 3600.0, params)
    dqn = learner("learn", total)
    learned = runs(learn, learn.name, dqn, True, 10**9, frames_for(600.0, params), total, tick=False)
    weights = dqn.dqn.weights()
    limit = frames_for(arm.limit_s, params)
    zero, tuned = {}, {}
    for task in transfer_tasks(params):
        frozen = learner(f"{task.name}-zero-shot", limit)
        frozen.dqn.load(weights)
        zero[task.name] = runs(task, f"{task.name}-pregrounded", frozen, False, arm.runs, limit, 10**12)
        fine = learner(f"{task.name}-fine-tuned", arm.runs * limit, weights)
        tuned[task.name] = runs(task, f"{task.name}-pregrounded", fine, True, arm.runs, limit, 10**12)
    return {
        "budget": dataclasses.asdict(arm),
        "learning": {"runs": learned, "reached": sum(r["reached"] for r in learned)},
        "zero_shot": zero,
        "fine_tuned": tuned,
    }

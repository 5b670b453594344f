"""The tabular baselines (Q-learning, and Dyna-Q: the same with a learned model and planning)
through the paper's protocols, on the same seeds as the EN.

It learns study 1's goal (haptic) from an empty table; is then switched to study 2's goal (the image
box) with its study-1 table, beside a fresh table; and then to study 3's goal (object not in view)
in the arena, with the table after study 2. Run, placement and pose seeds are the EN's study names
with a ``q-`` prefix, so the experimenter and the arena poses are drawn independently of the EN's;
both learners meet the same placements and poses (only the learner's own generator differs).

The learner perceives through an ``Agent`` (the same frame checks and dropped-frame handling); the
agent's network is grown but never consulted.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from expnet.baselines.dyna import DynaQ
from expnet.baselines.qlearning import QLearner, n_states
from expnet.core.goals import Goal, goal_box
from expnet.core.params import Params
from expnet.io.fingerprint import code_fingerprint
from expnet.robot.wander import Wander
from expnet.studies.policies import PolicyController, TablePolicy, perceiving
from expnet.studies.protocol import RunRecord, arena_trial, runs_to_goal
from expnet.studies.setup import Budget, Progress, Setup, generators
from expnet.studies.study1 import GOAL as HAPTIC
from expnet.studies.study2 import GOAL_BOX
from expnet.studies.study3 import GOAL as UNDETECTED

SCHEMA = "expnet/baseline-v1"


def _runs(
    seed: int,
    name: str,
    learner: QLearner,
    target: Goal,
    params: Params,
    budget: Budget,
    progress: Progress | None,
) -> list[dict[str, Any]]:
    setup = Setup(seed, name, params)
    agent = perceiving(setup, params)

    def entry(run: int, record: RunRecord) -> dict[str, Any]:
        return {"run": run, "time_s": record.frames / params.frame_rate_hz, "reached": record.reached}

    return runs_to_goal(
        setup, agent, PolicyController(TablePolicy(learner, params.q_cell_px), target), target, budget, entry,
        progress=progress,
    )  # fmt: skip


def _trial(seed: int, name: str, learner: QLearner, params: Params, duration_s: float) -> dict[str, Any]:
    setup, wander_rng = Setup.arena(seed, name, params)
    agent = perceiving(setup, params)
    steer = PolicyController(TablePolicy(learner, params.q_cell_px), UNDETECTED)
    wander = Wander(wander_rng, params, setup.robot.laser.angles, steer)
    return arena_trial(agent, wander, setup.robot.world, duration_s)


LEARNERS = ("q", "dyna")


def learner_for(seed: int, name: str, params: Params, kind: str = "q") -> QLearner:
    """A fresh learner of ``kind`` (``"q"`` or ``"dyna"``), seeded by ``name``."""
    options: dict[str, Any] = {
        "states": n_states(cell=params.q_cell_px), "timeout_frames": params.timeout_frames,
        "frame_rate_hz": params.frame_rate_hz, "epsilon": params.q_epsilon, "alpha": params.q_alpha,
        "failure_s": params.failure_time / params.frame_rate_hz,
    }  # fmt: skip
    if kind == "q":
        return QLearner(params.actions, generators(seed, name, 1)[0], **options)
    if kind == "dyna":
        return DynaQ(params.actions, generators(seed, "dyna-" + name, 1)[0], **options)
    raise ValueError(f"learner {kind!r}: one of {', '.join(LEARNERS)}")


def describe(learner: QLearner) -> str:
    what = "Dyna-Q" if isinstance(learner, DynaQ) else "tabular Q-learning"
    extra = f", {learner.planning_steps} planning steps" if isinstance(learner, DynaQ) else ""
    return f"{what}, {learner.q.shape[0]} states, epsilon {learner.epsilon}, alpha {learner.alpha}{extra}"


def run_baseline(
    seed: int, params: Params, budget: Budget, *, progress: Progress | None = None, kind: str = "q"
) -> dict[str, Any]:
    """Studies 1–3 for a tabular learner (``"q"``: ``baseline.json``'s content; ``"dyna"``)."""
    box = goal_box(*GOAL_BOX)
    learner = learner_for(seed, "q-learner", params, kind)
    study1 = _runs(seed, "q-study1", learner, HAPTIC, params, budget, progress)
    switched = _runs(seed, "q-study2-switched", learner, box, params, budget, progress)
    fresh = _runs(
        seed, "q-study2-fresh", learner_for(seed, "q-fresh", params, kind), box, params, budget, progress
    )
    trials = []
    for trial in range(budget.trials):
        trials.append(_trial(seed, f"q-study3-{trial}", learner, params, budget.duration_s))
        if progress:
            progress(1)
    return {
        "schema": SCHEMA,
        "code": code_fingerprint(),
        "seed": seed,
        "params": params.to_dict(),
        "budget": budget.to_dict(),
        "learner": describe(learner),
        "study1": {"runs": study1},
        "study2": {"goal_box": list(GOAL_BOX), "switched": {"runs": switched}, "fresh": {"runs": fresh}},
        "study3": {"duration_s": budget.duration_s, "trials": trials},
    }


def read_baseline(path: Path, seed: int, params: Params, budget: Budget) -> dict[str, Any] | None:
    """A ``baseline.json`` written by ``run_baseline`` for this seed, parameters and budget under
    this code, or ``None`` (missing, unreadable, or from other settings: it is run again)."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    header = (SCHEMA, code_fingerprint(), seed, params.to_dict(), budget.to_dict())
    if (
        not isinstance(data, dict)
        or tuple(data.get(k) for k in ("schema", "code", "seed", "params", "budget")) != header
    ):
        return None
    return data

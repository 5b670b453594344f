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
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

from expnet.baselines.dyna import DynaQ
from expnet.baselines.qlearning import QLearner, n_states
from expnet.core.goals import Goal, goal_box
from expnet.core.params import Params
from expnet.core.state import rng_state, set_rng_state
from expnet.io.fingerprint import code_fingerprint
from expnet.robot.wander import Wander
from expnet.studies.engine import Call, Output, Part, trusted
from expnet.studies.policies import PolicyController, TablePolicy, perceiving
from expnet.studies.protocol import RunRecord, arena_trial, runs_to_goal
from expnet.studies.setup import Budget, Progress, Setup, generators
from expnet.studies.study1 import GOAL as HAPTIC
from expnet.studies.study2 import GOAL_BOX
from expnet.studies.study3 import GOAL as UNDETECTED

SCHEMA, COMMAND = "expnet/baseline-v1", "expnet sweep: baseline"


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


def _learner(call: Call, kind: str, name: str, start: str | None) -> QLearner:
    """The part's learner: fresh (seeded by ``name``), or the one the part ``start`` left, its
    table and generator where they were."""
    learner = learner_for(call.seed, name, call.params, kind)
    if start is not None:
        carry = call.inputs[start]["carry"]
        learner.set_table(carry["table"])
        set_rng_state(learner.rng, carry["rng"], f"{start}.carry.rng")
    return learner


def _carry(learner: QLearner) -> dict[str, Any]:
    return {"table": learner.get_table(), "rng": rng_state(learner.rng)}


def _learn(kind: str, name: str, goal: str, start: str | None, call: Call) -> Output:
    """Runs to ``goal`` (``"study1"``, ``"study2"``) in the set-ups of ``name``."""
    learner = _learner(call, kind, "q-fresh" if name == "q-study2-fresh" else "q-learner", start)
    target = HAPTIC if goal == "study1" else goal_box(*GOAL_BOX)
    return call.once(
        lambda: {"runs": _runs(call.seed, name, learner, target, call.params, call.budget, call.progress),
                 "carry": _carry(learner), "learner": describe(learner)},
        trusted,
    )  # fmt: skip


def _arena(kind: str, call: Call) -> Output:
    learner = _learner(call, kind, "q-learner", SWITCHED)

    def compute() -> Output:
        trials = []
        for trial in range(call.budget.trials):
            trials.append(
                _trial(call.seed, f"q-study3-{trial}", learner, call.params, call.budget.duration_s)
            )
            call.tick()
        return {"trials": trials}

    return call.once(compute, trusted)


STUDY1, SWITCHED, FRESH, STUDY3 = "study 1", "study 2, switched", "study 2, fresh", "study 3"


@dataclass(frozen=True)
class Baseline:
    """A tabular learner (``kind``) through studies 1–3, as parts for the engine: study 1 from an
    empty table; study 2 from study 1's table (switched) and from an empty one (fresh); study 3
    from the switched table. A part's carry is its learner's table and generator."""

    budget: Budget
    kind: str = "q"

    def parts(self) -> list[Part]:
        b, k = self.budget, self.kind
        return [
            Part(STUDY1, partial(_learn, k, "q-study1", "study1", None), (), b.runs),
            Part(SWITCHED, partial(_learn, k, "q-study2-switched", "study2", STUDY1), (STUDY1,), b.runs),
            Part(FRESH, partial(_learn, k, "q-study2-fresh", "study2", None), (), b.runs),
            Part(STUDY3, partial(_arena, k), (SWITCHED,), b.trials),
        ]


def run_baseline(
    seed: int, params: Params, budget: Budget, *, progress: Progress | None = None, kind: str = "q",
    checkpoint: Path | None = None,
) -> dict[str, Any]:  # fmt: skip
    """Studies 1–3 for a tabular learner (``"q"``: ``baseline.json``'s content; ``"dyna"``),
    checkpointed after each part at ``checkpoint`` when given (and resumed from it when it holds
    this run's parts)."""
    from expnet.studies.engine import Checkpoint
    from expnet.studies.workers import run_parts

    study = Baseline(budget, kind)
    settings = {"seed": seed, "kind": kind, "params": params.to_dict(), "budget": budget.to_dict()}
    names = {p.name for p in study.parts()}
    ck = (
        Checkpoint.open(checkpoint, COMMAND, settings, names)
        if checkpoint
        else Checkpoint(None, COMMAND, settings)
    )
    tick = None if progress is None else _Ticks(progress)
    out = run_parts(study, Call(seed, params, budget), ck, progress=tick)
    ck.finish()
    return {
        "schema": SCHEMA,
        "code": code_fingerprint(),
        "seed": seed,
        "params": params.to_dict(),
        "budget": budget.to_dict(),
        "learner": out[STUDY1]["learner"],
        "study1": {"runs": out[STUDY1]["runs"]},
        "study2": {
            "goal_box": list(GOAL_BOX),
            "switched": {"runs": out[SWITCHED]["runs"]},
            "fresh": {"runs": out[FRESH]["runs"]},
        },
        "study3": {"duration_s": budget.duration_s, "trials": out[STUDY3]["trials"]},
    }


class _Ticks:
    """A ``progress(n)`` function as the engine's display."""

    def __init__(self, progress: Progress) -> None:
        self.progress = progress

    def started(self, part: str, steps: int) -> None:
        pass

    def advanced(self, part: str, n: float) -> None:
        self.progress(int(n))

    def ended(self, part: str, line: str) -> None:
        pass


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

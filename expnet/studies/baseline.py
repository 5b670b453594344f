"""The Q-learning baseline through the paper's protocols, on the same seeds as the EN.

It learns study 1's goal (haptic) from an empty table; is then switched to study 2's goal (the image
box) with its study-1 table, beside a fresh table; and then to study 3's goal (object not in view)
in the arena, with the table after study 2. Run, placement and pose seeds are the EN's study names
with a ``q-`` prefix, so the experimenter and the arena poses are drawn independently of the EN's.

The learner perceives through an ``Agent`` (the same frame checks and dropped-frame handling); the
agent's network is grown but never consulted.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from expnet.agent import Agent, RunRecord, frames_for, study3_command
from expnet.baselines.qlearning import QLearner, discretise
from expnet.behaviour import Behaviour
from expnet.network import ExperienceNetwork
from expnet.params import Params
from expnet.planning import Goal, goal_box
from expnet.studies.setup import Budget, Progress, Setup, generators
from expnet.studies.study1 import GOAL as HAPTIC
from expnet.studies.study2 import GOAL_BOX
from expnet.studies.study3 import arena, trial_dict


def _agent(setup: Setup, params: Params) -> Agent:
    net = ExperienceNetwork.pioneer(params)
    unused = np.random.default_rng(0)  # the behaviour is never asked to decide: the learner does
    return Agent(setup.robot, net, Behaviour(net, None, unused, params), setup.detector)


def run_q_to_goal(agent: Agent, learner: QLearner, target: Goal, place: Any, max_frames: int) -> RunRecord:
    """``run_to_goal``'s protocol for the Q-learner: place the object, act until the sensation is a
    goal; when the object leaves the view the run's decision fails and the object is placed again."""
    place()
    agent.interrupt()
    learner.reset()
    frames = 0
    while frames < max_frames:
        sensation = agent.perceive().sensation
        if target(sensation):
            learner.end(reached=True)
            return RunRecord(frames, frames, 0, True)
        if not sensation["detected"]:
            learner.end(reached=False)
            place()
            agent.interrupt()
            continue
        agent.drive(*learner.step(discretise(sensation)))
        frames += 1
    learner.reset()  # cut off by the run limit: no update
    return RunRecord(frames, frames, 0, False)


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
    agent, place = _agent(setup, params), setup.placer(target)
    runs = []
    for run in range(1, budget.runs + 1):
        record = run_q_to_goal(agent, learner, target, place, frames_for(budget.run_limit_s, params))
        runs.append({"run": run, "time_s": record.frames / params.frame_rate_hz, "reached": record.reached})
        if progress:
            progress(1)
    return runs


def _trial(seed: int, name: str, learner: QLearner, params: Params, duration_s: float) -> dict[str, Any]:
    setup, wander = arena(seed, name, params)
    agent, laser = _agent(setup, params), setup.robot.laser
    in_view, contacts, was_seen = 0, [], False
    for _ in range(frames_for(duration_s, params)):
        seen = agent.perceive()
        detected = bool(seen.sensation["detected"])
        in_view += detected
        motor = None
        if detected:
            motor = learner.step(discretise(seen.sensation))
        elif was_seen:
            learner.end(reached=True)  # study 3's goal: the object out of view
        was_seen = detected
        v, w = study3_command(wander, seen.frame.scan, laser.angles, motor)
        agent.drive(v, w)
        contacts.append(setup.robot.world.marker_contacts_robot(front_only=True))
    return trial_dict(in_view, contacts, params)


def learner_for(seed: int, name: str, params: Params) -> QLearner:
    return QLearner(
        params.actions, generators(seed, name, 1)[0], timeout_frames=params.timeout_frames, frame_rate_hz=params.frame_rate_hz,
        failure_s=params.failure_time,
    )  # fmt: skip


def run_baseline(
    seed: int, params: Params, budget: Budget, *, progress: Progress | None = None
) -> dict[str, Any]:
    """Studies 1–3 for the Q-learner: ``baseline.json``'s content."""
    box = goal_box(*GOAL_BOX)
    learner = learner_for(seed, "q-learner", params)
    study1 = _runs(seed, "q-study1", learner, HAPTIC, params, budget, progress)
    switched = _runs(seed, "q-study2-switched", learner, box, params, budget, progress)
    fresh = _runs(seed, "q-study2-fresh", learner_for(seed, "q-fresh", params), box, params, budget, progress)
    trials = []
    for trial in range(budget.trials):
        trials.append(_trial(seed, f"q-study3-{trial}", learner, params, budget.duration_s))
        if progress:
            progress(1)
    return {
        "schema": "expnet/baseline-v1",
        "seed": seed,
        "learner": f"tabular Q-learning, {learner.q.shape[0]} states, epsilon {learner.epsilon}, "
        f"alpha {learner.alpha}",
        "study1": {"runs": study1},
        "study2": {"goal_box": list(GOAL_BOX), "switched": {"runs": switched}, "fresh": {"runs": fresh}},
        "study3": {"duration_s": budget.duration_s, "trials": trials},
    }

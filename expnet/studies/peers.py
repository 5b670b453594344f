"""The deep peers through the studies' protocols, in robot time (issue 22): DQN, one network per goal.

Study 1's goal is learned from nothing until a budget of robot time is spent, or until the
criterion has held for ``hold`` runs: the mean of 5 consecutive runs within 1.5× the bound that the
hand-written controller sets on the same seed (``expnet.studies.bounds``). Study 2's box is then
learned twice: fine-tuned from study 1's weights, and fresh. Every run is the protocol's own
(``run_to_goal``: the experimenter places the object, places it again when it leaves the view, a
run is cut off at ``run_limit_s``), with the tabular peers' placements (their ``q-`` names).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from expnet.core.goals import Goal, goal_box
from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params
from expnet.core.seeds import generators
from expnet.peers.dqn import DQNLearner, observation
from expnet.robot.agent import Perceived
from expnet.robot.control import Command
from expnet.studies.bounds import bound
from expnet.studies.protocol import frames_for, run_to_goal
from expnet.studies.setup import Budget, Setup
from expnet.studies.study1 import GOAL as HAPTIC
from expnet.studies.study2 import GOAL_BOX

WINDOW, FACTOR = 5, 1.5  # the criterion: 5 consecutive runs averaging within 1.5× the bound


class DQNController:
    """A ``DQNLearner`` as the protocol's controller: it sees ``observation(sensation)`` and
    learns from every frame."""

    def __init__(self, learner: DQNLearner, goal: Goal, actions: list[tuple[float, float]]) -> None:
        self.learner, self.goal, self.actions = learner, goal, actions
        self._obs = observation({"detected": False, "x": 0.0, "y": 0.0, "haptic": False})

    def begin(self) -> None:
        self.learner.begin()

    def reached(self, seen: Perceived) -> bool:
        self._obs = observation(seen.sensation)
        return self.goal(seen.sensation)

    def command(self, seen: Perceived) -> Command:
        return Command(self.actions[self.learner.act(self._obs)], "explore")

    def end(self, reached: bool | None) -> None:
        self.learner.end(self._obs, bool(reached))


def met(times: list[float], bound_s: float) -> bool:
    """Whether the last ``WINDOW`` runs average within ``FACTOR`` × the bound."""
    return len(times) >= WINDOW and sum(times[-WINDOW:]) / WINDOW <= FACTOR * bound_s


def learn(
    seed: int,
    name: str,
    learner: DQNLearner,
    target: Goal,
    params: Params,
    budget_s: float,
    bound_s: float,
    *,
    run_limit_s: float = Budget.run_limit_s,
    hold: int = 20,
    progress: Callable[[float], None] | None = None,
) -> dict[str, Any]:
    """Runs to ``target`` until ``budget_s`` of robot time is spent or the criterion has held for
    ``hold`` runs: each run's time, whether it reached, and the robot time spent when it ended;
    the robot time at which the criterion was first met (``None``: never)."""
    setup = Setup(seed, name, params)
    agent = setup.agent(ExperienceNetwork.pioneer(params), None)  # perception only
    controller = DQNController(learner, target, list(params.actions))
    place = setup.placer(target)
    limit = frames_for(run_limit_s, params)
    runs: list[dict[str, Any]] = []
    spent, first, held = 0.0, None, 0
    while spent < budget_s and held < hold:
        record = run_to_goal(agent, controller, place, min(limit, frames_for(budget_s - spent, params) or 1))
        seconds = record.frames / params.frame_rate_hz
        spent += seconds
        runs.append({"time_s": seconds, "reached": record.reached, "robot_s": spent})
        if met([r["time_s"] for r in runs], bound_s):
            first = spent if first is None else first
            held += 1
        if progress:
            progress(seconds)
    return {"runs": runs, "criterion_robot_s": first, "robot_s": spent}


def run_dqn(
    seed: int,
    params: Params,
    budget_hours: float,
    *,
    hold: int = 20,
    progress: Callable[[float], None] | None = None,
) -> dict[str, Any]:
    """DQN on studies 1 and 2 (fine-tuned and fresh), each within ``budget_hours`` of robot time."""
    budget_s = budget_hours * 3600.0
    frames = frames_for(budget_s, params)
    bounds = {study: bound(seed, study, params, Budget())["mean_time_s"] for study in ("study1", "study2")}

    def learner(name: str) -> DQNLearner:
        rng = generators(seed, f"dqn-{name}", 1)[0]
        return DQNLearner(len(params.actions), rng, int(rng.integers(2**31)), budget_frames=frames)

    box = goal_box(*GOAL_BOX)
    first = learner("learner")

    def study(name: str, dqn: DQNLearner, target: Goal, bound_s: float) -> dict[str, Any]:
        return learn(seed, name, dqn, target, params, budget_s, bound_s, hold=hold, progress=progress)

    study1 = study("q-study1", first, HAPTIC, bounds["study1"])
    tuned = study("q-study2-switched", first, box, bounds["study2"])
    fresh = study("q-study2-fresh", learner("fresh"), box, bounds["study2"])
    return {
        "seed": seed,
        "learner": "DQN (skrl, JAX): 2×64 ReLU, batch 64, lr 1e-3, discount 0.99, an update every 4 frames",
        "budget_hours": budget_hours,
        "bounds": bounds,
        "study1": study1,
        "study2": {"goal_box": list(GOAL_BOX), "fine_tuned": tuned, "fresh": fresh},
    }

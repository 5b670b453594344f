"""What the robot can do: hand-written controllers with Table 3's actions, on a seed's own placements.

The EN's time to a goal depends on how far the experimenter places the object; the time a simple
controller needs on the same placements does not depend on the EN. "EN / bound" is then the honest
yardstick of a grounded network (the paper's ≈10 s sits at it):

- **study 1** (``CentreThenForward``): turn at ``turn_speed`` until the blob is within 10 px of the
  image's middle column, then drive forward at ``forward_speed`` (turning again if it drifts out);
  the run ends when the object breaks the beam.
- **study 2** (``RowThenColumn``): fix the blob's row with forward or backward until it is within
  8 px of the box's centre row, then its column with turns; the run ends when the blob is inside
  the box (as sensed, not as an experience).

Each runs ``budget.runs`` runs through ``run_to_goal`` with the same seeded set-up as the study
(``Setup(seed, "study1")``, ``Setup(seed, "study2-pregrounded")``): the same experimenter and
sensor generators, so the first placement is the study's own and the rest are drawn the same way.
The robot still perceives through an agent (its network is thrown away), so the frames are the
EN's.
"""

from __future__ import annotations

from typing import Any

from expnet.core.goals import Goal, goal_box
from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params
from expnet.robot.agent import Perceived
from expnet.robot.control import Command
from expnet.sim.camera import WIDTH
from expnet.studies.protocol import RunRecord, runs_to_goal
from expnet.studies.setup import Budget, Progress, Setup
from expnet.studies.study1 import GOAL as HAPTIC
from expnet.studies.study2 import GOAL_BOX

COLUMN_PX = 10.0  # study 1: the blob counts as centred within this of the middle column
ROW_PX = 8.0  # study 2: the blob's row counts as fixed within this of the box's centre row


class CentreThenForward:
    """Study 1's bound: centre the blob's column by turning, then drive forward into it."""

    def __init__(self, params: Params, middle: float = WIDTH / 2, tolerance: float = COLUMN_PX) -> None:
        self.v, self.w, self.middle, self.tolerance = (
            params.forward_speed,
            params.turn_speed,
            middle,
            tolerance,
        )

    def begin(self) -> None:
        pass

    def reached(self, seen: Perceived) -> bool:
        return bool(seen.sensation["haptic"])

    def command(self, seen: Perceived) -> Command:
        off = float(seen.sensation["x"]) - self.middle
        if abs(off) > self.tolerance:  # turning right (w < 0) moves the blob left in the image
            return Command((0.0, -self.w if off > 0 else self.w), "follow")
        return Command((self.v, 0.0), "follow")

    def end(self, reached: bool | None) -> None:
        pass


class RowThenColumn:
    """Study 2's bound: the blob's row by forward (it moves down the image) or backward, then its
    column by turns, until it is in the box."""

    def __init__(self, params: Params, box: tuple[float, float, float], tolerance: float = ROW_PX) -> None:
        self.v, self.w = params.forward_speed, params.turn_speed
        self.x, self.y, self.half = box
        self.tolerance = tolerance
        self.goal = goal_box(*box)

    def begin(self) -> None:
        pass

    def reached(self, seen: Perceived) -> bool:
        return self.goal(seen.sensation)

    def command(self, seen: Perceived) -> Command:
        x, y = float(seen.sensation["x"]), float(seen.sensation["y"])
        if abs(y - self.y) > self.tolerance:
            return Command((-self.v if y > self.y else self.v, 0.0), "follow")
        return Command((0.0, -self.w if x > self.x else self.w), "follow")

    def end(self, reached: bool | None) -> None:
        pass


def _bound(
    seed: int,
    name: str,
    params: Params,
    budget: Budget,
    goal: Goal,
    controller: Any,
    progress: Progress | None,
) -> dict[str, Any]:
    setup = Setup(seed, name, params)
    agent = setup.agent(ExperienceNetwork.pioneer(params), None)

    def entry(run: int, record: RunRecord) -> dict[str, Any]:
        return {"run": run, "time_s": record.frames / params.frame_rate_hz, "reached": record.reached}

    runs = runs_to_goal(setup, agent, controller, goal, budget, entry, progress=progress)
    return {"runs": runs, "mean_time_s": sum(r["time_s"] for r in runs) / len(runs)}


def bound(
    seed: int,
    study: str,
    params: Params,
    budget: Budget,
    *,
    box: tuple[float, float, float] = GOAL_BOX,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """One study's bound (``study``: ``"study1"`` or ``"study2"``), with that study's placements."""
    if study == "study1":
        return _bound(seed, "study1", params, budget, HAPTIC, CentreThenForward(params), progress)
    if study == "study2":
        target = goal_box(*box)
        return _bound(
            seed, "study2-pregrounded", params, budget, target, RowThenColumn(params, box), progress
        )
    raise ValueError(f"no bound for {study!r}: 'study1' or 'study2'")


def run_bounds(
    seed: int,
    params: Params,
    budget: Budget,
    *,
    box: tuple[float, float, float] = GOAL_BOX,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """Both bounds for one seed: results.json's ``bounds`` section."""
    return {
        study: bound(seed, study, params, budget, box=box, progress=progress)
        for study in ("study1", "study2")
    }

"""``expnet run``: the EN live on a robot, towards a goal, grounding as it goes (§3.2.3).

Any ``Robot`` will do: the staged simulator in this process, or a ROS 2 robot (``Ros2Robot``). The
loop senses, grounds, decides and drives, frame by frame, until the goal has been reached
``reaches`` times or ``max_frames`` frames have passed. A reach is an arrival: a frame at the goal
after one that was not (or after a placement); staying in the goal counts once. The network is saved atomically every
``save_every_s`` seconds of wall time and at the end. A robot with an experimenter (the staged
simulator, ``sim-robot``) counts its placements (``placements``); after one the agent is
interrupted, as in the studies, so that no link is grounded across the move. Whatever ends the loop (the end, Ctrl-C, an
exception, a stale input), the robot is sent zero velocity first.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

from expnet.core.goals import Goal
from expnet.core.network import ExperienceNetwork
from expnet.io.network_file import save
from expnet.robot.agent import Agent
from expnet.robot.control import Command
from expnet.robot.observer import Observer


@dataclass
class Status:
    """What the status line shows, once per frame."""

    frame: int
    experience: int
    mode: str
    p_goal: float
    time_to_goal_s: float
    reaches: int
    frames_per_s: float
    dropped: int = 0
    gaps: int | None = None  # messages lost by their publishers' sequence numbers, where known

    def line(self) -> str:
        t = "∞" if math.isinf(self.time_to_goal_s) else f"{self.time_to_goal_s:.1f} s"
        lost = f"  dropped {self.dropped}" + ("" if self.gaps is None else f"  gaps {self.gaps}")
        return (f"frame {self.frame}  experience {self.experience}  {self.mode:7s}  P(goal) {self.p_goal:.2f}  "
                f"T {t}  reached {self.reaches}  {self.frames_per_s:.0f} frames/s{lost}")  # fmt: skip


@dataclass(frozen=True)
class Outcome:
    """How a live run ended: the frames it drove, the goal's arrivals, and the network."""

    frames: int
    reaches: int
    network: ExperienceNetwork


def run_live(
    agent: Agent,
    goal: Goal,
    *,
    max_frames: int,
    reaches: int = 1,
    save_to: str | None = None,
    save_every_s: float = 30.0,
    status: Callable[[Status], None] | None = None,
    clock: Callable[[], float] = time.monotonic,
    observer: Observer | None = None,
    world: object | None = None,
) -> Outcome:
    """Drive ``agent`` towards ``goal``; see the module's docstring."""
    network, hz = agent.network, agent.params.frame_rate_hz
    start = last_save = clock()
    frames = reached = 0
    was_at_goal = False
    placed = getattr(agent.robot, "placements", 0)
    if observer is not None:
        observer.start("run", agent, world)
    try:
        while frames < max_frames and reached < reaches:
            frame = agent.robot.sense()
            if getattr(agent.robot, "placements", 0) != placed:
                placed = getattr(agent.robot, "placements", 0)
                agent.interrupt()  # the experimenter moved the object: no link across that
                was_at_goal = False
            seen = agent.perceive(frame)
            at_goal = goal(network.features(seen.experience))
            if at_goal and not was_at_goal:
                reached += 1
                if reached >= reaches:
                    break
            was_at_goal = at_goal
            decision = agent.decide(seen.experience)
            if observer is not None:
                observer.frame(
                    seen, Command((float(decision.motor[0]), float(decision.motor[1])), decision.mode.value)
                )
            agent.drive(float(decision.motor[0]), float(decision.motor[1]))
            frames += 1
            if status is not None:
                elapsed = max(clock() - start, 1e-9)
                route = agent.behaviour.plan()
                gaps = getattr(agent.robot, "sequence_gaps", None)
                status(Status(frames, seen.experience, decision.mode.value, route.p_goal(seen.experience),
                              route.time_to_goal(seen.experience) / hz, reached, frames / elapsed,
                              agent.dropped_frames, gaps))  # fmt: skip
            if save_to is not None and clock() - last_save >= save_every_s:
                save(network, save_to)
                last_save = clock()
    finally:
        agent.robot.pause()  # zero velocity, whatever ended the loop
        if observer is not None:
            observer.end()
        if save_to is not None:
            save(network, save_to)
    return Outcome(frames, reached, network)

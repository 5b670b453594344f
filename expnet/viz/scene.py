"""What an observer reads of a frame, in one place: the plan at the current experience, the network
as nodes and edges, and the simulated world from above."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from expnet.core.network import ExperienceNetwork
from expnet.core.planning import Plan
from expnet.robot.agent import Agent

UNSEEN_AT = (160.0, -40.0)  # where the 'not detected' experiences are drawn: above the image


def p_colour(p_goal: float) -> tuple[int, int, int]:
    """An experience's colour by P(goal): red (0) to green (1); grey without a plan."""
    if not math.isfinite(p_goal):
        return (150, 150, 150)
    return (int(255 * (1 - p_goal)), int(200 * p_goal), 60)


def graph_position(network: ExperienceNetwork, experience: int) -> list[float]:
    """Where an experience is drawn: its (x, y), or ``UNSEEN_AT`` when nothing is detected."""
    f = network.features(experience)
    return list(UNSEEN_AT) if not f["detected"] else [float(f["x"]), float(f["y"])]


def current_plan(agent: Agent) -> Plan | None:
    """The behaviour's plan to its goal (cached by the behaviour), or ``None`` without a goal."""
    return agent.behaviour.plan() if agent.behaviour.goal is not None else None


@dataclass(frozen=True)
class Graph:
    """The network drawn at its experiences' (x, y): node positions, P(goal), edges, best links."""

    positions: NDArray[np.float64]  # N × 2, image pixels
    p_goal: NDArray[np.float64]  # N, NaN without a plan
    haptic: NDArray[np.bool_]
    edges: list[tuple[int, int]]  # distinct (source, target), self-links left out
    best: list[tuple[int, int]]  # each experience's best link (source, target)


def graph(network: ExperienceNetwork, route: Plan | None) -> Graph:
    """The network as drawn: experiences at their blob's place, links, goals and the plan's route."""
    cols, arrays = network.columns(), network.arrays()
    n = network.n_experiences
    x, y = np.asarray(cols["x"][:n], dtype=float), np.asarray(cols["y"][:n], dtype=float)
    unseen = ~np.asarray(cols["detected"][:n], dtype=bool)
    positions = np.column_stack([np.where(unseen, UNSEEN_AT[0], x), np.where(unseen, UNSEEN_AT[1], y)])
    pairs = {(int(s), int(t)) for s, t in zip(arrays["source"], arrays["target"], strict=True) if s != t}
    p_goal = np.full(n, np.nan)
    best: list[tuple[int, int]] = []
    if route is not None:
        k = min(n, len(route.probability))
        p_goal[:k] = route.probability[:k]
        for i in range(k):
            link = route.best_link_id(i)
            if link is not None and int(arrays["target"][link]) != i:
                best.append((i, int(arrays["target"][link])))
    return Graph(positions, p_goal, np.asarray(cols["haptic"][:n], dtype=bool), sorted(pairs), best)


@dataclass(frozen=True)
class TopDown:
    """The simulated world from above: metres in the world frame."""

    robot: tuple[float, float, float]  # x, y, yaw
    marker: tuple[float, float]
    hits: NDArray[np.float64]  # laser returns, K × 2 (world frame)
    arena: float | None  # the arena's half width, or None on the open floor


ARENA_HALF_M = 1.25  # arena.xml: 2.5 m × 2.5 m inside the walls


def top_down(
    world: Any, scan: NDArray[np.float64], angles: NDArray[np.float64] | None, max_range: float
) -> TopDown:
    """The floor from above: the robot's pose, the object and the laser's returns."""
    x, y, yaw = world.robot_pose()
    marker = world.marker_position()
    hits = np.zeros((0, 2))
    if angles is not None and len(scan) == len(angles):
        near = scan < max_range - 1e-6
        a = angles[near] + yaw
        r = scan[near]
        laser_x, laser_y = x + 0.18 * math.cos(yaw), y + 0.18 * math.sin(yaw)  # pioneer.xml's laser site
        hits = np.column_stack([laser_x + r * np.cos(a), laser_y + r * np.sin(a)])
    arena = ARENA_HALF_M if getattr(world, "scene", "") == "arena" else None
    return TopDown((float(x), float(y), float(yaw)), (float(marker[0]), float(marker[1])), hits, arena)

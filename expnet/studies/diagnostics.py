"""What results.json and report.md say about a network's health (docs/design.md, "Diagnostics").

From the network: the share of traversals on links of 2 frames or fewer (flicker at experience
boundaries, credited to whatever action ran), and, for study 3, how often the best action at an
edge experience leaves the view through the nearest edge of the image, as the paper's "remove the
obstacle from vision via the closest visual edge" says it should. From the agent's ``Health``: the
share of experience changes that go straight back, following episodes over 15 s, and the P(goal)
seen at decisions.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from expnet.core.goals import Goal
from expnet.core.network import ExperienceNetwork
from expnet.core.planning import plan
from expnet.robot.health import Health
from expnet.sim.camera.pinhole import HEIGHT, WIDTH

FLICKER_FRAMES = 2.0  # a link this short is noise at a boundary, not an action's effect


def flicker_share(network: ExperienceNetwork) -> float:
    """The share of all link traversals on links of ``FLICKER_FRAMES`` frames or fewer (0 with no
    links)."""
    a = network.arrays()
    total = int(a["link_counts"].sum())
    return float(a["link_counts"][a["time"] <= FLICKER_FRAMES].sum()) / total if total else 0.0


def exit_edge(action: tuple[float, ...], x: float) -> int:
    """The image edge (0 left, 1 right, 2 top, 3 bottom) through which ``action`` takes a blob at
    column ``x`` out of view, in this camera's geometry: turning left moves it out through the right
    edge, turning right through the left; driving forward it grows and slides out through the nearer
    side edge (never the bottom: the camera looks down between the paddles); backing away it shrinks
    towards the horizon, out through the top.

    >>> exit_edge((100.0, 0.0), 30.0), exit_edge((100.0, 0.0), 250.0), exit_edge((-100.0, 0.0), 30.0)
    (0, 1, 2)
    """
    v, w = action[0], action[1]
    if w != 0:
        return 1 if w > 0 else 0
    if v > 0:
        return 0 if x < (WIDTH - 1) / 2 else 1
    return 2


def nearest_edge_share(network: ExperienceNetwork, goal: Goal) -> float | None:
    """Of the edge experiences (seen ones with a link to an unseen one) that have a best action
    towards ``goal``, the share whose best action takes the blob out through the image's nearest
    edge (``exit_edge``)."""
    route = plan(network, goal)
    cols = network.columns()
    seen = cols["detected"]
    a = network.arrays()
    edge = np.zeros(network.n_experiences, dtype=bool)
    edge[a["source"][seen[a["source"]] & ~seen[a["target"]]]] = True
    hits = total = 0
    for i in np.flatnonzero(edge).tolist():
        action = route.best_action(i)
        if action is None:
            continue
        x, y = float(cols["x"][i]), float(cols["y"][i])
        nearest = int(np.argmin([x, WIDTH - 1 - x, y, HEIGHT - 1 - y]))  # left, right, top, bottom
        through = exit_edge(action, x)
        total += 1
        hits += through == nearest
    return hits / total if total else None


def diagnostics(health: Health, network: ExperienceNetwork) -> dict[str, Any]:
    """One study's (or study part's) diagnostics for results.json."""
    return {"short_link_share": flicker_share(network), **health.to_dict()}

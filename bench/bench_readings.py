"""What each reading of the unseen share costs a plan at scale: 0.4's (the share at every step and in
Eq. 5) against 0.5's (Eq. 5 and 8 over the outcomes seen, the first step's share in P(goal)).

Run: python bench/bench_readings.py N   (N experiences on bench_core's grid network)

Prints, per reading: a full plan's time and policy-iteration steps, then the median and max time of
re-planning after each of 10 new links, and how many of those were updates, not full solves.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import expnet
from expnet import Params, goal
from expnet.synthetic.grid import grid_network

READINGS = {"0.4": Params(p_goal_unseen="every step", unseen_in_time=True), "0.5": Params()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", type=int, nargs="?", default=1000, help="experiences (default 1000)")
    n = ap.parse_args().n
    grown = grid_network(n, np.random.default_rng(0))
    a = grown.arrays()
    for label, p in READINGS.items():
        net = expnet.ExperienceNetwork(grown.sensor, grown.motor, p)
        links = (
            a["source"].copy(),
            a["target"].copy(),
            a["motor"].copy(),
            a["time"].copy(),
            a["link_counts"].copy(),
        )
        net.extend(a["flags"].copy(), a["values"].copy(), a["counts"].copy(), links)
        start = time.perf_counter()
        plan = expnet.plan(net, goal(haptic=True))
        full = time.perf_counter() - start
        planner = expnet.Planner(net, goal(haptic=True))
        planner.plan()
        rng = np.random.default_rng(1)
        times, updated = [], 0
        for _ in range(10):
            i, j = (int(v) for v in rng.integers(n, size=2))
            net.add_link(i, j, p.actions[int(rng.integers(4))], 10.0, 1)
            start = time.perf_counter()
            planner.plan()
            times.append(time.perf_counter() - start)
            updated += planner.how == "updated"
        print(f"{label} reading, {n} experiences: full plan {full * 1e3:.1f} ms ({plan.sweeps} steps); "
              f"re-plan median {np.median(times) * 1e3:.2f} ms, max {max(times) * 1e3:.1f} ms; {updated} of 10 updated")  # fmt: skip


if __name__ == "__main__":
    main()

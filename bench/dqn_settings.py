"""DQN's small, recorded set of settings on study 1 (issue 22's "a fair shot"), on a seed that
none of the peers' tables uses, each within the same robot-time budget.

Run: python bench/dqn_settings.py --seeds 5 --hours 1 [--only "30%"]

Per setting: runs, runs that reached the beam, the mean of the last 5, and the robot time at which
the criterion (5 runs averaging within 1.5× the seed's bound) was first met ("—": never).
"""

from __future__ import annotations

import argparse
import time
from typing import Any

from expnet.core.params import Params
from expnet.studies.learners import dqn_learner
from expnet.studies.peers import HAPTIC, PARTS, Context, PeerBudget, bounds_for, learn
from expnet.studies.policies import DQNPolicy, with_policy

SETTINGS: dict[str, dict[str, Any]] = {
    "skrl's defaults, 2×64, an update every 4 frames": {},
    "learning rate 3e-4": {"learning_rate": 3e-4},
    "2×128 hidden units": {"hidden": (128, 128)},
    "ε falling over 30% of the budget": {"explore_fraction": 0.3},
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="5", help="comma-separated")
    ap.add_argument("--hours", type=float, default=1.0)
    ap.add_argument("--only", default="", help="run only the settings whose name contains this")
    args = ap.parse_args()
    params, budget = Params(), PeerBudget(hours=args.hours)
    print(f"{args.hours:g} robot h a setting")
    print("| seed (bound) | setting | runs | reached | last 5 (s) | robot time to criterion (s) | wall (s) |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for seed in (int(s) for s in args.seeds.split(",")):
        context = Context(seed, params, budget, bounds_for(seed, params))
        for name, settings in SETTINGS.items():
            if args.only not in name:
                continue
            start = time.perf_counter()
            learner = dqn_learner(context, PARTS["study 1"], **settings)
            make = with_policy(DQNPolicy(learner, context.actions), HAPTIC, params)
            part, _ = learn(seed, "peer-study1", make, HAPTIC, params, budget, context.bounds["study1"])
            runs = part["runs"]
            last = [r["time_s"] for r in runs[-5:]]
            crit = part["criterion_robot_s"]
            print(f"| {seed} ({context.bounds['study1']:.1f} s) | {name} | {len(runs)} | "
                  f"{sum(r['reached'] for r in runs)} | {sum(last) / len(last):.1f} | "
                  f"{'—' if crit is None else f'{crit:,.0f}'} | {time.perf_counter() - start:.0f} |", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()

"""DQN's sensitivity to its settings on study 1: the chosen ones (``DQNSettings()``: the Zoo's
Acrobot-v1 settings with SB3's algorithm), a few around them, and 0.14's, each on the full
study-1 protocol of ``expnet peers`` (``dqn_learner``, then ``learn``), on seeds no table uses.

Run: python -m analyses.dqn_settings --seeds 40,41 --hours 10 [--only "double"]

Per setting: runs, runs that reached the beam, the mean of the last 5, and the robot time at which
the criterion (5 runs averaging within 1.5× the seed's bound, held 20 runs) was first met ("—":
never), and the wall time. Prints a markdown table, a row as each run ends.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

from expnet.core.params import Params
from expnet.peers.dqn import SKRL_DEFAULTS, DQNSettings
from expnet.studies.learners import dqn_learner
from expnet.studies.peers import HAPTIC, PARTS, Context, PeerBudget, bounds_for, learn
from expnet.studies.policies import DQNPolicy, with_policy

CHOSEN = DQNSettings()
SETTINGS: dict[str, DQNSettings] = {
    "chosen (the Zoo's Acrobot-v1, SB3's DQN)": CHOSEN,
    "the target copied every 1,000 frames": replace(CHOSEN, target_period_frames=1000),
    "one gradient step per 4 frames (SB3's default)": replace(
        CHOSEN, gradient_steps=1, target_period_frames=252
    ),
    "double DQN": replace(CHOSEN, double=True),
    "2×64 hidden units (SB3's default network)": replace(CHOSEN, hidden=(64, 64)),
    "0.14's (skrl's defaults, a target lag of 8,000 frames)": SKRL_DEFAULTS,
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="40,41", help="comma-separated")
    ap.add_argument("--hours", type=float, default=10.0)
    ap.add_argument("--only", default="", help="run only the settings whose name contains this")
    args = ap.parse_args()
    params, budget = Params(), PeerBudget(hours=args.hours)
    print(f"{args.hours:g} robot h a setting")
    print(
        "| seed (bound) | setting | runs | reached | last 5 (s) | robot time to criterion (min) | wall (s) |"
    )
    print("|---|---|---:|---:|---:|---:|---:|")
    for seed in (int(s) for s in args.seeds.split(",")):
        context = Context(seed, params, budget, bounds_for(seed, params))
        for name, settings in SETTINGS.items():
            if args.only not in name:
                continue
            start = time.perf_counter()
            learner = dqn_learner(context, PARTS["study 1"], settings=settings)
            make = with_policy(DQNPolicy(learner, context.actions), HAPTIC, params)
            part, _ = learn(seed, "peer-study1", make, HAPTIC, params, budget, context.bounds["study1"])
            runs = part["runs"]
            last = [r["time_s"] for r in runs[-5:]]
            crit = part["criterion_robot_s"]
            print(f"| {seed} ({context.bounds['study1']:.1f} s) | {name} | {len(runs)} | "
                  f"{sum(r['reached'] for r in runs)} | {sum(last) / len(last):.1f} | "
                  f"{'not met' if crit is None else f'{crit / 60:,.0f}'} | {time.perf_counter() - start:.0f} |",
                  flush=True)  # fmt: skip


if __name__ == "__main__":
    main()

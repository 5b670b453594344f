"""Each learner's frames per second of wall time while it learns study 1 on the simulated robot.

Run: python bench/learners.py [--minutes 10] [--seed 0] [--learners dqn,gcdqn,dyna,q]

Every learner runs ``expnet peers``' study 1 step (the same arena, drive, camera and perception)
for the same robot time, one after another in this one process, and the table gives each one's
frames/s and its ratio to Dyna-Q's. The simulator's share is the same for all; what differs is what
the learner does each frame (a DQN's gradient steps, Dyna-Q's planning sweeps). Set
``XLA_FLAGS=--xla_cpu_multi_thread_eigen=false`` to hold JAX to one core, as a shared machine does.
"""

from __future__ import annotations

import argparse
import time

from expnet.core.params import Params
from expnet.studies.learners import run_step
from expnet.studies.peers import STEPS, Context, PeerBudget, bounds_for


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=10.0, help="robot minutes each learner learns")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--learners", default="dqn,gcdqn,dyna,q")
    args = parser.parse_args()
    params = Params()
    # the criterion never holds in so short a time with a hold this long: every learner runs it all
    budget = PeerBudget(hours=args.minutes / 60.0, hold=10_000)
    context = Context(args.seed, params, budget, bounds_for(args.seed, params))
    rates = {}
    for method in args.learners.split(","):
        began = time.perf_counter()
        section, _ = run_step(method, STEPS["study 1"], context, {})
        wall = time.perf_counter() - began
        frames = section["robot_s"] * params.frame_rate_hz
        rates[method] = frames / wall
        print(
            f"{method:>6}: {frames:7.0f} frames in {wall:6.1f} s: {rates[method]:7.0f} frames/s", flush=True
        )
    if "dyna" in rates:
        print(
            "ratio to Dyna-Q's frames/s: "
            + ", ".join(f"{m} {r / rates['dyna']:.2f}" for m, r in rates.items())
        )


if __name__ == "__main__":
    main()

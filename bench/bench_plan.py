"""A full plan (``expnet.plan``) on ``bench_core``'s grid network, twice, with the default readings.

Run: OPENBLAS_NUM_THREADS=1 python bench/bench_plan.py N [--save FILE.npz]

Prints both plans' times (rows that ``bench/side_by_side.py`` compares), the policy-iteration steps and the first experiences' T and P; ``--save``
keeps T, P and a* so that two checkouts' plans can be compared (``PYTHONPATH=<other checkout>``
runs the other code with this script).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import expnet
from expnet.synthetic.grid import grid_network


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", type=int, help="experiences")
    ap.add_argument("--save", type=Path, help="write T, P and a* to this .npz file")
    args = ap.parse_args()
    net = grid_network(args.n, np.random.default_rng(0))
    target = expnet.goal(haptic=True)
    times = []
    for _ in range(2):
        t0 = time.perf_counter()
        plan = expnet.plan(net, target)
        times.append(time.perf_counter() - t0)
    where = Path(expnet.__file__).parent.parent
    print(
        f"{where}: {args.n} experiences, {plan.sweeps} policy steps; T[:3] {plan.time[:3].round(6).tolist()}"
    )
    print(f"full plan at {args.n}, the process's first (s)  {times[0]:.2f}")
    print(f"full plan at {args.n}, the next (s)  {times[1]:.2f}", flush=True)
    if args.save:
        np.savez(args.save, time=plan.time, probability=plan.probability, best=plan.best_link)


if __name__ == "__main__":
    main()

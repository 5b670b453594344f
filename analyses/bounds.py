"""What the robot can do: the hand-written controllers of ``expnet.studies.bounds`` on each seed's
set-up, and, given a sweep folder, the EN's time over them.

Run: python -m analyses.bounds --seeds 0-9 [--sweep SWEEP_DIR] [--workers 2]

For each seed: the mean time to the goal of study 1's bound (centre the blob's column by turning,
then forward) and of study 2's (the blob's row by forward or backward, then its column by turns),
20 runs each on the full protocol's set-up. With ``--sweep``, also the seed's study-1 grounded time
(last 5 runs) and study-2 pre-grounded time per run from ``SWEEP_DIR/seed-NNN/results.json``, each
over its bound (results written since 0.5 carry their own bounds, which these reproduce).
"""

from __future__ import annotations

import argparse
import json
import time
from multiprocessing import Pool
from pathlib import Path
from statistics import mean, median
from typing import Any

from expnet.core.params import Params
from expnet.studies.bounds import run_bounds
from expnet.studies.setup import Budget
from expnet.sweep.run import parse_seeds


def one(seed: int) -> tuple[int, dict[str, Any], float]:
    start = time.perf_counter()
    bounds = run_bounds(seed, Params(), Budget())
    return seed, bounds, time.perf_counter() - start


def en_times(folder: Path, seed: int) -> tuple[float, float] | None:
    path = folder / f"seed-{seed:03d}" / "results.json"
    if not path.exists():
        return None
    r = json.loads(path.read_text())
    pre = r["study2"]["pregrounded"]["runs"]
    return r["study1"]["grounded_time_s"], mean(x["time_s"] for x in pre)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0-9")
    parser.add_argument("--sweep", type=Path, default=None, help="a sweep folder, for EN / bound")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    seeds = parse_seeds(args.seeds)
    with Pool(args.workers) as pool:
        done = sorted(pool.map(one, seeds))
    print(
        f"{'seed':>4} {'bound 1 (s)':>11} {'bound 2 (s)':>11} {'EN 1 (s)':>9} {'EN 2 (s)':>9} {'EN/bound 1':>10} {'EN/bound 2':>10} {'wall (s)':>8}"
    )
    ratios: list[tuple[float, float]] = []
    for seed, bounds, wall in done:
        b1, b2 = bounds["study1"]["mean_time_s"], bounds["study2"]["mean_time_s"]
        en = en_times(args.sweep, seed) if args.sweep else None
        if en is None:
            print(f"{seed:>4} {b1:>11.2f} {b2:>11.2f} {'':>9} {'':>9} {'':>10} {'':>10} {wall:>8.1f}")
            continue
        ratios.append((en[0] / b1, en[1] / b2))
        print(
            f"{seed:>4} {b1:>11.2f} {b2:>11.2f} {en[0]:>9.2f} {en[1]:>9.2f} {ratios[-1][0]:>9.2f}× {ratios[-1][1]:>9.2f}× {wall:>8.1f}"
        )
    b1s = [b["study1"]["mean_time_s"] for _, b, _ in done]
    b2s = [b["study2"]["mean_time_s"] for _, b, _ in done]
    print(
        f"mean bound: study 1 {mean(b1s):.2f} s (range {min(b1s):.1f}–{max(b1s):.1f}), study 2 {mean(b2s):.2f} s (range {min(b2s):.1f}–{max(b2s):.1f})"
    )
    if ratios:
        for k, name in enumerate(("study 1 grounded", "study 2 pre-grounded")):
            values = [r[k] for r in ratios]
            print(
                f"{name} / bound: mean {mean(values):.2f}×, median {median(values):.2f}× over {len(values)} seeds"
            )


if __name__ == "__main__":
    main()

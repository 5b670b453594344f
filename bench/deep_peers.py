"""DQN (skrl, JAX) through studies 1 and 2 in robot time, seed by seed (issue 22's deep peer).

Run: python bench/deep_peers.py --seeds 0,1 --hours 2 [--cache DIR]

Per seed and part: the runs within the budget, how many reached the goal, the mean of the last 5,
the robot time at which 5 consecutive runs first averaged within 1.5× the seed's bound ("—":
never), and the wall time. ``--cache DIR`` keeps each seed's document as ``DIR/dqn_{seed}.json``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

from expnet.core.params import Params
from expnet.studies.peers import run_dqn


def document(seed: int, hours: float, cache: Path | None) -> dict[str, Any]:
    path = None if cache is None else cache / f"dqn_{seed}.json"
    if path is not None and path.exists():
        cached = dict(json.loads(path.read_text()))
        if cached.get("budget_hours") == hours:
            return cached
    start = time.perf_counter()
    done = run_dqn(seed, Params(), hours)
    done["wall_s"] = time.perf_counter() - start
    if path is not None:
        path.write_text(json.dumps(done))
    return done


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0,1")
    ap.add_argument("--hours", type=float, default=2.0, help="robot time per part")
    ap.add_argument("--cache", type=Path)
    args = ap.parse_args()
    print("| seed, part (bound) | runs | reached | last 5 (s) | robot time to 5 runs ≤ 1.5× bound (s) |")
    print("|---|---:|---:|---:|---:|")
    for seed in (int(s) for s in args.seeds.split(",")):
        done = document(seed, args.hours, args.cache)
        parts = (
            ("study 1", done["study1"], done["bounds"]["study1"]),
            ("study 2, fine-tuned", done["study2"]["fine_tuned"], done["bounds"]["study2"]),
            ("study 2, fresh", done["study2"]["fresh"], done["bounds"]["study2"]),
        )
        for name, part, bound_s in parts:
            runs = part["runs"]
            last = [r["time_s"] for r in runs[-5:]]
            crit = part["criterion_robot_s"]
            print(
                f"| {seed}, {name} ({bound_s:.1f} s) | {len(runs)} | {sum(r['reached'] for r in runs)} | "
                f"{sum(last) / len(last):.1f} | {'—' if crit is None else f'{crit:,.0f}'} |"
            )
        print(f"(seed {seed}: {done['wall_s']:.0f} s of wall time for {3 * args.hours:g} robot hours)")


if __name__ == "__main__":
    main()

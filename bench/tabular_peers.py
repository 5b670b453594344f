"""The tabular learners (Q-learning and Dyna-Q) beside the EN, seed by seed, on the full protocol.

Run: python bench/tabular_peers.py --seeds 0-4 --en 'results/seed{seed}' [--cache DIR]

Each learner runs ``expnet.studies.baseline.run_baseline`` (studies 1–3 with the Q-learner's set-up:
the same placements and poses for both); ``--cache DIR`` keeps each learner's document as
``DIR/peer_{kind}_{seed}.json`` and reads it back instead of running again. ``--en`` names each
seed's ``expnet reproduce`` folder (its ``results.json`` gives the EN's numbers and the bound).

Per learner and seed: study 1's runs that reached the goal, the mean of its last 5 runs, and the robot
time until 5 consecutive runs averaged within 1.5× the bound (the criterion of issue 22; "—": never
within the 20 runs); study 2's pre-grounded (switched) and fresh first-10 means; study 3's time in
view per trial.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

from expnet.core.params import Params
from expnet.studies.baseline import run_baseline
from expnet.studies.setup import Budget


def seeds(text: str) -> list[int]:
    if "-" in text:
        a, b = text.split("-")
        return list(range(int(a), int(b) + 1))
    return [int(s) for s in text.split(",")]


def to_criterion(times: list[float], bound: float, window: int = 5, factor: float = 1.5) -> float | None:
    """Robot time (s) spent until the first ``window`` consecutive runs average ≤ factor × bound."""
    for k in range(window, len(times) + 1):
        if sum(times[k - window : k]) / window <= factor * bound:
            return sum(times[:k])
    return None


def learner(kind: str, seed: int, cache: Path | None) -> dict[str, Any]:
    path = None if cache is None else cache / f"peer_{kind}_{seed}.json"
    if path is not None and path.exists():
        return dict(json.loads(path.read_text()))
    start = time.perf_counter()
    doc = run_baseline(seed, Params(), Budget(), kind=kind)
    doc["wall_s"] = time.perf_counter() - start
    if path is not None:
        path.write_text(json.dumps(doc))
    return doc


def row(name: str, s1: list[dict[str, Any]], s2: list[dict[str, Any]], fresh: list[dict[str, Any]],
        s3: list[float], bound: float) -> str:  # fmt: skip
    times = [r["time_s"] for r in s1]
    reached = sum(r["reached"] for r in s1)
    crit = to_criterion(times, bound)
    first10 = lambda runs: sum(r["time_s"] for r in runs[:10]) / len(runs[:10])  # noqa: E731
    return (
        f"| {name} | {reached}/{len(s1)} | {sum(times[-5:]) / 5:.1f} | "
        f"{'—' if crit is None else f'{crit:,.0f}'} | {first10(s2):.1f} | {first10(fresh):.1f} | "
        f"{sum(s3) / len(s3):.1f} |"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-4")
    ap.add_argument("--en", required=True, help="each seed's reproduce folder, with {seed}")
    ap.add_argument("--cache", type=Path)
    args = ap.parse_args()
    print("| seed, learner | study 1 reached | study 1 last 5 (s) | robot time to 5 runs ≤ 1.5× bound (s) "
          "| study 2 with study 1's, first 10 (s) | study 2 fresh, first 10 (s) | study 3 in view (s) |")  # fmt: skip
    print("|---|---:|---:|---:|---:|---:|---:|")
    for seed in seeds(args.seeds):
        en = json.loads((Path(args.en.format(seed=seed)) / "results.json").read_text())
        bound = en["bounds"]["study1"]["mean_time_s"]
        trials = [t["time_in_view_s"] for t in en["study3"]["en"]["trials"]]
        print(row(f"{seed}, EN (bound {bound:.1f} s)", en["study1"]["runs"], en["study2"]["pregrounded"]["runs"],
                  en["study2"]["fresh"]["runs"], trials, bound))  # fmt: skip
        for kind, name in (("q", "Q-learning"), ("dyna", "Dyna-Q")):
            doc = learner(kind, seed, args.cache)
            s2 = doc["study2"]
            print(row(f"{seed}, {name}", doc["study1"]["runs"], s2["switched"]["runs"], s2["fresh"]["runs"],
                      [t["time_in_view_s"] for t in doc["study3"]["trials"]], bound))  # fmt: skip


if __name__ == "__main__":
    main()

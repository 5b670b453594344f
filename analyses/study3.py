"""Study 3 over many seeds, quickly: each seed's network after studies 1 and 2 is made once and
cached; then the paired arena trials are run for one or more readings, side by side.

Run: python -m analyses.study3 --seeds 0-29 [--trials 3] [--cache DIR] [--unchained] [--set name=value ...]

``--unchained`` starts every EN trial from the study-2 network (0.7's protocol) instead of the
chain; ``--keep-decision`` leaves the EN's decision in force when the object leaves the view
(0.7's ``EnController.end``, which did nothing), to measure that fix alone. ``--set`` changes a ``Params`` field for the arena only (the cached networks are made with
the defaults). Prints one line per seed and, over seeds, the means and 95% bootstrap intervals of
the headlines (the same functions as ``expnet sweep``: paired ratios, carries, collisions, exits).
"""

from __future__ import annotations

import argparse
import ast
import json
import time
from multiprocessing import Pool
from pathlib import Path
from typing import Any

import numpy as np

from expnet.core.params import Params
from expnet.io.network_file import network_from_dict, network_to_dict
from expnet.report.pairs import study3_ratio
from expnet.studies import study3
from expnet.studies.engine import Call
from expnet.studies.parts import PRE, STUDY1, Paper
from expnet.studies.setup import Budget
from expnet.sweep.run import parse_seeds
from expnet.sweep.stats import exit_shares, summarise

HEADLINES = ("in view", "not carried")


def network_after_study2(seed: int, cache: Path) -> dict[str, Any]:
    path = cache / f"seed-{seed:03d}-study2.json"
    if path.exists():
        return json.loads(path.read_text(encoding="utf-8"))
    budget, params = Budget(), Params()
    by_name = {p.name: p for p in Paper(budget).parts()}
    outputs: dict[str, Any] = {}
    for name in (STUDY1, PRE):
        part = by_name[name]
        outputs[name] = part.run(Call(seed, params, budget, {n: outputs[n] for n in part.needs}))
    net = outputs[PRE]["network"]
    path.write_text(json.dumps(net), encoding="utf-8")
    return net


def run_seed(job: tuple[int, Path, int, bool, bool, dict[str, Any]]) -> tuple[int, dict[str, Any]]:
    seed, cache, trials, unchained, keep, changes = job
    if keep:
        from expnet.robot.control import EnController

        EnController.end = lambda self, reached: None  # type: ignore[method-assign]
    start = network_after_study2(seed, cache)
    params = Params().replace(**changes)
    en, wander = [], []
    net = network_from_dict(start, params=params)
    for k in range(trials):
        if unchained:
            net = network_from_dict(start, params=params)
        en.append(study3.run_trial(seed, study3.trial_name(k), params, 300.0, net))
        wander.append(study3.run_trial(seed, study3.trial_name(k), params, 300.0, None))
    return seed, {"en": {"trials": en}, "wander": {"trials": wander}, "network": network_to_dict(net)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0-29")
    parser.add_argument("--trials", type=int, default=3)
    parser.add_argument("--cache", type=Path, default=Path("out/study3-cache"))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--unchained", action="store_true")
    parser.add_argument("--keep-decision", action="store_true")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    parser.add_argument("--json", type=Path, help="write the per-seed sections here")
    args = parser.parse_args()
    changes = {k: ast.literal_eval(v) for k, v in (s.split("=", 1) for s in args.set)}
    args.cache.mkdir(parents=True, exist_ok=True)
    seeds = parse_seeds(args.seeds)
    began = time.perf_counter()
    jobs = [(s, args.cache, args.trials, args.unchained, args.keep_decision, changes) for s in seeds]
    with Pool(args.workers) as pool:
        sections = dict(pool.imap_unordered(run_seed, jobs))
    rows: dict[str, list[float]] = {}
    for seed in seeds:
        s3 = sections[seed]
        en, wa = s3["en"]["trials"], s3["wander"]["trials"]
        row = {
            "in view": study3_ratio(s3, "in view", slice(0, 3)),
            "not carried": study3_ratio(s3, "not carried", slice(0, 3)),
            "later": study3_ratio(s3, "in view", slice(3, None)),
            "collisions EN - wander": float(
                sum(a["collisions"] - b["collisions"] for a, b in zip(en[:3], wa[:3], strict=True))
            ),
            "carries EN": float(sum(t["carries"] for t in en[:3])),
            "carries wander": float(sum(t["carries"] for t in wa[:3])),
            **exit_shares(en[:3]),
        }
        for key, value in row.items():
            rows.setdefault(key, []).append(value)
        print(
            f"seed {seed:3d}: in view {row['in view']:.2f}x, not carried {row['not carried']:.2f}x, "
            f"collisions {row['collisions EN - wander']:+.0f}, carries {row['carries EN']:.0f}/{row['carries wander']:.0f}"
        )
    rng = np.random.default_rng(0)
    print(
        f"\n{len(seeds)} seeds, {args.trials} pairs, {'unchained' if args.unchained else 'chained'}, "
        f"changes {changes or 'none'}; {time.perf_counter() - began:.0f} s"
    )
    for key, values in rows.items():
        s = summarise(values, rng)
        print(f"  {key:32s} mean {s['mean']:.3f} [{s['ci_low']:.3f}, {s['ci_high']:.3f}] (n {s['n']})")
    if args.json:
        args.json.write_text(json.dumps({str(k): v for k, v in sections.items()}), encoding="utf-8")


if __name__ == "__main__":
    main()

"""Where study 3's time in view goes: each side's frames with the object in view, by who drove
(the EN following or exploring, the wander, the wall avoidance), the kind of action, and whether the
object was between the paddles (the break-beam on).

Run: python -m analyses.study3_trace --seeds 0-9 [--cache DIR]

Uses analyses/study3.py's cached networks after study 2 (made there on first use) and the paired,
chained trials of ``expnet reproduce`` (``expnet.studies.study3.run_trial`` with an observer).
Prints seconds in view per trial, summed over the seeds' three pairs, for the EN and the wander.
"""

from __future__ import annotations

import argparse
import collections
from multiprocessing import Pool
from pathlib import Path
from typing import Any

from analyses.study3 import network_after_study2  # the cached networks
from expnet.core.params import Params
from expnet.io.network_file import network_from_dict
from expnet.studies import study3 as s3
from expnet.studies.protocol import action_kind
from expnet.sweep.run import parse_seeds


class InView:
    """An observer counting the frames with the object in view by (mode, kind of action, beam)."""

    def __init__(self) -> None:
        self.counts: collections.Counter[tuple[str, str, bool]] = collections.Counter()

    def start(self, name: str, agent: Any, world: Any) -> None:
        pass

    def frame(self, seen: Any, command: Any) -> None:
        if seen.sensation["detected"]:
            self.counts[command.mode, action_kind(command.motor), bool(seen.sensation["haptic"])] += 1

    def end(self) -> None:
        pass


def trace(job: tuple[int, Path]) -> dict[str, collections.Counter[tuple[str, str, bool]]]:
    seed, cache = job
    params = Params()
    net = network_from_dict(network_after_study2(seed, cache), params=params)
    sides = {"en": InView(), "wander": InView()}
    for k in range(3):
        s3.run_trial(seed, s3.trial_name(k), params, 300.0, net, sides["en"])
        s3.run_trial(seed, s3.trial_name(k), params, 300.0, None, sides["wander"])
    return {side: o.counts for side, o in sides.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0-9")
    parser.add_argument("--cache", type=Path, default=Path("out/study3-cache"))
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    args.cache.mkdir(parents=True, exist_ok=True)
    seeds = parse_seeds(args.seeds)
    total = {"en": collections.Counter(), "wander": collections.Counter()}
    with Pool(args.workers) as pool:
        for counts in pool.imap_unordered(trace, [(s, args.cache) for s in seeds]):
            for side, c in counts.items():
                total[side].update(c)
    trials = 3 * len(seeds)
    hz = Params().frame_rate_hz
    for side, counts in total.items():
        print(f"\n{side}: {sum(counts.values()) / hz / trials:.1f} s in view per trial ({len(seeds)} seeds)")
        for (mode, kind, beam), n in counts.most_common():
            print(f"  {mode:8s} {kind:9s} {'beam on ' if beam else '        '} {n / hz / trials:6.1f} s")


if __name__ == "__main__":
    main()

"""What study 3's arena allows: time in view against the wander, for steering rules other than the EN.

Run: python -m analyses.study3_bounds --sweep SWEEP_DIR [--seeds 0-9]

Each seed's three 5-minute trials (the same start poses and wander draws as ``expnet sweep``'s
study 3) are run with two steering controllers in place of the EN, and the time with the object
in view is divided by the seed's wander-only time from ``SWEEP_DIR/seed-NNN/results.json``:

- **nearest edge**: whenever the object is in view, turn at Table 3's ``turn_speed`` so that the blob
  leaves through the nearer side edge (the paper's "closest visual edge"). This is not learned: it
  shows what Table 3's actions can do in our arena.
- **no backward exits**: the EN, planning over the seed's study-2 network from which every
  backward link into 'not detected' has been dropped (the exits through the top of the image that
  study 1 grounds on the open floor, where reversing is free; in the arena a wall is behind).

Prints one line per seed and the mean and geometric mean of the ratios.
"""

from __future__ import annotations

import argparse
import json
from multiprocessing import Pool
from pathlib import Path
from typing import Any

import numpy as np

from expnet.core.network import ExperienceNetwork
from expnet.core.params import Params
from expnet.io.network_file import network_from_dict
from expnet.robot.control import Command, EnController
from expnet.robot.wander import Wander
from expnet.studies.protocol import arena_trial
from expnet.studies.setup import Setup
from expnet.studies.study3 import GOAL, trial_name
from expnet.sweep.run import parse_seeds

TRIALS = 3


class NearestEdge:
    """Turn so that the blob leaves through the nearer side edge of the image."""

    def __init__(self, params: Params, width: int = 320) -> None:
        self.turn, self.middle = params.turn_speed, width / 2

    def begin(self) -> None:
        pass

    def reached(self, seen: Any) -> bool:
        return False

    def end(self, reached: bool | None) -> None:
        pass

    def command(self, seen: Any) -> Command:
        # turning right (w < 0) moves the blob left in the image
        return Command((0.0, -self.turn if seen.sensation["x"] < self.middle else self.turn), "follow")


def without_backward_exits(path: Path) -> Any:
    data = json.loads(path.read_text())
    unseen = {e["id"] for e in data["experiences"] if not e["features"]["detected"]}
    links = [link for link in data["links"] if not (link["target"] in unseen and link["motor"][0] < 0)]
    for k, link in enumerate(links):
        link["id"] = k
    data["links"] = links
    return network_from_dict(data)


def trial(job: tuple[str, int, int, str]) -> tuple[str, int, float]:
    sweep_dir, seed, k, rule = job
    results = json.loads((Path(sweep_dir) / f"seed-{seed:03d}" / "results.json").read_text())
    params = Params.from_dict(results["params"])
    setup, wander_rng = Setup.arena(seed, trial_name(k), params)
    if rule == "nearest edge":
        agent = setup.agent(ExperienceNetwork.pioneer(params), None)  # grown, never consulted
        steer: Any = NearestEdge(params)
    else:
        network = without_backward_exits(Path(sweep_dir) / f"seed-{seed:03d}" / "networks" / "study2.json")
        agent = setup.agent(network, GOAL)
        steer = EnController(agent, GOAL)
    wander = Wander(wander_rng, params, setup.robot.laser.angles, steer)
    return rule, seed, arena_trial(agent, wander, setup.robot.world, 300.0)["time_in_view_s"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sweep", required=True, help="a folder written by expnet sweep (full protocol)")
    ap.add_argument("--seeds", default="0-9")
    args = ap.parse_args()
    seeds = parse_seeds(args.seeds)
    wander = {}
    for s in seeds:
        results = json.loads((Path(args.sweep) / f"seed-{s:03d}" / "results.json").read_text())
        wander[s] = sum(t["time_in_view_s"] for t in results["study3"]["wander"]["trials"])
    rules = ("nearest edge", "no backward exits")
    jobs = [(args.sweep, s, k, rule) for rule in rules for s in seeds for k in range(TRIALS)]
    with Pool(2) as pool:
        out = pool.map(trial, jobs)
    for rule in rules:
        ratios = []
        for s in seeds:
            shown = sum(t for r, seed, t in out if r == rule and seed == s)
            ratios.append(shown / wander[s])
            print(
                f"{rule:18s} seed {s:3d}: {shown:6.1f} s in view / wander {wander[s]:6.1f} s = {ratios[-1]:.2f}×"
            )
        geo = float(np.exp(np.mean(np.log(ratios))))
        print(f"{rule:18s} mean {np.mean(ratios):.2f}×, geometric mean {geo:.2f}× over {len(seeds)} seeds")


if __name__ == "__main__":
    main()

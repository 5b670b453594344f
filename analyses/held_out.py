"""Where the object can be seen: for each of the peers' held-out boxes (and 0.7.0's near-left box),
how many placements of the object clear of the robot put its blob in the box, the nearest such
blob to the box's centre, and the hand-written controller's time to it (study 2's bound, with
study 2's placements).

Run: python -m analyses.held_out [--seeds 0-1]

A box no placement reaches cannot be a goal: 0.7.0's (90, 190) needed the object inside the left
paddle; 0.7.1 moved it up its column to (90, 145), the lowest row with a placement whose blob is
within 3 px of the centre (the grid's 1 cm is about 6 px there).
"""

from __future__ import annotations

import argparse

import numpy as np

from expnet.core.params import Params
from expnet.sim.view import in_box, placement_blobs
from expnet.studies.bounds import bound
from expnet.studies.peers import HELD_OUT
from expnet.studies.setup import Budget
from expnet.sweep.run import parse_seeds

BOXES = (*HELD_OUT, (90.0, 190.0, 15.0))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", default="0-1")
    args = parser.parse_args()
    seeds = parse_seeds(args.seeds)
    xy = placement_blobs(np.arange(0.2, 1.2, 0.01), np.arange(-0.4, 0.4, 0.01))  # 1 cm apart
    print(f"{len(xy)} placements clear of the robot with a blob")
    print(
        "| box | placements in it | nearest to its centre (px) | "
        + " | ".join(f"bound, seed {s}" for s in seeds)
        + " |"
    )
    print("|---|---:|---:|" + "---:|" * len(seeds))
    for box in BOXES:
        x, y, half = box
        inside = int(np.sum(in_box(xy, box)))
        nearest = float(np.min(np.hypot(xy[:, 0] - x, xy[:, 1] - y)))
        cells = []
        for seed in seeds:
            b = bound(seed, "study2", Params(), Budget(), box=box)
            reached = sum(bool(r["reached"]) for r in b["runs"])
            cells.append(f"{reached}/{len(b['runs'])} in {b['mean_time_s']:.1f} s")
        print(
            f"| ({x:.0f}, {y:.0f}) ± {half:.0f} | {inside} | {nearest:.1f} | " + " | ".join(cells) + " |",
            flush=True,
        )


if __name__ == "__main__":
    main()

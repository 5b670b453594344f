"""Speed-up of the sweep with 2 Dask workers over 1, measured in one run.

Run: python bench/bench_sweep.py [--seeds 0-3] [--no-baseline]

The same quick seeds are swept twice into fresh folders, first on a LocalCluster of one worker
process, then of two (one thread each); the wall times and their ratio are printed. On a 2-core
machine the ideal is 2×; less means the cores were shared (or the seeds' lengths were uneven: the
last task runs alone).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from expnet.sweep.run import parse_seeds, sweep


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-3")
    ap.add_argument("--no-baseline", action="store_true")
    args = ap.parse_args()
    seeds = parse_seeds(args.seeds)
    times = {}
    with tempfile.TemporaryDirectory() as tmp:
        for workers in (1, 2):
            start = time.perf_counter()
            summary = sweep(
                seeds, Path(tmp) / f"w{workers}", quick=True, baseline=not args.no_baseline, workers=workers
            )
            times[workers] = time.perf_counter() - start
            assert not summary["failed"], summary["failed"]
            print(f"{workers} worker(s): {len(seeds)} quick seeds in {times[workers]:.1f} s", flush=True)
    print(f"speed-up of 2 workers over 1: {times[1] / times[2]:.2f}×")


if __name__ == "__main__":
    main()

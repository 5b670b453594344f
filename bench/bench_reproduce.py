"""Wall time of ``expnet reproduce`` as a newcomer runs it (the full protocol, clips and figures
included), with one worker and with two; and whether the results are the same.

Run: python bench/bench_reproduce.py [--seed 0] [--workers 1 2] [--quick]

Each run is a fresh process in a fresh folder. Code without ``--workers`` (before 0.6) is timed
once, as it runs: in one process. Under ``bench/side_by_side.py`` the rows of two versions line up.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def supports_workers() -> bool:
    done = subprocess.run(
        [sys.executable, "-m", "expnet.cli", "reproduce", "--help"],
        capture_output=True,
        text=True,
        check=True,
    )
    return "--workers" in done.stdout


def run(seed: int, quick: bool, workers: int | None, out: Path) -> float:
    command = [sys.executable, "-m", "expnet.cli", "reproduce", "--seed", str(seed), "--out", str(out)]
    if quick:
        command.append("--quick")
    if workers is not None:
        command += ["--workers", str(workers)]
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True)
    seconds = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed:\n{done.stderr[-2000:]}")
    return seconds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    counts: list[int | None] = list(args.workers) if supports_workers() else [None]
    results = {}
    mode = f"--seed {args.seed}{' --quick' if args.quick else ''}"
    with tempfile.TemporaryDirectory() as tmp:
        for n in counts:
            out = Path(tmp) / f"w{n}"
            seconds = run(args.seed, args.quick, n, out)
            document = json.loads((out / "results.json").read_text())
            document.pop("version")
            results[n] = document
            label = f"expnet reproduce {mode}, workers {1 if n is None else n} (s)"
            print(f"{label:<62} {seconds:>10.1f}")
    first = next(iter(results.values()))
    same = all(r == first for r in results.values())
    print(f"results.json the same for every worker count: {'yes' if same else 'NO'}")


if __name__ == "__main__":
    main()

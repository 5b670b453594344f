"""Run one bench script under two source trees, alternately, and print each row's figures side by
side with their ratio: the way to compare two versions on a shared, noisy machine.

Run: python bench/side_by_side.py --base /path/to/old/checkout [--rounds 2] -- bench/bench_sim.py --steps 2000

``--base`` is a checkout of the other version (e.g. ``git worktree add ../v0.5 663f008``, 0.5.0's last commit; the repository has no tags); this tree is
the one the script lies in. Each round runs the script once per tree, in alternating order, with
``PYTHONPATH`` set to the tree; rows are the output lines ending in a number (the last number is
compared: frames/s, or seconds), and each tree's figure is the median over the rounds.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent
ROW = re.compile(r"^(?P<label>\S.*?)\s{2,}(?:[-\d.,]+\s+)*(?P<value>[-\d.,]+)%?\s*$")


def rows(output: str) -> dict[str, float]:
    found = {}
    for line in output.splitlines():
        match = ROW.match(line.rstrip())
        if match:
            try:
                found[match["label"].strip()] = float(match["value"].replace(",", ""))
            except ValueError:
                continue
    return found


def run(tree: Path, command: list[str]) -> dict[str, float]:
    """The script's rows under ``tree``: run from a folder holding the bench scripts alone (a
    script may import its siblings, as ``bench_plan`` imports ``bench_core``), so that neither the
    working folder nor the script's own folder puts another tree's package first on ``sys.path``."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    script, *rest = command
    with tempfile.TemporaryDirectory() as empty:
        for sibling in (HERE / script).parent.glob("*.py"):
            shutil.copy(sibling, Path(empty) / sibling.name)
        copy = Path(empty) / Path(script).name
        done = subprocess.run(
            [sys.executable, str(copy), *rest], env=env, capture_output=True, text=True, cwd=empty
        )
    if done.returncode != 0:
        raise SystemExit(f"{tree}: {' '.join(command)} failed:\n{done.stderr[-2000:]}")
    return rows(done.stdout)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", type=Path, required=True, help="a checkout of the version to compare with")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("command", nargs=argparse.REMAINDER, help="the bench script and its arguments, after --")
    args = ap.parse_args()
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command:
        raise SystemExit("give the bench script to run after --")
    trees = {"base": args.base.resolve(), "this": HERE}
    seen: dict[str, dict[str, list[float]]] = {name: {} for name in trees}
    for k in range(args.rounds):
        order = list(trees) if k % 2 == 0 else list(reversed(trees))
        for name in order:
            print(f"round {k + 1}: {name} ({trees[name]})", file=sys.stderr)
            for label, value in run(trees[name], command).items():
                seen[name].setdefault(label, []).append(value)
    print(f"{'row':<62} {'base':>10} {'this':>10} {'this/base':>10}")
    labels = list(dict.fromkeys([*seen["base"], *seen["this"]]))
    for label in labels:  # a row only one version prints is shown with a dash for the other
        base, this = (statistics.median(seen[n][label]) if label in seen[n] else None for n in trees)
        ratio = f"{this / base:>10.2f}" if base and this is not None else f"{'':>10}"
        shown = [f"{v:>10.3f}" if v is not None else f"{'—':>10}" for v in (base, this)]
        print(f"{label:<62} {shown[0]} {shown[1]} {ratio}")


if __name__ == "__main__":
    main()

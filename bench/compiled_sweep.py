"""The compiled Gauss–Seidel sweep against SuperLU's, on the two-object study's networks.

Run: OPENBLAS_NUM_THREADS=1 python bench/compiled_sweep.py CHECKPOINT plans [--repeats 15]
     OPENBLAS_NUM_THREADS=1 python bench/compiled_sweep.py CHECKPOINT replay PART [--superlu]

CHECKPOINT is a two-object study's ``checkpoint.json`` (its learning part done). ``plans`` plans the
learned network to each goal, the two preconditioners alternated in one process
(``solvers.COMPILED`` switched), and prints each goal's median times, their ratio, how far T and
P(goal) differ and whether the best actions are the same. ``replay`` runs a finished part again
(``red-touched-pregrounded``, ``blue-alone-fresh``, ...) with today's code, the compiled sweep (or
SuperLU's with ``--superlu``), and says whether its runs and diagnostics are the checkpoint's.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from statistics import median
from typing import Any

import numpy as np

import expnet
from expnet.core import solvers
from expnet.core.params import Params
from expnet.io.network_file import network_from_dict
from expnet.studies import two_objects
from expnet.studies.setup import Budget, Setup


def plans(state: dict[str, Any], repeats: int) -> None:
    p = Params.from_dict(state["params"])
    net = network_from_dict(state["parts"]["learning"]["network"])
    goals = [("haptic", two_objects.learning_task().goal)]
    goals += [(t.name, t.goal) for t in two_objects.transfer_tasks(p)]
    print(f"{net.n_experiences} experiences, {net.n_links} links")
    times: dict[tuple[bool, str], list[float]] = {}
    last: dict[tuple[bool, str], Any] = {}
    for _ in range(repeats):
        for compiled in (False, True):
            solvers.COMPILED = compiled
            for name, goal in goals:
                start = time.perf_counter()
                last[compiled, name] = expnet.plan(net, goal)
                times.setdefault((compiled, name), []).append(time.perf_counter() - start)
    for name, _ in goals:
        superlu, compiled = median(times[False, name]), median(times[True, name])
        a, b = last[False, name], last[True, name]
        finite = np.isfinite(a.time)
        dt = float(np.abs(a.time[finite] - b.time[finite]).max()) if finite.any() else 0.0
        dp = float(np.abs(a.probability - b.probability).max())
        print(
            f"{name:22s} SuperLU {1e3 * superlu:7.2f} ms, compiled {1e3 * compiled:7.2f} ms, "
            f"ratio {compiled / superlu:.2f}; T within {dt:.1e}, P within {dp:.1e}, "
            f"same actions: {np.array_equal(a.best_link, b.best_link)}"
        )


def replay(state: dict[str, Any], part: str, superlu: bool) -> None:
    solvers.COMPILED = not superlu
    p = Params.from_dict(state["params"])
    task = {t.name: t for t in two_objects.transfer_tasks(p)}[part.rsplit("-", 1)[0]]
    learned = state["parts"]["learning"]["network"]
    net = network_from_dict(learned) if part.endswith("-pregrounded") else two_objects.empty_network(p)
    setup = Setup(
        state["seed"], f"two-objects-{part}", p, scene=two_objects.SCENE, vision=two_objects.vision(p)
    )
    start = time.perf_counter()
    out = two_objects.run_goal(setup, net, task, Budget.from_dict(state["budget"]), None)
    old = state["parts"][part]
    print(f"{part}, {'SuperLU' if superlu else 'compiled'} sweep, {time.perf_counter() - start:.0f} s")
    print(f"runs the same: {out['runs'] == old['runs']} ({len(out['runs'])} runs)")
    for key, value in out["diagnostics"].items():
        if value != old["diagnostics"].get(key):
            print(f"diagnostics differ in {key}: {value} here, {old['diagnostics'].get(key)} there")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("checkpoint", type=Path)
    sub = ap.add_subparsers(dest="mode", required=True)
    sub.add_parser("plans").add_argument("--repeats", type=int, default=15)
    r = sub.add_parser("replay")
    r.add_argument("part")
    r.add_argument("--superlu", action="store_true")
    args = ap.parse_args()
    state = json.loads(args.checkpoint.read_text())
    if args.mode == "plans":
        plans(state, args.repeats)
    else:
        replay(state, args.part, args.superlu)


if __name__ == "__main__":
    main()

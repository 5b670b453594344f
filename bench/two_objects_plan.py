"""The plan's time per decision with one object against two: the networks learned on the gripper goal
(study 1's, and the two-object study's learning part), each planned to its goals.

Run: OPENBLAS_NUM_THREADS=1 python bench/two_objects_plan.py [--seed 0] [--runs 20] [--repeats 7]
         [--checkpoint sweep/seed-002/two-objects/checkpoint.json]

Grows both networks as the studies do (same seed, same budget; the two-object one, about an hour
of one core, is taken instead from a sweep's checkpoint once its learning part is done), then
times ``expnet.plan`` on each (the full plan a decision makes when nothing is cached), ``repeats``
times per goal, and prints the networks' sizes and the median and fastest times. One process, the
networks alternated.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from statistics import median

import expnet
from expnet.core.params import Params
from expnet.io.network_file import network_from_dict
from expnet.studies import two_objects
from expnet.studies.engine import Call
from expnet.studies.setup import Budget, Setup
from expnet.studies.study1 import run_study1


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--checkpoint", type=Path, help="take the two-object network from this checkpoint")
    args = ap.parse_args()
    p, budget = Params(), Budget(runs=args.runs)
    t0 = time.perf_counter()
    task = two_objects.learning_task()
    if args.checkpoint:
        state = json.loads(args.checkpoint.read_text())
        seed = state["seed"]
        two = network_from_dict(state["parts"]["learning"]["network"])
    else:
        seed = args.seed
        two = two_objects.empty_network(p)
        setup = Setup(seed, "two-objects-learn", p, scene=two_objects.SCENE, vision=two_objects.vision(p))
        two_objects.run_goal(setup, two, task, budget, None)
    _, one, _ = run_study1(Call(seed, p, budget))
    print(f"grew the networks in {time.perf_counter() - t0:.0f} s (seed {seed}, {args.runs} runs)")
    cases = [("one object", one, expnet.goal(haptic=True), "haptic")]
    cases += [("two objects", two, task.goal, "haptic")]
    cases += [("two objects", two, t.goal, t.name) for t in two_objects.transfer_tasks(p)]
    times: dict[int, list[float]] = {k: [] for k in range(len(cases))}
    for _ in range(args.repeats):
        for k, (_, net, goal, _) in enumerate(cases):
            start = time.perf_counter()
            expnet.plan(net, goal)
            times[k].append(time.perf_counter() - start)
    for k, (label, net, _, name) in enumerate(cases):
        print(
            f"{label:12s} {net.n_experiences:5d} experiences {net.n_links:6d} links  goal {name:22s} "
            f"plan median {1e3 * median(times[k]):7.2f} ms, fastest {1e3 * min(times[k]):7.2f} ms"
        )


if __name__ == "__main__":
    main()

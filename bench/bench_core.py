"""Per-frame ``observe`` and ``plan`` on networks of 50, 1,000 and 100,000 experiences.

Run: python bench/bench_core.py [--sizes 50 1000 100000] [--plan-up-to 100000] [--files] [--memory]

``plan ms`` is a full solve from scratch (``expnet.plan``); ``re-plan ms`` is ``Planner(net, goal).plan()`` after
one frame's change, updated from the plan kept on the network (``expnet/core/replan.py``): a new link
out of a random experience, or a consolidation of one of its links through ``observe``, 30 of each,
as median / 90th percentile / max.

Recognition goes through the grid index in a flag group of ``INDEX_FROM`` (2,048) experiences or
more, and scans smaller groups (``expnet/core/network.py``).

Networks are laid out like the Pioneer's: detected experiences on a grid in image space (one
recognition radius apart), each with about four outgoing links (Table 3's actions) to neighbours, and a
row of haptic goal experiences at the bottom centre. ``observe`` is timed on a frame recognised as an
existing experience and on one that moves to a neighbour (grounding a link).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import expnet
from expnet import ExperienceNetwork, goal
from expnet.synthetic.grid import grid_network


def per_call(fn, min_time: float = 0.5) -> float:
    fn()
    calls, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < min_time:
        fn()
        calls += 1
    return elapsed / calls


def measure(
    n: int, rng: np.random.Generator, plan_too: bool = True
) -> tuple[int, int, float, float, float, int, str, str]:
    """(experiences, links, observe-same µs, observe-move µs, plan ms, plan steps, re-plan ms after
    a new link, after a consolidation) for one size (plan NaN and steps 0 when ``plan_too`` is false)."""
    net = grid_network(n, rng)
    target = goal(haptic=True)
    f, g = net.features(n // 2), net.features(n // 2 + 1)
    here = {"detected": True, "x": f["x"] + 1.0, "y": f["y"], "haptic": False}
    there = {"detected": True, "x": g["x"], "y": g["y"], "haptic": False}
    same = per_call(lambda: net.observe(here, (0.0, 5.0)))
    # alternate between two neighbours: every frame changes experience and grounds a link
    moving = per_call(lambda: net.observe(there if net.current == n // 2 else here, (0.0, 5.0)))
    if not plan_too:
        return n, net.n_links, same * 1e6, moving * 1e6, float("nan"), 0, "", ""
    t0 = time.perf_counter()
    plan = expnet.plan(net, target)
    first = time.perf_counter() - t0
    if first < 2.0:
        planning = per_call(lambda: expnet.plan(net, target), min_time=1.0)
    else:  # slow: the better of two (the first in a process also pays for touching fresh memory)
        t0 = time.perf_counter()
        expnet.plan(net, target)
        planning = min(first, time.perf_counter() - t0)
        print(f"({n} experiences: plans of {first:.1f} s and {time.perf_counter() - t0:.1f} s)", flush=True)
    links = net.n_links
    new_link, consolidated = replans(net, target, rng)
    return n, links, same * 1e6, moving * 1e6, planning * 1e3, plan.sweeps, new_link, consolidated


def replans(
    net: ExperienceNetwork, target: expnet.Goal, rng: np.random.Generator, k: int = 30
) -> tuple[str, str]:
    """A kept plan (``Planner``) after one change, ``k`` times for each kind: 'median / p90 / max'
    ms, checked against a plan from scratch at the end."""
    planner = expnet.Planner(net, target)
    planner.plan()  # the first is a full solve; the planner keeps it
    actions = net.params.actions
    net.add_link(0, 1, actions[0], 10.0, 1)
    planner.plan()  # one update untimed: the first pays for numpy's first calls
    out = []
    for kind in ("link", "consolidate"):
        times = []
        for _ in range(k):
            i = int(rng.integers(net.n_experiences))
            if kind == "link":
                j = int(rng.integers(net.n_experiences))
                net.add_link(i, j, actions[int(rng.integers(4))], float(rng.integers(3, 20)), 1)
            else:
                a = net.arrays()
                links = np.flatnonzero(a["source"] == i)
                if links.size == 0:
                    continue
                link = net.link(int(links[rng.integers(links.size)]))
                net.break_chain()
                net.observe(dict(net.features(i)), (0.0, 0.0))
                net.observe(dict(net.features(link.target)), link.motor)
            t0 = time.perf_counter()
            planner.plan()
            times.append((time.perf_counter() - t0) * 1e3)
        q = np.percentile(times, [50, 90, 100])
        out.append(f"{q[0]:.2f} / {q[1]:.2f} / {q[2]:.1f}")
    kept, cold = planner.plan(), expnet.plan(net, target)
    finite = np.isfinite(cold.time)
    error = float(np.max(np.abs(kept.time[finite] - cold.time[finite]), initial=0.0))
    assert error < 1e-6, f"the updated plan is {error} frames from the plan from scratch"
    return out[0], out[1]


def memory(n: int, rng: np.random.Generator) -> tuple[float, float, float]:
    """Bytes per experience (with its links) held by a network loaded from a .npz file, after its
    first frames built the recognition grid and the link chains; the same for the plan kept by
    a ``Planner`` (its arrays and Eq. 6's pairs); and the arrays alone."""
    import gc
    import tempfile
    import tracemalloc
    from pathlib import Path

    from expnet.io.network_file import load, save

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "net.npz"
        save(grid_network(n, rng), path)
        gc.collect()
        tracemalloc.start()
        net = load(path)
    i = n // 2
    a = net.arrays()
    k = int(np.flatnonzero((a["source"] == i) & (a["target"] != i))[0])
    link, links = net.link(k), net.n_links
    net.observe(dict(net.features(i)), (0.0, 0.0))  # recognised through the grid
    net.observe(dict(net.features(link.target)), link.motor)  # consolidates link k: the chains
    assert net.n_links == links  # nothing appended: the arrays keep the exact size of the load
    gc.collect()
    held = tracemalloc.get_traced_memory()[0]
    planner = expnet.Planner(net, goal(haptic=True))
    planner.plan()
    gc.collect()
    planned = tracemalloc.get_traced_memory()[0] - held
    tracemalloc.stop()
    arrays = sum(a.nbytes for a in net.arrays().values())
    return held / n, planned / n, arrays / n


def files(n: int, rng: np.random.Generator) -> tuple[float, float, float]:
    """(save s, load s, bytes in memory per experience with its links) for the .npz format."""
    import tempfile
    from pathlib import Path

    from expnet.io.network_file import load, save

    net = grid_network(n, rng)
    held = sum(a.nbytes for a in net.arrays().values())
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "net.npz"
        t0 = time.perf_counter()
        save(net, path)
        t1 = time.perf_counter()
        back = load(path)
        t2 = time.perf_counter()
    assert back.n_links == net.n_links
    return t1 - t0, t2 - t1, held / n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[50, 1000, 100_000])
    ap.add_argument(
        "--plan-up-to", type=int, default=100_000, help="plan only networks this large or smaller"
    )
    ap.add_argument("--files", action="store_true", help="also time .npz save and load, and the arrays' size")
    ap.add_argument("--memory", action="store_true", help="also measure the bytes held per experience")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    head = ("experiences", "links", "observe same µs", "observe move µs", "plan ms", "plan steps")
    print(
        " ".join(f"{h:>15}" for h in head), f"{'re-plan ms, new link':>24} {'re-plan ms, consolidation':>26}"
    )
    for n in args.sizes:
        *row, new_link, consolidated = measure(n, rng, plan_too=n <= args.plan_up_to)
        cells = " ".join(f"{v:>15.1f}" if isinstance(v, float) else f"{v:>15}" for v in row)
        print(cells, f"{new_link:>24} {consolidated:>26}", flush=True)
    if args.files:
        print(f"\n{'experiences':>15} {'npz save s':>15} {'npz load s':>15} {'arrays B/exp':>15}")
        for n in args.sizes:
            saved, loaded, per = files(n, rng)
            print(f"{n:>15} {saved:>15.2f} {loaded:>15.2f} {per:>15.0f}", flush=True)
    if args.memory:
        print(f"\n{'experiences':>15} {'network B/exp':>15} {'kept plan B/exp':>16} {'arrays B/exp':>15}")
        for n in args.sizes:
            held, planned, per = memory(n, rng)
            print(f"{n:>15} {held:>15.0f} {planned:>16.0f} {per:>15.0f}", flush=True)


if __name__ == "__main__":
    main()

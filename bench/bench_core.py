"""Per-frame ``observe`` and ``plan`` on networks of 50, 1,000 and 100,000 experiences.

Run: python bench/bench_core.py [--sizes 50 1000 100000] [--plan-up-to 100000] [--files]

Recognition goes through the grid index in a flag group of ``INDEX_FROM`` (2,048) experiences or
more, and scans smaller groups (``expnet/core/network.py``).

Networks are laid out like the Pioneer's: detected experiences on a grid in image space (one
recognition radius apart), each with about four outgoing links (Table 3's actions) to neighbours, and a
row of haptic goal experiences at the bottom centre. ``observe`` is timed on a frame recognised as an
existing experience and on one that moves to a neighbour (grounding a link).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

import expnet
from expnet import ExperienceNetwork, Params, goal, recognition_radius


def grid_network(n: int, rng: np.random.Generator) -> ExperienceNetwork:
    p = Params()
    net = ExperienceNetwork.pioneer(p)
    step = recognition_radius(p.position_variance, p.experience_prior, p.experience_threshold) * 1.5
    side = math.ceil(math.sqrt(n))
    for i in range(n):
        r, c = divmod(i, side)
        net.add_experience({"detected": True, "x": c * step, "y": r * step, "haptic": r == 0 and c < 2})
    actions = p.actions
    for i in range(n):
        r, c = divmod(i, side)
        for (dr, dc), a in zip(((-1, 0), (1, 0), (0, -1), (0, 1)), actions, strict=True):
            j = (r + dr) * side + (c + dc)
            if r + dr >= 0 and 0 <= c + dc < side and j < n:
                motor = (a[0] + rng.normal(0, 5), a[1] + rng.normal(0, 0.2))
                net.add_link(i, j, motor, float(rng.integers(3, 20)), int(rng.integers(1, 6)))
            if rng.random() < 0.2 and j < n and j >= 0 and j != i:  # a noisy second outcome
                net.add_link(i, max(0, min(n - 1, j + 1)) if j + 1 != i else j, a, 10.0, 1)
    return net


def per_call(fn, min_time: float = 0.5) -> float:
    fn()
    calls, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < min_time:
        fn()
        calls += 1
    return elapsed / calls


def measure(
    n: int, rng: np.random.Generator, plan_too: bool = True
) -> tuple[int, int, float, float, float, int]:
    """(experiences, links, observe-same µs, observe-move µs, plan ms, plan steps) for one size
    (plan NaN and steps 0 when ``plan_too`` is false)."""
    net = grid_network(n, rng)
    target = goal(haptic=True)
    f, g = net.features(n // 2), net.features(n // 2 + 1)
    here = {"detected": True, "x": f["x"] + 1.0, "y": f["y"], "haptic": False}
    there = {"detected": True, "x": g["x"], "y": g["y"], "haptic": False}
    same = per_call(lambda: net.observe(here, (0.0, 5.0)))
    # alternate between two neighbours: every frame changes experience and grounds a link
    moving = per_call(lambda: net.observe(there if net.current == n // 2 else here, (0.0, 5.0)))
    if not plan_too:
        return n, net.n_links, same * 1e6, moving * 1e6, float("nan"), 0
    t0 = time.perf_counter()
    plan = expnet.plan(net, target)
    first = time.perf_counter() - t0
    planning = per_call(lambda: expnet.plan(net, target), min_time=1.0) if first < 2.0 else first
    return n, net.n_links, same * 1e6, moving * 1e6, planning * 1e3, plan.sweeps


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
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    head = ("experiences", "links", "observe same µs", "observe move µs", "plan ms", "plan steps")
    print(" ".join(f"{h:>15}" for h in head))
    for n in args.sizes:
        row = measure(n, rng, plan_too=n <= args.plan_up_to)
        print(" ".join(f"{v:>15.1f}" if isinstance(v, float) else f"{v:>15}" for v in row), flush=True)
    if args.files:
        print(f"\n{'experiences':>15} {'npz save s':>15} {'npz load s':>15} {'arrays B/exp':>15}")
        for n in args.sizes:
            saved, loaded, per = files(n, rng)
            print(f"{n:>15} {saved:>15.2f} {loaded:>15.2f} {per:>15.0f}", flush=True)


if __name__ == "__main__":
    main()

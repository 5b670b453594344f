"""Eq. 1–8 as the paper writes them: plain loops over experiences and links, slow and literal.

Nothing in expnet runs these; they are what the fast paths are held to. The property tests
(``tests/core/test_reference.py``) build random networks and check that the network's grid
recognition, the dense, sparse and compiled plans and the incremental re-plan give what these
give. Where the paper leaves a choice open, these take expnet's default reading (``Params``):
an outcome with no path to a goal costs F in Eq. 5; Eq. 6 keeps ``unseen_outcomes`` traversals for
outcomes not seen yet, which Eq. 8 counts as a failure for the first step only. docs/reading.md
links each equation to its function here and to the one that runs.

A link is ``(source, target, motor, time, count)``: time in frames, motor (v, w).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

Link = tuple[int, int, Sequence[float], float, int]
NEGLIGIBLE = 1e-9  # an outcome less likely than this is no way to a goal in Eq. 8 (planning.NEGLIGIBLE)


def similarity(a: Sequence[float], b: Sequence[float], variances: Sequence[float]) -> float:
    """Π_g exp(−(a_g − b_g)² / σ²_g): Eq. 1 without its prior, and Eq. 3, P(l_i = l_j)."""
    return math.prod(math.exp(-((x - y) ** 2) / v) for x, y, v in zip(a, b, variances, strict=True))


def recognise(
    flags: Sequence[bool],
    values: Sequence[float],
    experiences: Sequence[tuple[Sequence[bool], Sequence[float]]],
    variances: Sequence[float],
    prior: float,
    threshold: float,
) -> int | None:
    """Eq. 1 with a uniform prior: P(e_i = e_j) = prior · Π_g exp(−(g_i − g_j)² / σ²_g) over the
    experiences with the same flags, comparing the elements both have (NaN: gated off); the best
    (the first on ties), if its score reaches E_t (``threshold``)."""
    best, score = None, -1.0
    for j, (f, e) in enumerate(experiences):
        if tuple(f) != tuple(flags):
            continue
        kept = [(s, x, v) for s, x, v in zip(values, e, variances, strict=True) if not math.isnan(s)]
        p = prior * similarity([s for s, _, _ in kept], [x for _, x, _ in kept], [v for _, _, v in kept])
        if p > score:
            best, score = j, p
    return best if best is not None and score >= threshold else None


def running_mean(mean: float, count: int, value: float) -> float:
    """Eq. 2 and Eq. 4: the mean of ``count`` values with ``value`` added as the next."""
    return mean + (value - mean) / (count + 1)


def outcomes(
    i: int, action: Sequence[float], links: Sequence[Link], variances: Sequence[float]
) -> dict[int, float]:
    """Eq. 6: P_l(a) = P(a | l) P(l) / Σ_k P(a | k) P(k) over the links l leaving i, with
    P(a | l) Eq. 3 and P(l) = n_l / Σ n_k; by link id."""
    w = {k: similarity(action, link[2], variances) * link[4] for k, link in enumerate(links) if link[0] == i}
    total = sum(w.values())
    return {k: x / total for k, x in w.items()}


def unseen_share(i: int, action: Sequence[float], links: Sequence[Link], variances: Sequence[float],
                 unseen: float) -> float:  # fmt: skip
    """The share of action ``a`` at i that Eq. 6 keeps for outcomes not seen yet: ``unseen``
    traversals against Σ_l P(a | l) n_l."""
    seen = sum(similarity(action, link[2], variances) * link[4] for link in links if link[0] == i)
    return unseen / (seen + unseen) if unseen > 0 else 0.0


def reaches(n: int, links: Sequence[Link], goal: Sequence[bool]) -> list[bool]:
    """The experiences with a chain of links to a goal (the goals among them)."""
    reach = list(goal)
    changed = True
    while changed:
        changed = False
        for src, dst, *_ in links:
            if reach[dst] and not reach[src]:
                reach[src] = changed = True
    return reach


def plan(
    n: int, links: Sequence[Link], goal: Sequence[bool], variances: Sequence[float], failure: float,
    unseen: float = 0.0, tolerance: float = 1e-9, policy: Sequence[int] | None = None,
) -> tuple[list[float], list[float], list[int], dict[int, float]]:  # fmt: skip
    """Eq. 5, 7 and 8 by value iteration: T_i = min_a Σ_l P_l(a) (t_l + T_dst(l)), an outcome
    with no path to a goal costing F (``failure``) in place of T_dst; a*_i the argmin (the
    lowest link id on ties); P(goal | i) = Σ_l P_l(a*_i) P(goal | dst(l)) over the outcomes seen,
    from each outcome on, and for the first step times (1 − the unseen share of a*_i). Goals: T = 0,
    P = 1; no path: T = ∞, P = 0. Returns (T, P, a* as a link id or −1, and Q(a) of every action
    link). ``policy``: P under these actions instead (another plan's a*, which may break a tie
    between equally quick actions otherwise)."""
    reach = reaches(n, links, goal)
    plannable = [reach[i] and not goal[i] for i in range(n)]
    actions = {i: [k for k, link in enumerate(links) if link[0] == i] for i in range(n) if plannable[i]}
    P_of = {k: outcomes(links[k][0], links[k][2], links, variances) for ks in actions.values() for k in ks}

    def q(k: int, T: list[float]) -> float:
        return sum(
            p * (links[l][3] + (T[links[l][1]] if reach[links[l][1]] else failure))
            for l, p in P_of[k].items()
        )

    T = [0.0 if reach[i] else math.inf for i in range(n)]
    while True:
        new = [min(q(k, T) for k in actions[i]) if plannable[i] else T[i] for i in range(n)]
        done = all(
            abs(a - b) <= tolerance * max(1.0, abs(a)) for a, b in zip(new, T, strict=True) if a < math.inf
        )
        T = new
        if done:
            break
    best = [min(actions[i], key=lambda k: (q(k, T), k)) if plannable[i] else -1 for i in range(n)]
    if policy is not None:
        best = [int(k) if plannable[i] else -1 for i, k in enumerate(policy)]
    P = [1.0 if goal[i] else 0.0 for i in range(n)]
    while True:
        new = [
            sum(p * P[links[l][1]] for l, p in P_of[best[i]].items() if p > NEGLIGIBLE)
            if plannable[i]
            else P[i]
            for i in range(n)
        ]
        done = max((abs(a - b) for a, b in zip(new, P, strict=True)), default=0.0) <= 1e-13
        P = new
        if done:
            break
    first = [
        (1.0 - unseen_share(i, links[best[i]][2], links, variances, unseen))
        * sum(p * P[links[l][1]] for l, p in P_of[best[i]].items())
        if plannable[i] else P[i]
        for i in range(n)
    ]  # fmt: skip
    return T, first, best, {k: q(k, T) for ks in actions.values() for k in ks}

"""Planning over experiences: expected time to goal and P(goal) (Eq. 5–8).

A goal (``expnet.core.goals``) is a predicate over an experience's features. For every experience i with outgoing links L_i, each
link's motor is a candidate action a. Eq. 6 gives the probability of each outcome link l given a:

    P_l(a) = P(a | l) P(l) / Σ_{k ∈ L_i} P(a | k) P(k),   P(l) = n_l / Σ_{k ∈ L_i} n_k,   P(a | l) = Eq. 3,

Eq. 5 the expected time Q_i(a) = Σ_l P_l(a) (t_l + T_dst(l)), T_i = min_a Q_i(a), and Eq. 7 the best
action a*_i = argmin_a Q_i(a). Eq. 8: P(goal | i) = Σ_l P_l(a*_i) P(goal | dst(l)). Both are iterated to a
fixed point. Goal experiences have T = 0 and P = 1. Experiences with no chain of links to a goal have
T = ∞ and P = 0; inside Q such an outcome costs the failure time F (``Params.failure_time``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from expnet.core import solvers
from expnet.core.goals import Goal, GoalLike, as_goal
from expnet.core.outcomes import Outcomes
from expnet.core.params import Params

if TYPE_CHECKING:
    from expnet.core.network import ExperienceNetwork


@dataclass(frozen=True)
class Plan:
    """Time to goal, P(goal) and the best action for every experience of one network snapshot.

    Experiences added to the network after the plan was made are unknown to it: their time is ∞,
    their probability 0 and their best action ``None``.
    """

    goal: Goal
    is_goal: NDArray[np.bool_]
    time: NDArray[np.float64]
    probability: NDArray[np.float64]
    best_link: NDArray[np.int64]
    best_motor: NDArray[np.float64]
    """a*_i's motor for every experience (N, M); NaN where there is none."""
    sweeps: int

    def _index(self, i: int) -> int | None:
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)) or i < 0:
            raise IndexError(f"an experience id must be a non-negative integer, got {i!r}")
        return int(i) if i < len(self.time) else None

    def time_to_goal(self, i: int) -> float:
        """T_i in frames (Eq. 5); ``math.inf`` where no chain of links reaches the goal."""
        k = self._index(i)
        return math.inf if k is None else float(self.time[k])

    def p_goal(self, i: int) -> float:
        """P(goal | e_i) (Eq. 8)."""
        k = self._index(i)
        return 0.0 if k is None else float(self.probability[k])

    def best_link_id(self, i: int) -> int | None:
        """The id of the link whose motor is a*_i (Eq. 7), or ``None`` at goals and dead ends."""
        k = self._index(i)
        if k is None or self.best_link[k] < 0:
            return None
        return int(self.best_link[k])

    def best_action(self, i: int) -> tuple[float, ...] | None:
        """a*_i's motor, or ``None`` at goals and where the goal is unreachable."""
        k = self._index(i)
        if k is None or self.best_link[k] < 0:
            return None
        return tuple(float(m) for m in self.best_motor[k])


def hops_to_goal(
    n: int, source: NDArray[np.int64], target: NDArray[np.int64], goal: NDArray[np.bool_]
) -> NDArray[np.int64]:
    """The fewest links from each experience to a goal experience (0 at goals, −1 if none).

    A breadth-first search backwards from the goals: level by level in numpy on small networks,
    SciPy's ``csgraph`` (one pass in C) from ``SPARSE_FROM`` experiences when SciPy is there.
    """
    if n >= solvers.SPARSE_FROM and solvers.SPARSE and solvers.sparse_available() and goal.any():
        import scipy.sparse as sparse
        from scipy.sparse.csgraph import dijkstra

        backwards = sparse.csr_matrix((np.ones(len(source)), (target, source)), shape=(n, n))
        d = dijkstra(backwards, indices=np.flatnonzero(goal), unweighted=True, min_only=True)
        return np.where(np.isfinite(d), d, -1).astype(np.int64)
    hops = np.where(goal, 0, -1)
    frontier = goal.copy()
    level = 0
    while frontier.any():
        level += 1
        found = np.zeros(n, dtype=bool)
        found[source[frontier[target]]] = True
        frontier = found & (hops < 0)
        hops[frontier] = level
    return hops


def plan(network: ExperienceNetwork, target: GoalLike, previous: Plan | None = None) -> Plan:
    """Plan to ``target`` over the whole network (Eq. 5–8).

    ``previous``, an earlier plan to the same goal over this network before it changed, warm-starts
    policy iteration on networks beyond ``DENSE_LIMIT`` (its best actions are the first policy,
    where they still descend properly), so a re-plan after a few changes takes one or two policy
    evaluations instead of several. The result is the same fixed point (up to ties between equally
    good actions); on networks up to ``DENSE_LIMIT`` ``previous`` is not used, so small plans do
    not depend on their history.

    Notes:
        Policy iteration: each greedy policy is evaluated exactly by a linear solve, dense up to
        ``DENSE_LIMIT`` plannable experiences and sparse (SciPy) beyond, until the policy is stable,
        so T and P are the exact fixed points of Eq. 5 and Eq. 8. Without SciPy (or with ``SPARSE``
        off) networks beyond ``DENSE_LIMIT`` use value iteration from T = 0 instead: Jacobi sweeps
        over all Σ_i |L_i|² action–outcome pairs until no T changes by more than
        ``params.plan_tolerance`` frames. Memory is O(Σ_i |L_i|²).

    Examples:
        >>> from expnet import ExperienceNetwork, goal
        >>> net = ExperienceNetwork.pioneer()
        >>> for y in (20.0, 80.0, 140.0, 200.0):
        ...     _ = net.observe({"detected": True, "x": 160.0, "y": y, "haptic": y > 150}, (100.0, 0.0))
        >>> route = plan(net, goal(haptic=True))
        >>> route.best_action(0), route.time.tolist()  # forward; 3, 2, 1 and 0 frames to the beam
        ((100.0, 0.0), [3.0, 2.0, 1.0, 0.0])
    """
    return solve(network, as_goal(target), previous)[0]


def solve(
    network: ExperienceNetwork, g: Goal, previous: Plan | None = None
) -> tuple[Plan, Outcomes | None, NDArray[np.bool_], NDArray[np.float64]]:
    """``plan``, with what it was computed from: Eq. 6's pairs (``None`` when nothing is
    plannable), which experiences reach the goal, and Eq. 8's P(goal) before the first step's
    unseen share (the plan's own where ``p_goal_unseen`` is not ``"first step"``); ``expnet.core.replan``
    keeps them."""
    p = network.params
    n = network.n_experiences
    is_goal = goal_experiences(network, g)
    a = network.arrays()
    hops = hops_to_goal(n, a["source"], a["target"], is_goal)
    reach = hops >= 0
    plannable = reach & ~is_goal
    T = np.where(reach, 0.0, math.inf)
    if not plannable.any():
        best = np.full(n, -1, dtype=np.int64)
        return (
            Plan(g, is_goal, T, is_goal.astype(np.float64), best, best_motors(a["motor"], best), 0),
            None,
            reach,
            is_goal.astype(np.float64),
        )

    out = Outcomes(
        network, reach, p.failure_time, p.unseen_outcomes, p.unseen_share == "good-turing", p.unseen_in_time
    )
    exact = int(plannable.sum()) <= solvers.DENSE_LIMIT or (solvers.SPARSE and solvers.sparse_available())
    if exact:
        descending = first = _descending(out, hops)
        large = int(plannable.sum()) > solvers.DENSE_LIMIT
        if large and not p.unseen_in_time and solvers.SPARSE and solvers.sparse_available():
            first = _quickest(out, is_goal)  # nothing leaks: a start near the fixed point saves steps
        if previous is not None and large and previous.goal is g:
            first = _warm_start(out, first, previous.best_link, plannable, reach)
        best, T, sweeps, exact = _policy_iteration(
            out, first, T, plannable, p, fallback=descending, hops=hops
        )
    else:
        T, sweeps = _value_iteration(out, T, plannable, p.plan_tolerance, p.plan_max_sweeps)
        best = out.greedy(out.q(T), plannable)

    # Eq. 8 under a*: P(goal | i) = Σ_l P_l(a*_i) P(goal | dst(l)); P = 1 at goals.
    to_goal = is_goal[out.dst_l].astype(np.float64)
    paper = p.p_goal_unseen != "every step"
    probability: NDArray[np.float64] | None
    if paper:  # only experiences from which a* can reach a goal have P > 0: the rest would be singular
        plannable_p = plannable & _reach_under(out, best, is_goal)
        if not plannable_p.any():
            probability = np.zeros(n)
        else:
            probability = out.evaluate(best, plannable_p, to_goal, paper=True, order=T) if exact else None
    else:
        probability = out.evaluate(best, plannable, to_goal, order=T) if exact else None
    if probability is None:
        probability = _iterate_probability(out, best, plannable, is_goal, p.plan_max_sweeps, paper)
    probability = np.where(is_goal, 1.0, np.where(plannable, probability, 0.0))
    seen = np.clip(probability, 0.0, 1.0)
    if p.p_goal_unseen == "first step":
        probability = np.where(plannable, _first_step(out, best, probability), probability)
    T = np.where(plannable, out.q(T)[np.maximum(best, 0)], T)
    result = Plan(g, is_goal, T, np.clip(probability, 0.0, 1.0), best, best_motors(a["motor"], best), sweeps)
    return result, out, reach, seen


def goal_experiences(network: ExperienceNetwork, g: Goal) -> NDArray[np.bool_]:
    """Which experiences are goals: those that satisfy ``g`` and, with ``Params.goal_centre``, the
    one that Eq. 1 recognises the goal's centre as (``centre_experience``)."""
    is_goal = g.mask(network.columns())
    j = centre_experience(network, g)
    if j is not None:
        is_goal = is_goal.copy()
        is_goal[j] = True
    return is_goal


def centre_experience(network: ExperienceNetwork, g: Goal) -> int | None:
    """The experience Eq. 1 recognises ``g``'s centre as, with ``Params.goal_centre`` (else ``None``)."""
    if not network.params.goal_centre or g.centre is None:
        return None
    return network.recognised(g.centre)


def best_motors(motor: NDArray[np.float64], best: NDArray[np.int64]) -> NDArray[np.float64]:
    """Each experience's best link's motor (NaN where ``best`` is −1)."""
    out = motor[np.maximum(best, 0)] if len(motor) else np.zeros((len(best), motor.shape[1]))
    out[best < 0] = np.nan
    return out


def _value_iteration(
    out: Outcomes, T: NDArray[np.float64], plannable: NDArray[np.bool_], tol: float, max_sweeps: int
) -> tuple[NDArray[np.float64], int]:
    """Jacobi sweeps of Eq. 5, T_i ← min_a Q_i(a), until no T changes by more than ``tol``."""
    links = plannable[out.src]
    nodes = out.src[links]
    sweeps = 0
    while sweeps < max_sweeps:
        sweeps += 1
        new = np.where(plannable, math.inf, T)
        np.minimum.at(new, nodes, out.q(T)[links])
        change = float(np.max(np.abs(new[plannable] - T[plannable])))
        T = new
        if change <= tol:
            break
    return T, sweeps


def _warm_start(
    out: Outcomes,
    descending: NDArray[np.int64],
    earlier: NDArray[np.int64],
    plannable: NDArray[np.bool_],
    reach: NDArray[np.bool_],
) -> NDArray[np.int64]:
    """The earlier plan's best links where they are still links out of that experience into one
    that reaches the goal; the descending policy elsewhere (new experiences, changed ones)."""
    best = descending.copy()
    k = min(len(earlier), out.n)
    old = earlier[:k]
    valid = (old >= 0) & (old < out.n_links)
    safe = np.where(valid, old, 0)
    valid &= (out.src[safe] == np.arange(k)) & reach[out.dst[safe]] & plannable[:k]
    best[:k] = np.where(valid, old, best[:k])
    return best


def _policy_iteration(
    out: Outcomes,
    best: NDArray[np.int64],
    T: NDArray[np.float64],
    plannable: NDArray[np.bool_],
    p: Params,
    fallback: NDArray[np.int64] | None = None,
    hops: NDArray[np.int64] | None = None,
) -> tuple[NDArray[np.int64], NDArray[np.float64], int, bool]:
    """Evaluate the policy exactly, improve it greedily, until stable. Returns (a*, T, steps, exact).

    Starting from a proper policy (one that reaches the goal with probability 1), every improved policy
    is proper too, so each evaluation is a regular linear system. Should one still fail numerically,
    value iteration takes over from the last values. Beyond ``DENSE_LIMIT`` plannable experiences
    the evaluations are rough (modified policy iteration) until the policy stops changing; from
    then on they are exact, so the result is the exact fixed point all the same.
    """
    steps = 0
    rough = int(plannable.sum()) > solvers.DENSE_LIMIT  # modified policy iteration until the policy settles
    while True:
        steps += 1
        guess = T if steps > 1 else None
        order = guess if guess is not None else (None if hops is None else hops.astype(np.float64))
        values = out.evaluate(
            best, plannable, out.pair_cost, out.unseen_cost, guess=guess, rough=rough, order=order
        )
        if values is None and steps == 1 and fallback is not None and not np.array_equal(best, fallback):
            best = fallback  # a warm start that is not proper: start from the descending policy
            continue
        if values is None and rough:
            rough = False  # evaluate exactly from here on
            continue
        if values is None or steps > p.plan_max_sweeps:
            T, sweeps = _value_iteration(out, T, plannable, p.plan_tolerance, p.plan_max_sweeps)
            return out.greedy(out.q(T), plannable), T, steps + sweeps, False
        T = np.where(plannable, values, T)
        q = out.q(T)
        improved = out.greedy(q, plannable)
        at = np.flatnonzero(plannable)
        # keep the current action wherever it is as good as the best, so ties cannot cycle
        keep = q[best[at]] <= q[improved[at]] + 1e-9 * (1.0 + T[at])
        improved[at] = np.where(keep, best[at], improved[at])
        if np.array_equal(improved, best):
            if rough:
                rough = False  # the policy settled on rough values: evaluate it exactly, and check
                continue
            return best, T, steps, True
        best = improved


def _descending(out: Outcomes, hops: NDArray[np.int64]) -> NDArray[np.int64]:
    """A proper first policy: from each experience, its quickest link to one a hop nearer the goal.

    The action's own outcome has positive probability (P(a | l) = 1 for l's own motor), so every
    experience descends with positive probability and the goal is reached with probability 1.
    """
    src, dst = out.src, out.dst
    down = np.flatnonzero((hops[src] > 0) & (hops[dst] == hops[src] - 1))
    return least_per_source(down, out.time, src, out.n)


def _quickest(out: Outcomes, is_goal: NDArray[np.bool_]) -> NDArray[np.int64]:
    """A proper first policy for large networks: from each experience, the link on its quickest
    chain of links to a goal (Dijkstra over the links' times, SciPy's ``csgraph``).

    The chosen link's target is nearer the goal by the link's time (> 0), so, as with
    ``_descending``, every experience descends with positive probability. Over the outcomes seen
    nothing leaks and policy iteration from ``_descending`` took 31 steps on a 20,000-experience
    grid; from here, fewer (``bench/bench_readings.py``).
    """
    import scipy.sparse as sparse
    from scipy.sparse.csgraph import dijkstra

    n, src, dst, time = out.n, out.src, out.dst, out.time
    pair = dst * n + src  # the quickest of the links between two experiences (csgraph would sum them)
    order = np.lexsort((time, pair))
    keep = order[np.r_[True, pair[order][1:] != pair[order][:-1]]]
    backwards = sparse.csr_matrix((time[keep], (dst[keep], src[keep])), shape=(n, n))
    dist = dijkstra(backwards, indices=np.flatnonzero(is_goal), min_only=True)
    links = np.flatnonzero(np.isfinite(dist[dst]) & ~is_goal[src] & (src != dst))
    return least_per_source(links, time + dist[dst], src, n)


def least_per_source(
    links: NDArray[np.int64], key: NDArray[np.float64], source: NDArray[np.int64], n: int
) -> NDArray[np.int64]:
    """For each experience, the id of its link among ``links`` with the least ``key`` (lower id on
    ties), or −1 where it has none."""
    best = np.full(n, -1, dtype=np.int64)
    by_node = links[np.lexsort((key[links], source[links]))]
    first = np.r_[True, source[by_node][1:] != source[by_node][:-1]]
    best[source[by_node][first]] = by_node[first]
    return best


def _first_step(out: Outcomes, best: NDArray[np.int64], after: NDArray[np.float64]) -> NDArray[np.float64]:
    """Eq. 8's sum for the action about to be taken, with its unseen share, over ``after`` (P(goal)
    from each outcome on, over the outcomes seen): Σ_l (1 − m) P_l(a*_i) P(goal | dst(l))."""
    on = best[out.src[out.k]] == out.k
    weights = out.with_share[on] * after[out.dst_l[on]]
    return np.bincount(out.src[out.k[on]], weights=weights, minlength=out.n).astype(np.float64)


NEGLIGIBLE = 1e-9
"""An outcome less likely than this under its action is no way to the goal when Eq. 8 counts the
outcomes seen only: Eq. 3 gives another action's links a similarity of about e⁻³⁰ (Table 4's
variances), which would otherwise be the only exit of a loop a* never leaves, after some 10¹³
steps, and make Eq. 8's system singular to working precision."""


def _reach_under(out: Outcomes, best: NDArray[np.int64], is_goal: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """The experiences from which following a* (its seen outcomes) reaches a goal: those whose P
    is not 0 in Eq. 8 over the outcomes seen."""
    on = (best[out.src[out.k]] == out.k) & (out.paper > NEGLIGIBLE)
    source, target = out.src[out.k[on]], out.dst_l[on]
    return hops_to_goal(out.n, source, target, is_goal) >= 0


def _iterate_probability(
    out: Outcomes,
    best: NDArray[np.int64],
    plannable: NDArray[np.bool_],
    is_goal: NDArray[np.bool_],
    max_sweeps: int,
    paper: bool = False,
) -> NDArray[np.float64]:
    """Eq. 8 by sweeps, where its linear solve failed."""
    on = best[out.src[out.k]] == out.k
    node, dst = out.src[out.k[on]], out.dst_l[on]
    prob = (out.paper if paper else out.prob)[on]
    probability = is_goal.astype(np.float64)
    for _ in range(max_sweeps):
        summed = np.bincount(node, weights=prob * probability[dst], minlength=out.n)
        new: NDArray[np.float64] = np.where(is_goal, 1.0, np.where(plannable, summed, 0.0))
        done = np.max(np.abs(new - probability)) <= 1e-12
        probability = new
        if done:
            break
    return probability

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
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from expnet.core.goals import Goal, GoalLike, as_goal
from expnet.core.params import Params
from expnet.core.similarity import link_similarity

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
    if n >= SPARSE_FROM and SPARSE and _sparse_available() and goal.any():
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


def ranges(starts: NDArray[np.int64], counts: NDArray[np.int64]) -> NDArray[np.int64]:
    """The concatenation of ``arange(s, s + c)`` for each (s, c), in order."""
    if len(counts) == 1:
        start = int(starts[0])
        return np.arange(start, start + int(counts[0]))
    ends = counts.cumsum()
    total = int(ends[-1]) if len(ends) else 0
    if total == 0:
        return np.zeros(0, dtype=np.int64)
    out: NDArray[np.int64] = (starts - ends + counts).repeat(counts)
    out += np.arange(total)
    return out


def outcome_probabilities(
    source: NDArray[np.int64],
    motor: NDArray[np.float64],
    counts: NDArray[np.int64],
    variances: NDArray[np.float64],
    n: int,
    unseen: float = 0.0,
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64], NDArray[np.int64]]:
    """Eq. 6 for every (action link k, outcome link l) pair leaving the same experience.

    Returns ``(k, l, P, count)``: link ids of the action and the outcome, and P_l(a_k), in order of
    k and, for each k, of l; and how many pairs each action link has (the pairs of link k are the
    ``count[k]`` after those of links 0..k−1). For each k the P sum to 1, or to Σw / (Σw + ``unseen``) when a weight
    ``unseen`` (in traversals) is kept for outcomes not seen yet. There are Σ_i |L_i|² pairs; Eq. 3
    is taken ``CHUNK`` pairs at a time, so its temporaries stay in cache on large networks.
    """
    order = np.argsort(source, kind="stable")  # each experience's links, ids ascending
    degree = np.bincount(source, minlength=n)
    start = np.cumsum(degree) - degree
    d = degree[source]  # the pairs of each action link
    k = np.arange(len(source)).repeat(d)
    l = order[ranges(start[source], d)]
    w = np.empty(k.size)
    for at in range(0, k.size, CHUNK):
        kk, ll = k[at : at + CHUNK], l[at : at + CHUNK]
        w[at : at + CHUNK] = link_similarity(motor[kk], motor[ll], variances) * counts[ll]
    norm = np.bincount(k, weights=w, minlength=len(source)) + unseen
    for at in range(0, k.size, CHUNK):
        w[at : at + CHUNK] /= norm[k[at : at + CHUNK]]
    return k, l, w, d


CHUNK = 1 << 20


def link_costs(
    k: NDArray[np.int64],
    prob: NDArray[np.float64],
    time: NDArray[np.float64],
    reaches: NDArray[np.bool_],
    n_links: int,
    failure_time: float,
    unseen: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64] | None, NDArray[np.float64]]:
    """Eq. 5's costs of each pair (its outcome link's ``time``, plus F where the outcome does not
    reach the goal), of each action's unseen share (F each; ``None`` without it), and their
    P-weighted sum per action link (``base``): Q_k = base_k + Σ_l P_l(a_k) T_dst(l)."""
    pair_cost = time.copy()
    pair_cost[~reaches] += failure_time
    seen = np.bincount(k, weights=prob, minlength=n_links)
    unseen_cost = np.where(seen > 0, 1.0 - seen, 0.0) * failure_time if unseen > 0 else None
    base = np.bincount(k, weights=prob * pair_cost, minlength=n_links).astype(np.float64)
    return pair_cost, unseen_cost, base if unseen_cost is None else base + unseen_cost


class _Outcomes:
    """Eq. 6's (action, outcome) pairs of one network snapshot, and the sums built on them.

    The pairs of each action link k are contiguous: ``pair_start[k]`` onwards, one per link leaving
    the same experience (``pair_count[k]`` of them).
    """

    def __init__(
        self, network: ExperienceNetwork, reach: NDArray[np.bool_], failure_time: float, unseen: float = 0.0
    ) -> None:
        a = network.arrays()
        self.n = network.n_experiences
        self.src, self.dst, self.time = a["source"], a["target"], a["time"]
        self.n_links = len(self.src)
        k, l, prob, self.pair_count = outcome_probabilities(
            self.src, a["motor"], a["link_counts"], network.motor.variances, self.n, unseen
        )
        self.indptr = np.r_[0, np.cumsum(self.pair_count)]
        self.pair_start = self.indptr[:-1]
        self.k, self.prob = k, prob
        self.dst_l = self.dst[l]
        self.reach = reach
        self.pair_cost, self.unseen_cost, self.base = link_costs(
            k, prob, self.time[l], reach[self.dst_l], self.n_links, failure_time, unseen
        )
        self._by_source: tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.bool_]] | None = None
        self._W: Any = None

    def matrix(self) -> Any:
        """Eq. 6 as a SciPy CSR matrix W (links × experiences): W[k, j] = Σ P_l(a_k) over the
        outcomes l of k that end in j. Built on first use (large networks only)."""
        if self._W is None:
            import scipy.sparse as sparse

            self._W = sparse.csr_matrix((self.prob, self.dst_l, self.indptr), shape=(self.n_links, self.n))
        return self._W

    def q(self, T: NDArray[np.float64]) -> NDArray[np.float64]:
        """Eq. 5 inside the min: Q for every action link, given T at the outcomes (∞ ignored)."""
        Tr = np.where(self.reach, T, 0.0)
        if self.n_links >= SPARSE_FROM and SPARSE and _sparse_available():
            waiting = self.matrix() @ Tr  # the same sums, in the same order, in C
        else:
            waiting = np.bincount(self.k, weights=self.prob * Tr[self.dst_l], minlength=self.n_links)
        q: NDArray[np.float64] = self.base + np.asarray(waiting, dtype=np.float64)
        return q

    def greedy(self, q: NDArray[np.float64], nodes: NDArray[np.bool_]) -> NDArray[np.int64]:
        """Eq. 7 for every node in ``nodes``: its link with the least Q (the lower id on ties).

        The links sorted by source (ids ascending within each) are kept, so each call is a segment
        minimum and a search for its first occurrence, not a sort.
        """
        if self._by_source is None:
            order = np.argsort(self.src, kind="stable")
            self._by_source = (
                order,
                self.src[order],
                np.r_[True, self.src[order][1:] != self.src[order][:-1]],
            )
        order, sources, first = self._by_source
        best = np.full(self.n, -1, dtype=np.int64)
        if order.size == 0:
            return best
        qs = q[order]
        starts = np.flatnonzero(first)
        lowest = np.minimum.reduceat(qs, starts)
        segment = np.cumsum(first) - 1
        at = np.flatnonzero(qs == lowest[segment])
        winners = at[np.r_[True, segment[at][1:] != segment[at][:-1]]]
        chosen = sources[winners]
        keep = nodes[chosen]
        best[chosen[keep]] = order[winners[keep]]
        return best

    def evaluate(
        self,
        best: NDArray[np.int64],
        nodes: NDArray[np.bool_],
        c_pair: NDArray[np.float64],
        c_action: NDArray[np.float64] | None = None,
        guess: NDArray[np.float64] | None = None,
        rough: bool = False,
    ) -> NDArray[np.float64] | None:
        """Solve x_i = c_action(a*_i) + Σ_l P_l(a*_i) (c_l + x_dst(l)) over ``nodes`` (x = 0 elsewhere)
        exactly; ``guess`` (x at every experience) starts the iterative solver of large systems, and
        ``rough`` lets it stop at a relative residual of 10⁻⁶ (dense systems are always exact).

        Returns ``None`` when the policy never leaves some set of nodes (the system is singular).
        """
        idx = np.flatnonzero(nodes)
        m = idx.size
        links = best[idx]
        if m > DENSE_LIMIT:
            return self._evaluate_sparse(idx, links, c_pair, c_action, guess, rough)
        pos = np.full(self.n, -1, dtype=np.int64)
        pos[idx] = np.arange(m)
        counts = self.pair_count[links]
        pairs = ranges(self.pair_start[links], counts)
        row = np.repeat(np.arange(m), counts)
        col = pos[self.dst_l[pairs]]
        p_on = self.prob[pairs]
        c = np.bincount(row, weights=p_on * c_pair[pairs], minlength=m).astype(np.float64)
        if c_action is not None:
            c = c + c_action[links]
        inner = col >= 0
        A = np.eye(m)
        np.add.at(A, (row[inner], col[inner]), -p_on[inner])
        try:
            x = np.linalg.solve(A, c)
        except np.linalg.LinAlgError:
            return None
        residual = np.abs(A @ x - c)
        limit = 1e-6 * (1.0 + np.abs(c).max())
        if not np.all(np.isfinite(x)) or np.any(x < -limit) or residual.max() > limit:
            return None
        out = np.zeros(self.n)
        out[idx] = x
        return out

    def _evaluate_sparse(
        self,
        idx: NDArray[np.int64],
        links: NDArray[np.int64],
        c_pair: NDArray[np.float64],
        c_action: NDArray[np.float64] | None,
        guess: NDArray[np.float64] | None,
        rough: bool,
    ) -> NDArray[np.float64] | None:
        """``evaluate`` over all n experiences at once: the rows of W for the policy's links, x = 0
        kept at the others by leaving their rows empty (so their x is their c, 0)."""
        import scipy.sparse as sparse

        W = self.matrix()
        rows = W[links]
        # x at non-plannable experiences is 0: their columns can stay, their rows are empty
        per_node = np.zeros(self.n, dtype=np.int64)
        per_node[idx] = np.diff(rows.indptr)
        indptr = np.r_[0, np.cumsum(per_node)]
        if c_pair is self.pair_cost and c_action is self.unseen_cost:
            c_links = self.base[links]  # Eq. 5's costs, summed once for every link
        else:
            weights = sparse.csr_matrix((self.prob * c_pair, self.dst_l, self.indptr), shape=W.shape)
            c_links = np.asarray(weights[links].sum(axis=1)).ravel()
            if c_action is not None:
                c_links = c_links + c_action[links]
        c = np.zeros(self.n)
        c[idx] = c_links
        start = None if guess is None else np.where(np.isfinite(guess), guess, 0.0)
        x, residual = _sparse_solve((rows.data, rows.indices, indptr), c, start, ROUGH if rough else EXACT)
        limit = (1e-3 if rough else 1e-6) * (1.0 + np.abs(c).max())
        if not np.all(np.isfinite(x)) or np.any(x < -limit) or residual.max() > limit:
            return None
        out = np.zeros(self.n)
        out[idx] = x[idx]
        return out


DENSE_LIMIT = 100
"""Policy evaluation solves a dense system up to this many plannable experiences, a sparse one
(SciPy) beyond."""
SPARSE_FROM = 2048
"""From this many experiences the hops to the goal are found by SciPy's ``csgraph``, and from this
many links Eq. 5's sums are a sparse product."""
SPARSE = True
"""Solve large networks by policy iteration with sparse evaluation (needs SciPy); ``False``, or no
SciPy: value iteration, as before 0.3."""


def _sparse_available() -> bool:
    try:
        import scipy.sparse.linalg  # noqa: F401
    except ImportError:
        return False
    return True


EXACT, ROUGH = 1e-12, 1e-6  # relative residuals of an exact and of a rough sparse evaluation


def _sparse_solve(
    csr: tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]],
    c: NDArray[np.float64],
    guess: NDArray[np.float64] | None = None,
    rtol: float = EXACT,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """x with (I − P) x = c for the m×m sparse P given as CSR (data, indices, indptr); and the
    residual.

    BiCGSTAB from ``guess``, unpreconditioned, to a relative residual of ``rtol``: P is
    substochastic and, with unseen outcomes kept, leaks at every experience, so it converges in a
    few dozen products (47 on the 10⁵-experience grid of ``bench/bench_core.py``, 0.12 s, against
    0.22 s for an incomplete LU alone; one run). Should it fail, restarted GMRES, which goes first
    when the right-hand side is zero at most experiences (Eq. 8's, nonzero next to the goal only),
    where BiCGSTAB breaks down; then BiCGSTAB preconditioned by an incomplete LU (drop tolerance
    10⁻⁵); then SuperLU's direct solve.
    """
    import warnings

    import scipy.sparse as sparse
    from scipy.sparse.linalg import (
        LinearOperator,
        MatrixRankWarning,
        bicgstab,
        gmres,
        spilu,
        spsolve,
    )

    m = len(c)
    P = sparse.csr_matrix(csr, shape=(m, m))
    scale = 1.0 + float(np.abs(c).max())
    operator = LinearOperator((m, m), matvec=lambda v: v - P @ v, dtype=np.float64)

    limit = max(1e-9, 1e3 * rtol) * scale

    def accepted(x: NDArray[np.float64], info: int) -> NDArray[np.float64] | None:
        residual = np.abs(x - P @ x - c)
        ok = info == 0 and np.all(np.isfinite(x)) and residual.max() <= limit
        return residual if ok else None

    krylov: list[tuple[Any, dict[str, int]]] = [
        (bicgstab, {"maxiter": 400}),
        (gmres, {"restart": 30, "maxiter": 20}),
    ]
    if np.count_nonzero(c) < m // 2:
        krylov.reverse()  # zero at most experiences (Eq. 8's, near the goal): BiCGSTAB breaks down
    for method, options in krylov:
        x, info = method(operator, c, x0=guess, rtol=rtol, atol=rtol * scale, **options)
        if (residual := accepted(x, info)) is not None:
            return np.asarray(x, dtype=np.float64), residual
    A = (sparse.identity(m, format="csr") - P).tocsc()
    with warnings.catch_warnings():
        warnings.simplefilter("error", MatrixRankWarning)
        try:
            ilu = spilu(A, drop_tol=1e-5)
            M = LinearOperator(A.shape, ilu.solve)
            x, info = bicgstab(A, c, x0=guess, rtol=1e-12, atol=1e-12 * scale, M=M, maxiter=100)
            if (residual := accepted(x, info)) is not None:
                return np.asarray(x, dtype=np.float64), residual
        except (MatrixRankWarning, RuntimeError, ValueError):
            pass
        try:
            x = np.asarray(spsolve(A, c), dtype=np.float64)
        except (MatrixRankWarning, RuntimeError, ValueError):
            return np.full(m, np.nan), np.full(m, np.inf)
    return x, np.abs(A @ x - c)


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
    """
    return solve(network, as_goal(target), previous)[0]


def solve(
    network: ExperienceNetwork, g: Goal, previous: Plan | None = None
) -> tuple[Plan, _Outcomes | None, NDArray[np.bool_]]:
    """``plan``, with what it was computed from: Eq. 6's pairs (``None`` when nothing is
    plannable) and which experiences reach the goal (``expnet.core.replan`` keeps both)."""
    p = network.params
    n = network.n_experiences
    is_goal = g.mask(network.columns())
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
        )

    out = _Outcomes(network, reach, p.failure_time, p.unseen_outcomes)
    exact = int(plannable.sum()) <= DENSE_LIMIT or (SPARSE and _sparse_available())
    if exact:
        first = _descending(out, hops)
        if previous is not None and int(plannable.sum()) > DENSE_LIMIT and previous.goal is g:
            first = _warm_start(out, first, previous.best_link, plannable, reach)
        best, T, sweeps, exact = _policy_iteration(
            out, first, T, plannable, p, fallback=_descending(out, hops)
        )
    else:
        T, sweeps = _value_iteration(out, T, plannable, p.plan_tolerance, p.plan_max_sweeps)
        best = out.greedy(out.q(T), plannable)

    # Eq. 8 under a*: P(goal | i) = Σ_l P_l(a*_i) P(goal | dst(l)); P = 1 at goals.
    to_goal = is_goal[out.dst_l].astype(np.float64)
    probability = out.evaluate(best, plannable, to_goal) if exact else None
    if probability is None:
        probability = _iterate_probability(out, best, plannable, is_goal, p.plan_max_sweeps)
    probability = np.where(is_goal, 1.0, np.where(plannable, probability, 0.0))
    T = np.where(plannable, out.q(T)[np.maximum(best, 0)], T)
    result = Plan(g, is_goal, T, np.clip(probability, 0.0, 1.0), best, best_motors(a["motor"], best), sweeps)
    return result, out, reach


def best_motors(motor: NDArray[np.float64], best: NDArray[np.int64]) -> NDArray[np.float64]:
    """Each experience's best link's motor (NaN where ``best`` is −1)."""
    out = motor[np.maximum(best, 0)] if len(motor) else np.zeros((len(best), motor.shape[1]))
    out[best < 0] = np.nan
    return out


def _value_iteration(
    out: _Outcomes, T: NDArray[np.float64], plannable: NDArray[np.bool_], tol: float, max_sweeps: int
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
    out: _Outcomes,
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
    out: _Outcomes,
    best: NDArray[np.int64],
    T: NDArray[np.float64],
    plannable: NDArray[np.bool_],
    p: Params,
    fallback: NDArray[np.int64] | None = None,
) -> tuple[NDArray[np.int64], NDArray[np.float64], int, bool]:
    """Evaluate the policy exactly, improve it greedily, until stable. Returns (a*, T, steps, exact).

    Starting from a proper policy (one that reaches the goal with probability 1), every improved policy
    is proper too, so each evaluation is a regular linear system. Should one still fail numerically,
    value iteration takes over from the last values. Beyond ``DENSE_LIMIT`` plannable experiences
    the evaluations are rough (modified policy iteration) until the policy stops changing; from
    then on they are exact, so the result is the exact fixed point all the same.
    """
    steps = 0
    rough = int(plannable.sum()) > DENSE_LIMIT  # modified policy iteration until the policy settles
    while True:
        steps += 1
        guess = T if steps > 1 else None
        values = out.evaluate(best, plannable, out.pair_cost, out.unseen_cost, guess=guess, rough=rough)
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


def _descending(out: _Outcomes, hops: NDArray[np.int64]) -> NDArray[np.int64]:
    """A proper first policy: from each experience, its quickest link to one a hop nearer the goal.

    The action's own outcome has positive probability (P(a | l) = 1 for l's own motor), so every
    experience descends with positive probability and the goal is reached with probability 1.
    """
    src, dst = out.src, out.dst
    down = np.flatnonzero((hops[src] > 0) & (hops[dst] == hops[src] - 1))
    return least_per_source(down, out.time, src, out.n)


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


def _iterate_probability(
    out: _Outcomes,
    best: NDArray[np.int64],
    plannable: NDArray[np.bool_],
    is_goal: NDArray[np.bool_],
    max_sweeps: int,
) -> NDArray[np.float64]:
    on = best[out.src[out.k]] == out.k
    node, prob, dst = out.src[out.k[on]], out.prob[on], out.dst_l[on]
    probability = is_goal.astype(np.float64)
    for _ in range(max_sweeps):
        summed = np.bincount(node, weights=prob * probability[dst], minlength=out.n)
        new: NDArray[np.float64] = np.where(is_goal, 1.0, np.where(plannable, summed, 0.0))
        done = np.max(np.abs(new - probability)) <= 1e-12
        probability = new
        if done:
            break
    return probability

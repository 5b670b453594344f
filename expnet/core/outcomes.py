"""Eq. 6's outcomes: for every action link, the probability of each outcome link leaving the same
experience, and Eq. 5's sums over them.

An action a at experience i is the motor of one of i's links; Eq. 6 gives each of i's links l the
probability P_l(a) = P(a | l) P(l) / Σ_k P(a | k) P(k), with P(l) ∝ n_l and P(a | l) Eq. 3. These
(action, outcome) pairs are what planning (``expnet.core.planning``) and the kept plan
(``expnet.core.replan``) sum over.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from expnet.core import solvers
from expnet.core.similarity import link_similarity

if TYPE_CHECKING:
    from expnet.core.network import ExperienceNetwork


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
    good_turing: bool = False,
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64], NDArray[np.int64], NDArray[np.float64]]:
    """Eq. 6 for every (action link k, outcome link l) pair leaving the same experience.

    Returns ``(k, l, P, count, m)``: link ids of the action and the outcome, and P_l(a_k), in order
    of k and, for each k, of l; how many pairs each action link has (the pairs of link k are the
    ``count[k]`` after those of links 0..k−1); and for each action link the share m_k kept for
    outcomes not seen yet.

    P is the paper's Eq. 6: with w_l = P(a_k | l) n_l (Eq. 3 times the traversals), P_l = w_l / Σ w,
    and each k's P sum to 1. Outcome l then has probability (1 − m_k) P_l, and an unseen one m_k:

    - ``unseen`` weight (traversals), a prior: m_k = ``unseen`` / (Σ w + ``unseen``); 0: none;
    - ``good_turing``: the Good–Turing estimate of the missing mass, m_k = Σ_{n_l = 1} w_l / Σ w:
      the chance that the next traversal ends somewhere new is the share of traversals whose
      outcome has been seen only once. An action whose outcomes all repeated has m = 0; one
      traversed once has m = 1.

    There are Σ_i |L_i|² pairs; Eq. 3 is taken ``CHUNK`` pairs at a time, so its temporaries stay
    in cache on large networks.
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
    seen = np.bincount(k, weights=w, minlength=len(source))  # > 0: each action's own link
    share: NDArray[np.float64]
    if good_turing:
        once = np.bincount(k, weights=np.where(counts[l] == 1, w, 0.0), minlength=len(source))
        share = np.asarray(once / seen, dtype=np.float64)
    else:
        share = (
            np.asarray(unseen / (seen + unseen), dtype=np.float64) if unseen > 0 else np.zeros(len(source))
        )
    for at in range(0, k.size, CHUNK):
        w[at : at + CHUNK] /= seen[k[at : at + CHUNK]]
    return k, l, w, d, share


def with_unseen(
    k: NDArray[np.int64], paper: NDArray[np.float64], share: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Each pair's probability once its action keeps ``share`` for unseen outcomes: (1 − m_k) P_l."""
    out: NDArray[np.float64] = paper * (1.0 - share[k]) if share.any() else paper
    return out


CHUNK = 1 << 20


def link_costs(
    k: NDArray[np.int64],
    prob: NDArray[np.float64],
    time: NDArray[np.float64],
    reaches: NDArray[np.bool_],
    n_links: int,
    failure_time: float,
    keeps_unseen: bool,
) -> tuple[NDArray[np.float64], NDArray[np.float64] | None, NDArray[np.float64]]:
    """Eq. 5's costs of each pair (its outcome link's ``time``, plus F where the outcome does not
    reach the goal), of each action's unseen share (F each; ``None`` when Eq. 6 keeps none), and
    their P-weighted sum per action link (``base``): Q_k = base_k + Σ_l P_l(a_k) T_dst(l)."""
    pair_cost = time.copy()
    pair_cost[~reaches] += failure_time
    seen = np.bincount(k, weights=prob, minlength=n_links)
    unseen_cost = np.asarray((1.0 - seen) * failure_time, dtype=np.float64) if keeps_unseen else None
    base = np.bincount(k, weights=prob * pair_cost, minlength=n_links).astype(np.float64)
    return pair_cost, unseen_cost, base if unseen_cost is None else base + unseen_cost


class Outcomes:
    """Eq. 6's (action, outcome) pairs of one network snapshot, and the sums built on them.

    The pairs of each action link k are contiguous: ``pair_start[k]`` onwards, one per link leaving
    the same experience (``pair_count[k]`` of them).
    """

    def __init__(
        self,
        network: ExperienceNetwork,
        reach: NDArray[np.bool_],
        failure_time: float,
        unseen: float = 0.0,
        good_turing: bool = False,
        in_time: bool = True,
    ) -> None:
        a = network.arrays()
        self.n = network.n_experiences
        self.src, self.dst, self.time = a["source"], a["target"], a["time"]
        self.n_links = len(self.src)
        k, l, self.paper, self.pair_count, share = outcome_probabilities(
            self.src, a["motor"], a["link_counts"], network.motor.variances, self.n, unseen, good_turing
        )
        self.with_share = with_unseen(k, self.paper, share)  # each outcome's P once the unseen keep theirs
        prob = self.with_share if in_time else self.paper  # else Eq. 5 over the outcomes seen: the paper's
        self.indptr = np.r_[0, np.cumsum(self.pair_count)]
        self.pair_start = self.indptr[:-1]
        self.k, self.prob = k, prob
        self.dst_l = self.dst[l]
        self.reach = reach
        self.pair_cost, self.unseen_cost, self.base = link_costs(
            k, prob, self.time[l], reach[self.dst_l], self.n_links, failure_time,
            in_time and (unseen > 0 or good_turing),
        )  # fmt: skip
        self._by_source: tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.bool_]] | None = None
        self._W: dict[bool, Any] = {}

    def matrix(self, paper: bool = False) -> Any:
        """Eq. 6 as a SciPy CSR matrix W (links × experiences): W[k, j] = Σ P_l(a_k) over the
        outcomes l of k that end in j, with the unseen share kept (or ``paper``: the paper's Eq. 6,
        over the outcomes seen). Built on first use (large networks only)."""
        paper = paper or self.prob is self.paper  # Eq. 5 over the outcomes seen: one matrix for both
        if paper not in self._W:
            import scipy.sparse as sparse

            data = self.paper if paper else self.prob
            self._W[paper] = sparse.csr_matrix((data, self.dst_l, self.indptr), shape=(self.n_links, self.n))
        return self._W[paper]

    def q(self, T: NDArray[np.float64]) -> NDArray[np.float64]:
        """Eq. 5 inside the min: Q for every action link, given T at the outcomes (∞ ignored)."""
        Tr = np.where(self.reach, T, 0.0)
        if self.n_links >= solvers.SPARSE_FROM and solvers.SPARSE and solvers.sparse_available():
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
        paper: bool = False,
        order: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64] | None:
        """Solve x_i = c_action(a*_i) + Σ_l P_l(a*_i) (c_l + x_dst(l)) over ``nodes`` (x = 0 elsewhere)
        exactly; ``guess`` (x at every experience) starts the iterative solver of large systems, and
        ``rough`` lets it stop at a relative residual of 10⁻⁶ (dense systems are always exact).
        ``paper``: with the paper's Eq. 6 (the outcomes seen only) for P. ``order`` (an estimate of
        the values, at every experience) lets a large system be preconditioned in that order
        (``solvers.sparse_solve``).

        Returns ``None`` when the policy never leaves some set of nodes (the system is singular).
        """
        idx = np.flatnonzero(nodes)
        m = idx.size
        links = best[idx]
        if m > solvers.DENSE_LIMIT:
            return self._evaluate_sparse(idx, links, c_pair, c_action, guess, rough, paper, order)
        pos = np.full(self.n, -1, dtype=np.int64)
        pos[idx] = np.arange(m)
        counts = self.pair_count[links]
        pairs = ranges(self.pair_start[links], counts)
        row = np.repeat(np.arange(m), counts)
        col = pos[self.dst_l[pairs]]
        p_on = (self.paper if paper else self.prob)[pairs]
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
        paper: bool,
        order: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64] | None:
        """``evaluate`` over all n experiences at once: the rows of W for the policy's links, x = 0
        kept at the others by leaving their rows empty (so their x is their c, 0)."""
        import scipy.sparse as sparse

        W = self.matrix(paper)
        rows = W[links]
        # x at non-plannable experiences is 0: their columns can stay, their rows are empty
        per_node = np.zeros(self.n, dtype=np.int64)
        per_node[idx] = np.diff(rows.indptr)
        indptr = np.r_[0, np.cumsum(per_node)]
        if c_pair is self.pair_cost and c_action is self.unseen_cost and not paper:
            c_links = self.base[links]  # Eq. 5's costs, summed once for every link
        else:
            p = self.paper if paper else self.prob
            weights = sparse.csr_matrix((p * c_pair, self.dst_l, self.indptr), shape=W.shape)
            c_links = np.asarray(weights[links].sum(axis=1)).ravel()
            if c_action is not None:
                c_links = c_links + c_action[links]
        c = np.zeros(self.n)
        c[idx] = c_links
        start = None if guess is None else np.where(np.isfinite(guess), guess, 0.0)
        x, residual = solvers.sparse_solve(
            (rows.data, rows.indices, indptr), c, start, solvers.ROUGH if rough else solvers.EXACT, order
        )
        limit = (1e-3 if rough else 1e-6) * (1.0 + np.abs(c).max())
        if not np.all(np.isfinite(x)) or np.any(x < -limit) or residual.max() > limit:
            return None
        out = np.zeros(self.n)
        out[idx] = x[idx]
        return out

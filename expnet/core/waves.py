"""What a ``Planner`` (``expnet.core.replan``) keeps between plans, and the waves that update it.

``PlanState`` holds T, P(goal) and a* for every experience, Eq. 6's pairs by action link, and the
links out of and into every experience, all growable. ``update`` reads a change (the experiences
whose links changed, those whose goal status may have) and propagates Eq. 5 and Eq. 8 backwards
from it wave by wave, as ``expnet.core.replan``'s docstring describes.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from expnet.core.column import Column
from expnet.core.goals import Goal
from expnet.core.outcomes import Outcomes, link_costs, outcome_probabilities, ranges, with_unseen
from expnet.core.planning import Plan, best_motors

if TYPE_CHECKING:
    from expnet.core.network import ExperienceNetwork

TOLERANCE = 1e-11
"""A time to goal that changes by less than this share of itself is not propagated further (Eq. 8's
probabilities: by less than this, absolutely)."""
EXTRA_LINKS = 4096
"""Links added since the in-adjacency was sorted, searched one by one, before it is sorted again."""
SLACK_PAIRS = 1024
"""Pairs left behind by updates are compacted once they outnumber the live ones by this many."""


def _column(values: NDArray[np.generic]) -> Column:
    column = Column(values.shape[1:], values.dtype)
    column.extend(values)
    return column


class PlanState:
    """What an update needs: T, P(goal) and a* for every experience, Eq. 6's pairs by action link,
    and the links out of and into every experience; all growable."""

    def __init__(
        self,
        network: ExperienceNetwork,
        plan: Plan,
        out: Outcomes,
        reach: NDArray[np.bool_],
        seen: NDArray[np.float64],
    ) -> None:
        p = network.params
        self.failure, self.variances = p.failure_time, network.motor.variances
        self.unseen = p.unseen_outcomes
        self.in_time = p.unseen_in_time  # else Eq. 5 and 8 over the outcomes seen
        self.first_step = p.p_goal_unseen == "first step"
        n, links = out.n, out.n_links
        self.n, self.n_links = n, links
        self.T = _column(np.where(reach, plan.time, math.inf))
        self.P = _column(seen.copy())  # Eq. 8 before the first step's share
        self.P_first = _column(plan.probability.copy())  # the plan's P(goal)
        self.best = _column(plan.best_link.copy())
        self.is_goal = _column(plan.is_goal.copy())
        self.reach = _column(reach.copy())
        self.plannable = _column(reach & ~plan.is_goal)
        self.best_motor = _column(plan.best_motor.copy())
        by_source = np.argsort(out.src, kind="stable")
        self.out_links = _column(by_source)
        count = np.bincount(out.src, minlength=n)
        self.out_count = _column(count)
        self.out_start = _column(np.cumsum(count) - count)
        by_target = np.argsort(out.dst, kind="stable")
        self.in_source = out.src[by_target]
        count = np.bincount(out.dst, minlength=n)
        self.in_count = _column(count)
        self.in_start = _column(np.cumsum(count) - count)
        self.extra_source = Column((), np.int64)  # links added since, for predecessors
        self.extra_target = Column((), np.int64)
        self.pair_dst = _column(out.dst_l.astype(np.int64))
        self.pair_prob = _column(out.prob)  # Eq. 5's and Eq. 8's
        self.pair_share = _column(out.with_share)  # each pair's P with the unseen share (first step)
        self.pair_start = _column(out.pair_start.copy())
        self.pair_count = _column(out.pair_count.copy())
        self.base = _column(out.base)
        self.live_pairs = len(out.prob)  # pairs of the current links (the rest: left behind)

    # --- graph ----------------------------------------------------------------------------------

    def predecessors(self, nodes: NDArray[np.int64]) -> NDArray[np.int64]:
        """The experiences with a link into any of ``nodes``."""
        found = self.in_source[ranges(self.in_start.view[nodes], self.in_count.view[nodes])]
        if self.extra_source.size:
            extra = self.extra_target.view
            if extra.size * nodes.size <= 1 << 16:
                hit = (extra[:, None] == nodes[None, :]).any(axis=1)  # small: no sort
            else:
                hit = np.isin(extra, nodes)
            found = np.concatenate([found, self.extra_source.view[hit]])
        return np.unique(found)

    def _grow(self, network: ExperienceNetwork, a: dict[str, NDArray[Any]]) -> None:
        """Room for the experiences and links added since; the new links' adjacency."""
        n, links = network.n_experiences, network.n_links
        if n > self.n:
            extra = n - self.n
            self.T.extend(np.full(extra, math.inf))
            self.P.extend(np.zeros(extra))
            self.P_first.extend(np.zeros(extra))
            self.best.extend(np.full(extra, -1, dtype=np.int64))
            self.is_goal.extend(np.zeros(extra, dtype=bool))
            self.reach.extend(np.zeros(extra, dtype=bool))
            self.plannable.extend(np.zeros(extra, dtype=bool))
            self.best_motor.extend(np.full((extra, self.best_motor.view.shape[1]), np.nan))
            for column in (self.out_count, self.out_start, self.in_count, self.in_start):
                column.extend(np.zeros(extra, dtype=np.int64))
            self.n = n
        if links > self.n_links:
            new = np.arange(self.n_links, links)
            source, target = a["source"][new], a["target"][new]
            self.extra_source.extend(source)
            self.extra_target.extend(target)
            # each source's out-links: its old block, then its new links (ids stay ascending)
            for i in np.unique(source).tolist():
                old = self.out_links.view[
                    self.out_start.view[i] : self.out_start.view[i] + self.out_count.view[i]
                ]
                block = np.concatenate([old, new[source == i]])
                self.out_start.view[i] = self.out_links.extend(block)
                self.out_count.view[i] = len(block)
            self.pair_start.extend(np.zeros(len(new), dtype=np.int64))
            self.pair_count.extend(np.zeros(len(new), dtype=np.int64))
            self.base.extend(np.zeros(len(new)))
            self.n_links = links

    def _merge(self, a: dict[str, NDArray[Any]]) -> None:
        """Fold the links added since into the sorted in-adjacency."""
        by_target = np.argsort(a["target"], kind="stable")
        self.in_source = a["source"][by_target]
        count = np.bincount(a["target"], minlength=self.n)
        self.in_count.view[:] = count
        self.in_start.view[:] = np.cumsum(count) - count
        self.extra_source, self.extra_target = Column((), np.int64), Column((), np.int64)

    def _links_of(self, nodes: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """The out-links of ``nodes`` (grouped by node, ascending within), and how many each has."""
        count = self.out_count.view[nodes]
        return self.out_links.view[ranges(self.out_start.view[nodes], count)], count

    def _rebuild(self, a: dict[str, NDArray[Any]], nodes: NDArray[np.int64]) -> None:
        """Eq. 6's pairs and Eq. 5's base costs again for every link out of ``nodes``."""
        links, count = self._links_of(nodes)
        if links.size == 0:
            return
        local = np.arange(len(nodes)).repeat(count)
        k, l, paper, pairs, share = outcome_probabilities(
            local, a["motor"][links], a["link_counts"][links], self.variances, len(nodes), self.unseen
        )
        with_share = with_unseen(k, paper, share)
        prob = with_share if self.in_time else paper
        dst = a["target"][links][l]
        _, _, base = link_costs(
            k, prob, a["time"][links][l], self.reach.view[dst], len(links), self.failure,
            self.in_time and self.unseen > 0,
        )  # fmt: skip
        first = self.pair_dst.extend(dst)
        self.pair_prob.extend(prob)
        self.pair_share.extend(with_share)
        self.pair_start.view[links] = first + pairs.cumsum() - pairs
        self.live_pairs += int(pairs.sum()) - int(self.pair_count.view[links].sum())
        self.pair_count.view[links] = pairs
        self.base.view[links] = base

    # --- the update -------------------------------------------------------------------------------

    def goals_changed(
        self, network: ExperienceNetwork, goal: Goal, moved: set[int], centre: int | None = None
    ) -> bool:
        """Whether any of the ``moved`` experiences (added or consolidated) changed goal status
        (``centre``, the goal's centre experience, stays a goal)."""
        ids = np.fromiter(moved, dtype=np.int64, count=len(moved))
        columns = network.columns()
        now = np.asarray(goal.mask({name: c[ids] for name, c in columns.items()}), dtype=bool)
        now |= ids == (-1 if centre is None else centre)
        was = np.zeros(len(ids), dtype=bool)
        old = ids < self.n
        was[old] = self.is_goal.view[ids[old]]
        return bool((now != was).any())

    def update(
        self, network: ExperienceNetwork, goal: Goal, touched: set[int], moved: set[int], centre: int | None
    ) -> Plan | None:
        """The updated plan, or ``None`` where a full solve is needed."""
        if moved and self.goals_changed(network, goal, moved, centre):
            return None  # goals changed: every time to goal may change
        a = network.arrays()
        self._grow(network, a)
        if self.extra_source.size > EXTRA_LINKS:
            self._merge(a)
        if self.pair_prob.size > 2 * self.live_pairs + SLACK_PAIRS:
            self._compact()
        changed = np.fromiter(touched, dtype=np.int64, count=len(touched))
        reach = self.reach.view
        # newly reaching: a touched experience with a link into one that reaches, then its ancestors
        newly = changed[:0]
        loose = changed[~reach[changed]]
        if loose.size:
            links, count = self._links_of(loose)
            frontier = np.unique(loose.repeat(count)[reach[a["target"][links]]])
            found = [frontier]
            while frontier.size:
                reach[frontier] = True
                self.T.view[frontier] = 0.0  # value iteration from below, for these
                up = self.predecessors(frontier)
                frontier = up[~reach[up]]
                found.append(frontier)
            newly = np.concatenate(found)
        rebuild = np.union1d(changed, self.predecessors(newly)) if newly.size else changed
        if rebuild.size > self.n // 4 + 16:
            return None
        self._rebuild(a, rebuild)
        plannable = self.plannable.view
        plannable[newly] = True
        starts = rebuild[plannable[rebuild]]  # the plannable experiences whose pairs changed
        region, waves = self._propagate_times(starts, plannable)
        if region is None:
            return None
        renewed = self._greedy(region)
        if renewed.size:
            starts = np.union1d(renewed, starts)
        more, changed_p = self._propagate_probability(starts, plannable)
        waves += more
        self.best_motor.view[starts] = best_motors(a["motor"], self.best.view[starts])
        if self.first_step:  # the first step's sum wherever its pairs, its a* or an outcome's P changed
            again = np.union1d(starts, self.predecessors(changed_p)) if changed_p.size else starts
            self._first_step(again[plannable[again]])
        return Plan(
            goal,
            self.is_goal.view.copy(),
            self.T.view.copy(),
            (self.P_first if self.first_step else self.P).view.copy(),
            self.best.view.copy(),
            self.best_motor.view.copy(),
            waves,
        )

    def _compact(self) -> None:
        """Drop the pairs that updates left behind (each update appends a source's pairs anew)."""
        count = self.pair_count.view
        live = ranges(self.pair_start.view, count)
        self.pair_dst = _column(self.pair_dst.view[live])
        self.pair_prob = _column(self.pair_prob.view[live])
        self.pair_share = _column(self.pair_share.view[live])
        self.pair_start.view[:] = count.cumsum() - count
        self.live_pairs = len(live)

    def _bellman(
        self, nodes: NDArray[np.int64]
    ) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
        """The links out of ``nodes`` (grouped by node), how many each node has, and for each link
        Q with T at the outcomes (a self-loop at the current T) and the action's own fixed point
        x, where a self-loop is solved for: x = (Q − P_self T_i) / (1 − P_self)."""
        links, count = self._links_of(nodes)
        pairs_count = self.pair_count.view[links]
        pairs = ranges(self.pair_start.view[links], pairs_count)
        which = np.arange(len(links)).repeat(pairs_count)
        dst = self.pair_dst.view[pairs]
        prob = self.pair_prob.view[pairs]
        T = self.T.view
        waiting = prob * np.where(self.reach.view[dst], T[dst], 0.0)
        q: NDArray[np.float64] = self.base.view[links] + np.bincount(
            which, weights=waiting, minlength=len(links)
        )
        home = dst == nodes.repeat(count)[which]
        if not home.any():
            return links, count, q, q
        away = q - np.bincount(which, weights=np.where(home, waiting, 0.0), minlength=len(links))
        stay = np.bincount(which, weights=np.where(home, prob, 0.0), minlength=len(links))
        with np.errstate(divide="ignore"):
            x: NDArray[np.float64] = np.where(stay < 1.0, away / np.maximum(1.0 - stay, 0.0), math.inf)
        return links, count, q, x

    def _propagate_times(
        self, frontier: NDArray[np.int64], plannable: NDArray[np.bool_]
    ) -> tuple[NDArray[np.int64] | None, int]:
        """Eq. 5 backwards from ``frontier``; returns every experience visited (or ``None``: too
        many, solve from scratch) and the number of waves."""
        T = self.T.view
        visited = [frontier]
        waves, work = 0, 0
        while frontier.size:
            waves += 1
            work += frontier.size
            if work > 2 * self.n:
                return None, waves
            _, count, _, x = self._bellman(frontier)
            new = np.minimum.reduceat(x, count.cumsum() - count)
            old = T[frontier]
            moved = ~(np.abs(new - old) <= TOLERANCE * (1.0 + np.abs(new)))
            T[frontier] = new
            if not moved.any():
                break
            up = self.predecessors(frontier[moved])
            frontier = up[plannable[up]]
            visited.append(frontier)
        return (visited[0] if len(visited) == 1 else np.unique(np.concatenate(visited))), waves

    def _greedy(self, nodes: NDArray[np.int64]) -> NDArray[np.int64]:
        """Eq. 7 at ``nodes``, keeping the current action where it is as good; returns those whose
        action changed."""
        if nodes.size == 0:
            return nodes
        links, count, q, _ = self._bellman(nodes)
        lowest = np.minimum.reduceat(q, count.cumsum() - count)
        node_of = np.arange(len(nodes)).repeat(count)
        at = np.flatnonzero(q == lowest[node_of])
        first = at[np.concatenate(([True], node_of[at][1:] != node_of[at][:-1]))]
        improved = links[first]
        current = self.best.view[nodes]
        T = self.T.view[nodes]
        # the current action's Q, where it is one of the node's links
        q_current = np.full(len(nodes), math.inf)
        mine = links == current.repeat(count)
        q_current[node_of[mine]] = q[mine]
        keep = (current >= 0) & (q_current <= lowest + 1e-9 * (1.0 + T))
        chosen = np.where(keep, current, improved)
        changed = chosen != current
        self.best.view[nodes] = chosen
        renewed: NDArray[np.int64] = nodes[changed]
        return renewed

    def _first_step(self, nodes: NDArray[np.int64]) -> None:
        """P(goal) at ``nodes`` with the unseen share of the action about to be taken:
        Σ_l (1 − m) P_l(a*_i) P(goal | dst(l)), over Eq. 8's P from each outcome on."""
        if nodes.size == 0:
            return
        links = self.best.view[nodes]
        pairs_count = self.pair_count.view[links]
        pairs = ranges(self.pair_start.view[links], pairs_count)
        which = np.arange(len(nodes)).repeat(pairs_count)
        after = self.P.view[self.pair_dst.view[pairs]]
        summed = np.bincount(which, weights=self.pair_share.view[pairs] * after, minlength=len(nodes))
        self.P_first.view[nodes] = np.clip(summed, 0.0, 1.0)

    def _propagate_probability(
        self, frontier: NDArray[np.int64], plannable: NDArray[np.bool_]
    ) -> tuple[int, NDArray[np.int64]]:
        """Eq. 8 backwards from ``frontier`` under the best actions.

        Returns the number of waves and the experiences whose P changed. (P is 1 at goals and 0
        where the goal is out of reach, as kept.)
        """
        P = self.P.view
        waves = 0
        changed = [frontier[:0]]
        while frontier.size:
            waves += 1
            links = self.best.view[frontier]
            pairs_count = self.pair_count.view[links]
            pairs = ranges(self.pair_start.view[links], pairs_count)
            which = np.arange(len(frontier)).repeat(pairs_count)
            dst = self.pair_dst.view[pairs]
            prob = self.pair_prob.view[pairs]
            home = dst == frontier[which]
            if home.any():
                away = np.bincount(which, weights=np.where(home, 0.0, prob * P[dst]), minlength=len(frontier))
                stay = np.bincount(which, weights=np.where(home, prob, 0.0), minlength=len(frontier))
                new = np.where(stay < 1.0, away / np.maximum(1.0 - stay, 1e-300), 0.0)
            else:
                new = np.bincount(which, weights=prob * P[dst], minlength=len(frontier))
            new = np.clip(new, 0.0, 1.0)
            moved = ~(np.abs(new - P[frontier]) <= TOLERANCE)
            P[frontier] = new
            if not moved.any():
                break
            changed.append(frontier[moved])
            up = self.predecessors(frontier[moved])
            frontier = up[plannable[up]]
        return waves, np.unique(np.concatenate(changed))

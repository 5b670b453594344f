"""The plan to one goal, kept and brought up to date after each change of the network (Eq. 5–8).

A frame changes the network locally: it consolidates one experience (Eq. 2) and grounds or
consolidates one link (Eq. 3–4). Of Eq. 6's pairs only those of the links leaving that link's
source change, so a ``Planner`` does not solve again: it reads the network's change log
(``expnet.core.changes``). From the last exact plan it

1. makes Eq. 6's pairs again for the experiences whose links changed (and for those whose outcomes
   now reach the goal, when a new link connected a part of the network to it);
2. propagates Eq. 5 backwards from there, wave by wave: each wave sets T_i = min_a Q_i(a) at the
   experiences whose outcomes changed (an action's outcome back to i itself solved exactly,
   T_i = (base + Σ_{l ≠ i} P_l T_l) / (1 − P_i)), and the next wave is the predecessors of those whose
   T changed by more than ``TOLERANCE`` of itself;
3. takes Eq. 7's best action again wherever an outcome's T changed (keeping the old one where it is
   as good, as policy iteration does), and propagates Eq. 8 the same way from the experiences whose
   best action or pairs changed.

This is value iteration restricted to the experiences that a change reaches, started at the old fixed
point, so it ends at the new one (to the tolerance: the property test in ``tests/core/test_replan.py``
compares it with the plan from scratch after every change). A change of which experiences are goals,
a bulk load (``extend``), or a change that reaches more experiences than a full solve would visit,
makes a full solve (policy iteration, warm-started from the last plan).

On 50 experiences an update after one frame takes about a quarter of the time of a full solve, on
1,000 a sixtieth, on 10⁵ about a thousandth (medians, ``bench/bench_core.py``); ``expnet reproduce
--seed 0`` and ``--seed 3`` give the same per-run records with updates as with full solves (checked).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from expnet.core.goals import GoalLike, as_goal
from expnet.core.params import Params
from expnet.core.planning import Plan, centre_experience, solve
from expnet.core.waves import PlanState

if TYPE_CHECKING:
    from expnet.core.network import ExperienceNetwork

INCREMENTAL_FROM = 0
"""Plans to networks with more plannable experiences than this are updated, not solved again (a
large value: always solve from scratch)."""


class Planner:
    """The plan to one goal over one network, kept up to date (see the module's docstring).

    Args:
        network: the network to plan over; the planner reads its change log (``changes``).
        goal: the goal to plan to.

    ``plan()`` returns the plan for the network as it is now: the same ``Plan`` while nothing it
    depends on changed (no link grounded or consolidated, no experience's goal status changed),
    the last one updated after a local change, or a full solve.
    """

    def __init__(self, network: ExperienceNetwork, goal: GoalLike) -> None:
        self.network = network
        self.goal = as_goal(goal)
        self.changes = network.changes()
        self.how = "none"
        """How the last plan was made: ``"full"``, ``"updated"`` or ``"kept"`` (nothing changed)."""
        self._plan: Plan | None = None
        self._state: PlanState | None = None
        self._centre: int | None = None  # the goal's centre experience in the last full solve

    def _goals_moved(self, centre: int | None) -> bool:
        """Whether the experiences added or consolidated since may have changed goal status
        (``centre``: the goal's centre experience now)."""
        moved = self.changes.moved
        if not moved:
            return False
        if centre != self._centre:
            return True
        return self._state is None or self._state.goals_changed(self.network, self.goal, moved, centre)

    def plan(self) -> Plan:
        """The plan to the goal over the network as it is now."""
        log = self.changes
        # only an added or consolidated experience can change which one the centre is recognised as
        centre = centre_experience(self.network, self.goal) if log.moved or log.reloaded else self._centre
        if self._plan is not None and not (log.reloaded or log.touched) and not self._goals_moved(centre):
            log.moved.clear()  # consolidations that changed no goal: the plan stands
            self.how = "kept"
            return self._plan
        updated = None
        if self._state is not None and not log.reloaded and centre == self._centre:
            updated = self._state.update(self.network, self.goal, log.touched, log.moved, centre)
        log.clear()
        if updated is not None:
            self._plan, self.how = updated, "updated"
            return updated
        plan, outcomes, reach, seen = solve(self.network, self.goal, self._plan)
        self._plan, self.how = plan, "full"
        self._centre = centre_experience(self.network, self.goal)
        plannable = int((reach & ~plan.is_goal).sum())
        self._state = (
            PlanState(self.network, plan, outcomes, reach, seen)
            if outcomes is not None and plannable > INCREMENTAL_FROM and updatable(self.network.params)
            else None
        )
        return plan


def updatable(p: Params) -> bool:
    """Whether plans under ``p`` are updated (else solved again after every change): Eq. 5 with the
    unseen share and Eq. 8 with it at every step (0.4's), or both over the outcomes seen, Eq. 8 with
    or without the first step's share (0.5's default)."""
    if p.unseen_share != "prior":
        return False
    return p.p_goal_unseen == "every step" if p.unseen_in_time else p.p_goal_unseen in ("first step", "none")

"""The Pioneer's behaviour (§3.2.3): explore, or follow the grounded path with probability P(goal).

On entering an experience, or after E_timeout frames without a change, a behaviour is chosen: follow
when u < P(goal | current) with u ~ U(0, 1), performing a* (Eq. 7); otherwise explore with one of
Table 3's actions, drawn with weight 1/(1 + c) where c counts how often that action was started from the
current experience (less performed actions preferred). The choice holds until the next decision.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from expnet.core.errors import ExpnetError
from expnet.core.goals import GoalLike, as_goal
from expnet.core.params import Params
from expnet.core.planning import Plan
from expnet.core.replan import Planner
from expnet.core.state import FIELDS, StateError, rng_state, set_rng_state
from expnet.core.validate import shorten

if TYPE_CHECKING:
    from expnet.core.network import ExperienceNetwork


class Mode(str, Enum):
    """What the behaviour does at a decision: explore (an exploratory action) or follow (a*)."""

    EXPLORE = "explore"
    FOLLOW = "follow"


@dataclass(frozen=True)
class Decision:
    """What to do this frame: the motor command, why, (when following) the link followed, and
    P(goal | current) when the plan was consulted."""

    motor: tuple[float, ...]
    mode: Mode
    link: int | None = None
    p_goal: float | None = None


def exploration_weights(counts: Sequence[int]) -> NDArray[np.float64]:
    """§3.2.3: the probability of each exploratory action, ∝ 1/(1 + c_a).

    Examples:
        >>> exploration_weights([0, 1, 3, 0]).round(4)  # 1, 1/2, 1/4, 1 over their sum, 2.75
        array([0.3636, 0.1818, 0.0909, 0.3636])
    """
    w: NDArray[np.float64] = 1.0 / (1.0 + np.asarray(counts, dtype=np.float64))
    return w / float(w.sum())


class Behaviour:
    """Explore or follow, decided on each change of experience and at each timeout.

    Args:
        network: the network being grounded (planned on at each decision).
        goal: the goal to follow towards, or ``None`` to explore only.
        rng: the only source of randomness.
        params: Table 3's actions and E_timeout come from here.
        actions: exploratory actions; Table 3's by default.
        exploration: ``"least-performed"`` (the paper) or ``"uniform"`` (the random control).

    With ``params.explore_after_stall``, when following times out without a change of experience the
    next decision explores instead of drawing against P(goal) again. The paper does not say; without
    it a path whose action no longer changes the experience (pushing the object along) is followed
    for ever wherever P(goal) = 1.
    """

    def __init__(
        self,
        network: ExperienceNetwork,
        goal: GoalLike | None,
        rng: np.random.Generator,
        params: Params | None = None,
        *,
        actions: Sequence[tuple[float, ...]] | None = None,
        exploration: str = "least-performed",
    ) -> None:
        if exploration not in ("least-performed", "uniform"):
            raise ExpnetError(f"exploration must be 'least-performed' or 'uniform', got {exploration!r}")
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        self.network = network
        self.params = params or network.params
        self.goal = None if goal is None else as_goal(goal)
        self.planner = None if self.goal is None else Planner(network, self.goal)
        self.rng = rng
        self.actions = tuple(tuple(float(v) for v in a) for a in (actions or self.params.actions))
        self.exploration = exploration
        self.explore_after_stall = self.params.explore_after_stall
        self.started: defaultdict[tuple[int, int], int] = defaultdict(int)
        self._experience: int | None = None
        self._frames = 0
        self._decision: Decision | None = None
        self.timed_out = False  # whether this step's decision was forced by E_timeout
        self.decided = False  # whether this step's decision was made afresh

    def reset(self) -> None:
        """Forget the current decision: the next ``step`` decides afresh (after a pause)."""
        self._experience = None
        self._decision = None

    def get_state(self) -> dict[str, Any]:
        """The generator, the exploration counts and the decision in force (see ``expnet.core.state``)."""
        d = self._decision
        return {
            "rng": rng_state(self.rng),
            "started": [[e, a, c] for (e, a), c in self.started.items()],
            "experience": self._experience,
            "frames": self._frames,
            "timed_out": self.timed_out,
            "decision": None
            if d is None
            else {"motor": list(d.motor), "mode": d.mode.value, "link": d.link, "p_goal": d.p_goal},
        }

    def set_state(self, state: Any, where: str = "behaviour") -> None:
        F = FIELDS
        F.keys(state, {"rng", "started", "experience", "frames", "timed_out", "decision"}, where)
        n, links = self.network.n_experiences, self.network.n_links
        started: defaultdict[tuple[int, int], int] = defaultdict(int)
        for k, entry in enumerate(F.list(state["started"], f"{where}.started")):
            at = f"{where}.started[{k}]"
            e, a, c = F.list(entry, at, 3)
            key = (F.integer(e, f"{at}[0]", 0, n), F.integer(a, f"{at}[1]", 0, len(self.actions)))
            started[key] = F.integer(c, f"{at}[2]")
        experience = state["experience"]
        if experience is not None:
            F.integer(experience, f"{where}.experience", 0, n)
        frames = F.integer(state["frames"], f"{where}.frames")
        timed_out = F.boolean(state["timed_out"], f"{where}.timed_out")
        decision, d = None, state["decision"]
        if d is not None:
            at = f"{where}.decision"
            F.keys(d, {"motor", "mode", "link", "p_goal"}, at)
            if d["mode"] not in ("explore", "follow"):
                raise StateError(f"{at}.mode: must be 'explore' or 'follow', got {shorten(d['mode'])}")
            link = None if d["link"] is None else F.integer(d["link"], f"{at}.link", 0, links)
            motor = F.numbers(d["motor"], f"{at}.motor", len(self.actions[0]))
            p_goal = None if d["p_goal"] is None else F.number(d["p_goal"], f"{at}.p_goal", 0.0)
            decision = Decision(tuple(motor), Mode(d["mode"]), link, p_goal)
        set_rng_state(self.rng, state["rng"], f"{where}.rng")
        self.started, self._experience, self._frames = started, experience, frames
        self.timed_out, self._decision = timed_out, decision

    def times_out(self, experience: int) -> bool:
        """Whether ``step(experience)`` will decide anew because the decision in force ran
        E_timeout frames without a change of experience (a stall, for the agent to ground first)."""
        return self._frames >= self.params.timeout_frames and experience == self._experience

    def step(self, experience: int) -> Decision:
        """The decision in force for this frame, deciding anew on a change or a timeout."""
        timed_out = self._frames >= self.params.timeout_frames
        self.timed_out = self.times_out(experience)
        decision = self._decision
        self.decided = experience != self._experience or timed_out or decision is None
        if self.decided or decision is None:
            stalled = (
                self.explore_after_stall
                and self.timed_out
                and decision is not None
                and decision.mode is Mode.FOLLOW
            )
            decision = self._decision = self._decide(experience, allow_follow=not stalled)
            self._experience = experience
            self._frames = 0
        self._frames += 1
        return decision

    def plan(self) -> Plan:
        """The plan to the goal (Eq. 5–8), kept by the behaviour's ``Planner``: the same plan
        while the links and the goal experiences are unchanged, updated from the last one when
        they changed."""
        if self.planner is None:
            raise ExpnetError("a behaviour without a goal has no plan")
        return self.planner.plan()

    def _decide(self, experience: int, allow_follow: bool = True) -> Decision:
        u = self.rng.random()
        p_goal = None
        if self.goal is not None and allow_follow:
            route = self.plan()
            link = route.best_link_id(experience)
            p_goal = route.p_goal(experience)
            if link is not None and u < p_goal:
                motor = route.best_action(experience)
                assert motor is not None
                return Decision(motor, Mode.FOLLOW, link, p_goal)
        if self.exploration == "uniform":
            a = int(self.rng.integers(len(self.actions)))
        else:
            counts = [self.started[experience, b] for b in range(len(self.actions))]
            a = int(self.rng.choice(len(self.actions), p=exploration_weights(counts)))
        self.started[experience, a] += 1
        return Decision(self.actions[a], Mode.EXPLORE, None, p_goal)

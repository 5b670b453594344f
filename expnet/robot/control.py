"""What drives the robot frame by frame: the ``Controller`` protocol, and the EN's controller.

A controller turns each perceived frame into a motor command. The protocols of the studies
(``expnet.studies.protocol``) run the same loop whatever the controller is: the EN's behaviour
(``EnController``), the random control (the same, with uniform exploration), the Q-learning baseline
(``expnet.studies.baseline.QController``) or study 3's wander (``expnet.robot.wander.Wander``), which
may hand the steering to another controller while the object is in view.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

from expnet.core.goals import Goal

if TYPE_CHECKING:
    from expnet.robot.agent import Agent, Perceived


@dataclass(frozen=True)
class Command:
    """One frame's motor command and the behaviour that chose it.

    Attributes:
        motor: (v mm/s, w deg/s).
        mode: ``"explore"`` or ``"follow"`` (the EN's §3.2.3), ``"wander"`` or ``"avoid"`` (study 3),
            or ``"hold"``: the wander driving while it holds the steering off after a wall turn.
    """

    motor: tuple[float, float]
    mode: str


class Controller(Protocol):
    """Chooses the motor command of every frame of a run."""

    def begin(self) -> None:
        """The world was just changed under the robot (the object placed): nothing is in progress."""
        ...

    def reached(self, seen: Perceived) -> bool:
        """Whether this frame is the goal, as this controller knows it."""
        ...

    def command(self, seen: Perceived) -> Command:
        """The command for this frame."""
        ...

    def end(self, reached: bool | None) -> None:
        """The episode ended: at the goal (``True``), by losing the object (``False``), or cut off by
        the time limit (``None``)."""
        ...


class EnController:
    """The EN's behaviour through an ``Agent``: explore or follow (§3.2.3), towards ``goal``.

    The run ends when the current *experience* is a goal experience: the EN knows the world only
    through its experiences. The behaviour's state lives in the agent (``Agent.interrupt`` resets it).
    """

    def __init__(self, agent: Agent, goal: Goal) -> None:
        self.agent = agent
        self.goal = goal

    def begin(self) -> None:
        pass

    def reached(self, seen: Perceived) -> bool:
        return self.goal(self.agent.network.features(seen.experience))

    def command(self, seen: Perceived) -> Command:
        decision = self.agent.decide(seen.experience)
        return Command((float(decision.motor[0]), float(decision.motor[1])), decision.mode.value)

    def end(self, reached: bool | None) -> None:
        """The episode ended: the decision in force is over, so the next frame decides afresh (in
        study 3, the object's next entry into view is a new episode, not the old action resumed)."""
        self.agent.behaviour.reset()
